"""flexswing.simulator.compiled: during the first compile, single swings run the kernels' own code interpreted.

The interpreted twin must give the compiled code's numbers (the stored reference swings, to
1e-12, and the compiled swing itself, bit for bit where the arithmetic is the same), compile
nothing, and the background compile must fill numba's cache for the next process.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import flexswing as fs
from flexswing.simulator import compiled
from flexswing.simulator import swing as fs_swing

HERE = Path(__file__).parent
_spec = importlib.util.spec_from_file_location("make_reference_swings", HERE / "make_reference_swings.py")
make = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make)
REFERENCE = json.loads((HERE / "data" / "reference_swings.json").read_text())


@pytest.fixture
def interpreted(monkeypatch):
    """Make every single swing take the interpreted twin, as during a first compile."""
    monkeypatch.setitem(compiled._state, "ready", False)
    monkeypatch.setattr(compiled, "cached", lambda names=None: False)
    monkeypatch.setattr(compiled, "compiling_in_background", lambda: True)
    monkeypatch.setattr(compiled, "_start_background_compile", lambda: None)
    monkeypatch.setattr(compiled, "_background_allowed", lambda: True)
    monkeypatch.setattr(fs_swing, "INTERPRETED_SWING_MAX_S", math.inf)   # every reference case, long ones too
    calls = []
    twin = compiled.interpreted_kernels()
    monkeypatch.setattr(twin, "run_protocol", _counting(twin.run_protocol, calls))
    yield calls


def _counting(function, calls):
    def wrapper(*args):
        calls.append(1)
        return function(*args)
    return wrapper


def test_the_twin_is_plain_python_calling_itself():
    twin = compiled.interpreted_kernels()
    assert type(twin.run_protocol).__name__ == "function"
    assert twin.run_protocol.__globals__["derivatives"] is twin.derivatives
    assert twin.derivatives.__globals__["lane_derivatives"] is twin.lane_derivatives
    assert twin.lane_derivatives.__globals__["lane_forces"] is twin.lane_forces


# Interpreted, a swing costs some 400 times the compiled one: the base case runs in the fast set, the rest are slow.
@pytest.mark.parametrize("name", [n if n == "base_case" else pytest.param(n, marks=pytest.mark.slow)
                                  for n in sorted(REFERENCE)])
def test_interpreted_swings_equal_the_compiled_ones(name, interpreted):
    case = REFERENCE[name]
    got = make.figures(fs.simulate(**make.build(case["inputs"])))
    assert interpreted, "the swing did not run on the interpreted twin"
    compiled._state["ready"] = True
    want = make.figures(fs.simulate(**make.build(case["inputs"])))
    for key, expected in want.items():
        value = got[key]
        if isinstance(expected, float) and math.isfinite(expected):
            assert value == pytest.approx(expected, rel=1e-12, abs=1e-15), key
        elif isinstance(expected, list):
            assert value == pytest.approx(expected, rel=1e-12, abs=1e-15), key
        elif isinstance(expected, float):
            assert math.isnan(value) and math.isnan(expected), key
        else:
            assert value == expected, key


def test_interpreted_histories_equal_the_compiled_ones(interpreted):
    slow = fs.simulate()
    speed = slow.history("head_speed_mps")
    compiled._state["ready"] = True
    fast = fs.simulate()
    assert slow.head_speed_mps == fast.head_speed_mps
    assert speed == pytest.approx(fast.history("head_speed_mps"), rel=1e-12, abs=0.0)
    assert slow.energy_error == pytest.approx(fast.energy_error, rel=1e-9, abs=1e-15)


@pytest.mark.slow   # a cold compile in a subprocess
def test_a_first_swing_on_an_empty_cache_compiles_nothing_and_fills_the_cache(tmp_path):
    script = textwrap.dedent("""
        import json, time
        import flexswing
        from flexswing import compiled, kernels
        from numba.core.registry import CPUDispatcher
        r = flexswing.simulate()
        compiled_here = sum(len(v.signatures) for v in vars(kernels).values() if isinstance(v, CPUDispatcher))
        running = compiled.compiling_in_background()
        process = compiled._state["process"]
        if process is not None:
            process.wait(timeout=900)
        print(json.dumps({"hv": r.head_speed_mps, "compiled_here": compiled_here, "running": running,
                          "cached": compiled.cached()}))
    """)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    env.pop("NUMBA_DISABLE_JIT", None)
    env.pop("FLEXSWING_BACKGROUND_COMPILE", None)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=1200)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["compiled_here"] == 0 and data["running"] and data["cached"]
    assert data["hv"] == fs.simulate().head_speed_mps
    again = subprocess.run([sys.executable, "-c", "from flexswing import compiled; print(compiled.cached())"],
                           capture_output=True, text=True, env=env, timeout=120)
    assert again.stdout.strip() == "True"


def test_a_long_swing_is_not_interpreted(interpreted, monkeypatch):
    """Interpreted, a step costs some 400 compiled ones: a long swing waits for the compiled kernels instead."""
    monkeypatch.setattr(fs_swing, "INTERPRETED_SWING_MAX_S", 5e-3)
    options = fs.SimulationOptions(dt_s=1e-4, end_time_s=5.0)
    assert fs_swing.PreparedSwing(options=options)._compiled_cost_s() > 5e-3
    fs.simulate(options=options, keep="events")
    assert not interpreted
    assert fs_swing.PreparedSwing()._interpretable     # the base case is short enough


def test_a_kernel_about_to_compile_in_this_process_is_detected():
    """A signature neither loaded nor in numba's cache compiles on the call; one loaded does not."""
    import numba

    fresh = numba.njit(cache=False)(lambda x: x + 1.0)
    assert compiled._compiles_here(fresh, (1.0,))
    fresh(1.0)
    assert not compiled._compiles_here(fresh, (1.0,))
    assert compiled._compiles_here(fresh, (1,))          # another signature: compiled again


def test_a_compile_in_this_process_says_so_once(monkeypatch):
    """Issue 21, item 3: the first DOP853 swing from Python compiled for some 35 s without a word (its
    coefficients make run_protocol's second signature, which the background compile does not make)."""
    monkeypatch.setattr(compiled, "_state", dict(compiled._state, compile_noticed=False, kinds_seen=set()))
    monkeypatch.setattr(compiled, "_compiles_here", lambda dispatcher, args: True)
    with pytest.warns(compiled.CompileNotice, match="compiling the numerical kernel run_protocol"):
        compiled._notice_compile("run_protocol", (1.0, None))
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compiled._notice_compile("run_protocol", (1.0, 2.0))   # once per process


def test_a_dop853_swing_is_checked_and_once_loaded_says_nothing(monkeypatch, recwarn):
    asked = []
    real = compiled._compiles_here
    options = fs.SimulationOptions(end_time_s=0.05)
    fs.simulate(method="adaptive", options=options)          # loaded (or compiled) in this process
    monkeypatch.setattr(compiled, "_state", dict(compiled._state, compile_noticed=False, kinds_seen=set()))
    monkeypatch.setattr(compiled, "_compiles_here", lambda d, a: asked.append(d) or real(d, a))
    recwarn.clear()
    fs.simulate(method="adaptive", options=options)
    assert compiled.K.run_protocol in asked                  # the adaptive swing's kernel is checked
    assert not [w for w in recwarn if issubclass(w.category, compiled.CompileNotice)]
