"""Stored reference swings: every event time, Hv and theta_im of ten swings, to 1e-12.

``tests/data/reference_swings.json`` was written by ``tests/make_reference_swings.py``
from the public API before the architecture change (commit f2ed781) and guards every
later change: a change that moves a result has to regenerate the file on purpose and
say why. The adaptive case is integrated by a different DOP853 implementation since
(the compiled one instead of scipy's), so it is held to the integrator's tolerance.
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

import flexswing as fs

HERE = Path(__file__).parent
_spec = importlib.util.spec_from_file_location("make_reference_swings", HERE / "make_reference_swings.py")
make = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make)
REFERENCE = json.loads((HERE / "data" / "reference_swings.json").read_text())
RK4_RTOL = 1e-12
ADAPTIVE_RTOL = 1e-9   # two DOP853 codes at tolerance 1e-11 (measured agreement 7e-14 in Hv)


@pytest.mark.parametrize("name", sorted(REFERENCE))
def test_reference_swing(name):
    case = REFERENCE[name]
    got = make.figures(fs.simulate(**make.build(case["inputs"])))
    rtol = ADAPTIVE_RTOL if case["inputs"].get("method") == "adaptive" else RK4_RTOL
    for key, expected in case["expected"].items():
        value = got[key]
        if key == "head_position_m":
            # X is zero at impact by definition (the event): compare it absolutely.
            assert abs(value[0] - expected[0]) <= 1e-12, key
            assert value[1] == pytest.approx(expected[1], rel=rtol), key
        elif isinstance(expected, list):
            assert value == pytest.approx(expected, rel=rtol), key
        elif expected is None or isinstance(expected, str):
            assert value == expected, key
        else:
            assert math.isfinite(value) and value == pytest.approx(expected, rel=rtol, abs=0.0), key


def test_reference_cases_cover_every_release_rule_and_integrator():
    rules = {c["inputs"].get("release", {"rule": "ReleaseAtZeroCrossing"})["rule"] for c in REFERENCE.values()}
    assert rules == {"ReleaseAtZeroCrossing", "ReleaseAtTime", "NeverRelease"}
    assert any(c["inputs"].get("method") == "adaptive" for c in REFERENCE.values())
    assert any(c["inputs"].get("options", {}).get("n_modes") == 0 for c in REFERENCE.values())
