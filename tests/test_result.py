"""SwingResult stands alone: JSON round trip, dense output from the step's interpolant, what is kept."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import flexswing as fs


def test_json_round_trip_rebuilds_the_result(base_rk4, tmp_path):
    path = tmp_path / "swing.json"
    base_rk4.to_json(path, include_histories=True)
    back = fs.SwingResult.from_json(path)
    assert back.summary() == base_rk4.summary()
    assert back.status is base_rk4.status and back.message == base_rk4.message
    assert back.integrator == base_rk4.integrator and back.torque == base_rk4.torque
    assert back.club == base_rk4.club and back.release == base_rk4.release and back.options == base_rk4.options
    for name, ev in base_rk4.events.items():
        assert back.events[name].time_s == ev.time_s
        np.testing.assert_array_equal(back.events[name].state, ev.state)
    assert set(back.histories) == set(base_rk4.histories)
    for name, values in base_rk4.histories.items():
        np.testing.assert_array_equal(back.histories[name], values)
    # Dense output survives too: identical states between the samples.
    ts = np.linspace(0.0, base_rk4.time_s[-1], 57)
    np.testing.assert_array_equal(back.at(ts), base_rk4.at(ts))
    # Plain JSON: no NaN tokens (a swing without theta_im writes null).
    never = fs.simulate(release=fs.NeverRelease())
    text = json.dumps(never.to_dict())
    assert "NaN" not in text and json.loads(text)["theta_im_rad"] is None
    assert math.isnan(fs.SwingResult.from_dict(json.loads(text)).theta_im_rad)


def test_torque_profile_round_trips(tmp_path):
    profile = fs.TorqueProfile.two_step(120.0, 60.0, 0.08, 0.2)
    r = fs.simulate(torque=profile, release=fs.ReleaseAtTime(0.15))
    back = fs.SwingResult.from_dict(json.loads(json.dumps(r.to_dict())))
    assert back.torque == profile


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_dense_output_is_the_steps_interpolant(method, base_rk4, base_adaptive):
    """At every sample the interpolant gives the recorded state; between samples it is
    4th-order (RK4, Hermite) or 7th-order (DOP853) accurate: against DOP853's own states
    at 1e-11 the RK4 interpolant is off by at most ~1e-4 rad (its step error), DOP853's
    interpolant by < 1e-8."""
    r = base_rk4 if method == "rk4" else base_adaptive
    np.testing.assert_allclose(r.at(r.time_s[:-1]), r.states[:-1], rtol=0, atol=1e-14)
    ts = 0.5 * (base_adaptive.time_s[1:] + base_adaptive.time_s[:-1])[::7]
    ts = ts[ts < min(base_rk4.time_s[-1], base_adaptive.time_s[-1])]
    ref = base_adaptive.at(ts)
    mid = fs.simulate(method="adaptive", integrator=fs.DOP853(rtol=1e-12, atol=1e-12),
                      options=fs.SimulationOptions(shaft_model="linear")).at(ts)
    assert np.abs(ref - mid)[:, :2].max() < 1e-8
    assert np.abs(base_rk4.at(ts) - ref)[:, :2].max() < 2e-3
    assert r.state_names()[0] == "theta1_rad" and len(r.state_names()) == r.states.shape[1]
    with pytest.raises(ValueError, match="outside"):
        r.at(r.time_s[-1] + 1.0)


def test_keep_events_only_same_events_no_histories(base_rk4):
    lean = fs.simulate(keep="events", options=fs.SimulationOptions(shaft_model="linear"))
    for name, ev in base_rk4.events.items():
        assert lean.events[name].time_s == ev.time_s
    assert lean.head_speed_mps == base_rk4.head_speed_mps
    assert dict(lean.histories) == {} and lean.dense is None
    with pytest.raises(KeyError, match="events only"):
        lean.history("head_speed_mps")
    assert lean.max_tip_deflection_m == base_rk4.max_tip_deflection_m  # tracked in the loop, kept either way
    with pytest.raises(ValueError, match="events only"):
        lean.at(0.1)
    with pytest.raises(fs.SpecError) as info:
        fs.simulate(keep="some")
    assert info.value.field_name == "keep" and "'events'" in str(info.value)


def test_validity_fields_round_trip_and_match_the_histories():
    """max_tip_deflection_m / max_tip_slope_rad are the largest |phi(L) q| and |phi'(L) q| over
    the samples up to and including the impact state; they and the warnings survive JSON."""
    r = fs.simulate(options=fs.SimulationOptions(shaft_model="stiffened"))
    t, h = r.time_s, r.histories
    before = t < r.impact_time_s
    tip = np.abs(h["tip_deflection_m"][before]).max()
    impact_q = r.events["impact"].state[2:4]
    modes = fs.uniform_shaft_modes(r.club, 2)
    tip = max(tip, abs(impact_q @ modes.tip_deflection))
    q = r.states[:, 2:4][before]
    slope = max(np.abs(q @ modes.tip_slope_per_m).max(), abs(impact_q @ modes.tip_slope_per_m))
    assert r.max_tip_deflection_m == pytest.approx(tip, rel=1e-12)
    assert r.max_tip_slope_rad == pytest.approx(slope, rel=1e-12)
    assert r.warnings and "tip deflection" in r.warnings[0]    # the base case bends the tip 0.24 m
    data = json.loads(json.dumps(r.summary()))
    assert data["max_tip_deflection_m"] == r.max_tip_deflection_m and data["warnings"] == list(r.warnings)
    assert data["shaft_model"] == "stiffened"
    back = fs.SwingResult.from_dict(json.loads(json.dumps(r.to_dict())))
    assert back.max_tip_slope_rad == r.max_tip_slope_rad and back.warnings == r.warnings
    calm = fs.simulate(club=fs.Club(shaft_ei_nm2=100.0), torque=fs.TrapezoidTorque(81.9, 0.33022))
    assert calm.warnings == () and json.loads(json.dumps(calm.summary()))["warnings"] == []


# --- the CSV export: "name [unit]" headers, no float noise, a row at the impact instant ------------
def _read_csv(path):
    import csv

    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], [[float(c) for c in r] for r in rows[1:]]


def test_csv_headers_are_quantities_with_units():
    from flexswing.simulator.result import csv_column

    assert csv_column("time_s", "s") == "time [s]"
    assert csv_column("theta1_rad", "rad") == "theta1 [rad]"
    assert csv_column("omega2_rad_s", "rad/s") == "omega2 [rad/s]"
    assert csv_column("head_speed_mps", "m/s") == "head_speed [m/s]"
    assert csv_column("torque_nm", "N m") == "torque [N m]"
    assert csv_column("q1dot_mps", "m/s") == "q1dot [m/s]" and csv_column("q2_m", "m") == "q2 [m]"
    assert csv_column("wrist_locked", "-") == "wrist_locked [-]"
    assert csv_column("root_tension_n", "N") == "root_tension [N]"
    assert csv_column("tmax", "N m") == "tmax [N m]"       # a name without the suffix is kept


def test_csv_numbers_have_no_float_noise():
    from flexswing.simulator.result import csv_cell, csv_number

    assert csv_number(0.1 + 0.2) == "0.3" and csv_number(0.009000000000000001) == "0.009"
    assert csv_number(1.0) == "1.0" and csv_number(-0.0) == "-0.0"
    assert csv_number(float("nan")) == "nan" and csv_number(float("-inf")) == "-inf"
    assert csv_number(np.float64(3.8310292715577337)) == "3.83102927156"      # 12 significant digits
    assert float(csv_number(1.2345678901234567e-7)) == pytest.approx(1.2345678901234567e-7, rel=1e-12)
    assert csv_cell(True) == "True" and csv_cell(np.bool_(False)) == "False" and csv_cell(None) == ""
    assert csv_cell("base") == "base" and csv_cell(np.int64(3)) == 3


def test_to_csv_has_a_row_at_the_impact_instant(base_rk4, tmp_path):
    r = base_rk4
    path = tmp_path / "h.csv"
    r.to_csv(path)
    header, rows = _read_csv(path)
    names = list(r.histories)
    from flexswing.simulator.result import csv_column

    assert header == [csv_column(n, r.unit_of(n)) for n in names]
    assert header[:3] == ["time [s]", "theta1 [rad]", "theta2 [rad]"] and "head_speed [m/s]" in header
    assert len(rows) == r.time_s.size + 1
    t = [row[0] for row in rows]
    assert all(b > a for a, b in zip(t, t[1:]))                 # in time order, strictly
    k = t.index(float(f"{r.impact_time_s:.12g}"))
    assert r.time_s[k - 1] < r.impact_time_s < r.time_s[k]     # inserted between the steps around it
    row = dict(zip(header, rows[k]))
    assert row["head_speed [m/s]"] == pytest.approx(r.head_speed_mps, rel=1e-11)
    assert row["head_x [m]"] == pytest.approx(r.head_position_m[0], abs=1e-12)
    assert row["theta1 [rad]"] == pytest.approx(r.events["impact"].state[0], rel=1e-11)
    assert row["wrist_locked [-]"] == 0.0                      # released before the impact
    # the steps are the histories, to 12 significant digits; no time shows float noise
    steps = [x for j, x in enumerate(rows) if j != k]
    np.testing.assert_allclose(np.array(steps), np.column_stack([r.histories[n] for n in names]),
                               rtol=1e-11, atol=1e-300)
    assert "0.009000000000000001" not in path.read_text() and "\n0.009," in path.read_text()
    # the steps themselves are left alone: histories, dense output and JSON as integrated
    assert r.histories["time_s"].size == r.time_s.size
    # a result read back from JSON writes the same CSV (its impact row rebuilt from its inputs)
    r.to_json(tmp_path / "s.json", include_histories=True)
    back = fs.SwingResult.from_json(tmp_path / "s.json")
    assert back.history_source is None and back.impact_row() == r.impact_row()
    back.to_csv(tmp_path / "back.csv")
    assert (tmp_path / "back.csv").read_text() == path.read_text()


def test_impact_row_is_the_histories_function_of_the_event_state(base_rk4):
    """Every column of the impact row, from the impact state, by the function the step histories come from:
    checked by computing the same row at a step (whose state is recorded) against that step's histories."""
    import dataclasses

    r = base_rk4
    k = 200
    ev = dataclasses.replace(r.events["impact"], time_s=float(r.time_s[k]), state=r.states[k])
    at_step = dataclasses.replace(r, events={**r.events, "impact": ev})
    row = at_step.impact_row()
    for name, values in r.histories.items():
        assert row[name] == pytest.approx(values[k], rel=1e-12, abs=1e-15), name
    assert at_step.histories_with_impact()["time_s"].size == r.time_s.size  # a step on the impact: no new row
    lean = fs.simulate(keep="events", options=fs.SimulationOptions(shaft_model="linear"))
    assert lean.impact_row() is None and lean.histories_with_impact() == {}


