"""``flexswing reproduce``: its flags, its errors (one line, exit 2) and a run through the command line.
"""

from __future__ import annotations

import pytest

from flexswing.study import claims as C
from flexswing.study import cli_reproduce

from reproduction import _parser, _copy


# --- command line ----------------------------------------------------------------------------------
@pytest.mark.parametrize("flags, needle", [
    (["--workers", "0"], "--workers"), (["--workers", "-3"], "--workers"), (["--workers", "two"], "--workers")])
def test_bad_workers_exit_2_with_one_line(flags, needle, tmp_path, capsys):
    args = _parser().parse_args(["reproduce", "--out", str(tmp_path / "o"), *flags])
    assert args.func(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err
    assert not (tmp_path / "o").exists()

def test_out_that_is_a_file_exits_2(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    for out in (f, f / "sub"):
        args = _parser().parse_args(["reproduce", "--out", str(out), "--quick"])
        assert args.func(args) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err

def test_cli_reproduce_runs_and_prints_verdicts(quick, tmp_path, capsys):
    out, _, _ = quick
    out = _copy(out, tmp_path)
    args = _parser().parse_args(["reproduce", "--out", str(out), "--quick", "--workers", "1"])
    assert args.func(args) == 0
    printed = capsys.readouterr().out
    for cid in C.CLAIM_IDS:
        assert cid in printed

def test_default_out_and_workers():
    args = _parser().parse_args(["reproduce"])
    assert args.out == "flexswing-output/reproduction" and args.workers is None and not args.quick
    assert args.stiffened is True
    assert args.func is cli_reproduce.run_reproduce
    assert _parser().parse_args(["reproduce", "--no-stiffened"]).stiffened is False

def test_the_flexswing_command_line_runs_the_reproduction(quick, capsys, tmp_path):
    """Through the public CLI: a rerun into the same folder reuses every piece.

    On a copy of the session's quick run, which the other tests still read as the 2-worker run wrote it.
    """
    from flexswing.cli.main import main

    out = _copy(quick[0], tmp_path)
    assert main(["reproduce", "--quick", "--out", str(out), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "(0 piece(s) computed, 16 reused; 0 figure(s) drawn, 9 reused)" in err
    assert main(["reproduce", "--workers", "0", "--out", str(out)]) == 2
    assert "--workers" in capsys.readouterr().err
