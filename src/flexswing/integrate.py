"""Integrators for one swing: fixed-step RK4 (compiled) and an adaptive scipy cross-check.

Both take the same inputs and return a :class:`RawSwing`: the sampled state history, the
wrist phase at each sample and the located events. Neither knows about specs or results;
:mod:`flexswing.swing` wires them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from . import kernels as K
from .dynamics import SystemArrays

EVENT_NAMES = ("release", "theta_im", "impact")


@dataclass(frozen=True, eq=False)
class RawSwing:
    """What an integrator produced: samples, phases, events and how the loop ended."""

    time_s: np.ndarray
    states: np.ndarray             # (k, dim)
    wrist_locked: np.ndarray       # (k,) bool
    event_times_s: np.ndarray      # (3,), NaN where not found; rows as EVENT_NAMES
    event_states: np.ndarray       # (3, dim)
    event_found: np.ndarray        # (3,) bool
    diverged: bool
    ran_out_of_storage: bool = False


@dataclass(frozen=True)
class ReleaseSetting:
    """The release rule as the integrators take it."""

    mode: int                      # kernels.RELEASE_*
    time_s: float                  # for RELEASE_AT_TIME
    signal_weights: np.ndarray     # sig: the watched deflection is sig . q


def integrate_fixed_step(arrays: SystemArrays, y0: np.ndarray, dt: float, t_end: float,
                         breaks: np.ndarray, release: ReleaseSetting, post_impact_s: float) -> RawSwing:
    """Classical RK4 at step dt, onto every break time exactly (compiled loop)."""
    dim = y0.shape[0]
    capacity = int(np.ceil(t_end / dt)) + breaks.shape[0] + 8
    out_t = np.empty(capacity)
    out_y = np.empty((capacity, dim))
    out_locked = np.empty(capacity, dtype=np.bool_)
    ev_t = np.empty(K.N_EVENTS)
    ev_y = np.full((K.N_EVENTS, dim), np.nan)
    ev_found = np.zeros(K.N_EVENTS, dtype=np.bool_)
    k, outcome = K.run_swing(
        np.ascontiguousarray(y0, dtype=float), float(dt), float(t_end), np.ascontiguousarray(breaks, dtype=float),
        *arrays.kernel_args, arrays.head_deflection, release.signal_weights, int(release.mode),
        float(release.time_s), float(post_impact_s), out_t, out_y, out_locked, ev_t, ev_y, ev_found)
    return RawSwing(out_t[:k], out_y[:k], out_locked[:k], ev_t, ev_y, ev_found,
                    diverged=outcome == K.OUTCOME_DIVERGED, ran_out_of_storage=outcome == K.OUTCOME_FULL)


def integrate_adaptive(arrays: SystemArrays, y0: np.ndarray, t_end: float, breaks: np.ndarray,
                       release: ReleaseSetting, post_impact_s: float, rtol: float = 1e-11,
                       atol: float = 1e-11) -> RawSwing:
    """The same swing by scipy's DOP853 with tight tolerances and its own event location.

    Restarts at every break (torque corners, fixed release time) and at the release, so the
    right-hand side is smooth inside each solve.
    """
    n = arrays.n_modes
    m = 2 + n
    dim = y0.shape[0]
    args = arrays.kernel_args
    psi, sig = arrays.head_deflection, release.signal_weights
    f = np.empty(m)

    def rhs(locked):
        def fun(t, y):
            dy = np.empty(dim)
            K.derivatives(t, y, locked, *args, dy, f)
            return dy
        return fun

    def release_event(t, y):
        return float(sig @ y[2:2 + n])
    release_event.terminal, release_event.direction = True, 1.0

    def impact_event(t, y):
        return K.head_kinematics(y, arrays.constants, psi)[0]
    impact_event.terminal, impact_event.direction = False, 1.0

    def theta_im_event(t, y):
        return y[0] - y[1]
    theta_im_event.terminal, theta_im_event.direction = False, -1.0

    ev_t = np.full(K.N_EVENTS, np.nan)
    ev_y = np.full((K.N_EVENTS, dim), np.nan)
    ev_found = np.zeros(K.N_EVENTS, dtype=bool)
    times, states, phases = [np.array([0.0])], [y0[None, :].copy()], [np.array([True])]
    t, y, locked = 0.0, y0.astype(float).copy(), True
    if release.mode == K.RELEASE_AT_TIME and release.time_s <= 0.0:
        locked = False
        ev_found[0], ev_t[0], ev_y[0] = True, 0.0, y
    t_stop = t_end
    diverged = False
    while t < t_stop - 1e-13:
        later = breaks[breaks > t + 1e-12]
        t_seg = min(t_stop, later[0]) if later.size else t_stop
        events = [impact_event]
        if locked and release.mode == K.RELEASE_ZERO_CROSSING and n > 0:
            events.append(release_event)
        if not locked:
            events.append(theta_im_event)
        sol = solve_ivp(rhs(locked), (t, t_seg), y, method="DOP853", rtol=rtol, atol=atol, events=events)
        if sol.status < 0 or not np.all(np.isfinite(sol.y)) or np.abs(sol.y[:-1]).max() > K.DIVERGENCE_LIMIT:
            diverged = True
            break
        t_last, y_last = sol.t[-1], sol.y[:, -1]
        released_here = False
        for ev_fn, t_events, y_events in zip(events, sol.t_events, sol.y_events):
            if ev_fn is impact_event and not ev_found[2]:
                for te, ye in zip(t_events, y_events):
                    if K.head_kinematics(ye, arrays.constants, psi)[1] < 0.0:
                        ev_found[2], ev_t[2], ev_y[2] = True, te, ye
                        t_stop = min(t_end, te + post_impact_s)
                        break
            elif ev_fn is theta_im_event and not ev_found[1] and len(t_events):
                ev_found[1], ev_t[1], ev_y[1] = True, t_events[0], y_events[0]
            elif ev_fn is release_event and len(t_events):
                released_here = True
                t_last, y_last = t_events[0], y_events[0]
        keep = sol.t[1:] < t_last if released_here else slice(1, None)
        times.append(sol.t[1:][keep] if released_here else sol.t[1:])
        states.append((sol.y[:, 1:][:, keep] if released_here else sol.y[:, 1:]).T)
        phases.append(np.full(times[-1].shape, locked))
        if released_here:
            times.append(np.array([t_last]))
            states.append(y_last[None, :])
            phases.append(np.array([locked]))
        t, y = t_last, np.array(y_last, dtype=float)
        if locked and (released_here or (release.mode == K.RELEASE_AT_TIME and abs(t - release.time_s) < 1e-12)):
            locked = False
            ev_found[0], ev_t[0], ev_y[0] = True, t, y.copy()
        if ev_found[1] and ev_found[2]:
            break
    return RawSwing(np.concatenate(times), np.concatenate(states), np.concatenate(phases),
                    ev_t, ev_y, ev_found, diverged=diverged)
