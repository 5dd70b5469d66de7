"""Fig. 7: head speed against Tmax for three EI, the posture condition met (light club)."""

from __future__ import annotations

from typing import Any, Mapping

from ..base import Figure, FigureData, Piece
from ..grid import Grid
from ..pieces import ei_calibration_specs
from ._calibration import calibration_notes, calibration_table, draw_calibration, paper_meta


def assemble(p: Mapping[str, Piece], grid: Grid) -> FigureData:
    pieces = [p[s.name] for s in ei_calibration_specs(grid)]
    tab, per = calibration_table(pieces, "ei [N m^2]", grid.ei_values_nm2)
    lo, hi = pieces[0].meta["fit_speed_range_mps"]
    return FigureData("fig07", "Head speed against Tmax for three EI, posture condition met",
                      "Every point meets theta_im = 3 pi/2 (the calibration curve of flexswing.calibrate: for each Tmax "
                      "the smallest rising-branch Tu). Filled points: the planner's fit points (first rising stretch, "
                      f"Hv in {lo:g}-{hi:g} m/s); lines: Hv = a Tmax + b fitted to them. Light club masses (0.075 kg shaft, "
                      "0.20 kg head).", {"fig07": tab}, {"per_ei": per, **paper_meta()})


def draw(data: FigureData) -> Any:
    return draw_calibration(data, "fig07", "ei [N m^2]", "per_ei",
                            lambda k, d: f"EI {float(k):g} N m$^2$",
                            "Fig. 7: Hv against Tmax, theta_im = 3 pi/2 (light club: Ic "
                            f"{next(iter(data.meta['per_ei'].values()))['club']['ic_kgm2']:.4f} kg m$^2$)")


def notes(data: FigureData) -> list[str]:
    return calibration_notes(data.meta["per_ei"], lambda k: f"EI {k} N m^2")


FIGURE = Figure("fig07", ei_calibration_specs, assemble, draw, notes)
