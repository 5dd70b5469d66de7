"""Fig. 8: head speed against Tmax for three Ic at EI 70 N m^2, the posture condition met."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..base import Figure, FigureData, Piece
from ..grid import Grid
from ..pieces import ic_calibration_specs
from ._calibration import calibration_notes, calibration_table, draw_calibration, paper_meta


def tmax_spread(per: Mapping[str, dict]) -> dict | None:
    """The Tmax each club needs at common speeds, from its planner line Tmax(Hv), and their spread."""
    ranges = [v["fit_hv_range_mps"] for v in per.values() if v["fit_hv_range_mps"]]
    if len(ranges) == len(per) and all(v["tmax_line"] for v in per.values()):
        lo, hi = max(r[0] for r in ranges), min(r[1] for r in ranges)
        if hi > lo:
            speeds = np.linspace(lo, hi, 5)
            tm = np.array([[v["tmax_line"]["slope"] * s + v["tmax_line"]["intercept"] for s in speeds]
                           for v in per.values()])
            rel = (tm.max(axis=0) - tm.min(axis=0)) / tm.mean(axis=0)
            return {"speeds_mps": speeds.tolist(), "tmax_nm": tm.tolist(), "relative_spread": rel.tolist(),
                    "max_relative_spread": float(rel.max()), "common_range_mps": [lo, hi]}
    return None


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    pieces = [p[s.name] for s in ic_calibration_specs(grid)]
    tab, per = calibration_table(pieces, "ic [kg m^2]", grid.ic_values_kgm2)
    return FigureData("fig08", f"Head speed against Tmax for three Ic at EI {grid.ic_shaft_ei_nm2:g} N m^2",
                      "As Fig. 7 for clubs given by Ic about the shaft root (Club.from_moment_of_inertia, "
                      f"{grid.ic_shaft_mass_kg:g} kg shaft, solid-sphere head) at EI {grid.ic_shaft_ei_nm2:g} N m^2.",
                      {"fig08": tab}, {"per_ic": per, "tmax_spread": tmax_spread(per), **paper_meta()})


def draw(data: FigureData) -> Any:
    ei = next(iter(data.meta["per_ic"].values()))["club"]["shaft_ei_nm2"]
    return draw_calibration(data, "fig08", "ic [kg m^2]", "per_ic",
                            lambda k, d: f"Ic {float(k):g} kg m$^2$ (head {d['club']['head_mass_kg'] * 1e3:.0f} g)",
                            f"Fig. 8: Hv against Tmax for three Ic, EI {ei:g} N m$^2$, theta_im = 3 pi/2")


def notes(data: FigureData) -> list[str]:
    return calibration_notes(data.meta["per_ic"], lambda k: f"Ic {k} kg m^2")


FIGURE = Figure("fig08", ic_calibration_specs, assemble, draw, notes)
