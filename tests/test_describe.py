"""A swing's inputs in words (flexswing.simulator.describe): one wording for simulate's table, plan and the viewer."""

from __future__ import annotations

import flexswing
from flexswing.core.torque import TorqueProfile
from flexswing.simulator.describe import describe_inputs, describe_torque, robot_club_text


def test_the_paper_club_and_torque_read_as_the_table_says():
    club_line, model_line = describe_inputs(flexswing.simulate())
    assert club_line == "EI 80 N m^2, shaft 0.075 kg, head 0.2 kg; Tmax 100 N m, Tu 116 ms, Te 50 ms"
    assert model_line == ("release first zero crossing of the tip deflection; stiffened shaft model, 2 shaft modes, "
                          "dt 1 ms, static initial shaft")


def test_a_two_step_and_a_table_are_said_in_their_own_words():
    assert describe_torque(TorqueProfile.two_step(60.0, 220.0, 0.13, 0.165, 0.001)) == (
        "two steps: t1 60 N m until 130 ms, t2 220 N m until 165 ms, ramps 1 ms")
    assert describe_torque(TorqueProfile([0.0, 0.1, 0.2], [0.0, -150.0, 0.0])) == (
        "torque table of 3 knots, peak -150 N m, until 200 ms")
    assert robot_club_text(flexswing.Club(shaft_ei_nm2=95.0)) == "EI 95 N m^2, shaft 0.075 kg, head 0.2 kg"


def test_a_swinger_in_words_names_its_peak_its_torque_and_the_links_swung():
    import dataclasses

    from flexswing.clubs.swingerfiles import read_swinger_preset
    from flexswing.simulator.describe import describe_swinger

    s = read_swinger_preset("average")
    text = describe_swinger(s)
    assert text.startswith("average (golfer), peak torque 112 N m, its torque two-step, 74.67 N m then 112 N m")
    assert "arm 0.591 m, 7.04 kg, 0.662 kg m^2; grip part 0.1 m, 0.96 kg, 0.0122 kg m^2" in text
    longer = dataclasses.replace(s.robot, arm_length_m=0.65)   # the robot flags on top of its links: those said
    assert "arm 0.65 m, 7.04 kg" in describe_swinger(s, longer)
    odd = dataclasses.replace(s, name="x\x1b[31m")
    assert "\x1b" not in describe_swinger(odd)
