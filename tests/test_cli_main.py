"""flexswing.cli.main: the parser with every subcommand, --version and --help, exit statuses, ``python -m flexswing``.

The first three tests are moved unchanged from tests/test_cli.py; the subcommand and negative-value tests are new.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import flexswing
from flexswing.cli.main import SUBCOMMANDS, build_parser, main

from test_cli_simulate import same_as_api


def test_version_and_help(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"flexswing {flexswing.__version__}"
    assert main(["simulate", "--help"]) == 0
    assert "--ei" in capsys.readouterr().out
    assert main([]) == 2
    assert "required" in capsys.readouterr().err


def test_python_dash_m_runs_the_command_line(capsys, monkeypatch):
    """flexswing/__main__.py in this process (the subprocess test below runs it as a user does)."""
    import runpy

    monkeypatch.setattr(sys, "argv", ["flexswing", "--version"])
    with pytest.raises(SystemExit) as done:
        runpy.run_module("flexswing.__main__", run_name="__main__")
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"flexswing {flexswing.__version__}"


@pytest.mark.slow
def test_python_dash_m_in_a_subprocess():
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    ok = subprocess.run([sys.executable, "-m", "flexswing", "simulate", "--json"], capture_output=True,
                        text=True, env=env, timeout=300)
    assert ok.returncode == 0, ok.stderr
    data = json.loads(ok.stdout)
    same_as_api(data, flexswing.simulate())
    bad = subprocess.run([sys.executable, "-m", "flexswing", "simulate", "--ei", "-5"], capture_output=True,
                         text=True, env=env, timeout=300)
    assert bad.returncode == 2
    assert bad.stdout == ""
    assert bad.stderr == "flexswing simulate: error: --ei = -5.0 is out of range: allowed [1, 100000] N m^2\n"



# Parsing imports no heavy module: the command line answers --help, --version and a bad flag at
# once (issue 21, item 2: 2.6 s when every command imported numba and scipy before parsing).
# (flexswing.planning.objectives is light on purpose: plan's --objective choices are its names)
_HEAVY_MODULES = ("numba", "scipy", "pandas", "matplotlib", "flexswing.simulator", "flexswing.planning.planner",
                  "flexswing.planning.adapt", "flexswing.planning.optimise", "flexswing.sweeps")
_PARSE_ONLY = """
import contextlib, io, json, sys
from flexswing.cli.main import main
codes = []
for argv in (["--help"], ["--version"], ["--bogus"], ["club", "--lenght-in", "45"], ["simulate", "--help"],
             ["plan", "--help"], ["club", "--help"], ["compare", "--help"], ["identify", "--help"],
             ["sweep", "--help"], ["animate", "--help"], ["view", "--help"], ["reproduce", "--help"]):
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        codes.append(main(argv))
print(json.dumps({"codes": codes, "loaded": [m for m in %r if m in sys.modules]}))
""" % (_HEAVY_MODULES,)


@pytest.mark.slow
def test_parsing_imports_neither_numba_nor_scipy():
    """In a fresh interpreter: every parser, its help and its one-line errors, without numba, scipy, pandas
    or the simulator (they are imported where a command runs)."""
    done = subprocess.run([sys.executable, "-c", _PARSE_ONLY], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["codes"] == [0, 0, 2, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    assert out["loaded"] == []
    # --version alone builds no parser and loads not even numpy
    version = subprocess.run([sys.executable, "-c", "import sys; from flexswing.cli.main import main; "
                              "code = main(['--version']); print(code, 'numpy' in sys.modules)"],
                             capture_output=True, text=True, timeout=120)
    assert version.stdout.splitlines() == [f"flexswing {flexswing.__version__}", "0 False"], version.stderr


def test_the_public_api_is_imported_on_first_use():
    """``import flexswing`` is cheap, and every public name still resolves (to the defining module's object)."""
    import importlib

    for name in flexswing.__all__:
        module = importlib.import_module("flexswing." + flexswing.PUBLIC_NAMES[name])
        assert getattr(flexswing, name) is getattr(module, name)
    assert set(flexswing.__all__) == set(flexswing.PUBLIC_NAMES)
    assert set(flexswing.__all__) <= set(dir(flexswing))
    with pytest.raises(AttributeError):
        flexswing.no_such_name


def test_every_subcommand_is_registered():
    parser = build_parser()
    choices = parser._subparsers._group_actions[0].choices
    assert list(choices) == ["simulate", "plan", "club", "compare", "identify", "sweep", "fit", "animate", "view",
                             "reproduce"]
    assert len(SUBCOMMANDS) == len(choices)


@pytest.mark.parametrize("argv, needle", [
    (["--tu", "-1e-3"], "--tu = -0.001 is out of range"),
    (["--tmax", "-inf"], "--tmax = -inf is out of range"),
])
def test_a_negative_value_reaches_the_range_check(capsys, argv, needle):
    """argparse takes '-1e-3' for a flag; main joins it to its flag so the spec reports it with its range."""
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("flexswing simulate: error: ") and needle in err and "expected one argument" not in err


def test_a_mode_solver_failure_is_one_line_exit_1(monkeypatch, capsys):
    """A shaft table whose modes fail their own checks ends in one line on stderr, exit status 1, no traceback."""
    from flexswing.cli.main import main
    from flexswing.core import modes

    def refuse(*args, **kwargs):
        raise modes.ModeSolverError("the modes of this shaft table came out of order")

    monkeypatch.setattr("flexswing.simulator.swing.swing_system", refuse)
    assert main(["simulate"]) == 1
    err = capsys.readouterr().err
    assert err.strip() == "flexswing simulate: error: the modes of this shaft table came out of order"


def test_a_compile_notice_is_one_line_on_the_command_line(monkeypatch, capsys):
    """A kernel compiling in the process (CompileNotice) shows as its one line, not as Python's
    two-line warning (file and source line); other warnings are left as they are."""
    from flexswing.cli.main import main
    from flexswing.simulator import compiled

    monkeypatch.setattr(compiled, "_state", dict(compiled._state, compile_noticed=False, kinds_seen=set()))
    monkeypatch.setattr(compiled, "_compiles_here", lambda dispatcher, args: True)
    monkeypatch.setattr(compiled, "kernels", lambda single_swing=False: compiled.K)
    assert main(["simulate", "--json"]) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if "compiling the numerical kernel" in line]
    assert len(err) == 1 and err[0].startswith("flexswing: compiling the numerical kernel"), err
