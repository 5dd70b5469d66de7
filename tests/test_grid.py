"""flexswing.study.grid: every grid and setting of the reproduction (part of each cache key)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import flexswing as fs
from flexswing.study.grid import Grid


def test_the_full_grid_is_the_papers_settings_on_its_linear_model():
    g = Grid.full()
    assert g == Grid() and not g.quick
    assert g.te_s == fs.TrapezoidTorque().te_s == 0.05        # the paper's plateau, from the torque spec
    assert (g.tmax_nm, g.base_tu_s) == (100.0, 0.116)
    assert g.options() == fs.SimulationOptions(shaft_model="linear")
    assert g.options(n_modes=0).n_modes == 0
    assert g.bounds().tmax_step_nm == 10.0
    assert g.speeds_mps == tuple(float(v) for v in range(33, 43))


def test_tu_values_run_from_the_plateau_to_600_ms_on_the_step():
    """50 ms to 600 ms by 2 ms is 276 values (by 10 ms in the quick grid: 56), rounded to the ns."""
    full, quick = Grid.full().tu_values_s(), Grid.quick_grid().tu_values_s()
    assert full.size == 276 and quick.size == 56
    assert full[0] == 0.05 and full[-1] == 0.6 and quick[-1] == 0.6
    np.testing.assert_allclose(np.diff(full), 0.002, rtol=0, atol=1e-9)
    assert 0.116 in full                                       # the base case's Tu is on the grid


def test_the_quick_grid_is_coarser_and_both_are_json_cache_keys():
    q, f = Grid.quick_grid(), Grid.full()
    assert q.quick and q.tu_step_s > f.tu_step_s and len(q.speeds_mps) < len(f.speeds_mps)
    d = q.as_dict()
    assert json.loads(json.dumps(d)) == d and d["speeds_mps"] == [33.0, 37.0, 42.0]
    assert Grid(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()}) == q
    assert f.as_dict() != d
    with pytest.raises(Exception):
        q.tmax_nm = 90.0                                       # frozen
