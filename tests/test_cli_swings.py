"""The swings animate and view show (flexswing.cli.swings) and their frames (core.kinematics.frames_at)."""

from __future__ import annotations

import numpy as np
import pytest

import flexswing
from flexswing.cli.common import CliError, OneLineErrorParser
from flexswing.cli.swings import add_swing_arguments, swings_from_args
from flexswing.core.kinematics import frames_at, states_at


def _args(*argv: str):
    p = OneLineErrorParser(prog="flexswing test")
    add_swing_arguments(p)
    args = p.parse_args(["--no-progress", *argv])
    args.prog = "flexswing test"
    return args


def test_clubs_keep_their_order_and_a_repeated_club_is_numbered(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('ei = 120.0\n', encoding="utf-8")
    shown = swings_from_args(_args("--club", "driver-R", "--club-file", str(path), "--club", "driver-R"))
    assert [s.label for s in shown] == ["driver-R", "mine", "driver-R (2)"]
    assert shown[0].result.head_speed_mps == pytest.approx(shown[2].result.head_speed_mps, rel=1e-12)
    assert shown[1].result.club.shaft_ei_nm2 == 120.0


def test_no_club_named_is_the_flags_club():
    (shown,) = swings_from_args(_args("--ei", "95"))
    assert shown.label == "EI 95 N m^2" and shown.plan is None


def test_head_speed_and_a_torque_are_refused():
    with pytest.raises(CliError, match="--head-speed plans the torque"):
        swings_from_args(_args("--head-speed", "38", "--tmax", "90"))


def test_head_speed_plans_each_club():
    (shown,) = swings_from_args(_args("--head-speed", "38"))
    assert abs(shown.plan.e_hv_percent) <= 0.05
    assert shown.result.head_speed_mps == pytest.approx(38.0, rel=5e-4)   # the exact planner's tolerance


@pytest.mark.parametrize("shaft_model", ["linear", "stiffened"])
def test_frames_put_the_head_where_the_histories_do(shaft_model):
    r = flexswing.simulate(shaft_model=shaft_model)
    t = r.time_s[::37]
    frames = frames_at(r, t)
    head = np.array([f["head_centre"] for f in frames])
    k = np.searchsorted(r.time_s, t)
    np.testing.assert_allclose(head[:, 0], r.history("head_x_m")[k], atol=1e-9)
    np.testing.assert_allclose(head[:, 1], r.history("head_y_m")[k], atol=1e-9)
    np.testing.assert_allclose(states_at(r, t), r.states[k], atol=1e-12)


@pytest.mark.parametrize("command", ["animate", "view"])
def test_a_bad_head_speed_is_the_one_line_said(tmp_path, capsys, command):
    from flexswing.cli.main import main

    out = tmp_path / ("s.gif" if command == "animate" else "s.html")
    assert main([command, "--head-speed", "0", "--out", str(out)]) == 2   # (progress lines on: none said first)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"flexswing {command}: error: --head-speed = 0.0 is out of range")
