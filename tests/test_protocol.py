"""The swing protocol as a table of events run by one loop."""

from __future__ import annotations

import numpy as np
import pytest

import flexswing as fs
from flexswing.core import kernels as K
from flexswing.simulator import dynamics, integrators, swing
from flexswing.core.modes import shaft_modes
from flexswing.simulator.protocol import EventRule, Protocol, swing_protocol


def test_paper_protocol_rows():
    modes = shaft_modes(fs.Club(), 2)
    p = swing_protocol(fs.ReleaseAtZeroCrossing(), modes)
    assert p.names == ("release", "theta_im", "impact")
    assert p.table[0, K.EV_ACTION] == K.ACTION_RELEASE and p.table[0, K.EV_PHASES] == K.PHASE_LOCKED
    np.testing.assert_array_equal(p.weights[0], modes.tip_deflection)
    assert p.table[2, K.EV_GUARD] == K.GUARD_HEAD_BELOW_AXIS and p.table[2, K.EV_STOP] == 1
    assert swing_protocol(fs.NeverRelease(), modes).names == ("theta_im", "impact")
    timed = swing_protocol(fs.ReleaseAtTime(0.12), modes)
    assert timed.break_times_s == (0.12,) and timed.table[0, K.EV_WATCH] == K.WATCH_TIME
    with pytest.raises(fs.SpecError, match="rigid"):
        swing_protocol(fs.ReleaseAtZeroCrossing(), shaft_modes(fs.Club(), 0))


@pytest.mark.parametrize("integrator", [fs.RK4(1e-3), fs.DOP853()], ids=["rk4", "dop853"])
def test_a_new_event_is_one_row(integrator):
    """An extra row (record the state at t = 0.2 s, whatever the phase) is located by the
    same loop for both integrators without touching it; it does not stop the run, and the
    other events are unchanged."""
    club, robot, options = fs.Club(), fs.Robot(), fs.SimulationOptions()
    modes = shaft_modes(club, 2)
    base = swing_protocol(fs.ReleaseAtZeroCrossing(), modes)
    rows = [EventRule("release", K.WATCH_MODAL, +1, K.PHASE_LOCKED, K.ACTION_RELEASE, weights=modes.tip_deflection),
            EventRule("at_200ms", K.WATCH_TIME, +1, K.PHASE_LOCKED | K.PHASE_FREE, K.ACTION_RECORD, time_s=0.2),
            EventRule("theta_im", K.WATCH_ARM_MINUS_CLUB, -1, K.PHASE_FREE, K.ACTION_RECORD, needed_to_stop=True),
            EventRule("impact", K.WATCH_HEAD_X, +1, K.PHASE_LOCKED | K.PHASE_FREE, K.ACTION_IMPACT,
                      guard=K.GUARD_HEAD_BELOW_AXIS, needed_to_stop=True)]
    extended = Protocol.from_rules(tuple(rows), 2)
    assert extended.break_times_s == (0.2,)
    system = dynamics.modal_system(robot, club, modes, fs.TrapezoidTorque())
    y0 = swing.initial_state(system, options)
    corners = fs.TrapezoidTorque().corner_times_s
    raw_base = integrators.integrate(system, base, integrator, y0, 1.5, np.array(corners), 0.3)
    raw = integrators.integrate(system, extended, integrator, y0, 1.5, np.array(sorted(corners + (0.2,))), 0.3)
    assert raw.event_time("at_200ms") == pytest.approx(0.2, abs=1e-15)
    # The new break at 0.2 s shifts the step grid after it (RK4 by a sub-ulp step, DOP853
    # by one boundary): the other events move by the integrators' error (measured 6e-8
    # relative for RK4 at 1 ms), not more; 1e-6 asserted.
    rtol = 1e-6
    for name in ("release", "theta_im", "impact"):
        assert raw.event_time(name) == pytest.approx(raw_base.event_time(name), rel=rtol)


def test_a_new_release_rule_is_one_class(tmp_path):
    """A rule defined here, and nowhere else, gets its event row, its description, its
    --release text and its JSON form through the same doors as the paper's rules: the
    protocol, the CLI's text and parser and the result's round trip ask the rule. Released on the tip's falling zero crossing, the
    swing frees the wrist where that deflection crosses zero going down."""
    from dataclasses import dataclass

    from flexswing.simulator.describe import describe_release
    from flexswing.core.specs import RELEASE_RULES, ReleaseRule, ReleaseWatch, release_from_text

    @dataclass(frozen=True)
    class ReleaseOnFallingCrossing(ReleaseRule):
        def release_watch(self, modes):
            return ReleaseWatch("modal", -1, weights=modes.tip_deflection)

        def describe(self):
            return "first falling zero crossing of the tip deflection"

        text_forms = "'falling'"

        @classmethod
        def from_text(cls, text):
            return cls() if text == "falling" else None

    try:
        rule = ReleaseOnFallingCrossing()
        modes = shaft_modes(fs.Club(), 2)
        p = swing_protocol(rule, modes)
        assert p.names[0] == "release" and p.table[0, K.EV_DIRECTION] == -1
        assert p.table[0, K.EV_WATCH] == K.WATCH_MODAL and p.table[0, K.EV_ACTION] == K.ACTION_RELEASE
        assert describe_release(rule) == "first falling zero crossing of the tip deflection"
        assert release_from_text(" Falling") == rule and release_from_text("never") == fs.NeverRelease()
        with pytest.raises(fs.SpecError, match="'never', a time in \\[0, 10\\] s or 'falling'"):
            release_from_text("soon")
        r = fs.simulate(release=rule)
        path = tmp_path / "swing.json"
        r.to_json(path)
        assert fs.SwingResult.from_json(path).release == rule
        # At the release the tip deflection is zero, and it was positive just before.
        t_rel = r.release_time_s
        tip = lambda t: float(r.at(t)[2:4] @ modes.tip_deflection)   # noqa: E731
        assert abs(tip(t_rel)) < 1e-9 and tip(t_rel - 1e-4) > 0.0
    finally:
        RELEASE_RULES.pop("ReleaseOnFallingCrossing", None)


def test_release_rows_are_the_rules_own():
    """The paper's rules give the rows they always gave: the watch, the direction, the time."""
    from flexswing.simulator.protocol import release_event

    modes = shaft_modes(fs.Club(), 3)
    head = release_event(fs.ReleaseAtZeroCrossing("head"), modes)
    assert (head.watch, head.direction, head.phases, head.action) == (K.WATCH_MODAL, 1, K.PHASE_LOCKED,
                                                                      K.ACTION_RELEASE)
    np.testing.assert_array_equal(head.weights, modes.head_deflection)
    timed = release_event(fs.ReleaseAtTime(0.1), modes)
    assert (timed.watch, timed.time_s, timed.weights) == (K.WATCH_TIME, 0.1, None)
    assert release_event(fs.NeverRelease(), modes) is None
    with pytest.raises(fs.SpecError, match="release"):
        release_event("zero", modes)
