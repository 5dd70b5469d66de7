"""flexswing.study.figures.fig05: the rigid shaft against the flexible one, same torque and matched Hv."""

from __future__ import annotations

import pytest

from reproduction import _rows_as_dicts


def test_the_rigid_swings_release_at_the_flexible_release_and_the_matched_one_has_its_speed(quick):
    """Same Tu and release time for every shaft; the matched rigid swing's Hv is the flexible Hv (brentq, 1e-9 N m)."""
    out, _, _ = quick
    summary = _rows_as_dicts(out / "data" / "fig05_summary.csv")
    for case in ("base", "posture"):
        by = {r["shaft [-]"]: r for r in summary if r["case [-]"] == case}
        assert set(by) == {"flexible", "rigid", "rigid_matched"}
        flex, rigid, matched = by["flexible"], by["rigid"], by["rigid_matched"]
        for r in (rigid, matched):
            assert r["release_time [s]"] == flex["release_time [s]"] and r["tu [s]"] == flex["tu [s]"]
        assert rigid["tmax [N m]"] == flex["tmax [N m]"] and matched["tmax [N m]"] != flex["tmax [N m]"]
        assert float(matched["head_speed [m/s]"]) == pytest.approx(float(flex["head_speed [m/s]"]), rel=1e-8)
        # the CSV's arm-leads flag is theta1 > theta2 at impact
        for r in by.values():
            assert r["arm_leads_at_impact [-]"] == str(float(r["theta1_impact [rad]"]) > float(r["theta2_impact [rad]"]))