def test_rigid_and_adaptive_swings_get_an_impact_row(tmp_path):
    for r in (fs.simulate(release=fs.ReleaseAtTime(0.2), options=fs.SimulationOptions(n_modes=0)),
              fs.simulate(method="adaptive")):
        h = r.histories_with_impact()
        j = int(np.flatnonzero(h["time_s"] == r.impact_time_s)[0])
        assert h["head_speed_mps"][j] == pytest.approx(r.head_speed_mps, rel=1e-12)
        assert np.all(np.diff(h["time_s"]) > 0)
        r.to_csv(tmp_path / "x.csv")
        _, rows = _read_csv(tmp_path / "x.csv")
        assert all(b[0] > a[0] for a, b in zip(rows, rows[1:]))


def test_ball_speed_is_the_impact_formula_at_hv_and_changes_no_swing(base_rk4, tmp_path):
    from flexswing.core.impact import ball_speed_mps

    r = base_rk4
    assert r.ball_speed_mps == ball_speed_mps(r.head_speed_mps, r.club.head_mass_kg, fs.DEFAULT_COR)
    assert r.summary()["ball_speed_mps"] == r.ball_speed_mps > r.head_speed_mps
    other = fs.simulate(options=fs.SimulationOptions(shaft_model="linear", cor=0.5))
    assert other.head_speed_mps == r.head_speed_mps and other.impact_time_s == r.impact_time_s
    assert other.ball_speed_mps == pytest.approx(r.ball_speed_mps * 1.5 / 1.83, rel=1e-12)
    other.to_json(tmp_path / "r.json")
    assert fs.SwingResult.from_json(tmp_path / "r.json").ball_speed_mps == other.ball_speed_mps


