"""Random and hostile command lines: exit 0, 1 or 2, never a traceback; an error is one line naming a flag."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flexswing.cli.main import main

pytestmark = pytest.mark.slow   # fuzzing

SIMULATE_FLAGS = ("--ei", "--shaft-mass", "--head-mass", "--tmax", "--tu", "--te", "--release", "--modes", "--dt",
                  "--end-time", "--damping-ratio", "--head-radius", "--arm-length", "--grip-part-length")
CLUB_FLAGS = ("--length-in", "--head-g", "--shaft-g", "--grip-g", "--cpm", "--clamp-in", "--tip-weight-g",
              "--swingweight", "--moi-kgcm2", "--ei", "--head-mass")
VALUES = st.one_of(st.sampled_from(["-1e-3", "-inf", "inf", "nan", "0", "-0", "1e300", "5e-324", "", "abc", "D2",
                                    "zero", "never", "0.2", "7", "7.0"]),
                   st.floats(-1e3, 1e3, allow_nan=False).map(repr))


def _check_run(capsys, argv):
    try:
        code = main(argv)
    except SystemExit as exc:   # pragma: no cover - main returns, it does not exit
        pytest.fail(f"main raised SystemExit({exc.code}) for {argv}")
    out = capsys.readouterr()
    assert code in (0, 1, 2), (argv, code)
    assert "Traceback" not in out.err, (argv, out.err)
    if code == 2:
        lines = out.err.strip().splitlines()
        assert len(lines) == 1 and "error" in lines[0], (argv, out.err)
    return code, out


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(pairs=st.lists(st.tuples(st.sampled_from(SIMULATE_FLAGS), VALUES), max_size=3))
def test_random_simulate_command_lines(capsys, pairs):
    argv = ["simulate", "--json", "--end-time", "0.5"]
    for flag, value in pairs:
        argv += [flag, value]
    _check_run(capsys, argv)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.function_scoped_fixture])
@given(pairs=st.lists(st.tuples(st.sampled_from(CLUB_FLAGS), VALUES), max_size=3))
def test_random_club_command_lines(capsys, pairs):
    argv = ["club", "--json", "--modes", "1"]
    for flag, value in pairs:
        argv += [flag, value]
    _check_run(capsys, argv)
