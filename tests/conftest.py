"""Shared, expensive results for the physics tests (each swing is simulated once per session).

Markers (registered in pyproject.toml): ``slow`` for what a developer need not run after each
change (cold compiles, subprocesses, Exudyn, Dask, the browser, fuzzing, long sweeps) and
``exact`` for the optional exact engine; an ``exact`` test is always ``slow`` as well (added
here, so a test names the engine once).
"""

from __future__ import annotations

import os
import time

# One BLAS thread in the test process and its subprocesses, set before numpy loads OpenBLAS:
# the fitting clubs' small finite-element eigensolves, threaded on a busy 2-core machine, spin
# against the other processes and run some 40 times slower (test_entry_f_tapered_profile_and_cpm:
# 52 s threaded, 1.2 s on one thread). A value set by the caller is kept.
for _name in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

import pytest  # noqa: E402

import flexswing as fs  # noqa: E402


def pytest_collection_modifyitems(items):
    """Every test on the exact engine is slow too: ``-m "not slow"`` never starts Exudyn."""
    for item in items:
        if item.get_closest_marker("exact") is not None and item.get_closest_marker("slow") is None:
            item.add_marker(pytest.mark.slow)


@pytest.fixture(autouse=True)
def progress_lines(monkeypatch) -> list[str]:
    """The progress lines (flexswing.common.progress) a test's commands printed, kept apart from stderr.

    In this process stderr is no terminal, so a long command prints a line per stage there (a
    user's log); what the tests read on stderr is the command's own output and its errors, the
    same whatever a cache saved (a calibration made by an earlier test prints nothing). A test
    that checks the progress reads this list; a subprocess test sees the real stderr.
    """
    from flexswing.common.progress import Progress

    lines: list[str] = []
    monkeypatch.setattr(Progress, "_say", staticmethod(lines.append))
    return lines


# The paper's model: the physics tests that quote the paper's or the linear model's figures use it.
PAPER_OPTIONS = fs.SimulationOptions(shaft_model="linear")


@pytest.fixture(scope="session")
def base_rk4() -> fs.SwingResult:
    """The paper's base case (its linear shaft model): RK4 at 1 ms, 2 modes, zero-crossing release."""
    return fs.simulate(options=PAPER_OPTIONS)


@pytest.fixture(scope="session")
def base_adaptive() -> fs.SwingResult:
    """The same swing by the adaptive DOP853 cross-check (tolerance 1e-11)."""
    return fs.simulate(options=PAPER_OPTIONS, method="adaptive")


@pytest.fixture(scope="session")
def base_half_step() -> fs.SwingResult:
    """The base case at half the step, 0.5 ms."""
    return fs.simulate(options=fs.SimulationOptions(dt_s=5.0e-4, shaft_model="linear"))


@pytest.fixture(scope="session")
def base_quarter_step() -> fs.SwingResult:
    """The base case at a quarter of the step, 0.25 ms."""
    return fs.simulate(options=fs.SimulationOptions(dt_s=2.5e-4, shaft_model="linear"))


@pytest.fixture(scope="session")
def quick(tmp_path_factory):
    """The quick reproduction, run once (2 workers) into a temporary folder: (folder, run, wall time [s]).

    The tests of flexswing.study (test_runner, test_figures, test_figNN, test_claims, test_report,
    test_cli_reproduce, test_reproduce) read what it wrote; those that rerun it work on copies.
    """
    from flexswing.study import runner

    out = tmp_path_factory.mktemp("reproduce") / "out"
    t0 = time.perf_counter()
    res = runner.run_reproduction(out, quick=True, workers=2, progress=False)
    return out, res, time.perf_counter() - t0