def test_a_swing_without_impact_has_no_ball_speed():
    r = fs.simulate(release=fs.NeverRelease(), options=fs.SimulationOptions(end_time_s=0.2))
    assert r.status is not fs.SwingStatus.IMPACT
    assert math.isnan(r.ball_speed_mps) and r.summary()["ball_speed_mps"] is None


# --- the delivery at impact (issue 26, item 1) ----------------------------------------------
def _tip_vectors(result):
    """phi_i(L) and phi_i'(L) of the result's modes (what the tip's deflection and slope weigh q by)."""
    from flexswing.simulator.dynamics import swing_system

    modes, _ = swing_system(result.robot, result.club, result.options)
    return np.asarray(modes.tip_deflection), np.asarray(modes.tip_slope_per_m)


def test_delivery_agrees_with_the_histories_at_the_impact_row(base_rk4, tmp_path):
    """Lead deflection = the tip deflection column at the impact row, loft change = the tip slope there
    in degrees; both the weighted sums of the impact event's modal state; the JSON keys in mm and deg."""
    d, row = base_rk4.delivery, base_rk4.impact_row()
    assert d.lead_deflection_m == row["tip_deflection_m"]
    assert d.shaft_loft_change_rad == row["tip_slope_rad"]
    assert d.kick_speed_mps == row["tip_deflection_rate_mps"]
    tip, slope = _tip_vectors(base_rk4)
    n = base_rk4.n_modes
    q = base_rk4.events["impact"].state[2:2 + n]
    assert d.lead_deflection_m == pytest.approx(float(q @ tip), rel=1e-12)
    assert d.shaft_loft_change_rad == pytest.approx(float(q @ slope), rel=1e-12)
    # the tip slope history is phi'(L) . q at every step, as the deflection is phi(L) . q
    h = base_rk4.histories
    qs = np.column_stack([h[f"q{i + 1}_m"] for i in range(n)])
    np.testing.assert_allclose(h["tip_slope_rad"], qs @ slope, rtol=1e-12, atol=1e-15)
    # the CSV's impact row carries the same figures
    path = tmp_path / "h.csv"
    base_rk4.to_csv(path)
    import csv as _csv
    rows = list(_csv.DictReader(open(path, newline="")))
    at = next(r for r in rows if float(r["time [s]"]) == pytest.approx(base_rk4.impact_time_s, abs=1e-12))
    assert float(at["tip_deflection [m]"]) == pytest.approx(d.lead_deflection_m, rel=1e-10)
    assert float(at["tip_slope [rad]"]) == pytest.approx(d.shaft_loft_change_rad, rel=1e-10)
    s = base_rk4.summary()
    assert s["lead_deflection_mm"] == pytest.approx(1e3 * row["tip_deflection_m"], rel=1e-12)
    assert s["shaft_loft_change_deg"] == pytest.approx(math.degrees(row["tip_slope_rad"]), rel=1e-12)
    assert s["kick_speed_mps"] == d.kick_speed_mps
    assert s["release_to_impact_s"] == pytest.approx(base_rk4.impact_time_s - base_rk4.release_time_s, rel=1e-12)


