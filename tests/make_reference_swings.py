"""Regenerate tests/data/reference_swings.json: stored swings that guard every later change.

Run only on purpose (a model change that is meant to change results), from the repository
root: ``python tests/make_reference_swings.py``. The cases use the public API alone.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import flexswing as fs

CASES = {
    "base_case": {},
    "release_early": {"release": {"rule": "ReleaseAtTime", "time_s": 0.11449}},
    "head_signal": {"release": {"rule": "ReleaseAtZeroCrossing", "signal": "head"}},
    "never_released": {"release": {"rule": "NeverRelease"}},
    "rigid": {"options": {"n_modes": 0}, "release": {"rule": "ReleaseAtTime", "time_s": 0.13449}},
    "planned_38mps_ei100": {"club": {"shaft_ei_nm2": 100.0}, "torque": {"tmax_nm": 81.90, "tu_s": 0.33022}},
    "fast_ei110": {"club": {"shaft_ei_nm2": 110.0}, "torque": {"tmax_nm": 150.0, "tu_s": 0.3},
                   "release": {"rule": "ReleaseAtTime", "time_s": 0.2}},
    "straight_4_modes": {"options": {"n_modes": 4, "initial_shaft": "straight", "dt_s": 5e-4}},
    "heavy_head_ic": {"club": {"head_mass_kg": 0.35, "shaft_mass_kg": 0.11, "shaft_ei_nm2": 70.0},
                      "torque": {"tmax_nm": 120.0, "tu_s": 0.28}},
    "adaptive_base_case": {"method": "adaptive"},
    "stiffened_base_case": {"options": {"shaft_model": "stiffened"}},
    "stiffened_planned_38mps_ei100": {"club": {"shaft_ei_nm2": 100.0}, "torque": {"tmax_nm": 81.90, "tu_s": 0.33022},
                                      "options": {"shaft_model": "stiffened"}},
    "stiffened_damped_adaptive": {"options": {"shaft_model": "stiffened", "damping_ratio": 0.02},
                                  "method": "adaptive"},
}

RELEASES = {"ReleaseAtTime": fs.ReleaseAtTime, "ReleaseAtZeroCrossing": fs.ReleaseAtZeroCrossing,
            "NeverRelease": fs.NeverRelease}


def build(case: dict) -> dict:
    """The keyword arguments of flexswing.simulate for a case (the paper's linear model unless it names another)."""
    rel = dict(case.get("release", {"rule": "ReleaseAtZeroCrossing"}))
    rule = RELEASES[rel.pop("rule")](**rel)
    return dict(club=fs.Club(**case.get("club", {})), torque=fs.TrapezoidTorque(**case.get("torque", {})),
                release=rule, options=fs.SimulationOptions(**{"shaft_model": "linear", **case.get("options", {})}),
                method=case.get("method", "rk4"))


def figures(result) -> dict:
    """The figures a reference swing stores (None where not reached)."""
    def num(x):
        return None if x is None or not math.isfinite(x) else float(x)
    return {
        "status": result.status.value,
        "release_time_s": num(result.release_time_s),
        "theta_im_time_s": num(result.theta_im_time_s),
        "impact_time_s": num(result.impact_time_s),
        "head_speed_mps": num(result.head_speed_mps),
        "theta_im_rad": num(result.theta_im_rad),
        "head_position_m": [num(v) for v in result.head_position_m],
        "natural_frequencies_hz": [float(f) for f in result.natural_frequencies_hz],
    }


def main() -> None:
    out = {name: {"inputs": case, "expected": figures(fs.simulate(**build(case)))} for name, case in CASES.items()}
    path = Path(__file__).with_name("data") / "reference_swings.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path} ({len(out)} swings)")


if __name__ == "__main__":
    main()
