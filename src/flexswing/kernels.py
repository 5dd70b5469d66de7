"""Compiled numeric kernels: equations of motion, the RK4 swing loop and event location.

Pure numeric code on floats and arrays in SI units. Every function is plain Python
decorated with numba's ``njit(cache=True)``: nothing compiles at import, the first call
compiles and caches to disk, and ``NUMBA_DISABLE_JIT=1`` runs the very same code as pure
Python (the benchmark's reference path). All kernels live in this one file so that
numba's on-disk cache, which is keyed on the file, is never stale across a change. The
small kernels are inlined at numba's IR level (``inline="always"``): a call with a dozen
array arguments otherwise costs as much as the arithmetic it does. ``error_model="numpy"``
lets a division by zero give inf/NaN (caught as divergence) instead of raising, which
removes an exception branch from every division and made the loop three times faster.

State vector ``y`` (length 2 m + 1, m = 2 + n_modes):
``[theta1, theta2, q_1..q_n, omega1, omega2, qdot_1..qdot_n, W]`` where W is the work
done by the shoulder torque, integrated with the motion for the energy budget.

Constants vector ``c`` (see :func:`flexswing.dynamics.constants`):
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Indices into the constants vector.
I_L1, I_L2, I_LR, I_C1, I_C2, I_C3, I_G1, I_G2, I_GS, I_TMAX, I_TU, I_TE, I_AA, I_AB, I_BB = range(15)
N_CONSTANTS = 15

# Event kinds, also the rows of the event arrays.
EVENT_RELEASE, EVENT_THETA_IM, EVENT_IMPACT = 0, 1, 2
N_EVENTS = 3

# Release modes.
RELEASE_ZERO_CROSSING, RELEASE_AT_TIME, RELEASE_NEVER = 0, 1, 2

# Loop outcome flags.
OUTCOME_OK, OUTCOME_DIVERGED, OUTCOME_FULL = 0, 1, 2

DIVERGENCE_LIMIT = 1.0e3  # |q| or |rate| beyond this is a blown-up swing


@njit(cache=True, inline="always", error_model="numpy")
def shoulder_torque(t, c):
    """The trapezoid torque Q1(t) [N m]."""
    tmax, tu, te = c[I_TMAX], c[I_TU], c[I_TE]
    r = 0.5 * (tu - te)
    if t <= 0.0 or t >= tu:
        return 0.0
    if t < r:
        return tmax * t / r
    if t <= r + te:
        return tmax
    return tmax * (tu - t) / r


@njit(cache=True, inline="always", error_model="numpy")
def generalized_forces(q1, y, c, A, N, Kq, f):
    """Fill f = p u - h - g with the wrist free and shoulder torque q1; return (Lc, Ls, D1, D2) for the mass matrix.

    Derived from the kinetic and potential energies of docs/model.md (checked by a
    symbolic derivation in tests/test_dynamics.py). The wrist torque Q2 is zero.
    """
    n = A.shape[0]
    m = 2 + n
    th1, th2 = y[0], y[1]
    w1, w2 = y[m], y[m + 1]
    L1 = c[I_L1]
    d = th1 - th2
    lc = L1 * math.cos(d)
    ls = L1 * math.sin(d)
    d1 = 0.0
    d1dot = 0.0
    d2 = 0.0
    d2dot = 0.0
    for i in range(n):
        d1 += A[i] * y[2 + i]
        d1dot += A[i] * y[m + 2 + i]
    c2, gs = c[I_C2], c[I_GS]
    cos2 = math.cos(th2)
    for i in range(n):
        nq = 0.0
        kq = 0.0
        for j in range(n):
            nq += N[i, j] * y[2 + j]
            kq += Kq[i, j] * y[2 + j]
        d2 += y[2 + i] * nq
        d2dot += 2.0 * y[m + 2 + i] * nq
        f[2 + i] = A[i] * ls * w1 * w1 + w2 * w2 * nq - kq - gs * A[i] * cos2
    k = c2 * ls - d1 * lc
    f[0] = q1 - (k * w2 * w2 + 2.0 * d1dot * ls * w2) - c[I_G1] * math.cos(th1)
    f[1] = -(-k * w1 * w1 + d2dot * w2) - (c[I_G2] * cos2 - gs * d1 * math.sin(th2))
    return lc, ls, d1, d2


@njit(cache=True, error_model="numpy")
def mass_matrix_and_forces(t, y, c, A, B, N, Mq, Kq, J, f):
    """Fill J (m x m) and f = p u - h - g (m) of  J v'' + h + g = p u  with the wrist free."""
    n = A.shape[0]
    lc, ls, d1, d2 = generalized_forces(shoulder_torque(t, c), y, c, A, N, Kq, f)
    J[0, 0] = c[I_C1]
    J[0, 1] = c[I_C2] * lc + d1 * ls
    J[1, 0] = J[0, 1]
    J[1, 1] = c[I_C3] + d2
    for i in range(n):
        J[0, 2 + i] = lc * A[i]
        J[2 + i, 0] = J[0, 2 + i]
        J[1, 2 + i] = B[i]
        J[2 + i, 1] = B[i]
        for j in range(n):
            J[2 + i, 2 + j] = Mq[i, j]


@njit(cache=True, inline="always", error_model="numpy")
def derivatives(t, y, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, dy, f):
    """dy/dt for the state y. ``locked``: wrist braked (theta2 - theta1 constant, one joint).

    Solves J v'' = f by eliminating the modal block, which is constant (Minv = Mq^-1,
    MA = Minv A, MB = Minv B and the scalars A.MA, A.MB, B.MB precomputed): only a 2x2
    (free) or 1x1 (locked) Schur complement S = Jrr - Jrq Minv Jqr is left, Jqr = [Lc A, B].
    """
    n = A.shape[0]
    m = 2 + n
    q1 = shoulder_torque(t, c)
    lc, ls, d1, d2 = generalized_forces(q1, y, c, A, N, Kq, f)
    for i in range(m):
        dy[i] = y[m + i]
    # u = Minv f_q, kept in dy's modal-acceleration slots until the joint accelerations are known.
    au = 0.0
    bu = 0.0
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += Minv[i, j] * f[2 + j]
        dy[m + 2 + i] = s
        au += A[i] * s
        bu += B[i] * s
    j01 = c[I_C2] * lc + d1 * ls
    s00 = c[I_C1] - lc * lc * c[I_AA]
    s01 = j01 - lc * c[I_AB]
    s11 = c[I_C3] + d2 - c[I_BB]
    r0 = f[0] - lc * au
    r1 = f[1] - bu
    if locked:
        # One joint: theta1'' = theta2'' = a; the rows of theta1 and theta2 add up.
        a1 = (r0 + r1) / (s00 + 2.0 * s01 + s11)
        a2 = a1
    else:
        det = s00 * s11 - s01 * s01
        a1 = (s11 * r0 - s01 * r1) / det
        a2 = (s00 * r1 - s01 * r0) / det
    dy[m] = a1
    dy[m + 1] = a2
    for i in range(n):
        dy[m + 2 + i] -= MA[i] * lc * a1 + MB[i] * a2
    dy[2 * m] = q1 * y[m]


@njit(cache=True, error_model="numpy")
def energies(y, c, A, B, N, Mq, Kq):
    """(kinetic, gravitational potential, strain energy) [J] of the state y."""
    n = A.shape[0]
    m = 2 + n
    J = np.empty((m, m))
    f = np.empty(m)
    mass_matrix_and_forces(0.0, y, c, A, B, N, Mq, Kq, J, f)
    kinetic = 0.0
    for i in range(m):
        for j in range(m):
            kinetic += 0.5 * y[m + i] * J[i, j] * y[m + j]
    d1 = 0.0
    strain = 0.0
    for i in range(n):
        d1 += A[i] * y[2 + i]
        for j in range(n):
            strain += 0.5 * y[2 + i] * Kq[i, j] * y[2 + j]
    gravity = c[I_G1] * math.sin(y[0]) + c[I_G2] * math.sin(y[1]) + c[I_GS] * d1 * math.cos(y[1])
    return kinetic, gravity, strain


@njit(cache=True, inline="always", error_model="numpy")
def head_kinematics(y, c, psi):
    """Head-centre position and velocity in the fixed frame: (X, Y, vX, vY)."""
    n = psi.shape[0]
    m = 2 + n
    th1, th2, w1, w2 = y[0], y[1], y[m], y[m + 1]
    yp = 0.0
    ypdot = 0.0
    for i in range(n):
        yp += psi[i] * y[2 + i]
        ypdot += psi[i] * y[m + 2 + i]
    L1, LR = c[I_L1], c[I_LR]
    c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
    x = L1 * c1 + LR * c2 - yp * s2
    yy = L1 * s1 + LR * s2 + yp * c2
    # v = L1 w1 n1 + (LR w2 + ypdot) n2 - yp w2 e2, with n = (-sin, cos), e = (cos, sin)
    a = LR * w2 + ypdot
    vx = -L1 * w1 * s1 - a * s2 - yp * w2 * c2
    vy = L1 * w1 * c1 + a * c2 - yp * w2 * s2
    return x, yy, vx, vy


@njit(cache=True, inline="always", error_model="numpy")
def event_value(kind, y, c, psi, sig):
    """The scalar whose zero is the event: release signal, theta1 - theta2, or head X."""
    if kind == EVENT_RELEASE:
        s = 0.0
        for i in range(sig.shape[0]):
            s += sig[i] * y[2 + i]
        return s
    if kind == EVENT_THETA_IM:
        return y[0] - y[1]
    x, _, _, _ = head_kinematics(y, c, psi)
    return x


@njit(cache=True, inline="always", error_model="numpy")
def hermite(y0, f0, y1, f1, h, s, out):
    """Cubic Hermite interpolant of the step at fraction s in [0, 1] (4th-order accurate)."""
    s2 = s * s
    s3 = s2 * s
    h00 = 2.0 * s3 - 3.0 * s2 + 1.0
    h10 = s3 - 2.0 * s2 + s
    h01 = -2.0 * s3 + 3.0 * s2
    h11 = s3 - s2
    for i in range(y0.shape[0]):
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i]


@njit(cache=True, error_model="numpy")
def locate_event(kind, y0, f0, y1, f1, h, s_hi, c, psi, sig, out):
    """Fraction s in (0, s_hi] of the step where the event function crosses zero (Illinois method).

    The event value must have opposite signs (or be zero at the end) at s = 0 and s_hi.
    ``out`` receives the interpolated state there.
    """
    a, b = 0.0, s_hi
    hermite(y0, f0, y1, f1, h, a, out)
    ga = event_value(kind, out, c, psi, sig)
    hermite(y0, f0, y1, f1, h, b, out)
    gb = event_value(kind, out, c, psi, sig)
    side = 0
    s = b
    for _ in range(100):
        if gb == ga:
            s = 0.5 * (a + b)
        else:
            s = (a * gb - b * ga) / (gb - ga)
        if s <= a or s >= b:
            s = 0.5 * (a + b)
        hermite(y0, f0, y1, f1, h, s, out)
        gs = event_value(kind, out, c, psi, sig)
        if gs == 0.0:
            return s
        if (b - a) < 1e-15:
            break
        if (gs > 0.0) == (gb > 0.0):
            b, gb = s, gs
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a, ga = s, gs
            if side == 1:
                gb *= 0.5
            side = 1
        if b - a < 1e-14:
            break
    s = b  # the end where the crossing has happened
    hermite(y0, f0, y1, f1, h, s, out)
    return s


@njit(cache=True, inline="always", error_model="numpy")
def rk4_step(t, y, f0, h, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, out, k2, k3, k4, tmp, f):
    """One classical RK4 step from (t, y) with y' = f0 known; result in out."""
    dim = y.shape[0]
    for i in range(dim):
        tmp[i] = y[i] + 0.5 * h * f0[i]
    derivatives(t + 0.5 * h, tmp, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, k2, f)
    for i in range(dim):
        tmp[i] = y[i] + 0.5 * h * k2[i]
    derivatives(t + 0.5 * h, tmp, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, k3, f)
    for i in range(dim):
        tmp[i] = y[i] + h * k3[i]
    derivatives(t + h, tmp, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, k4, f)
    for i in range(dim):
        out[i] = y[i] + h / 6.0 * (f0[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit(cache=True, error_model="numpy")
def _record(k, t, y, locked, out_t, out_y, out_locked):
    out_t[k] = t
    out_locked[k] = locked
    for i in range(y.shape[0]):
        out_y[k, i] = y[i]


@njit(cache=True, error_model="numpy")
def run_swing(y0, dt, t_end, breaks, c, A, B, N, Mq, Kq, Minv, MA, MB, psi, sig, release_mode, release_time,
              post_impact, out_t, out_y, out_locked, ev_t, ev_y, ev_found):
    """Integrate one swing with fixed-step RK4, stepping onto every time in ``breaks`` exactly.

    Phases: wrist locked from t = 0, free after the release (zero crossing of sig . q from
    negative to positive, a fixed time, or never). Events located inside the step on the
    cubic Hermite interpolant: release, theta1 = theta2 (theta_im), impact (head centre
    crossing X0 = 0 from X < 0 with Y < 0). The run stops once both impact and theta_im are
    found, ``post_impact`` seconds after impact, or at ``t_end``.

    Returns (number of recorded points, outcome flag).
    """
    dim = y0.shape[0]
    n = A.shape[0]
    m = 2 + n
    y = y0.copy()
    y1 = np.empty(dim)
    f0 = np.empty(dim)
    f1 = np.empty(dim)
    k2 = np.empty(dim)
    k3 = np.empty(dim)
    k4 = np.empty(dim)
    tmp = np.empty(dim)
    ys = np.empty(dim)
    ye = np.empty(dim)
    f = np.empty(m)
    for e in range(N_EVENTS):
        ev_found[e] = False
        ev_t[e] = np.nan
    t = 0.0
    locked = True
    if release_mode == RELEASE_AT_TIME and release_time <= 0.0:
        locked = False
        ev_found[EVENT_RELEASE] = True
        ev_t[EVENT_RELEASE] = 0.0
        for i in range(dim):
            ev_y[EVENT_RELEASE, i] = y[i]
    derivatives(t, y, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, f0, f)
    k = 0
    _record(k, t, y, locked, out_t, out_y, out_locked)
    k += 1
    t_stop = t_end
    kb = 0
    nb = breaks.shape[0]
    capacity = out_t.shape[0]
    outcome = OUTCOME_OK
    # Event values at the start of the step, carried over from the previous step's end.
    head_x_prev = event_value(EVENT_IMPACT, y, c, psi, sig)
    release_prev = event_value(EVENT_RELEASE, y, c, psi, sig)
    while t < t_stop - 1e-13:
        while kb < nb and breaks[kb] <= t + 1e-12:
            kb += 1
        t_next = t + dt
        if kb < nb and breaks[kb] < t_next + 1e-12:
            t_next = breaks[kb]
        if t_next > t_stop:
            t_next = t_stop
        h = t_next - t
        rk4_step(t, y, f0, h, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, y1, k2, k3, k4, tmp, f)
        bad = False
        for i in range(dim - 1):
            if not math.isfinite(y1[i]) or abs(y1[i]) > DIVERGENCE_LIMIT:
                bad = True
        if bad:
            outcome = OUTCOME_DIVERGED
            break
        derivatives(t_next, y1, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, f1, f)

        # Release at a zero crossing: truncate the step there and change phase.
        s_end = 1.0
        release_now = False
        if locked and release_mode == RELEASE_ZERO_CROSSING and n > 0:
            g1 = event_value(EVENT_RELEASE, y1, c, psi, sig)
            if release_prev < 0.0 and g1 >= 0.0:
                s_end = locate_event(EVENT_RELEASE, y, f0, y1, f1, h, 1.0, c, psi, sig, ys)
                release_now = True
            release_prev = g1
        # ye: the state where this step ends (the release point when it was truncated).
        for i in range(dim):
            ye[i] = ys[i] if release_now else y1[i]
        head_x_end = event_value(EVENT_IMPACT, ye, c, psi, sig)
        if not ev_found[EVENT_IMPACT]:
            if head_x_prev < 0.0 and head_x_end >= 0.0:
                s = locate_event(EVENT_IMPACT, y, f0, y1, f1, h, s_end, c, psi, sig, ys)
                _, yhead, _, _ = head_kinematics(ys, c, psi)
                if yhead < 0.0:
                    ev_found[EVENT_IMPACT] = True
                    ev_t[EVENT_IMPACT] = t + s * h
                    for i in range(dim):
                        ev_y[EVENT_IMPACT, i] = ys[i]
                    t_stop = min(t_end, ev_t[EVENT_IMPACT] + post_impact)
        if not locked and not ev_found[EVENT_THETA_IM]:
            g0 = y[0] - y[1]
            g1 = ye[0] - ye[1]
            if g0 > 0.0 and g1 <= 0.0:
                s = locate_event(EVENT_THETA_IM, y, f0, y1, f1, h, s_end, c, psi, sig, ys)
                ev_found[EVENT_THETA_IM] = True
                ev_t[EVENT_THETA_IM] = t + s * h
                for i in range(dim):
                    ev_y[EVENT_THETA_IM, i] = ys[i]
        t = t + s_end * h
        head_x_prev = head_x_end
        for i in range(dim):
            y[i] = ye[i]
        if release_now or (locked and release_mode == RELEASE_AT_TIME and abs(t - release_time) < 1e-12):
            locked = False
            ev_found[EVENT_RELEASE] = True
            ev_t[EVENT_RELEASE] = t
            for i in range(dim):
                ev_y[EVENT_RELEASE, i] = y[i]
            derivatives(t, y, locked, c, A, B, N, Mq, Kq, Minv, MA, MB, f0, f)
        else:
            for i in range(dim):
                f0[i] = f1[i]
        if k >= capacity:
            outcome = OUTCOME_FULL
            break
        _record(k, t, y, locked, out_t, out_y, out_locked)
        k += 1
        if ev_found[EVENT_IMPACT] and ev_found[EVENT_THETA_IM]:
            break
    return k, outcome


@njit(cache=True, error_model="numpy")
def history_energies(ys, c, A, B, N, Mq, Kq):
    """Kinetic, gravitational and strain energy for each row of a state history, shape (k, 3)."""
    out = np.empty((ys.shape[0], 3))
    for r in range(ys.shape[0]):
        ke, pg, ps = energies(ys[r], c, A, B, N, Mq, Kq)
        out[r, 0] = ke
        out[r, 1] = pg
        out[r, 2] = ps
    return out