def test_delivery_signs_flip_on_a_lagging_shaft(base_rk4):
    """The paper's linear model delivers its base case leading, the stiffened one lagging: the lead
    deflection and the loft change take the sign of the tip deflection and slope at impact in each."""
    lagging = fs.simulate()   # the stiffened model, the same swing
    assert base_rk4.impact_row()["tip_deflection_m"] > 0 > lagging.impact_row()["tip_deflection_m"]
    for r in (base_rk4, lagging):
        d, row = r.delivery.summary(), r.impact_row()
        assert math.copysign(1.0, d["lead_deflection_mm"]) == math.copysign(1.0, row["tip_deflection_m"])
        assert math.copysign(1.0, d["shaft_loft_change_deg"]) == math.copysign(1.0, row["tip_slope_rad"])
    assert base_rk4.delivery.lead_deflection_m > 0 and base_rk4.delivery.shaft_loft_change_rad > 0
    assert lagging.delivery.lead_deflection_m < 0 and lagging.delivery.shaft_loft_change_rad < 0


def test_kick_is_the_rate_of_the_tip_deflection(base_rk4):
    """kick_speed_mps = d/dt of the tip deflection at impact: a central difference of the tip deflection
    along the dense output (the steps' interpolants) around the impact, and the rate history against
    a finite difference of the deflection history."""
    tip, _ = _tip_vectors(base_rk4)
    n, t, h = base_rk4.n_modes, base_rk4.impact_time_s, 1.0e-6
    deflection = [float(base_rk4.at(t + s)[2:2 + n] @ tip) for s in (-h, h)]
    fd = (deflection[1] - deflection[0]) / (2 * h)
    assert base_rk4.delivery.kick_speed_mps == pytest.approx(fd, rel=1e-4)
    hist = base_rk4.histories
    rate, fd_hist = hist["tip_deflection_rate_mps"], np.gradient(hist["tip_deflection_m"], hist["time_s"])
    assert np.max(np.abs(rate[1:-1] - fd_hist[1:-1])) < 0.02 * np.max(np.abs(rate))


