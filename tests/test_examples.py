"""Examples are tests: every script in examples/ and every command shown in the README runs.

The README's console blocks (``$ command`` followed by its output) are run through
``flexswing.cli.main`` and their output compared line by line; its Python blocks are run
and, where a bare block introduced by "prints" follows, their output compared (both in this
process: the output is what is checked); the example scripts and the benchmark command
(with few repetitions) run in subprocesses, as a user runs them, and are marked slow.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from flexswing.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
README = (ROOT / "README.md").read_text()
FENCE = re.compile(r"^```(\w*)\n(.*?)^```\n", re.S | re.M)


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("NUMBA_DISABLE_JIT", None)
    return env


def _blocks() -> list[tuple[str, str, str]]:
    """(language, body, text between this block and the next) for each fenced block of the README."""
    found = list(FENCE.finditer(README))
    out = []
    for i, m in enumerate(found):
        after = README[m.end():found[i + 1].start()] if i + 1 < len(found) else README[m.end():]
        out.append((m.group(1), m.group(2), after))
    return out


def _console_commands() -> list[tuple[str, str, tuple[str, ...]]]:
    """(command, its output, the commands before it in its block): a block's commands run in one folder, in
    order, as a user types them (``identify --example-file swing.csv``, then ``identify --measured swing.csv``)."""
    cmds = []
    for lang, body, _ in _blocks():
        if lang != "console":
            continue
        before: list[str] = []
        for chunk in re.split(r"^\$ ", body, flags=re.M)[1:]:
            command, _, output = chunk.partition("\n")
            cmds.append((command.strip(), output, tuple(before)))
            before.append(command.strip())
    return cmds


def _python_blocks() -> list[tuple[str, str | None]]:
    blocks = _blocks()
    out = []
    for i, (lang, body, after) in enumerate(blocks):
        if lang == "python":
            expected = None
            if i + 1 < len(blocks) and blocks[i + 1][0] == "" and after.strip() == "prints":
                expected = blocks[i + 1][1]
            out.append((body, expected))
    return out


# README commands and blocks that take some seconds each (planning fitting clubs, a sweep, an identification, a
# DOP853 swing at 1e-10 with its JSON): they run in the full suite, marked slow. Matched on their text, not their place.
SLOW_README = ("flexswing compare ", "flexswing.sweep(", "integrator=DOP853(rtol=1e-10", "flexswing identify --measured")


def _cases(items, text=lambda item: item):
    return [pytest.param(*item if isinstance(item, tuple) else (item,),
                         marks=[pytest.mark.slow] if any(w in text(item) for w in SLOW_README) else [])
            for item in items]


def test_there_are_examples_and_readme_commands():
    assert EXAMPLES, "examples/ holds no scripts"
    assert _console_commands() and _python_blocks()


@pytest.mark.slow   # each script in a fresh interpreter, as a user runs it
@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True,
                          env=_env(), timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip()
    assert "Traceback" not in proc.stderr


@pytest.mark.parametrize("command, expected, before", _cases(_console_commands(), lambda c: c[0]),
                         ids=[c for c, _, _ in _console_commands()])
def test_readme_console_command(command, expected, before, tmp_path, monkeypatch, capsys):
    """Each command through ``flexswing.cli.main`` in this process, after the commands before it in its
    block: the output is what is checked (test_cli_main.py's test_python_dash_m_in_a_subprocess runs
    ``python -m flexswing`` as a user does)."""
    argv = shlex.split(command)
    assert argv[0] == "flexswing", "README console blocks run flexswing commands only"
    monkeypatch.chdir(tmp_path)
    for earlier in before:
        main(shlex.split(earlier)[1:])
    capsys.readouterr()
    code = main(argv[1:])   # (progress lines, a bar on a terminal, are not shown: conftest's progress_lines)
    out = capsys.readouterr()
    _assert_shown(expected, code, out.out + out.err, out.err)


def _assert_shown(expected: str, code: int, printed: str, err: str) -> None:
    # The exit status the shown output implies: 2 for a usage error, 1 for a plan out of reach.
    expected_code = 2 if ": error:" in expected else 1 if ": cannot plan:" in expected else 0
    assert code == expected_code, err
    got = printed.rstrip().splitlines()
    assert [line.rstrip() for line in got] == [line.rstrip() for line in expected.rstrip().splitlines()]


@pytest.mark.parametrize("index", _cases(range(len(_python_blocks())), lambda i: _python_blocks()[i][0]))
def test_readme_python_block(index, tmp_path, monkeypatch, capsys):
    """Each block run as a script in this process (its own globals, in an empty folder), its print-out compared."""
    code, expected = _python_blocks()[index]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, f"README.md python block {index}", "exec"), {"__name__": "__main__"})
    printed = capsys.readouterr().out
    if expected is not None:
        assert printed.rstrip().splitlines() == expected.rstrip().splitlines()


def test_readme_setup_commands_are_what_ci_runs():
    lang, body, _ = _blocks()[0]
    assert lang == "bash"
    install, test = body.strip().splitlines()
    venv = "python3 -m venv .venv && . .venv/bin/activate && "
    assert install == venv + 'python -m pip install -e ".[test]" && flexswing reproduce'
    assert test == venv + 'python -m pip install -e ".[test]" && python -m pytest -q'
    ci = (ROOT / ".ci" / "run").read_text()
    assert '-m pip install -e ".[test]"' in ci
    assert "\npython -m pytest -q --durations=15\n" in ci          # the whole suite, its 15 slowest named
    assert 'python -m pytest -m "not slow"' in README            # the fast set is named beside them


def test_readme_says_how_to_install_the_engine_its_first_warning_suggests():
    """Issue 21, item 8: every default case warns "try --shaft-model exact", which the set-up lines do
    not install: the text after the first output that warns says how, once, and pyproject has the extra."""
    blocks = _blocks()
    first = next(i for i, (lang, body, _) in enumerate(blocks) if lang == "console" and "--shaft-model exact" in body)
    after = blocks[first][2]
    assert 'python -m pip install -e ".[exact]"' in after, after
    assert README.count('pip install -e ".[exact]"') == 1
    assert "exact = [" in (ROOT / "pyproject.toml").read_text()


@pytest.mark.slow   # the benchmark, in a subprocess
def test_readme_benchmark_command(tmp_path):
    commands = [line for lang, body, _ in _blocks() if lang == "bash" for line in body.splitlines()
                if line.startswith("python benchmarks/")]
    assert commands, "the README shows no benchmark command"
    for command in commands:
        argv = shlex.split(command)
        argv = [sys.executable, str(ROOT / argv[1]), *argv[2:]]
        argv = [str(tmp_path / "bench.json") if a == "bench.json" else a for a in argv]
        proc = subprocess.run([*argv, "--repeats", "5", "--pure-repeats", "1"], cwd=tmp_path,
                              capture_output=True, text=True, env=_env(), timeout=900)
        assert proc.returncode == 0, proc.stderr
        for word in ("compiled kernel loop", "pure / compiled", "targets:"):
            assert word in proc.stdout
        data = json.loads((tmp_path / "bench.json").read_text())
        assert data["compiled_loop"]["median_us"] > 0
        assert set(data["targets"].values()) <= {"PASS", "MISS"}
        assert data["import_alone"]["signatures_compiled_by_import"] == 0
        assert data["import_alone"]["cache_files_after_import"] == 0
