"""Compiled batched swing loop: many RK4 swings of one club side by side (SIMD lanes).

Development file; moves into kernels.py (numba's cache is per file).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

from . import kernels as K
from .kernels import (ACTION_IMPACT, ACTION_RELEASE, EV_ACTION, EV_DIRECTION, EV_PHASES, EV_STOP, EV_WATCH,
                      PHASE_FREE, PHASE_LOCKED, WATCH_ARM_MINUS_CLUB, WATCH_MODAL, WATCH_TIME, DIVERGENCE_LIMIT)

# --- sine and cosine by polynomial --------------------------------------------------------
# numba has no vector math library, and a call to libm's sin stops LLVM's loop vectoriser:
# the batched loop evaluates sin and cos by Cody-Waite reduction to [-pi/4, pi/4] and
# fdlibm's minimax kernels (within 1 ulp of libm; tests/test_batch.py).
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_HI = 1.57079632673412561417e+00     # the first 33 bits of pi/2: k * _PIO2_HI is exact for |k| < 2^20
_PIO2_LO = 6.07710050650619224932e-11     # pi/2 - _PIO2_HI
_ROUNDER = 6755399441055744.0             # 1.5 * 2^52: (x + _ROUNDER) - _ROUNDER rounds x to an integer
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(cache=True, inline="always", error_model="numpy")
def sincos(x):
    """(sin x, cos x) for |x| < 1e5 without a library call (vectorisable)."""
    k = (x * _TWO_OVER_PI + _ROUNDER) - _ROUNDER
    r = (x - k * _PIO2_HI) - k * _PIO2_LO
    z = r * r
    sp = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    cp = w + (((1.0 - w) - hz) + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6))))))
    q = k - 4.0 * ((k * 0.25 + _ROUNDER) - _ROUNDER)   # k mod 4 in {-2, -1, 0, 1, 2}
    q = q + 4.0 if q < 0.0 else q
    # the quadrant by selects, not branches (a switch stops the vectoriser)
    odd = q == 1.0 or q == 3.0
    s = cp if odd else sp
    c = sp if odd else cp
    s = -s if q >= 2.0 else s
    c = -c if (q == 1.0 or q == 2.0) else c
    return s, c


@njit(cache=True, error_model="numpy")
def sincos_array(x, s_out, c_out):
    """:func:`sincos` over an array (for tests and the assembly check)."""
    for i in range(x.shape[0]):
        s_out[i], c_out[i] = sincos(x[i])


# Rows of the batched loop's per-lane scratch (one row of `lanes` values each).
(_LC, _LS, _D1, _D1DOT, _D2, _D2DOT, _COS2, _SIN2, _COS1, _E1, _E2, _E1DOT, _E2DOT, _QDGQD, _AU, _BU, _GU, _MAGQ,
 _MBGQ, _GQMG, _Q1, _NQ, _KQ, _GQ, _HQ, _GQD, _ACC, _F0, _F1, _A1, _A2) = range(31)
N_SCRATCH_ROWS = 31
LANES = 64   # swings side by side in the batched loop: a compile-time constant (see batch_derivatives)


@njit(cache=True, inline="always", error_model="numpy")
def _torque(t, tmax, ramp, fall, tu):
    """The trapezoid (0, ramp, fall = ramp + te, tu) -> (0, tmax, tmax, 0) at t, as torque_at computes it."""
    v = 0.0
    if t > 0.0 and t < tu:
        if t < ramp:
            v = 0.0 + (tmax - 0.0) * (t - 0.0) / (ramp - 0.0)
        elif t < fall or fall >= tu:
            v = tmax
        else:
            v = tmax + (0.0 - tmax) * (t - fall) / (tu - fall)
    return v


# Offsets of the modal coefficients in the flat array the batched derivative reads (one
# array, so that LLVM needs a single overlap check against the output to vectorise).
@njit(cache=True, inline="always", error_model="numpy")
def _coefficient_offsets(nm):
    """(A, B, MA, MB, N, K, C, G, H, MG, Minv, size) offsets for nm modes."""
    q = nm * nm
    return 0, nm, 2 * nm, 3 * nm, 4 * nm, 4 * nm + q, 4 * nm + 2 * q, 4 * nm + 3 * q, 4 * nm + 4 * q, \
        4 * nm + 5 * q, 4 * nm + 6 * q, 4 * nm + 7 * q


@njit(cache=True, error_model="numpy")
def batch_coefficients(s, nm, stiff, damped):
    """The modal terms of ``s`` in one flat array (zeros for the terms that are off)."""
    oA, oB, oMA, oMB, oN, oK, oC, oG, oH, oMG, oMi, size = _coefficient_offsets(nm)
    cf = np.zeros(max(size, 1))
    for i in range(nm):
        cf[oA + i] = s.first_moment[i]
        cf[oB + i] = s.grip_coupling[i]
        cf[oMA + i] = s.inverse_first_moment[i]
        cf[oMB + i] = s.inverse_grip_coupling[i]
        for j in range(nm):
            cf[oN + i * nm + j] = s.softening[i, j]
            cf[oK + i * nm + j] = s.stiffness[i, j]
            cf[oMi + i * nm + j] = s.modal_mass_inverse[i, j]
            if damped:
                cf[oC + i * nm + j] = s.damping[i, j]
            if stiff:
                cf[oG + i * nm + j] = s.shortening_mass[i, j]
                cf[oH + i * nm + j] = s.grip_shortening_moment[i, j]
                cf[oMG + i * nm + j] = s.inverse_shortening_mass[i, j]
    return cf


# rows of the lanes' parameters (one 2D array LP)
LP_TIME, LP_TMAX, LP_RAMP, LP_FALL, LP_TU, LP_LOCKED = range(6)


@njit(cache=True, error_model="numpy")
def batch_derivatives(Y, LP, cf, g1, g2, c2, gs, L1, c1m, c3m, aa, ab, bb, KS, st, nm, stiff, damped):
    """dy/dt of every lane (Y: dim rows of LANES) into KS's block st; the lanes' K.derivatives.

    The same arithmetic in the same order as :func:`flexswing.kernels.derivatives` (with
    :func:`sincos` for the library's sin and cos) in one loop over the lanes, which LLVM
    vectorises: ``nm`` (modes) is a compile-time constant (a numba literal), so the modal
    loops unroll; the stiffened terms and damping are always computed (zeros when off:
    exact zeros in the linear model's arithmetic), and the wrist phase is a mask. The arrays are flat, rows of LANES
    (a compile-time constant) values: with constant offsets LLVM proves the rows apart, and
    the loop reads three arrays (the state, the lanes' parameters LP, the coefficients cf)
    and writes one (KS), few enough overlap checks for its vectoriser. The modal forces wait in
    KS[st, 2:2 + nm] (overwritten last by the rates), and G q and Mq^-1 G q are computed
    again where needed (the same arithmetic, so the same values) rather than stored.
    """
    oA, oB, oMA, oMB, oN, oK, oC, oG, oH, oMG, oMi, _ = _coefficient_offsets(nm)
    m = 2 + nm
    dim = 2 * m + 1
    for l in range(LANES):
        q1 = _torque(LP[LP_TIME * LANES + l], LP[LP_TMAX * LANES + l], LP[LP_RAMP * LANES + l], LP[LP_FALL * LANES + l], LP[LP_TU * LANES + l])
        th1 = Y[(0) * LANES + l]
        th2 = Y[(1) * LANES + l]
        w1 = Y[(m) * LANES + l]
        w2 = Y[(m + 1) * LANES + l]
        sd, cd = sincos(th1 - th2)
        lc = L1 * cd
        ls = L1 * sd
        sin2, cos2 = sincos(th2)
        _, cos1 = sincos(th1)
        d1 = 0.0
        d1dot = 0.0
        d2 = 0.0
        d2dot = 0.0
        for i in range(nm):
            d1 += cf[oA + i] * Y[(2 + i) * LANES + l]
            d1dot += cf[oA + i] * Y[(m + 2 + i) * LANES + l]
        for i in range(nm):
            nq = 0.0
            kq = 0.0
            for j in range(nm):
                nq += cf[oN + i * nm + j] * Y[(2 + j) * LANES + l]
                kq += cf[oK + i * nm + j] * Y[(2 + j) * LANES + l]
            d2 += Y[(2 + i) * LANES + l] * nq
            d2dot += 2.0 * Y[(m + 2 + i) * LANES + l] * nq
            fq = cf[oA + i] * ls * w1 * w1 + w2 * w2 * nq - kq - gs * cf[oA + i] * cos2
            cq = 0.0      # damping (zero when off: fq - 0.0 is fq)
            for j in range(nm):
                cq += cf[oC + i * nm + j] * Y[(m + 2 + j) * LANES + l]
            fq -= cq
            KS[(st * dim + 2 + i) * LANES + l] = fq
        e1 = 0.0
        e2 = 0.0
        e1dot = 0.0
        e2dot = 0.0
        qdgqd = 0.0
        axial_pull = lc * w1 * w1 - gs * sin2
        spin2 = w2 * w2
        for i in range(nm):
            gq = 0.0
            hq = 0.0
            gqd = 0.0
            for j in range(nm):
                gq += cf[oG + i * nm + j] * Y[(2 + j) * LANES + l]
                hq += cf[oH + i * nm + j] * Y[(2 + j) * LANES + l]
                gqd += cf[oG + i * nm + j] * Y[(m + 2 + j) * LANES + l]
            e1 += 0.5 * Y[(2 + i) * LANES + l] * gq
            e2 += 0.5 * Y[(2 + i) * LANES + l] * hq
            e1dot += Y[(m + 2 + i) * LANES + l] * gq
            e2dot += Y[(m + 2 + i) * LANES + l] * hq
            qdgqd += Y[(m + 2 + i) * LANES + l] * gqd
            KS[(st * dim + 2 + i) * LANES + l] -= axial_pull * gq + spin2 * hq
        # (the stiffened model's form; with its terms zero, as in the linear model, every extra
        # term is an exact zero and the values are the linear model's)
        k = (c2 - e1) * ls - d1 * lc
        f0 = q1 - (k * w2 * w2 + 2.0 * d1dot * ls * w2 - 2.0 * e1dot * lc * w2 + ls * qdgqd) - g1 * cos1
        f1 = -(-k * w1 * w1 + (d2dot - 2.0 * e2dot) * w2) - ((g2 - gs * e1) * cos2 - gs * d1 * sin2)
        au = 0.0
        bu = 0.0
        for i in range(nm):
            acc = 0.0
            for j in range(nm):
                acc += cf[oMi + i * nm + j] * KS[(st * dim + 2 + j) * LANES + l]
            KS[(st * dim + m + 2 + i) * LANES + l] = acc
            au += cf[oA + i] * acc
            bu += cf[oB + i] * acc
        j01 = c2 * lc + d1 * ls
        s00 = c1m - lc * lc * aa
        s01 = j01 - lc * ab
        s11 = c3m + d2 - bb
        r0 = f0 - lc * au
        r1 = f1 - bu
        gu = 0.0
        magq = 0.0
        mbgq = 0.0
        gqmg = 0.0
        for i in range(nm):
            gq = 0.0
            mg = 0.0
            for j in range(nm):
                gq += cf[oG + i * nm + j] * Y[(2 + j) * LANES + l]
                mg += cf[oMG + i * nm + j] * Y[(2 + j) * LANES + l]
            gu += gq * KS[(st * dim + m + 2 + i) * LANES + l]
            magq += cf[oMA + i] * gq
            mbgq += cf[oMB + i] * gq
            gqmg += gq * mg
        s00 -= ls * (2.0 * lc * magq + ls * gqmg)
        s01 -= e1 * lc + ls * mbgq
        s11 -= 2.0 * e2
        r0 -= ls * gu
        lk = LP[LP_LOCKED * LANES + l] != 0.0
        den_l = s00 + 2.0 * s01 + s11
        det = s00 * s11 - s01 * s01
        al = (r0 + r1) / den_l
        af1 = (s11 * r0 - s01 * r1) / det
        af2 = (s00 * r1 - s01 * r0) / det
        a1 = al if lk else af1
        a2 = al if lk else af2
        bad = stiff and ((den_l <= 0.0) if lk else (s00 <= 0.0 or det <= 0.0))
        a1 = np.nan if bad else a1
        a2 = np.nan if bad else a2
        KS[(st * dim + m) * LANES + l] = a1
        KS[(st * dim + m + 1) * LANES + l] = a2
        for i in range(nm):
            KS[(st * dim + m + 2 + i) * LANES + l] -= cf[oMA + i] * lc * a1 + cf[oMB + i] * a2
        if stiff:   # (a uniform condition: the term is absent, not zero times a1, in the linear model)
            for i in range(nm):
                mg = 0.0
                for j in range(nm):
                    mg += cf[oMG + i * nm + j] * Y[(2 + j) * LANES + l]
                KS[(st * dim + m + 2 + i) * LANES + l] -= ls * mg * a1
        KS[(st * dim + 2 * m) * LANES + l] = q1 * w1
        for i in range(m):
            KS[(st * dim + i) * LANES + l] = Y[(m + i) * LANES + l]


@njit(cache=True, inline="always", error_model="numpy")
def batch_event_values(tt, Y, table, params, weights, arm_length_m, head_distance_m, head_deflection,
                       head_shortening, GV, lanes, nm):
    """Every event row's value for every lane, into GV (rows, lanes); as K.event_values computes it."""
    for e in range(table.shape[0]):
        watch = table[e, EV_WATCH]
        if watch == WATCH_MODAL:
            for l in range(lanes):
                v = 0.0
                for i in range(nm):
                    v += weights[e, i] * Y[2 + i, l]
                GV[e, l] = v
        elif watch == WATCH_ARM_MINUS_CLUB:
            for l in range(lanes):
                GV[e, l] = Y[0, l] - Y[1, l]
        elif watch == WATCH_TIME:
            for l in range(lanes):
                GV[e, l] = tt[l] - params[e]
        else:
            for l in range(lanes):
                yp = 0.0
                for i in range(nm):
                    yp += head_deflection[i] * Y[2 + i, l]
                lr = head_distance_m
                for i in range(nm):   # (zeros in the linear model: lr - 0.0 is lr)
                    for j in range(nm):
                        lr -= 0.5 * Y[2 + i, l] * head_shortening[i, j] * Y[2 + j, l]
                _, c1 = sincos(Y[0, l])
                s2, c2 = sincos(Y[1, l])
                GV[e, l] = arm_length_m * c1 + lr * c2 - yp * s2


@njit(cache=True, error_model="numpy")
def _lane_breaks(ramp, fall, tu, t_end, out):
    """The trapezoid's corner times after 0 and before t_end, sorted and distinct, inf-padded
    (as PreparedSwing.integrate builds a swing's breaks)."""
    c = np.array((ramp, fall, tu))
    c.sort()
    k = 0
    for b in c:
        if b > 0.0 and b < t_end and (k == 0 or b != out[k - 1]):
            out[k] = b
            k += 1
    for j in range(k, out.shape[0]):
        out[j] = np.inf


@njit(cache=True, error_model="numpy")
def _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
               ev_weights, impact_row, theta_row, energy_check, damped,
               out_ev_t, out_diverged, out_hv, out_theta_im, out_energy, out_steps, nm):
    """Every swing k with the trapezoid (tmax[k], tu_s[k], te_s[k]): RK4 at dt, the protocol's events.

    Swings run in ``lanes`` SIMD lanes; a lane whose swing has ended takes the next swing.
    Each step is taken for all lanes at once (vectorised); a lane whose step crossed an event
    row is handled alone by the scalar loop's own routine (:func:`K.handle_crossings`), so
    events are located exactly as :func:`flexswing.kernels.run_protocol` locates them.
    Outputs per swing: event times (NaN: not found), whether it diverged, Hv, theta_im and
    the energy balance at the impact (or the end).
    """
    n_sw = tmax.shape[0]
    dim = y0.shape[0]
    n_ev = table.shape[0]
    empty = np.zeros(4)
    s = K.unpack_system(buffer, layout, floats, stiffened, empty, empty)
    n = s.first_moment.shape[0]
    m = 2 + n
    L1, LR, psi, P = s.arm_length_m, s.head_distance_m, s.head_deflection, s.head_shortening
    g1, g2, c2, gs, c1m, c3m, aa, ab, bb = s.g1, s.g2, s.c2, s.gravity_mps2, s.c1, s.c3, s.aa, s.ab, s.bb
    cf = batch_coefficients(s, nm, stiffened, damped)
    Pz = np.zeros((nm, nm))           # the head's shortening, zero in the linear model
    for i in range(P.shape[0]):
        for j in range(nm):
            Pz[i, j] = P[i, j]
    numba.literally(nm)      # one compiled loop per number of modes (see batch_derivatives)
    stiff = stiffened
    lanes = LANES
    Yf = np.empty(dim * lanes)      # flat, rows of LANES (what batch_derivatives indexes), and 2-D views
    Y = Yf.reshape((dim, lanes))
    F0 = np.empty((dim, lanes))
    Y1 = np.empty((dim, lanes))
    F1 = np.empty((dim, lanes))
    TMPf = np.empty(dim * lanes)
    TMP = TMPf.reshape((dim, lanes))
    KSf = np.empty(4 * dim * lanes)
    KS = KSf.reshape((4, dim, lanes))
    SC = np.empty((N_SCRATCH_ROWS, lanes))
    FQ = np.empty((max(n, 1), lanes))
    FG = np.empty((max(n, 1), lanes))
    FMG = np.empty((max(n, 1), lanes))
    GP = np.empty((n_ev, lanes))
    GE = np.empty((n_ev, lanes))
    t = np.zeros(lanes)
    tn = np.zeros(lanes)
    h = np.zeros(lanes)
    LPf = np.zeros(6 * lanes)
    LP = LPf.reshape((6, lanes))   # the lanes' parameters, rows LP_*
    LP[LP_TU] = 1.0
    tt, T, ramp, fall, tu, locked = LP[LP_TIME], LP[LP_TMAX], LP[LP_RAMP], LP[LP_FALL], LP[LP_TU], LP[LP_LOCKED]
    tstop = np.zeros(lanes)
    tbreak = np.zeros(lanes)
    handled = np.zeros(lanes)
    flag = np.zeros(lanes)
    watch = np.zeros((n_ev, lanes))     # 1.0: row e is not found yet and watched in the lane's phase
    direction = np.empty(n_ev)
    for e in range(n_ev):
        direction[e] = table[e, EV_DIRECTION]
    brk = np.empty((lanes, 3))
    kb = np.zeros(lanes, dtype=np.int64)
    swing = np.full(lanes, -1, dtype=np.int64)
    steps = np.zeros(lanes, dtype=np.int64)
    ev_t = np.empty((lanes, n_ev))
    ev_y = np.empty((lanes, n_ev, dim))
    ev_found = np.zeros((lanes, n_ev), dtype=np.bool_)
    # per-lane scalar work vectors (the rare path)
    yv = np.empty(dim)
    f0v = np.empty(dim)
    y1v = np.empty(dim)
    f1v = np.empty(dim)
    ys = np.empty(dim)
    ye = np.empty(dim)
    gpv = np.empty(n_ev)
    gev = np.empty(n_ev)
    dense = np.empty((4, dim))
    fs = np.empty(K.force_scratch_size(n))
    times = np.empty(4)
    values = np.empty(4)
    ke0, pg0, ps0 = K.energies(y0, s)
    e0 = ke0 + pg0 + ps0
    next_swing = 0
    active = 0

    for l in range(lanes):       # idle lanes hold the start state (finite arithmetic, no effect)
        swing[l] = -1
        for i in range(dim):
            Y[i, l] = y0[i]
            F0[i, l] = 0.0
            Y1[i, l] = y0[i]
            F1[i, l] = 0.0
            TMP[i, l] = y0[i]
    while True:
        # hand free lanes the next swings
        for l in range(lanes):
            if swing[l] >= 0 or next_swing >= n_sw:
                continue
            k = next_swing
            next_swing += 1
            swing[l] = k
            active += 1
            T[l] = tmax[k]
            r = 0.5 * (tu_s[k] - te_s[k])
            ramp[l] = r
            fall[l] = r + te_s[k]
            tu[l] = tu_s[k]
            _lane_breaks(ramp[l], fall[l], tu[l], t_end, brk[l])
            kb[l] = 0
            while kb[l] < 3 and brk[l, kb[l]] <= 0.0 + 1e-12:
                kb[l] += 1
            tbreak[l] = brk[l, kb[l]] if kb[l] < 3 else np.inf
            for e in range(n_ev):
                watch[e, l] = 1.0 if (table[e, EV_PHASES] & PHASE_LOCKED) != 0 else 0.0
            t[l] = 0.0
            locked[l] = 1.0
            tstop[l] = t_end
            steps[l] = 0
            for e in range(n_ev):
                ev_found[l, e] = False
                ev_t[l, e] = np.nan
            times[0], times[1], times[2], times[3] = 0.0, r, fall[l], tu[l]
            values[0], values[1], values[2], values[3] = 0.0, T[l], T[l], 0.0
            sl = K.unpack_system(buffer, layout, floats, stiffened, times, values)
            K.derivatives_call(0.0, y0, True, sl, f0v, fs)
            for i in range(dim):
                Y[i, l] = y0[i]
                F0[i, l] = f0v[i]
            K.event_values(0.0, y0, table, ev_params, ev_weights, L1, LR, psi, P, gpv)
            for e in range(n_ev):
                GP[e, l] = gpv[e]
        if active == 0:
            break
        # the step of each lane: dt, landing on its next torque corner, not past its stop time
        for l in range(lanes):
            tl = t[l]
            tnl = tl + dt
            if tbreak[l] < tnl + 1e-12:
                tnl = tbreak[l]
            if tnl > tstop[l]:
                tnl = tstop[l]
            if swing[l] < 0:
                tnl = tl
            tn[l] = tnl
            h[l] = tnl - tl
        # RK4, every lane at once (as K.rk4_step): stages k2, k3, k4 and the end's rate (KS[0..3])
        # from one (inlined) evaluation site
        for st in range(4):
            if st == 0:
                for i in range(dim):
                    for l in range(lanes):
                        TMP[i, l] = Y[i, l] + 0.5 * h[l] * F0[i, l]
                for l in range(lanes):
                    tt[l] = t[l] + 0.5 * h[l]
            elif st == 1:
                for i in range(dim):
                    for l in range(lanes):
                        TMP[i, l] = Y[i, l] + 0.5 * h[l] * KS[0, i, l]
            elif st == 2:
                for i in range(dim):
                    for l in range(lanes):
                        TMP[i, l] = Y[i, l] + h[l] * KS[1, i, l]
                for l in range(lanes):
                    tt[l] = t[l] + h[l]
            else:
                for i in range(dim):
                    for l in range(lanes):
                        TMP[i, l] = Y[i, l] + h[l] / 6.0 * (F0[i, l] + 2.0 * KS[0, i, l] + 2.0 * KS[1, i, l]
                                                            + KS[2, i, l])
                        Y1[i, l] = TMP[i, l]
                for l in range(lanes):
                    tt[l] = tn[l]
            batch_derivatives(TMPf, LPf, cf, g1, g2, c2, gs, L1, c1m, c3m, aa, ab, bb, KSf, st, nm, stiff, damped)
        for i in range(dim):
            for l in range(lanes):
                F1[i, l] = KS[3, i, l]
        batch_event_values(tn, Y1, table, ev_params, ev_weights, L1, LR, psi, Pz, GE, lanes, nm)
        # Flag the lanes whose step needs more than moving on (vectorised): a blown-up state,
        # a crossing of a watched row, the stop time, a torque corner next.
        for l in range(lanes):
            flag[l] = 0.0
        for i in range(dim - 1):
            for l in range(lanes):
                flag[l] = flag[l] if abs(Y1[i, l]) <= DIVERGENCE_LIMIT else 1.0   # (NaN fails the test)
        for e in range(n_ev):
            d = direction[e]
            for l in range(lanes):
                before = d * GP[e, l]
                after = d * GE[e, l]
                flag[l] = 1.0 if (watch[e, l] != 0.0 and before < 0.0 and after >= 0.0) else flag[l]
        for l in range(lanes):
            tnew = t[l] + h[l]
            flag[l] = 1.0 if (not (tnew < tstop[l] - 1e-13) or tbreak[l] <= tnew + 1e-12) else flag[l]
            handled[l] = 0.0
            steps[l] += 1
        # the flagged lanes, one by one: divergence, crossings (the scalar loop's routine), the end
        for l in range(lanes):
            k = swing[l]
            if flag[l] == 0.0 or k < 0:
                continue
            bad = False
            for i in range(dim - 1):
                v = Y1[i, l]
                if not math.isfinite(v) or abs(v) > DIVERGENCE_LIMIT:
                    bad = True
            finished = False
            diverged = False
            if bad:
                finished = True
                diverged = True
            else:
                phase = PHASE_LOCKED if locked[l] != 0.0 else PHASE_FREE
                crossing = False
                for e in range(n_ev):
                    if (not ev_found[l, e] and (table[e, EV_PHASES] & phase) != 0
                            and K.crossed(table[e, EV_DIRECTION], GP[e, l], GE[e, l])):
                        crossing = True
                if crossing:
                    handled[l] = 1.0
                    for i in range(dim):
                        yv[i] = Y[i, l]
                        f0v[i] = F0[i, l]
                        y1v[i] = Y1[i, l]
                        f1v[i] = F1[i, l]
                        dense[0, i] = yv[i]
                        dense[1, i] = f0v[i]
                        dense[2, i] = y1v[i]
                        dense[3, i] = f1v[i]
                    for e in range(n_ev):
                        gpv[e] = GP[e, l]
                        gev[e] = GE[e, l]
                    times[0], times[1], times[2], times[3] = 0.0, ramp[l], fall[l], tu[l]
                    values[0], values[1], values[2], values[3] = 0.0, T[l], T[l], 0.0
                    sl = K.unpack_system(buffer, layout, floats, stiffened, times, values)
                    s_end, released, t_stop_new, done = K.handle_crossings(
                        phase, t[l], h[l], y1v, K.INTEGRATOR_RK4, dense, gpv, gev, sl, table, ev_params, ev_weights,
                        t_end, tstop[l], post_impact, ev_t[l], ev_y[l], ev_found[l], ys, ye)
                    tstop[l] = t_stop_new
                    tl = t[l] + s_end * h[l]
                    t[l] = tl
                    for e in range(n_ev):
                        GP[e, l] = gev[e]
                    for i in range(dim):
                        Y[i, l] = ye[i]
                    if released >= 0:
                        locked[l] = 0.0
                        ev_found[l, released] = True
                        ev_t[l, released] = tl
                        for i in range(dim):
                            ev_y[l, released, i] = ye[i]
                        K.derivatives_call(tl, ye, False, sl, f0v, fs)
                        for i in range(dim):
                            F0[i, l] = f0v[i]
                    else:
                        for i in range(dim):
                            F0[i, l] = f1v[i]
                    phase = PHASE_LOCKED if locked[l] != 0.0 else PHASE_FREE
                    for e in range(n_ev):
                        watch[e, l] = 1.0 if (not ev_found[l, e] and (table[e, EV_PHASES] & phase) != 0) else 0.0
                    if done:
                        finished = True
                else:
                    t[l] = t[l] + h[l]     # t + 1.0 * h, as the scalar loop advances
                    handled[l] = 1.0
                    for i in range(dim):
                        Y[i, l] = Y1[i, l]
                        F0[i, l] = F1[i, l]
                    for e in range(n_ev):
                        GP[e, l] = GE[e, l]
                while kb[l] < 3 and brk[l, kb[l]] <= t[l] + 1e-12:
                    kb[l] += 1
                tbreak[l] = brk[l, kb[l]] if kb[l] < 3 else np.inf
                if not finished and not (t[l] < tstop[l] - 1e-13):
                    finished = True
            if finished:
                out_diverged[k] = diverged
                out_steps[k] = steps[l]
                for e in range(n_ev):
                    out_ev_t[k, e] = ev_t[l, e] if ev_found[l, e] else np.nan
                out_hv[k] = np.nan
                out_theta_im[k] = np.nan
                out_energy[k] = np.nan
                found_impact = impact_row >= 0 and ev_found[l, impact_row]
                if found_impact:   # (a swing that blew up after its impact keeps it, as the scalar path)
                    for i in range(dim):
                        yv[i] = ev_y[l, impact_row, i]
                    _, _, vx, vy = K.head_kinematics(yv, s)
                    out_hv[k] = math.hypot(vx, vy)
                else:
                    for i in range(dim):
                        yv[i] = Y[i, l]
                if theta_row >= 0 and ev_found[l, theta_row]:
                    out_theta_im[k] = ev_y[l, theta_row, 0]
                if energy_check and (found_impact or not diverged):
                    ke, pg, ps = K.energies(yv, s)
                    work = yv[dim - 1]
                    out_energy[k] = (ke + pg + ps - e0 - work) / max(abs(work), ke, 1e-3)
                swing[l] = -1
                handled[l] = 1.0    # its columns are not advanced below
                active -= 1
        # every other lane: the step's end becomes its state
        for l in range(lanes):
            t[l] = t[l] if handled[l] != 0.0 else t[l] + h[l]
        for i in range(dim):
            for l in range(lanes):
                keep = handled[l] != 0.0
                Y[i, l] = Y[i, l] if keep else Y1[i, l]
                F0[i, l] = F0[i, l] if keep else F1[i, l]
        for e in range(n_ev):
            for l in range(lanes):
                GP[e, l] = GP[e, l] if handled[l] != 0.0 else GE[e, l]


# One entry point per number of modes: each passes its count on as a compile-time constant,
# and only the one a club needs is compiled (literal dispatch from Python costs milliseconds
# a call; from compiled code, nothing).
@njit(cache=True, nogil=True, error_model="numpy")
def _batch_1(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params, ev_weights,
              impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv, out_theta_im, out_energy,
              out_steps):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
                      ev_weights, impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, 1)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_2(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params, ev_weights,
              impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv, out_theta_im, out_energy,
              out_steps):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
                      ev_weights, impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, 2)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_3(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params, ev_weights,
              impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv, out_theta_im, out_energy,
              out_steps):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
                      ev_weights, impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, 3)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_4(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params, ev_weights,
              impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv, out_theta_im, out_energy,
              out_steps):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
                      ev_weights, impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, 4)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_5(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params, ev_weights,
              impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv, out_theta_im, out_energy,
              out_steps):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
                      ev_weights, impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, 5)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_6(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params, ev_weights,
              impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv, out_theta_im, out_energy,
              out_steps):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, tmax, tu_s, te_s, table, ev_params,
                      ev_weights, impact_row, theta_row, energy_check, damped, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, 6)


BATCH_LOOPS = {1: _batch_1, 2: _batch_2, 3: _batch_3, 4: _batch_4, 5: _batch_5, 6: _batch_6}