def test_max_lag_is_the_most_negative_tip_deflection_before_the_release(base_rk4):
    d, h = base_rk4.delivery, base_rk4.histories
    before = h["time_s"] <= base_rk4.release_time_s
    y = h["tip_deflection_m"][before]
    assert y.min() < 0 and d.max_lag_m == -y.min() > 0
    assert d.max_lag_time_s == h["time_s"][before][np.argmin(y)] <= base_rk4.release_time_s
    assert base_rk4.summary()["max_lag_mm"] == pytest.approx(1e3 * d.max_lag_m, rel=1e-12)
    assert base_rk4.summary()["max_lag_time_s"] == d.max_lag_time_s


def test_delivery_without_histories(base_rk4, tmp_path):
    """A result kept lean has the figures at impact from the impact event and the largest lag from its
    loop's read-out at the same steps; one read back from a summary JSON without histories has the
    figures it was written with."""
    lean = fs.simulate(options=base_rk4.options, keep="events")
    assert lean.delivery.lead_deflection_m == pytest.approx(base_rk4.delivery.lead_deflection_m, rel=1e-12)
    assert lean.delivery.kick_speed_mps == pytest.approx(base_rk4.delivery.kick_speed_mps, rel=1e-12)
    assert lean.delivery.max_lag_m == pytest.approx(base_rk4.delivery.max_lag_m, rel=1e-12)
    assert lean.delivery.max_lag_time_s == base_rk4.delivery.max_lag_time_s
    path = tmp_path / "s.json"
    base_rk4.to_json(path)
    back = fs.SwingResult.from_json(path)
    assert back.delivery == base_rk4.delivery
    short = fs.simulate(torque=fs.TrapezoidTorque(tmax_nm=5.0, tu_s=0.1, te_s=0.05))   # released, no impact
    assert short.status is fs.SwingStatus.NO_IMPACT
    s = short.summary()
    assert s["lead_deflection_mm"] is None and s["kick_speed_mps"] is None and s["release_to_impact_s"] is None
    never = fs.simulate(release=fs.NeverRelease())    # impact, never released: the lag up to the impact
    assert never.summary()["release_to_impact_s"] is None and never.summary()["lead_deflection_mm"] is not None
    h = never.histories
    assert never.delivery.max_lag_m == -h["tip_deflection_m"][h["time_s"] <= never.impact_time_s].min()


@pytest.mark.exact
def test_exact_engine_delivery_is_its_own_histories_at_impact():
    """The exact engine has no modal state: its delivery is its histories (grip-frame tip deflection,
    slope, deflection rate) at the impact, and its kick the rate of its tip deflection."""
    pytest.importorskip("exudyn")
    from flexswing.simulator.swing import simulate_exact_result

    r = simulate_exact_result(options=fs.SimulationOptions(), n_elements=4, dt_s=2e-4)
    d, row, h = r.delivery, r.impact_row(), r.histories
    assert d.lead_deflection_m == row["tip_deflection_m"] and d.shaft_loft_change_rad == row["tip_slope_rad"]
    fd = np.interp(r.impact_time_s, h["time_s"], np.gradient(h["tip_deflection_m"], h["time_s"]))
    assert d.kick_speed_mps == pytest.approx(fd, rel=0.01)
    assert d.max_lag_m > 0 and d.max_lag_time_s <= r.release_time_s
