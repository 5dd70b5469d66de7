"""Linear vs stiffened shaft model on the swing protocol, with the numpy reference implementation.

Integrates with scipy's DOP853 (tolerances 1e-11), restarting at the torque's corners and
at the release. Protocol as docs/model.md: start at rest (theta1 = pi/2, theta2 = 0, shaft
bent statically by gravity), wrist locked until the tip deflection y(L) = phi(L) . q
crosses zero from negative to positive, then free; impact when the head centre crosses
X0 = 0 from X0 < 0 with Y0 < 0; theta_im where theta1 - theta2 first reaches zero after
the release. Prints release time, impact time, Hv, theta_im and the largest |y(L)| up to
impact, for both models, beside flexswing.simulate() (RK4 1 ms and adaptive) for the linear one.

    PYTHONPATH=src python scripts/stiffened_compare.py
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

import flexswing as fs
from flexswing import stiffened_reference as sr
from flexswing.modes import uniform_shaft_modes

RTOL = ATOL = 1e-11


def swing(sys: sr.StiffenedSystem, torque: fs.TrapezoidTorque, end_time=1.5, post_impact=0.3):
    n = sys.n_modes
    m = 2 + n
    y = np.zeros(2 * m + 1)
    y[0] = math.pi / 2
    y[2:m] = sr.static_deflection(sys, 0.0)

    def release_event(t, y):
        return float(sys.tip @ y[2:m])
    release_event.terminal, release_event.direction = True, 1.0

    def impact_event(t, y):
        return sr.head_kinematics(sys, y)[0]
    impact_event.terminal, impact_event.direction = False, 1.0

    def theta_im_event(t, y):
        return y[0] - y[1]
    theta_im_event.terminal, theta_im_event.direction = False, -1.0

    breaks = sorted(set(torque.corner_times_s))
    t, locked = 0.0, True
    ev = {}
    t_stop = end_time
    tip_max, tip_at = 0.0, 0.0
    free_max = 0.0
    while t < t_stop - 1e-13:
        later = [b for b in breaks if b > t + 1e-12]
        t_seg = min(t_stop, later[0]) if later else t_stop
        events = [impact_event] + ([release_event] if locked else [theta_im_event])
        sol = solve_ivp(lambda tt, yy: sr.derivatives(sys, tt, yy, torque, locked), (t, t_seg), y,
                        method="DOP853", rtol=RTOL, atol=ATOL, events=events, dense_output=True)
        assert sol.status >= 0, sol.message
        t_last, y_last = sol.t[-1], sol.y[:, -1]
        released = False
        for fn, tes, yes in zip(events, sol.t_events, sol.y_events):
            if fn is impact_event and "impact" not in ev:
                for te, ye in zip(tes, yes):
                    if sr.head_kinematics(sys, ye)[1] < 0.0:
                        ev["impact"] = (te, ye)
                        t_stop = min(end_time, te + post_impact)
                        break
            elif fn is theta_im_event and "theta_im" not in ev and len(tes):
                ev["theta_im"] = (tes[0], yes[0])
            elif fn is release_event and len(tes):
                released = True
                t_last, y_last = tes[0], yes[0]
        # Largest |tip deflection| up to impact, on a 0.1 ms grid of the dense output.
        t_hi = min(t_last, ev["impact"][0]) if "impact" in ev else t_last
        if t_hi > t:
            grid = np.linspace(t, t_hi, max(2, int((t_hi - t) / 1e-4) + 2))
            tips = sys.tip @ sol.sol(grid)[2:m]
            k = int(np.argmax(np.abs(tips)))
            if abs(tips[k]) > abs(tip_max):
                tip_max, tip_at = float(tips[k]), float(grid[k])
            if not locked and abs(tips[k]) > abs(free_max):
                free_max = float(tips[k])
        t, y = t_last, np.array(y_last)
        if released and locked:
            locked = False
            ev["release"] = (t, y.copy())
        if "impact" in ev and "theta_im" in ev:
            break
    out = {"release_s": ev.get("release", (math.nan,))[0], "impact_s": ev.get("impact", (math.nan,))[0],
           "theta_im": float(ev["theta_im"][1][0]) if "theta_im" in ev else math.nan,
           "tip_max_m": tip_max, "tip_max_at_s": tip_at, "free_max_m": free_max, "hv": math.nan,
           "tip_impact_m": math.nan}
    if "impact" in ev:
        _, _, vx, vy = sr.head_kinematics(sys, ev["impact"][1])
        out["hv"] = math.hypot(vx, vy)
        out["tip_impact_m"] = float(sys.tip @ ev["impact"][1][2:m])
    return out


def _absmax(a):
    return float(a[np.argmax(np.abs(a))])


def main():
    cases = {
        "base case (EI 80, Tmax 100, Tu 0.116)": (fs.Club(), fs.TrapezoidTorque()),
        "EI 100, Tmax 81.90, Tu 0.33022": (fs.Club(shaft_ei_nm2=100.0), fs.TrapezoidTorque(tmax_nm=81.90, tu_s=0.33022)),
    }
    robot = fs.Robot()
    header = f"{'model':<24}{'release ms':>11}{'impact ms':>11}{'Hv m/s':>9}{'theta_im':>10}{'max|y(L)| m':>12}{'at ms':>8}{'free max':>10}{'y(L) imp':>10}"
    for name, (club, torque) in cases.items():
        modes = uniform_shaft_modes(club, 2)
        print(f"\n{name}")
        print(header)
        for label, method in (("flexswing rk4 1 ms", "rk4"), ("flexswing adaptive", "adaptive")):
            r = fs.simulate(club, torque, robot, method=method)
            h = r.histories
            sel = h["time_s"] <= r.impact_time_s
            k = int(np.argmax(np.abs(h["tip_deflection_m"][sel])))
            print(f"{label:<24}{r.release_time_s * 1e3:>11.3f}{r.impact_time_s * 1e3:>11.3f}{r.head_speed_mps:>9.3f}"
                  f"{r.theta_im_rad:>10.4f}{h['tip_deflection_m'][sel][k]:>12.4f}{h['time_s'][sel][k] * 1e3:>8.1f}"
                  f"{_absmax(h['tip_deflection_m'][sel & (h['wrist_locked'] == 0)]):>10.4f}"
                  f"{r.events['impact'].state[2:4] @ modes.tip_deflection:>10.4f}")
        for label, stiff in (("reference, linear", False), ("reference, stiffened", True)):
            o = swing(sr.build(robot, club, modes, stiffened=stiff), torque)
            print(f"{label:<24}{o['release_s'] * 1e3:>11.3f}{o['impact_s'] * 1e3:>11.3f}{o['hv']:>9.3f}"
                  f"{o['theta_im']:>10.4f}{o['tip_max_m']:>12.4f}{o['tip_max_at_s'] * 1e3:>8.1f}"
                  f"{o['free_max_m']:>10.4f}{o['tip_impact_m']:>10.4f}")


if __name__ == "__main__":
    main()
