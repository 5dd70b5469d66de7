"""Compiled numeric kernels: equations of motion, the swing protocol loop, integrators, events.

Pure numeric code on floats and arrays in SI units. Every function is plain Python
decorated with numba's ``njit(cache=True)``: nothing compiles at import, the first call
compiles and caches to disk, and ``NUMBA_DISABLE_JIT=1`` runs the very same code as pure
Python (the benchmark's reference path; ``kernel.py_func`` runs one kernel uncompiled).
All kernels live in this one file so that numba's on-disk cache, which is keyed on the
file, is never stale across a change, and the scalar and batched loops share its lane
kernels: that is why it is the package's one module over 800 lines (tests/test_layers.py). The small kernels are inlined by LLVM
(``forceinline=True``): a call with many arguments otherwise costs as much as the
arithmetic it does. (numba's own IR-level inlining, ``inline="always"``, runs as fast but
re-types every inlined copy, which doubled the first swing's compile: docs/performance.md.) Kernels that
only other kernels call are compiled without a Python entry (``no_cpython_wrapper``,
``no_cfunc_wrapper``): numba otherwise builds for each one a wrapper that unboxes every
argument from Python, the whole ModalSystem included, a large part of the first
swing's compile; ``kernel.py_func`` still runs each in Python. The batched loop takes the
same lane kernels (below) inlined at numba's IR level instead (``*_unrolled``): there the
mode count is a numba literal, which reaches their loops as a constant (unrolled) only so. In an inlined kernel, read the fields of the system (``s.field``) into
locals at its top, never inside a branch, and guard optional terms by zero-trip loops over
their (empty) arrays or by branches on those locals: a field read inside a branch defeats
numba's reference-count pruning (each evaluation then pays dozens of atomic reference
counts: docs/performance.md). ``error_model="numpy"`` lets a division by zero give inf/NaN (caught
as divergence) instead of raising, which removes an exception branch from every division.

The model is one :class:`ModalSystem`, a NamedTuple whose fields are the named terms of
the equations of motion (each zero when off), so a new term is a new field, not a new
argument of every kernel. The swing protocol is data: a table of events (what is watched,
in which direction, in which wrist phase, what happens) run by :func:`run_protocol`, one
loop for every integrator (``INTEGRATOR_RK4``, ``INTEGRATOR_DOP853``). The equations of
motion, the watched values and the torque's segments are written once, for one *lane*
(:func:`lane_forces`, :func:`lane_derivatives`, :func:`lane_event_values`,
:func:`segment_value`): the scalar loop runs them on one state, the batched loop at the end
of the file (``BATCH_LOOPS``, used by :mod:`flexswing.batch`) on many RK4 swings of one club
side by side in SIMD lanes, each with its own piecewise-linear torque, under the same event
table, with the scalar loop's own start, crossing logic, validity read-outs and energy
balance. Its entry points, one per mode count, are generated (:mod:`flexswing.core.kernel_entries`).

State vector ``y`` (length 2 m + 1, m = 2 + n_modes):
``[theta1, theta2, q_1..q_n, omega1, omega2, qdot_1..qdot_n, W]`` where W is the work
done by the shoulder torque, integrated with the motion for the energy budget.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numba import njit
from numba.extending import overload


def uncompiled(kernel):
    """A kernel's own Python function (``py_func``); the function itself under ``NUMBA_DISABLE_JIT=1``."""
    return getattr(kernel, "py_func", kernel)


class ModalSystem(NamedTuple):
    """The equations of motion of robot + club + torque as named terms (SI units).

    ``J(v) v'' + h(v, v') + g(v) = p u`` with ``v = [theta1, theta2, q]``; see docs/model.md.
    Every modal term is an array indexed by mode; a term that is off is zero (damping:
    empty, so that an undamped swing pays nothing for it).
    """

    # rigid-body coefficients, the paper's notation
    arm_length_m: float           # L1
    grip_length_m: float          # L2
    head_distance_m: float        # LR = L2 + L3 + Rp, wrist to head centre on the straight club
    c1: float                     # [kg m^2]
    c2: float                     # [kg m]
    c3: float                     # [kg m^2]
    g1: float                     # arm gravity moment [N m]
    g2: float                     # club gravity moment [N m]
    gravity_mps2: float           # in-plane gravity; 0 turns every gravity term off
    # modal terms
    first_moment: np.ndarray      # A_i [kg]: couples the shaft with the arm's rotation
    grip_coupling: np.ndarray     # B_i = L2 A_i + axial moment [kg m]
    modal_mass: np.ndarray        # Mq_ij [kg] (= M3 delta_ij by eq. 7)
    softening: np.ndarray         # N_ij [kg]: centrifugal softening -N q w2^2 and D2 = q N q
    stiffness: np.ndarray         # K_ij [N/m]: elastic bending stiffness
    damping: np.ndarray           # C_ij [N s/m]: modal damping force -C qdot; empty (0 x 0) when off, as in the paper
    # the stiffened (second-order) model's terms, docs/stiffened-model.md; each empty (0 x 0)
    # in the paper's linear model, so that a linear swing pays nothing for them
    stiffened: bool                      # whether the four terms below are on (a flag, read in the hot path)
    shortening_mass: np.ndarray          # G_ij [kg/m]: the club's first moment lost to shortening, 1/2 q G q
    grip_shortening_moment: np.ndarray   # H_ij = L2 G + H0 [kg]: its inertia about the wrist lost, q H q
    inverse_shortening_mass: np.ndarray  # Mq^-1 G [1/m], for the solve
    head_shortening: np.ndarray          # P_ij [1/m]: the head centre moves inward by 1/2 q P q
    # read-outs
    head_deflection: np.ndarray   # psi_i: head-centre deflection per unit q_i
    tip_deflection: np.ndarray    # phi_i(L)
    tip_slope: np.ndarray         # phi_i'(L) [1/m]
    # precomputed for the solve (constant modal block eliminated)
    modal_mass_inverse: np.ndarray
    inverse_first_moment: np.ndarray   # Mq^-1 A
    inverse_grip_coupling: np.ndarray  # Mq^-1 B
    aa: float                     # A . Mq^-1 A
    ab: float                     # A . Mq^-1 B
    bb: float                     # B . Mq^-1 B
    # every modal term above in one flat array, laid out by coefficient_offsets (zeros for a term
    # that is off): what the lane kernels read, so that one text of the equations serves the
    # scalar loop and the batched one (see lane_derivatives); built by model_coefficients
    coefficients: np.ndarray
    # the shoulder torque, a piecewise-linear profile (zero outside its first and last knot)
    torque_times_s: np.ndarray
    torque_values_nm: np.ndarray


# --- one argument for the modal terms ------------------------------------------------------
# Passing a ModalSystem from Python unboxes each of its 18 arrays on every call (some 7 us,
# a twentieth of a swing). A prepared swing packs the modal terms once into one buffer with
# a table of offsets and shapes (:func:`pack_system`); the compiled entry point rebuilds the
# ModalSystem from views of it (:func:`unpack_system`, free in compiled code), and the torque
# comes as its own two arrays. A new term is one entry in each of the two lists below.
SYSTEM_FLOAT_FIELDS = ("arm_length_m", "grip_length_m", "head_distance_m", "c1", "c2", "c3", "g1", "g2",
                       "gravity_mps2", "aa", "ab", "bb")
SYSTEM_ARRAY_FIELDS = ("first_moment", "grip_coupling", "modal_mass", "softening", "stiffness", "damping",
                       "shortening_mass", "grip_shortening_moment", "inverse_shortening_mass", "head_shortening",
                       "head_deflection", "tip_deflection", "tip_slope", "modal_mass_inverse", "inverse_first_moment",
                       "inverse_grip_coupling", "coefficients")


class PackedSystem(NamedTuple):
    """A ModalSystem's terms less the torque as four plain arguments (see :func:`pack_system`)."""

    buffer: np.ndarray    # every array field, flattened one after another
    layout: np.ndarray    # (fields, 3) int64: offset, rows, columns (columns 0 for a vector)
    floats: np.ndarray    # the scalar fields, in SYSTEM_FLOAT_FIELDS order
    stiffened: bool


def pack_system(s: ModalSystem) -> PackedSystem:
    """The modal terms of ``s`` (not its torque) packed for :func:`run_protocol`."""
    arrays = [np.ascontiguousarray(getattr(s, name), dtype=np.float64) for name in SYSTEM_ARRAY_FIELDS]
    layout = np.zeros((len(arrays), 3), dtype=np.int64)
    offset = 0
    for k, a in enumerate(arrays):
        layout[k] = (offset, a.shape[0], a.shape[1] if a.ndim == 2 else 0)
        offset += a.size
    buffer = np.concatenate([a.ravel() for a in arrays]) if offset else np.zeros(0)
    floats = np.array([float(getattr(s, name)) for name in SYSTEM_FLOAT_FIELDS])
    return PackedSystem(buffer, layout, floats, bool(s.stiffened))


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def unpack_system(buffer, layout, floats, stiffened, torque_times_s, torque_values_nm):
    """The ModalSystem of a PackedSystem and a torque: views of the buffer, no copies."""
    b, o, r, c = buffer, layout[:, 0], layout[:, 1], layout[:, 2]   # (slices here, not 16 calls of a helper)
    return ModalSystem(
        arm_length_m=floats[0], grip_length_m=floats[1], head_distance_m=floats[2], c1=floats[3], c2=floats[4],
        c3=floats[5], g1=floats[6], g2=floats[7], gravity_mps2=floats[8], aa=floats[9], ab=floats[10], bb=floats[11],
        stiffened=stiffened, torque_times_s=torque_times_s, torque_values_nm=torque_values_nm,
        first_moment=b[o[0]:o[0] + r[0]],
        grip_coupling=b[o[1]:o[1] + r[1]],
        modal_mass=b[o[2]:o[2] + r[2] * c[2]].reshape((r[2], c[2])),
        softening=b[o[3]:o[3] + r[3] * c[3]].reshape((r[3], c[3])),
        stiffness=b[o[4]:o[4] + r[4] * c[4]].reshape((r[4], c[4])),
        damping=b[o[5]:o[5] + r[5] * c[5]].reshape((r[5], c[5])),
        shortening_mass=b[o[6]:o[6] + r[6] * c[6]].reshape((r[6], c[6])),
        grip_shortening_moment=b[o[7]:o[7] + r[7] * c[7]].reshape((r[7], c[7])),
        inverse_shortening_mass=b[o[8]:o[8] + r[8] * c[8]].reshape((r[8], c[8])),
        head_shortening=b[o[9]:o[9] + r[9] * c[9]].reshape((r[9], c[9])),
        head_deflection=b[o[10]:o[10] + r[10]],
        tip_deflection=b[o[11]:o[11] + r[11]],
        tip_slope=b[o[12]:o[12] + r[12]],
        modal_mass_inverse=b[o[13]:o[13] + r[13] * c[13]].reshape((r[13], c[13])),
        inverse_first_moment=b[o[14]:o[14] + r[14]],
        inverse_grip_coupling=b[o[15]:o[15] + r[15]],
        coefficients=b[o[16]:o[16] + r[16]])


@njit(cache=True, error_model="numpy")
def unpack_system_call(buffer, layout, floats, stiffened, torque_times_s, torque_values_nm):
    """:func:`unpack_system` callable from Python (for tests)."""
    return unpack_system(buffer, layout, floats, stiffened, torque_times_s, torque_values_nm)


class IntegratorSettings(NamedTuple):
    """An integrator's settings as the compiled loop takes them: RK4 uses ``dt_s``, DOP853
    the tolerances and the step cap."""

    kind: int           # INTEGRATOR_RK4 or INTEGRATOR_DOP853
    dt_s: float
    rtol: float
    atol: float
    max_step_s: float


class DOP853Coefficients(NamedTuple):
    """Hairer's DOP853 coefficients (as scipy ships them)."""

    a: np.ndarray       # (16, 16) stages, with the three extra dense-output stages
    b: np.ndarray       # (12,)
    c: np.ndarray       # (16,)
    e3: np.ndarray      # (13,)
    e5: np.ndarray      # (13,)
    d: np.ndarray       # (4, 16) dense-output coefficients


# --- the event table: columns, and the codes in them ------------------------------------
EV_WATCH, EV_DIRECTION, EV_PHASES, EV_ACTION, EV_GUARD, EV_STOP = range(6)
N_EVENT_COLUMNS = 6
WATCH_MODAL, WATCH_ARM_MINUS_CLUB, WATCH_HEAD_X, WATCH_TIME = 0, 1, 2, 3
PHASE_LOCKED, PHASE_FREE = 1, 2                      # bits of EV_PHASES
ACTION_RECORD, ACTION_RELEASE, ACTION_IMPACT = 0, 1, 2
GUARD_NONE, GUARD_HEAD_BELOW_AXIS = 0, 1

# Integrators' dense-output forms.
INTEGRATOR_RK4, INTEGRATOR_DOP853 = 0, 1
DENSE_ROWS = (4, 8)                                  # rows of one step's interpolant, per integrator

# Loop outcome flags.
OUTCOME_OK, OUTCOME_DIVERGED, OUTCOME_FULL, OUTCOME_STEP_TOO_SMALL = 0, 1, 2, 3

# The loops' read-outs of the tip over a swing (out_extremes, run_protocol's order): the largest
# |tip deflection| and |tip slope|, the most negative tip deflection (the largest lag) and its time.
N_EXTREMES = 4

DIVERGENCE_LIMIT = 1.0e3  # |q| or |rate| beyond this is a blown-up swing


# --- shoulder torque -------------------------------------------------------------------
@njit(cache=True, inline="always", error_model="numpy")
def segment_value(t, t0, t1, v0, v1):
    """The torque at t on the knot segment (t0, v0) - (t1, v1): linear; at a jump (t1 <= t0) the later value.

    The one formula of a piecewise-linear torque: :func:`torque_at` (the scalar loop) and
    the batched loop's lanes (:func:`lane_torque`) both evaluate it. A select, not a
    branch, so that it vectorises. The small helpers here are inlined at numba's IR level
    (each would otherwise be a function of its own to compile: seconds of the first compile).
    """
    return v1 if t1 <= t0 else v0 + (v1 - v0) * (t - t0) / (t1 - t0)


@njit(cache=True, inline="always", error_model="numpy")
def torque_segment(t, times):
    """The knot segment k (times[k] .. times[k + 1]) that holds t: the last one whose start is <= t."""
    n = times.shape[0]
    k = 0
    while k + 2 < n and times[k + 1] <= t:
        k += 1
    return k


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def torque_at(t, times, values):
    """The piecewise-linear torque profile at t [N m]: zero outside (times[0], times[-1]).

    Linear between knots; at a repeated knot time (a jump) the later value holds
    (right-continuous), as the paper's rectangle (Tu = Te) always had it: the step that ends
    on a jump sees the later value at its end, which costs that step its order. Ramp a
    jump over a short time for accurate work (``TorqueProfile.two_step`` does). Plain float code: ``torque_at.py_func`` is the same formula in Python.
    Not inlined at numba's IR level: inlined there, its search loop made every derivative
    evaluation four times slower; LLVM inlines the call itself.
    """
    n = times.shape[0]
    if n == 0 or t <= times[0] or t >= times[n - 1]:
        return 0.0
    k = torque_segment(t, times)
    return segment_value(t, times[k], times[k + 1], values[k], values[k + 1])


# --- equations of motion, written once for one lane --------------------------------------
# The scalar loop and the batched loop run the same kernels below. Each works on one *lane*
# of flat arrays: element r of the lane's state is Y[r * w + l] (the scalar loop: w = 1,
# l = 0; the batched loop: w = LANES, one lane per swing, and LLVM vectorises its loop over
# l), its output element r goes to out[o + r * w + l]. The modal terms come as one flat
# array (``ModalSystem.coefficients``, :func:`coefficient_offsets`), zeros for a term that is
# off: a zero term adds exact zeros, so the values are the linear model's in the linear
# model, and one flat array is what lets LLVM prove the batched loop's arrays apart.
@njit(cache=True, inline="always", error_model="numpy")
def coefficient_offsets(nm):
    """(A, B, MA, MB, N, K, C, G, H, MG, Minv, size): offsets of the modal terms in ``coefficients`` (nm modes)."""
    q = nm * nm
    return 0, nm, 2 * nm, 3 * nm, 4 * nm, 4 * nm + q, 4 * nm + 2 * q, 4 * nm + 3 * q, 4 * nm + 4 * q, \
        4 * nm + 5 * q, 4 * nm + 6 * q, 4 * nm + 7 * q


COEFFICIENT_FIELDS = ("first_moment", "grip_coupling", "inverse_first_moment", "inverse_grip_coupling", "softening",
                      "stiffness", "damping", "shortening_mass", "grip_shortening_moment", "inverse_shortening_mass",
                      "modal_mass_inverse")   # in coefficient_offsets' order


def model_coefficients(s) -> np.ndarray:
    """The flat ``coefficients`` of a ModalSystem's terms (a term that is off, an empty array, gives zeros)."""
    nm = int(s.first_moment.shape[0])
    offsets = uncompiled(coefficient_offsets)(nm)
    out = np.zeros(max(offsets[-1], 1))
    for name, start, end in zip(COEFFICIENT_FIELDS, offsets[:-1], offsets[1:]):
        values = np.asarray(getattr(s, name), dtype=np.float64).ravel()
        if values.size:
            out[start:end] = values
    return out


@njit(cache=True, inline="always", error_model="numpy")
def model_floats(s):
    """The scalar terms the lane kernels take: (g1, g2, c2, gravity, L1, c1, c3, A.MA, A.MB, B.MB)."""
    return s.g1, s.g2, s.c2, s.gravity_mps2, s.arm_length_m, s.c1, s.c3, s.aa, s.ab, s.bb


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def lane_forces(q1, Y, l, w, cf, nm, nc, ng, fl, out, o):
    """p u - h - g of one lane with the wrist free and shoulder torque q1: the modal rows into
    out[o + (2 + i) w + l]; returns (Lc, Ls, D1, D2, E1, E2, f_theta1, f_theta2).

    ``nc`` and ``ng`` are the numbers of modes the damping and the stiffened terms run over:
    nm when on, 0 when off (the scalar loop then skips them; the batched loop passes nm, a
    constant, and adds their zeros).

    Derived from the kinetic and potential energies of docs/model.md (checked by a symbolic
    derivation in tests/test_dynamics.py), with the stiffened model's terms
    (docs/stiffened-model.md, tests/test_stiffened.py): E1 = 1/2 q G q, E2 = 1/2 q H q (both
    exact zeros in the linear model, whose G and H are zero). The wrist torque Q2 is zero.
    sin and cos by the inlined :func:`sincos`; those of theta1 - theta2 by the difference
    formulas (two polynomial evaluations, not three).
    """
    oA, oB, oMA, oMB, oN, oK, oC, oG, oH, oMG, oMi, _ = coefficient_offsets(nm)
    g1, g2, c2, gs, L1 = fl[0], fl[1], fl[2], fl[3], fl[4]
    m = 2 + nm
    th1 = Y[l]
    th2 = Y[w + l]
    w1 = Y[m * w + l]
    w2 = Y[(m + 1) * w + l]
    sin1, cos1 = sincos(th1)
    sin2, cos2 = sincos(th2)
    lc = L1 * (cos1 * cos2 + sin1 * sin2)
    ls = L1 * (sin1 * cos2 - cos1 * sin2)
    d1 = 0.0
    d1dot = 0.0
    d2 = 0.0
    d2dot = 0.0
    for i in range(nm):
        d1 += cf[oA + i] * Y[(2 + i) * w + l]
        d1dot += cf[oA + i] * Y[(m + 2 + i) * w + l]
    for i in range(nm):
        nq = 0.0
        kq = 0.0
        for j in range(nm):
            nq += cf[oN + i * nm + j] * Y[(2 + j) * w + l]
            kq += cf[oK + i * nm + j] * Y[(2 + j) * w + l]
        d2 += Y[(2 + i) * w + l] * nq
        d2dot += 2.0 * Y[(m + 2 + i) * w + l] * nq
        fq = cf[oA + i] * ls * w1 * w1 + w2 * w2 * nq - kq - gs * cf[oA + i] * cos2
        cq = 0.0      # modal damping -C qdot (zero when off: fq - 0.0 is fq)
        for j in range(nc):
            cq += cf[oC + i * nm + j] * Y[(m + 2 + j) * w + l]
        out[o + (2 + i) * w + l] = fq - cq
    e1 = 0.0
    e2 = 0.0
    e1dot = 0.0
    e2dot = 0.0
    qdgqd = 0.0
    axial_pull = lc * w1 * w1 - gs * sin2
    spin2 = w2 * w2
    for i in range(ng):
        gq = 0.0
        hq = 0.0
        gqd = 0.0
        for j in range(nm):
            gq += cf[oG + i * nm + j] * Y[(2 + j) * w + l]
            hq += cf[oH + i * nm + j] * Y[(2 + j) * w + l]
            gqd += cf[oG + i * nm + j] * Y[(m + 2 + j) * w + l]
        e1 += 0.5 * Y[(2 + i) * w + l] * gq
        e2 += 0.5 * Y[(2 + i) * w + l] * hq
        e1dot += Y[(m + 2 + i) * w + l] * gq
        e2dot += Y[(m + 2 + i) * w + l] * hq
        qdgqd += Y[(m + 2 + i) * w + l] * gqd
        # tension: the wrist's centripetal pull, gravity along the shaft, the club's own rotation
        out[o + (2 + i) * w + l] -= axial_pull * gq + spin2 * hq
    k = (c2 - e1) * ls - d1 * lc
    f0 = q1 - (k * w2 * w2 + 2.0 * d1dot * ls * w2 - 2.0 * e1dot * lc * w2 + ls * qdgqd) - g1 * cos1
    f1 = -(-k * w1 * w1 + (d2dot - 2.0 * e2dot) * w2) - ((g2 - gs * e1) * cos2 - gs * d1 * sin2)
    return lc, ls, d1, d2, e1, e2, f0, f1


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def lane_derivatives(q1, locked, Y, l, w, cf, nm, nc, ng, fl, stiff, out, o):
    """dy/dt of one lane (shoulder torque q1; ``locked``: wrist braked) into out[o + r w + l].

    Solves J v'' = f by eliminating the modal block, which is constant (Minv = Mq^-1,
    MA = Minv A, MB = Minv B and the scalars A.MA, A.MB, B.MB precomputed): only a 2x2
    (free) or 1x1 (locked: theta1'' = theta2'', the rows of theta1 and theta2 add up) Schur
    complement S = Jrr - Jrq Minv Jqr is left, Jqr = [a, B] with a = Lc A (+ Ls G q in the
    stiffened model, whose Minv a = Lc MA + Ls (Minv G) q). The modal forces wait in the
    output's position rows, and then (Minv G) q does, until the velocities overwrite them,
    last; G q is computed again where needed (the same arithmetic, so the same values)
    rather than stored. The phase is a select, not a branch (the batched loop's lanes differ in it).
    """
    oA, oB, oMA, oMB, oN, oK, oC, oG, oH, oMG, oMi, _ = coefficient_offsets(nm)
    c2, c1m, c3m, aa, ab, bb = fl[2], fl[5], fl[6], fl[7], fl[8], fl[9]
    m = 2 + nm
    lc, ls, d1, d2, e1, e2, f0, f1 = lane_forces(q1, Y, l, w, cf, nm, nc, ng, fl, out, o)
    # u = Minv f_q, kept in the modal-acceleration rows until the joint accelerations are known
    au = 0.0
    bu = 0.0
    for i in range(nm):
        acc = 0.0
        for j in range(nm):
            acc += cf[oMi + i * nm + j] * out[o + (2 + j) * w + l]
        out[o + (m + 2 + i) * w + l] = acc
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
    for i in range(ng):
        gq = 0.0
        mg = 0.0
        for j in range(nm):
            gq += cf[oG + i * nm + j] * Y[(2 + j) * w + l]
            mg += cf[oMG + i * nm + j] * Y[(2 + j) * w + l]
        out[o + (2 + i) * w + l] = mg   # (Minv G q)_i, kept where the velocities go last
        gu += gq * out[o + (m + 2 + i) * w + l]
        magq += cf[oMA + i] * gq
        mbgq += cf[oMB + i] * gq
        gqmg += gq * mg
    s00 -= ls * (2.0 * lc * magq + ls * gqmg)
    s01 -= e1 * lc + ls * mbgq
    s11 -= 2.0 * e2
    r0 -= ls * gu
    den_l = s00 + 2.0 * s01 + s11
    det = s00 * s11 - s01 * s01
    al = (r0 + r1) / den_l
    af1 = (s11 * r0 - s01 * r1) / det
    af2 = (s00 * r1 - s01 * r0) / det
    a1 = al if locked else af1
    a2 = al if locked else af2
    # The truncated (second-order) kinetic energy is positive definite only for moderate
    # deflections; beyond, the swing is outside the model: NaN, which the loop stops as diverged.
    bad = stiff and ((den_l <= 0.0) if locked else (s00 <= 0.0 or det <= 0.0))
    a1 = np.nan if bad else a1
    a2 = np.nan if bad else a2
    out[o + m * w + l] = a1
    out[o + (m + 1) * w + l] = a2
    for i in range(nm):
        out[o + (m + 2 + i) * w + l] -= cf[oMA + i] * lc * a1 + cf[oMB + i] * a2
    if stiff:   # (a uniform condition: the term is absent, not zero times a1, in the linear model)
        for i in range(ng):
            out[o + (m + 2 + i) * w + l] -= ls * out[o + (2 + i) * w + l] * a1
    out[o + 2 * m * w + l] = q1 * Y[m * w + l]
    for i in range(m):
        out[o + i * w + l] = Y[(m + i) * w + l]


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def generalized_forces(q1, y, s, f):
    """Fill f[:m] = p u - h - g with the wrist free and shoulder torque q1 (:func:`lane_forces` on
    one state), and f[m:m + n] with G q; return (Lc, Ls, D1, D2, E1, E2)."""
    cf = s.coefficients
    fl = model_floats(s)
    n = s.first_moment.shape[0]
    m = 2 + n
    lc, ls, d1, d2, e1, e2, f0, f1 = lane_forces(q1, y, 0, 1, cf, n, s.damping.shape[0], s.shortening_mass.shape[0],
                                                 fl, f, 0)
    f[0] = f0
    f[1] = f1
    oG = coefficient_offsets(n)[7]
    for i in range(n):
        gq = 0.0
        for j in range(n):
            gq += cf[oG + i * n + j] * y[2 + j]
        f[m + i] = gq
    return lc, ls, d1, d2, e1, e2


@njit(cache=True, error_model="numpy")
def mass_matrix_and_forces(t, y, s, J, f):
    """Fill J (m x m) and f[:m] = p u - h - g of  J v'' + h + g = p u  with the wrist free.

    ``f`` has room for :func:`force_scratch_size` values (the stiffened terms use the rest).
    """
    A, B, Mq = s.first_moment, s.grip_coupling, s.modal_mass
    n = A.shape[0]
    m = 2 + n
    stiff = s.stiffened
    lc, ls, d1, d2, e1, e2 = generalized_forces(torque_at(t, s.torque_times_s, s.torque_values_nm), y, s, f)
    J[0, 0] = s.c1
    J[0, 1] = (s.c2 - e1) * lc + d1 * ls
    J[1, 0] = J[0, 1]
    J[1, 1] = s.c3 + d2 - 2.0 * e2
    for i in range(n):
        J[0, 2 + i] = lc * A[i] + (ls * f[m + i] if stiff else 0.0)
        J[2 + i, 0] = J[0, 2 + i]
        J[1, 2 + i] = B[i]
        J[2 + i, 1] = B[i]
        for j in range(n):
            J[2 + i, 2 + j] = Mq[i, j]


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def derivatives(t, y, locked, s, dy, f):
    """dy/dt for the state y: :func:`lane_derivatives` on one state with the torque at t.

    ``locked``: wrist braked (theta2 - theta1 constant, one joint). ``f`` (scratch of
    :func:`force_scratch_size` values) is not needed by the lane kernel, which keeps its
    intermediate forces in ``dy``; it stays in the signature its callers share.
    """
    q1 = torque_at(t, s.torque_times_s, s.torque_values_nm)
    lane_derivatives(q1, locked, y, 0, 1, s.coefficients, s.first_moment.shape[0], s.damping.shape[0],
                     s.shortening_mass.shape[0], model_floats(s), s.stiffened, dy, 0)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def force_scratch_size(n):
    """Length of the scratch ``f`` that the force and derivative kernels take (n modes)."""
    return 2 * (2 + n) + n


@njit(cache=True, error_model="numpy")
def derivatives_call(t, y, locked, s, dy, f):
    """:func:`derivatives` as a called (not inlined) kernel, for the many-stage integrator."""
    derivatives(t, y, locked, s, dy, f)


@njit(cache=True, error_model="numpy")
def energies(y, s):
    """(kinetic, gravitational potential, strain energy) [J] of the state y."""
    A, Kq = s.first_moment, s.stiffness
    n = A.shape[0]
    m = 2 + n
    J = np.empty((m, m))
    f = np.empty(force_scratch_size(n))
    mass_matrix_and_forces(0.0, y, s, J, f)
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
    gravity = s.g1 * math.sin(y[0]) + s.g2 * math.sin(y[1]) + s.gravity_mps2 * d1 * math.cos(y[1])
    G = s.shortening_mass
    if G.shape[0] != 0:  # the club's first moment along the shaft shrinks by E1 = 1/2 q G q
        e1 = 0.0
        for i in range(n):
            for j in range(n):
                e1 += 0.5 * y[2 + i] * G[i, j] * y[2 + j]
        gravity -= s.gravity_mps2 * e1 * math.sin(y[1])
    return kinetic, gravity, strain


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def head_kinematics(y, s):
    """Head-centre position and velocity in the fixed frame: (X, Y, vX, vY)."""
    psi = s.head_deflection
    n = psi.shape[0]
    m = 2 + n
    th1, th2, w1, w2 = y[0], y[1], y[m], y[m + 1]
    yp = 0.0
    ypdot = 0.0
    for i in range(n):
        yp += psi[i] * y[2 + i]
        ypdot += psi[i] * y[m + 2 + i]
    L1, LR = s.arm_length_m, s.head_distance_m
    c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
    P = s.head_shortening
    if P.shape[0] != 0:
        # stiffened: the head centre sits 1/2 q P q nearer the wrist along e2
        ps = 0.0
        psdot = 0.0
        for i in range(n):
            for j in range(n):
                ps += 0.5 * y[2 + i] * P[i, j] * y[2 + j]
                psdot += y[2 + i] * P[i, j] * y[m + 2 + j]
        LR = LR - ps
        b = -psdot - yp * w2
        a = LR * w2 + ypdot
        x = L1 * c1 + LR * c2 - yp * s2
        yy = L1 * s1 + LR * s2 + yp * c2
        return x, yy, -L1 * w1 * s1 - a * s2 + b * c2, L1 * w1 * c1 + a * c2 + b * s2
    x = L1 * c1 + LR * c2 - yp * s2
    yy = L1 * s1 + LR * s2 + yp * c2
    # v = L1 w1 n1 + (LR w2 + ypdot) n2 - yp w2 e2, with n = (-sin, cos), e = (cos, sin)
    a = LR * w2 + ypdot
    vx = -L1 * w1 * s1 - a * s2 - yp * w2 * c2
    vy = L1 * w1 * c1 + a * c2 - yp * w2 * s2
    return x, yy, vx, vy


@njit(cache=True, error_model="numpy")
def head_kinematics_call(y, s):
    """:func:`head_kinematics` as a called kernel (for Python callers)."""
    return head_kinematics(y, s)


# --- events ------------------------------------------------------------------------------
def lane_time(t, l):
    """Lane l's clock: ``t`` itself for one state (a float: the scalar loop), ``t[l]`` for the
    batched loop's lanes (an array), so that :func:`lane_event_values` serves both."""
    return t[l] if isinstance(t, np.ndarray) else t


@overload(lane_time, inline="always")
def _lane_time(t, l):
    if isinstance(t, numba.types.Float):
        return lambda t, l: t
    return lambda t, l: t[l]


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def lane_event_values(t, Y, l0, l1, w, table, params, weights, arm_length_m, head_distance_m, head_deflection,
                      head_shortening, nm, ng, out, ow):
    """Every event row's watched value for lanes l0 .. l1 - 1 (element r of lane l's state at
    Y[r * w + l], as the lane kernels take it; its clock :func:`lane_time`) into out[e * ow + l]:
    a modal signal, theta1 - theta2, t - t_e or the head centre's X (as :func:`head_kinematics`
    computes it; ``ng``: the modes of the stiffened shortening, 0 in the linear model). The one
    text of every watch, for both loops: the scalar loop takes its one state (l0, l1 = 0, 1),
    the batched loop every lane. Row by row, so that a row's kind is one branch outside the
    loop over the lanes, which then vectorises (one call for all rows: a call per row, or per
    lane, cost reference counts)."""
    for e in range(table.shape[0]):
        watch = table[e, EV_WATCH]
        for l in range(l0, l1):
            if watch == WATCH_MODAL:
                v = 0.0
                for i in range(nm):
                    v += weights[e, i] * Y[(2 + i) * w + l]
            elif watch == WATCH_ARM_MINUS_CLUB:
                v = Y[l] - Y[w + l]
            elif watch == WATCH_TIME:
                v = lane_time(t, l) - params[e]
            else:
                yp = 0.0
                for i in range(nm):
                    yp += head_deflection[i] * Y[(2 + i) * w + l]
                lr = head_distance_m
                for i in range(ng):
                    for j in range(nm):
                        lr -= 0.5 * Y[(2 + i) * w + l] * head_shortening[i, j] * Y[(2 + j) * w + l]
                c1 = sincos(Y[l])[1]
                s2, c2 = sincos(Y[w + l])
                v = arm_length_m * c1 + lr * c2 - yp * s2
            out[e * ow + l] = v


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def event_values(t, y, table, params, weights, arm_length_m, head_distance_m, head_deflection, head_shortening,
                 out):
    """Every event row's value at (t, y), into out (:func:`lane_event_values` on one state). Takes
    only the terms the watches need: a call with the whole system, once a step, costs more than the values."""
    lane_event_values(t, y, 0, 1, 1, table, params, weights, arm_length_m, head_distance_m, head_deflection,
                      head_shortening, head_deflection.shape[0], head_shortening.shape[0], out, 1)


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def crossed(direction, g0, g1):
    """A crossing in the watched direction over a step: +1 from g < 0 to g >= 0, -1 from g > 0 to g <= 0."""
    return direction * g0 < 0.0 and direction * g1 >= 0.0


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def interpolate(kind, dense, h, s, out):
    """The step's own interpolant at fraction s in [0, 1] of the step (length h).

    RK4: cubic Hermite from rows (y0, f0, y1, f1), 4th-order accurate. DOP853: its
    7th-order dense output, rows F0..F6 and y0 in row 7 (scipy's Dop853DenseOutput form).
    """
    dim = out.shape[0]
    if kind == INTEGRATOR_RK4:
        s2 = s * s
        s3 = s2 * s
        h00 = 2.0 * s3 - 3.0 * s2 + 1.0
        h10 = s3 - 2.0 * s2 + s
        h01 = -2.0 * s3 + 3.0 * s2
        h11 = s3 - s2
        for i in range(dim):
            out[i] = h00 * dense[0, i] + h10 * h * dense[1, i] + h01 * dense[2, i] + h11 * h * dense[3, i]
    else:
        for i in range(dim):
            acc = 0.0
            for r in range(7):
                acc += dense[6 - r, i]
                if r % 2 == 0:
                    acc *= s
                else:
                    acc *= 1.0 - s
            out[i] = acc + dense[7, i]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def locate_event(e, kind, dense, h, t0, s_hi, y_end, s, table, params, weights, out):
    """Fraction in (0, s_hi] of the step where row e's value crosses zero (Illinois method).

    The value must have opposite signs (or be zero at the end) at 0 and s_hi. A time
    event is located exactly. ``out`` receives the interpolated state there.
    """
    if table[e, EV_WATCH] == WATCH_TIME:
        frac = (params[e] - t0) / h
        if frac >= 1.0:
            for i in range(out.shape[0]):
                out[i] = y_end[i]
            return 1.0
        interpolate(kind, dense, h, frac, out)
        return frac
    values = np.empty(table.shape[0])
    # Iterations -2 and -1 evaluate the ends; then Illinois steps (one evaluation site, so
    # the inlined interpolant and event value are compiled once).
    a, b = 0.0, s_hi
    ga, gb = 0.0, 0.0
    side = 0
    it = -2
    while it < 100:
        if it == -2:
            x = a
        elif it == -1:
            x = b
        else:
            if gb == ga:
                x = 0.5 * (a + b)
            else:
                x = (a * gb - b * ga) / (gb - ga)
            if x <= a or x >= b:
                x = 0.5 * (a + b)
        interpolate(kind, dense, h, x, out)
        event_values(t0 + x * h, out, table, params, weights, s.arm_length_m, s.head_distance_m,
                     s.head_deflection, s.head_shortening, values)
        gx = values[e]
        if it == -2:
            ga = gx
        elif it == -1:
            gb = gx
        else:
            if gx == 0.0:
                return x
            if (b - a) < 1e-15:
                break
            if (gx > 0.0) == (gb > 0.0):
                b, gb = x, gx
                if side == -1:
                    ga *= 0.5
                side = -1
            else:
                a, ga = x, gx
                if side == 1:
                    gb *= 0.5
                side = 1
            if b - a < 1e-14:
                break
        it += 1
    x = b  # the end where the crossing has happened
    interpolate(kind, dense, h, x, out)
    return x


# --- integrators: one step each, with the step's dense output -----------------------------
@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def dop853_stages(first, last, t, y, h, locked, s, tab_a, tab_c, stages, tmp, f):
    """Stages first..last-1 of the DOP853 tableau: stages[st] = f(t + c_st h, y + h sum_r a_st,r stages[r])."""
    dim = y.shape[0]
    for st in range(first, last):
        for i in range(dim):
            acc = 0.0
            for r in range(st):
                acc += stages[r, i] * tab_a[st, r]
            tmp[i] = y[i] + acc * h
        derivatives_call(t + tab_c[st] * h, tmp, locked, s, stages[st], f)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def dop853_step(t, y, f0, h, locked, s, tab_a, tab_b, tab_c, stages, y_new, tmp, f):
    """One DOP853 step (Hairer's coefficients, as scipy ships them): y_new, and the stages.

    Fills stages[0..12] (stage 12 is f(t + h, y_new), the next step's f0); the caller
    computes the error norm from them (:func:`dop853_error_norm`).
    """
    dim = y.shape[0]
    n_st = tab_b.shape[0]
    for i in range(dim):
        stages[0, i] = f0[i]
    dop853_stages(1, n_st, t, y, h, locked, s, tab_a, tab_c, stages, tmp, f)
    for i in range(dim):
        acc = 0.0
        for r in range(n_st):
            acc += stages[r, i] * tab_b[r]
        y_new[i] = y[i] + h * acc
    derivatives_call(t + h, y_new, locked, s, stages[n_st], f)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def dop853_error_norm(y, y_new, h, stages, e3, e5, rtol, atol):
    """scipy's DOP853 error norm of the step (below 1: accept)."""
    dim = y.shape[0]
    n5 = 0.0
    n3 = 0.0
    for i in range(dim):
        scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
        a5 = 0.0
        a3 = 0.0
        for r in range(e5.shape[0]):
            a5 += stages[r, i] * e5[r]
            a3 += stages[r, i] * e3[r]
        n5 += (a5 / scale) ** 2
        n3 += (a3 / scale) ** 2
    if n5 == 0.0 and n3 == 0.0:
        return 0.0
    return abs(h) * n5 / math.sqrt((n5 + 0.01 * n3) * dim)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def dop853_dense(t, y, y_new, f_new, h, locked, s, tab_a, tab_c, dmat, stages, dense, tmp, f):
    """Fill ``dense`` (8 x dim) with DOP853's 7th-order interpolant of the step just taken."""
    dim = y.shape[0]
    dop853_stages(13, 16, t, y, h, locked, s, tab_a, tab_c, stages, tmp, f)
    for i in range(dim):
        dy = y_new[i] - y[i]
        dense[0, i] = dy
        dense[1, i] = h * stages[0, i] - dy
        dense[2, i] = 2.0 * dy - h * (f_new[i] + stages[0, i])
        for r in range(4):
            acc = 0.0
            for c in range(16):
                acc += dmat[r, c] * stages[c, i]
            dense[3 + r, i] = h * acc
        dense[7, i] = y[i]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _record(k, t, y, dy, locked, out_t, out_y, out_rate, out_locked):
    out_t[k] = t
    out_locked[k] = locked
    for i in range(y.shape[0]):
        out_y[k, i] = y[i]
        out_rate[k, i] = dy[i]


# --- one step of an integrator, chosen when the loop compiles ------------------------------
@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _rk4_advance(settings, t, y, f0, h_try, t_break, t_stop, locked, s, y1, f1, k2, k3, k4, tmp, f):
    """RK4's step: one classical RK4 step of fixed dt, landing on the next break; fills y1 and
    f1 = y'(t_next) (the interpolant: :func:`_rk4_dense`, written only when a result keeps it
    or an event is located).

    Four inlined evaluations of the equations of motion (three stages and the end point):
    sharing one call site in a loop compiles faster but ran the loop 40 % slower. The stages
    k2, k3, k4 and ``tmp`` are rows the caller takes once, before its loop: a view taken in
    every step costs two atomic reference counts (3 % of a swing).

    Returns (t_next, h = t_next - t, next trial step, ok), as every integrator's step does.
    """
    dim = y.shape[0]
    t_next = t + settings.dt_s
    if t_break < t_next + 1e-12:
        t_next = t_break
    if t_next > t_stop:
        t_next = t_stop
    h = t_next - t
    for i in range(dim):
        tmp[i] = y[i] + 0.5 * h * f0[i]
    derivatives(t + 0.5 * h, tmp, locked, s, k2, f)
    for i in range(dim):
        tmp[i] = y[i] + 0.5 * h * k2[i]
    derivatives(t + 0.5 * h, tmp, locked, s, k3, f)
    for i in range(dim):
        tmp[i] = y[i] + h * k3[i]
    derivatives(t + h, tmp, locked, s, k4, f)
    for i in range(dim):
        y1[i] = y[i] + h / 6.0 * (f0[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    derivatives(t_next, y1, locked, s, f1, f)
    return t_next, h, h_try, True


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _rk4_dense(y, f0, y1, f1, dense):
    """RK4's step interpolant (cubic Hermite) as rows y0, f0, y1, f1: filled only when needed."""
    for i in range(y.shape[0]):
        dense[0, i] = y[i]
        dense[1, i] = f0[i]
        dense[2, i] = y1[i]
        dense[3, i] = f1[i]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _dop853_advance(settings, co, t, y, f0, h_try, t_break, t_stop, locked, s, y1, f1, dense, stages, work, f):
    """DOP853's step: retried with a smaller h until its error norm is below 1 (as :func:`_rk4_advance`)."""
    dim = y.shape[0]
    h = h_try
    while True:
        h = min(h, settings.max_step_s)
        if h < 1e-14:
            return t, h, h, False
        t_next = t + h
        if t_break < t_next + 1e-12:
            t_next = t_break
        if t_next > t_stop:
            t_next = t_stop
        h = t_next - t
        dop853_step(t, y, f0, h, locked, s, co.a, co.b, co.c, stages, y1, work[0], f)
        err = dop853_error_norm(y, y1, h, stages, co.e3, co.e5, settings.rtol, settings.atol)
        if not math.isfinite(err):
            err = 1.0e10
        if err < 1.0:
            factor = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** (-1.0 / 8.0))
            for i in range(dim):
                f1[i] = stages[12, i]
            dop853_dense(t, y, y1, f1, h, locked, s, co.a, co.c, co.d, stages, dense, work[0], f)
            return t_next, h, h * factor, True
        h = h * max(0.2, 0.9 * err ** (-1.0 / 8.0))


# --- the swing protocol -------------------------------------------------------------------
@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def any_crossing(phase, table, g_prev, g_end, ev_found):
    """Whether a row not yet found and watched in this phase crossed zero over the step."""
    for e in range(table.shape[0]):
        if not ev_found[e] and (table[e, EV_PHASES] & phase) != 0 and crossed(table[e, EV_DIRECTION],
                                                                               g_prev[e], g_end[e]):
            return True
    return False


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def handle_crossings(phase, t, h, y1, dense_kind, dense, g_prev, g_end, s, table, params, weights, t_end, t_stop,
                     post_impact, ev_t, ev_y, ev_found, ys, ye):
    """Apply the event table to a step in which some watched value crossed zero.

    A release row truncates the step at its crossing (it frees the wrist: the caller
    switches the phase); every other row active in this phase is located inside the
    (truncated) step and recorded if its guard holds; an impact row sets the stop time.
    Fills ``ye`` (the state where the step ends) and returns (s_end, released row or -1,
    stop time, whether every row needed to stop is now found).
    """
    dim = y1.shape[0]
    n_ev = table.shape[0]
    s_end = 1.0
    released = -1
    for e in range(n_ev):
        if (table[e, EV_ACTION] == ACTION_RELEASE and not ev_found[e] and (table[e, EV_PHASES] & phase) != 0
                and released < 0 and crossed(table[e, EV_DIRECTION], g_prev[e], g_end[e])):
            s_end = locate_event(e, dense_kind, dense, h, t, 1.0, y1, s, table, params, weights, ys)
            released = e
    if released >= 0 and s_end < 1.0:
        for i in range(dim):
            ye[i] = ys[i]
        event_values(t + s_end * h, ye, table, params, weights, s.arm_length_m, s.head_distance_m,
                     s.head_deflection, s.head_shortening, g_end)
    else:
        for i in range(dim):
            ye[i] = y1[i]
    for e in range(n_ev):
        if e == released or ev_found[e] or (table[e, EV_PHASES] & phase) == 0:
            continue
        if table[e, EV_ACTION] == ACTION_RELEASE:
            continue
        if crossed(table[e, EV_DIRECTION], g_prev[e], g_end[e]):
            x = locate_event(e, dense_kind, dense, h, t, s_end, y1, s, table, params, weights, ys)
            # the row's guard: the impact counts only with the head below the X0 axis
            if table[e, EV_GUARD] != GUARD_HEAD_BELOW_AXIS or head_kinematics(ys, s)[1] < 0.0:
                ev_found[e] = True
                ev_t[e] = t + x * h
                for i in range(dim):
                    ev_y[e, i] = ys[i]
                if table[e, EV_ACTION] == ACTION_IMPACT:
                    t_stop = min(t_end, ev_t[e] + post_impact)
    done = False
    for e in range(n_ev):
        if table[e, EV_STOP] != 0:
            done = True
    for e in range(n_ev):
        if table[e, EV_STOP] != 0 and not ev_found[e]:
            done = False
    return s_end, released, t_stop, done


@njit(cache=True, inline="always", error_model="numpy")
def start_events(y0, locked, table, params, ev_t, ev_y, ev_found):
    """A swing's start, for both loops: no row found yet, except a time event at or before the
    start, which fires at once (a release at t <= 0 frees the wrist). Returns the wrist phase."""
    dim = y0.shape[0]
    for e in range(table.shape[0]):
        ev_found[e] = False
        ev_t[e] = np.nan
    for e in range(table.shape[0]):
        if table[e, EV_WATCH] == WATCH_TIME and params[e] <= 0.0 and (table[e, EV_PHASES] & PHASE_LOCKED) != 0:
            ev_found[e] = True
            ev_t[e] = 0.0
            for i in range(dim):
                ev_y[e, i] = y0[i]
            if table[e, EV_ACTION] == ACTION_RELEASE:
                locked = False
    return locked


@njit(cache=True, inline="always", error_model="numpy")
def tip_and_slope(Y, l, w, tip, slope, nm):
    """The validity read-outs of one lane's state: tip deflection phi(L) . q [m] and tip slope phi'(L) . q [rad]."""
    tip_now = 0.0
    slope_now = 0.0
    for i in range(nm):
        tip_now += tip[i] * Y[(2 + i) * w + l]
        slope_now += slope[i] * Y[(2 + i) * w + l]
    return tip_now, slope_now


@njit(cache=True, inline="always", error_model="numpy")
def larger_extreme(largest, weight, value):
    """The largest |value| so far, a value counting with weight 1 (0: not tracked any more; a
    weight, not a branch around array code)."""
    return max(largest, weight * abs(value))


@njit(cache=True, inline="always", error_model="numpy")
def lag_window_end(table, ev_t, ev_found):
    """The last time a swing's largest lag is looked for: the first release or impact found so far
    (inf before either). The delivery's largest lag is the one from the start to the release, or
    to the impact for a swing not released before it (result.Delivery): the earlier of the two."""
    end = np.inf
    for e in range(table.shape[0]):
        action = table[e, EV_ACTION]
        if ev_found[e] and (action == ACTION_RELEASE or action == ACTION_IMPACT):
            end = min(end, ev_t[e])
    return end


@njit(cache=True, inline="always", error_model="numpy")
def deeper_lag(least, least_t, t, end, value):
    """The most negative tip deflection so far and its time, with a sample ``value`` at ``t``
    counted when t <= end (:func:`lag_window_end`); the first of equal ones kept (selects, not a
    branch around array code)."""
    take = (t <= end) & (value < least)
    return (value if take else least), (t if take else least_t)


@njit(cache=True, forceinline=True, error_model="numpy")
def energy_drift(e0, kinetic, gravity, strain, work):
    """The energy balance of a swing: (E - E0 - W) / max(|W|, kinetic energy, 1 mJ), W the
    shoulder's work (swing.energy_error and the batched loop; ``energy_drift.py_func`` from Python)."""
    return (kinetic + gravity + strain - e0 - work) / max(abs(work), kinetic, 1e-3)


@njit(cache=True, error_model="numpy")
def run_protocol(settings, coefficients, dense_kind, h_first, y0, start_locked, t_end, breaks, buffer, layout,
                 floats, stiffened, torque_times_s, torque_values_nm, table, ev_params, ev_weights, post_impact,
                 keep_steps, out_t, out_y, out_rate, out_locked, out_dense, out_h, ev_t, ev_y, ev_found, out_extremes):
    """Integrate one swing, run by its event table; one loop for every integrator.

    ``settings`` is an :class:`IntegratorSettings` and ``coefficients`` None for RK4 (fixed
    step) or :class:`DOP853Coefficients` for DOP853 (adaptive: ``h_first`` is its first
    trial step); each gets a loop of its own when compiled. ``dense_kind`` names the form
    of the step interpolant. Steps land on every time in
    ``breaks`` exactly. Each step checks every event row active in the wrist phase at its
    start: a release row truncates the step at its crossing and frees the wrist; the other
    rows are located inside the (truncated) step on the step's own interpolant. An impact
    row also sets the stop time ``post_impact`` later. The run stops when every row marked
    EV_STOP has been found, at the stop time, or at ``t_end``.

    Kept steps: the samples ``out_t``, ``out_y``, the derivative there ``out_rate`` (the
    phase's own: after a release, the free one), the wrist phase, each step's length
    ``out_h``, and the interpolants: DOP853's in ``out_dense[j]``; RK4's follow from the
    samples and rates (cubic Hermite), except the release step's (its end was cut at the
    release, its end rate is the locked one), which goes to ``out_dense[0]``.

    ``out_extremes`` receives the largest |tip deflection| [m] and |tip slope| [rad] up to
    the impact (at the step ends and the impact itself; to the end when there is none), then
    the most negative tip deflection [m] at the step ends (the samples) from the start to the
    first release or impact (:func:`lag_window_end`; to the end without either) and its time [s].

    Returns (number of recorded points, outcome flag, number of steps, RK4 release step or -1).
    """
    s = unpack_system(buffer, layout, floats, stiffened, torque_times_s, torque_values_nm)
    dim = y0.shape[0]
    n = s.first_moment.shape[0]
    m = 2 + n
    n_ev = table.shape[0]
    L1, LR, psi, P = s.arm_length_m, s.head_distance_m, s.head_deflection, s.head_shortening
    y = y0.copy()
    y1 = np.empty(dim)
    f0 = np.empty(dim)
    f1 = np.empty(dim)
    work = np.empty((4, dim))
    ys = np.empty(dim)
    ye = np.empty(dim)
    f = np.empty(force_scratch_size(n))
    g_prev = np.empty(n_ev)
    g_end = np.empty(n_ev)
    scratch_dense = np.empty((out_dense.shape[1], dim))
    stages = np.empty((16, dim))
    impact_row = -1
    for e in range(n_ev):
        if table[e, EV_ACTION] == ACTION_IMPACT:
            impact_row = e
    tip, slope = s.tip_deflection, s.tip_slope
    tip_now, slope_now = tip_and_slope(y0, 0, 1, tip, slope, n)
    largest_tip = abs(tip_now)
    largest_slope = abs(slope_now)
    tracking = True
    t = 0.0
    locked = start_events(y, start_locked, table, ev_params, ev_t, ev_y, ev_found)
    lag_end = lag_window_end(table, ev_t, ev_found)
    least_tip, least_tip_t = tip_now, 0.0
    derivatives_call(t, y, locked, s, f0, f)
    out_t[0] = t
    out_locked[0] = locked
    for i in range(dim):
        out_y[0, i] = y[i]
        out_rate[0, i] = f0[i]
    k = 1
    release_step = -1
    n_steps = 0
    t_stop = t_end
    kb = 0
    nb = breaks.shape[0]
    capacity = out_t.shape[0]
    outcome = OUTCOME_OK
    h_try = h_first
    k2, k3, k4, tmp = stages[1], stages[2], stages[3], work[0]   # views made once, not every step
    dense = scratch_dense
    event_values(t, y, table, ev_params, ev_weights, L1, LR, psi, P, g_prev)
    while t < t_stop - 1e-13:
        while kb < nb and breaks[kb] <= t + 1e-12:
            kb += 1
        t_break = breaks[kb] if kb < nb else np.inf
        # One step of the integrator. ``coefficients is None`` is known when the loop compiles
        # (numba prunes the other branch): RK4 swings compile only RK4's step, inlined (the
        # hot path); DOP853 swings only DOP853's, called (15 evaluations a step).
        if coefficients is None:
            t_next, h, h_try, ok = _rk4_advance(settings, t, y, f0, h_try, t_break, t_stop, locked, s,
                                                y1, f1, k2, k3, k4, tmp, f)
        else:
            # DOP853's interpolant goes straight into the kept record (no copy), or into scratch.
            dense = out_dense[k - 1] if keep_steps else scratch_dense
            t_next, h, h_try, ok = _dop853_advance(settings, coefficients, t, y, f0, h_try, t_break, t_stop,
                                                   locked, s, y1, f1, dense, stages, work, f)
        if not ok:
            outcome = OUTCOME_STEP_TOO_SMALL
            break
        n_steps += 1
        bad = False
        for i in range(dim - 1):
            if not math.isfinite(y1[i]) or abs(y1[i]) > DIVERGENCE_LIMIT:
                bad = True
        if bad:
            outcome = OUTCOME_DIVERGED
            break
        phase = PHASE_LOCKED if locked else PHASE_FREE
        event_values(t_next, y1, table, ev_params, ev_weights, L1, LR, psi, P, g_end)
        s_end = 1.0
        released = -1
        done = False
        crossing = any_crossing(phase, table, g_prev, g_end, ev_found)
        if coefficients is None and crossing:
            _rk4_dense(y, f0, y1, f1, dense)
        # Most steps cross nothing: only then is the table's full logic run.
        if crossing:
            s_end, released, t_stop, done = handle_crossings(
                phase, t, h, y1, dense_kind, dense, g_prev, g_end, s, table, ev_params, ev_weights, t_end, t_stop,
                post_impact, ev_t, ev_y, ev_found, ys, ye)
        else:
            for i in range(dim):
                ye[i] = y1[i]
        if keep_steps:
            out_h[k - 1] = h
            if released >= 0 and coefficients is None:
                release_step = k - 1
                for r in range(4):
                    for i in range(dim):
                        out_dense[0, r, i] = dense[r, i]
        t = t + s_end * h
        for e in range(n_ev):
            g_prev[e] = g_end[e]
        for i in range(dim):
            y[i] = ye[i]
        if released >= 0:
            locked = False
            ev_found[released] = True
            ev_t[released] = t
            for i in range(dim):
                ev_y[released, i] = y[i]
            derivatives_call(t, y, not ev_found[released], s, f0, f)  # (a bool, not the literal False)
        else:
            for i in range(dim):
                f0[i] = f1[i]
        if crossing:
            lag_end = lag_window_end(table, ev_t, ev_found)
        # The validity read-outs at the step ends before the impact (the impact state itself is
        # added after the loop). Scalar weights, not a branch around the array code.
        tracking = tracking and not (impact_row >= 0 and ev_found[impact_row])
        weight = 1.0 if tracking else 0.0
        tip_now, slope_now = tip_and_slope(y, 0, 1, tip, slope, n)
        largest_tip = larger_extreme(largest_tip, weight, tip_now)
        largest_slope = larger_extreme(largest_slope, weight, slope_now)
        least_tip, least_tip_t = deeper_lag(least_tip, least_tip_t, t, lag_end, tip_now)
        if keep_steps:
            if k >= capacity:
                outcome = OUTCOME_FULL
                break
            _record(k, t, y, f0, locked, out_t, out_y, out_rate, out_locked)
            k += 1
        if done:
            break
    if not keep_steps:
        _record(k, t, y, f0, locked, out_t, out_y, out_rate, out_locked)
        k += 1
    if impact_row >= 0 and ev_found[impact_row]:
        tip_now, slope_now = tip_and_slope(ev_y[impact_row], 0, 1, tip, slope, n)
        largest_tip = larger_extreme(largest_tip, 1.0, tip_now)
        largest_slope = larger_extreme(largest_slope, 1.0, slope_now)
    out_extremes[0] = largest_tip
    out_extremes[1] = largest_slope
    out_extremes[2] = least_tip
    out_extremes[3] = least_tip_t
    return k, outcome, n_steps, release_step


@njit(cache=True, error_model="numpy")
def history_columns(ts, ys, s):
    """Derived histories of a state history, shape (k, 8): head X, Y, vX, vY, torque, and the
    kinetic, gravitational and strain energies."""
    out = np.empty((ys.shape[0], 8))
    for r in range(ys.shape[0]):
        x, yy, vx, vy = head_kinematics(ys[r], s)
        ke, pg, ps = energies(ys[r], s)
        out[r, 0] = x
        out[r, 1] = yy
        out[r, 2] = vx
        out[r, 3] = vy
        out[r, 4] = torque_at(ts[r], s.torque_times_s, s.torque_values_nm)
        out[r, 5] = ke
        out[r, 6] = pg
        out[r, 7] = ps
    return out


# --- many swings at once: the batched loop (flexswing.simulator.batch) -----------------------------
# --- sine and cosine by polynomial --------------------------------------------------------
# numba has no vector math library, and a call to libm's sin stops LLVM's loop vectoriser:
# the batched loop evaluates sin and cos by Cody-Waite reduction to [-pi/4, pi/4] and
# fdlibm's minimax kernels (within 2 ulp of libm; tests/test_batch.py). The scalar loop's
# equations of motion and event values use it too: some 18 libm calls a step were most of
# a swing's time, and one inlined sincos costs less than one call (the swing 12 % faster;
# results move by some 1e-15 relative). Angles stay below DIVERGENCE_LIMIT, well inside
# the reduction's exact range.
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_HI = 1.57079632673412561417e+00     # the first 33 bits of pi/2: k * _PIO2_HI is exact for |k| < 2^20
_PIO2_LO = 6.07710050650619224932e-11     # pi/2 - _PIO2_HI
_ROUNDER = 6755399441055744.0             # 1.5 * 2^52: (x + _ROUNDER) - _ROUNDER rounds x to an integer
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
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


LANES = 64   # swings side by side in the batched loop: a compile-time constant (see batch_derivatives)

# rows of the lanes' parameters (one flat array LP, rows of LANES): the clock, the wrist phase,
# the torque's first and last knot times, and the two knot segments the lane's next step can
# reach (the one it is on, and the one from its next knot on: see lane_segments)
(LP_TIME, LP_LOCKED, LP_TORQUE, LP_TFIRST, LP_TLAST, LP_KNOT, LP_T0, LP_T1, LP_V0, LP_V1, LP_NT0, LP_NT1,
 LP_NV0, LP_NV1) = range(14)
N_LANE_PARAMETERS = 14


@njit(cache=True, forceinline=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def lane_segments(t, times, values, LP, l):
    """Set lane l's torque rows of LP for a step from t: the knot segment torque_at uses at t,
    the next knot, and the segment torque_at uses from that knot on (a step never passes a
    knot: every knot is a break, so these two are all the step's stage times can reach)."""
    n = times.shape[0]
    k = torque_segment(t, times)
    knot = times[k + 1] if k + 2 < n else np.inf
    kn = torque_segment(knot, times) if k + 2 < n else k
    LP[LP_TFIRST * LANES + l] = times[0]
    LP[LP_TLAST * LANES + l] = times[n - 1]
    LP[LP_KNOT * LANES + l] = knot
    LP[LP_T0 * LANES + l] = times[k]
    LP[LP_T1 * LANES + l] = times[k + 1]
    LP[LP_V0 * LANES + l] = values[k]
    LP[LP_V1 * LANES + l] = values[k + 1]
    LP[LP_NT0 * LANES + l] = times[kn]
    LP[LP_NT1 * LANES + l] = times[kn + 1]
    LP[LP_NV0 * LANES + l] = values[kn]
    LP[LP_NV1 * LANES + l] = values[kn + 1]


@njit(cache=True, inline="always", error_model="numpy")
def lane_torque(t, LP, l):
    """Lane l's torque at t, as :func:`torque_at` gives it: its segment (:func:`lane_segments`)
    by selects, :func:`segment_value` on it, zero outside the first and last knot. (Inlined at
    numba's IR level: a call that takes an array, once per lane, costs two atomic reference
    counts, which also stop the vectoriser.)"""
    # (every row loaded, then selects: a load inside a branch would stop the vectoriser)
    c0, c1, cv0, cv1 = LP[LP_T0 * LANES + l], LP[LP_T1 * LANES + l], LP[LP_V0 * LANES + l], LP[LP_V1 * LANES + l]
    n0, n1, nv0, nv1 = LP[LP_NT0 * LANES + l], LP[LP_NT1 * LANES + l], LP[LP_NV0 * LANES + l], LP[LP_NV1 * LANES + l]
    first, last, knot = LP[LP_TFIRST * LANES + l], LP[LP_TLAST * LANES + l], LP[LP_KNOT * LANES + l]
    nxt = t >= knot
    t0 = n0 if nxt else c0
    t1 = n1 if nxt else c1
    v0 = nv0 if nxt else cv0
    v1 = nv1 if nxt else cv1
    v = segment_value(t, t0, t1, v0, v1)
    return v if ((t > first) & (t < last)) else 0.0


@njit(cache=True, inline="always", error_model="numpy")
def batch_derivatives(Y, LP, cf, fl, stiff, KS, st, nm):
    """dy/dt of every lane (Y: dim rows of LANES) into KS's block st: :func:`lane_derivatives`
    for each lane, with the lane's torque (LP_TORQUE, set by :func:`lane_torque` in a loop of
    its own: inside this one, its loads stopped the vectoriser) and wrist phase.

    Inlined at numba's IR level: there ``nm`` (modes) is a compile-time constant (a numba
    literal), which reaches the lane kernels' modal loops as a constant, so they unroll and
    LLVM vectorises the loop over the lanes. The arrays are flat, rows of LANES (a
    compile-time constant) values: with constant offsets LLVM proves the rows apart, and the
    loop reads three arrays (the state, the lanes' parameters LP, the coefficients cf) and
    writes one (KS), few enough overlap checks for its vectoriser.
    """
    dim = 2 * (2 + nm) + 1
    for l in range(LANES):
        q1 = LP[LP_TORQUE * LANES + l]
        lane_derivatives_unrolled(q1, LP[LP_LOCKED * LANES + l] != 0.0, Y, l, LANES, cf, nm, nm, nm, fl, stiff, KS,
                                  st * dim * LANES)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def lane_breaks(times, t_end, table, params, out):
    """The times a swing's steps land on, sorted and distinct, inf-padded: its torque's knots
    and the protocol's clock events after 0 and before t_end (as PreparedSwing.integrate
    builds a swing's breaks). Returns how many."""
    k = 0
    for b in times:
        if b > 0.0 and b < t_end:
            out[k] = b
            k += 1
    for e in range(table.shape[0]):
        if table[e, EV_WATCH] == WATCH_TIME and params[e] > 0.0 and params[e] < t_end:
            out[k] = params[e]
            k += 1
    out[:k].sort()
    n = 0
    for j in range(k):
        if n == 0 or out[j] != out[n - 1]:
            out[n] = out[j]
            n += 1
    for j in range(n, out.shape[0]):
        out[j] = np.inf
    return n


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True)
def _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
               ev_params, ev_weights, impact_row, theta_row, energy_check,
               out_ev_t, out_diverged, out_hv, out_theta_im, out_energy, out_steps, out_extremes, out_impact_y,
               nm):
    """Every swing k with the torque of knots (knot_t[k, :n_knots[k]], knot_v[k, :n_knots[k]]):
    RK4 at dt, the protocol's events.

    Swings run in ``lanes`` SIMD lanes; a lane whose swing has ended takes the next swing.
    Each step is taken for all lanes at once (vectorised) by the scalar loop's kernels on
    lanes (:func:`lane_derivatives`, :func:`lane_event_values`); a lane whose step crossed an
    event row, reached a break or blew up is handled alone by the scalar loop's own routine
    (:func:`handle_crossings`), so events are located exactly as :func:`run_protocol`
    locates them. Outputs per swing: event times (NaN: not found), whether it diverged, Hv,
    theta_im, the energy balance at the impact (or the end), :func:`run_protocol`'s four
    ``out_extremes`` (the largest tip deflection and slope up to the impact, the most negative
    tip deflection up to the release or impact and its time, at the same step ends) and the
    state at the impact ``out_impact_y`` (NaN without one).
    """
    n_sw = n_knots.shape[0]
    dim = y0.shape[0]
    n_ev = table.shape[0]
    empty = np.zeros(4)
    s = unpack_system(buffer, layout, floats, stiffened, empty, empty)
    n = s.first_moment.shape[0]
    L1, LR, psi, P = s.arm_length_m, s.head_distance_m, s.head_deflection, s.head_shortening
    tip, slope = s.tip_deflection, s.tip_slope
    PZ = np.zeros((nm, nm))   # the head's shortening, zeros in the linear model (lr - 0.0 is lr)
    PZ[:P.shape[0], :P.shape[1]] = P
    cf = s.coefficients.copy()   # (its own array, not a view of the buffer: the vectoriser's overlap checks)
    fl = model_floats(s)
    numba.literally(nm)      # one compiled loop per number of modes (see batch_derivatives)
    stiff = stiffened
    lanes = LANES
    Yf = np.empty(dim * lanes)      # flat, rows of LANES (what the lane kernels index), and 2-D views
    Y = Yf.reshape((dim, lanes))
    F0 = np.empty((dim, lanes))
    Y1f = np.empty(dim * lanes)
    Y1 = Y1f.reshape((dim, lanes))
    F1 = np.empty((dim, lanes))
    TMPf = np.empty(dim * lanes)
    TMP = TMPf.reshape((dim, lanes))
    KSf = np.empty(4 * dim * lanes)
    KS = KSf.reshape((4, dim, lanes))
    GP = np.empty((n_ev, lanes))
    GEf = np.empty(n_ev * lanes)
    GE = GEf.reshape((n_ev, lanes))
    t = np.zeros(lanes)
    tn = np.zeros(lanes)
    h = np.zeros(lanes)
    LPf = np.zeros(N_LANE_PARAMETERS * lanes)
    LP = LPf.reshape((N_LANE_PARAMETERS, lanes))   # the lanes' parameters, rows LP_*
    tt, locked = LP[LP_TIME], LP[LP_LOCKED]
    tstop = np.zeros(lanes)
    tbreak = np.zeros(lanes)
    handled = np.zeros(lanes)
    flag = np.zeros(lanes)
    watch = np.zeros((n_ev, lanes))     # 1.0: row e is not found yet and watched in the lane's phase
    direction = np.empty(n_ev)
    for e in range(n_ev):
        direction[e] = table[e, EV_DIRECTION]
    brk = np.empty((lanes, knot_t.shape[1] + n_ev))
    nbrk = np.zeros(lanes, dtype=np.int64)
    kb = np.zeros(lanes, dtype=np.int64)
    swing = np.full(lanes, -1, dtype=np.int64)
    steps = np.zeros(lanes, dtype=np.int64)
    ev_t = np.empty((lanes, n_ev))
    ev_y = np.empty((lanes, n_ev, dim))
    ev_found = np.zeros((lanes, n_ev), dtype=np.bool_)
    largest_tip = np.zeros(lanes)       # the validity read-outs, as run_protocol tracks them
    largest_slope = np.zeros(lanes)
    tracking = np.zeros(lanes)          # 1.0 until the lane's impact is found
    least_tip = np.zeros(lanes)         # the most negative tip deflection (run_protocol's), its time,
    least_tip_t = np.zeros(lanes)       # and the time after which it is not looked for (lag_window_end)
    lag_end = np.zeros(lanes)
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
    fs = np.empty(force_scratch_size(n))
    ke0, pg0, ps0 = energies(y0, s)
    e0 = ke0 + pg0 + ps0
    next_swing = 0
    active = 0

    for l in range(lanes):       # idle lanes hold the start state and no torque (finite arithmetic, no effect)
        swing[l] = -1
        LP[LP_TFIRST, l] = np.inf
        LP[LP_TLAST, l] = -np.inf
        LP[LP_KNOT, l] = np.inf
        LP[LP_T1, l] = 1.0
        LP[LP_NT1, l] = 1.0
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
            times_k, values_k = knot_t[k, :n_knots[k]], knot_v[k, :n_knots[k]]
            nbrk[l] = lane_breaks(times_k, t_end, table, ev_params, brk[l])
            kb[l] = 0
            while kb[l] < nbrk[l] and brk[l, kb[l]] <= 0.0 + 1e-12:
                kb[l] += 1
            tbreak[l] = brk[l, kb[l]] if kb[l] < nbrk[l] else np.inf
            t[l] = 0.0
            lane_segments(0.0, times_k, values_k, LPf, l)
            lk = start_events(y0, True, table, ev_params, ev_t[l], ev_y[l], ev_found[l])
            locked[l] = 1.0 if lk else 0.0
            phase = PHASE_LOCKED if lk else PHASE_FREE
            for e in range(n_ev):
                watch[e, l] = 1.0 if (not ev_found[l, e] and (table[e, EV_PHASES] & phase) != 0) else 0.0
            tstop[l] = t_end
            steps[l] = 0
            tip_now, slope_now = tip_and_slope(y0, 0, 1, tip, slope, n)
            largest_tip[l] = abs(tip_now)
            largest_slope[l] = abs(slope_now)
            tracking[l] = 1.0
            least_tip[l] = tip_now
            least_tip_t[l] = 0.0
            lag_end[l] = lag_window_end(table, ev_t[l], ev_found[l])
            sl = unpack_system(buffer, layout, floats, stiffened, times_k, values_k)
            derivatives_call(0.0, y0, lk, sl, f0v, fs)
            for i in range(dim):
                Y[i, l] = y0[i]
                F0[i, l] = f0v[i]
            event_values(0.0, y0, table, ev_params, ev_weights, L1, LR, psi, P, gpv)
            for e in range(n_ev):
                GP[e, l] = gpv[e]
        if active == 0:
            break
        # the step of each lane: dt, landing on its next break, not past its stop time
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
        # RK4, every lane at once (as _rk4_advance): stages k2, k3, k4 and the end's rate (KS[0..3])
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
            if st != 1:   # (stages 1 and 2 share their time)
                for l in range(lanes):
                    # (the flat array at constant offsets, not LP's row views: LLVM then proves
                    # the rows apart without runtime overlap checks)
                    LPf[LP_TORQUE * LANES + l] = lane_torque(LPf[LP_TIME * LANES + l], LPf, l)
            batch_derivatives(TMPf, LPf, cf, fl, stiff, KSf, st, nm)
        for i in range(dim):
            for l in range(lanes):
                F1[i, l] = KS[3, i, l]
        lane_event_values_unrolled(tn, Y1f, 0, LANES, LANES, table, ev_params, ev_weights, L1, LR, psi, PZ, nm, nm,
                                   GEf, LANES)
        # Flag the lanes whose step needs more than moving on (vectorised): a blown-up state,
        # a crossing of a watched row, the stop time, a break next.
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
            times_k, values_k = knot_t[k, :n_knots[k]], knot_v[k, :n_knots[k]]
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
                            and crossed(table[e, EV_DIRECTION], GP[e, l], GE[e, l])):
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
                    sl = unpack_system(buffer, layout, floats, stiffened, times_k, values_k)
                    s_end, released, t_stop_new, done = handle_crossings(
                        phase, t[l], h[l], y1v, INTEGRATOR_RK4, dense, gpv, gev, sl, table, ev_params, ev_weights,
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
                        derivatives_call(tl, ye, locked[l] != 0.0, sl, f0v, fs)   # (free now; a bool, not a literal)
                        for i in range(dim):
                            F0[i, l] = f0v[i]
                    else:
                        for i in range(dim):
                            F0[i, l] = f1v[i]
                    lag_end[l] = lag_window_end(table, ev_t[l], ev_found[l])
                    phase = PHASE_LOCKED if locked[l] != 0.0 else PHASE_FREE
                    for e in range(n_ev):
                        watch[e, l] = 1.0 if (not ev_found[l, e] and (table[e, EV_PHASES] & phase) != 0) else 0.0
                    if impact_row >= 0 and ev_found[l, impact_row]:
                        tracking[l] = 0.0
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
                while kb[l] < nbrk[l] and brk[l, kb[l]] <= t[l] + 1e-12:
                    kb[l] += 1
                tbreak[l] = brk[l, kb[l]] if kb[l] < nbrk[l] else np.inf
                lane_segments(t[l], times_k, values_k, LPf, l)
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
                lt, ls_ = largest_tip[l], largest_slope[l]
                lq, lqt = least_tip[l], least_tip_t[l]
                if not diverged:   # the last step's end counts, as in run_protocol (a blown-up one does not)
                    tip_now, slope_now = tip_and_slope(Yf, l, LANES, tip, slope, n)
                    lt = larger_extreme(lt, tracking[l], tip_now)
                    ls_ = larger_extreme(ls_, tracking[l], slope_now)
                    lq, lqt = deeper_lag(lq, lqt, t[l], lag_end[l], tip_now)
                if found_impact:   # (a swing that blew up after its impact keeps it, as the scalar path)
                    for i in range(dim):
                        yv[i] = ev_y[l, impact_row, i]
                    tip_now, slope_now = tip_and_slope(yv, 0, 1, tip, slope, n)
                    lt = larger_extreme(lt, 1.0, tip_now)
                    ls_ = larger_extreme(ls_, 1.0, slope_now)
                    _, _, vx, vy = head_kinematics(yv, s)
                    out_hv[k] = math.hypot(vx, vy)
                    for i in range(dim):
                        out_impact_y[k, i] = yv[i]
                else:
                    for i in range(dim):
                        yv[i] = Y[i, l]
                        out_impact_y[k, i] = np.nan
                out_extremes[k, 0] = lt
                out_extremes[k, 1] = ls_
                out_extremes[k, 2] = lq
                out_extremes[k, 3] = lqt
                if theta_row >= 0 and ev_found[l, theta_row]:
                    out_theta_im[k] = ev_y[l, theta_row, 0]
                if energy_check and (found_impact or not diverged):
                    ke, pg, ps = energies(yv, s)
                    out_energy[k] = energy_drift(e0, ke, pg, ps, yv[dim - 1])
                swing[l] = -1
                LP[LP_TFIRST, l] = np.inf     # an idle lane: no torque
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
        # the validity read-outs at the step ends before the impact, every lane at once
        for l in range(lanes):
            tip_now, slope_now = tip_and_slope(Yf, l, LANES, tip, slope, nm)
            largest_tip[l] = larger_extreme(largest_tip[l], tracking[l], tip_now)
            largest_slope[l] = larger_extreme(largest_slope[l], tracking[l], slope_now)
            least_tip[l], least_tip_t[l] = deeper_lag(least_tip[l], least_tip_t[l], t[l], lag_end[l], tip_now)


# The lane kernels as the batched loop inlines them: the same functions, inlined at numba's
# IR level (where the mode count, a literal, reaches their loops as a constant, so that they
# unroll and the loop over the lanes vectorises), each calling the others' such twins.
# (LLVM's inlining, which the scalar loop takes, does not carry a literal into the callee.)
UNROLLED = ("lane_forces", "lane_derivatives", "lane_event_values")


def _unrolled_twins(names):
    import types

    space = dict(globals())
    for name in names:
        f = uncompiled(globals()[name])
        twin = types.FunctionType(f.__code__, space, f"{name}_unrolled", f.__defaults__, f.__closure__)
        space[name] = njit(inline="always", error_model="numpy")(twin)
    return {f"{name}_unrolled": space[name] for name in names}


globals().update(_unrolled_twins(UNROLLED))


# --- generated: one entry point per number of modes (python src/flexswing/core/kernel_entries.py) ---
# One entry point per number of modes: each passes its count on as a compile-time constant,
# and only the one a club needs is compiled. Generated by flexswing.core.kernel_entries: do not edit.
@njit(cache=True, nogil=True, error_model="numpy")
def _batch_1(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
             ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
             out_theta_im, out_energy, out_steps, out_extremes, out_impact_y):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
                      ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, out_extremes, out_impact_y, 1)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_2(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
             ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
             out_theta_im, out_energy, out_steps, out_extremes, out_impact_y):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
                      ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, out_extremes, out_impact_y, 2)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_3(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
             ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
             out_theta_im, out_energy, out_steps, out_extremes, out_impact_y):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
                      ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, out_extremes, out_impact_y, 3)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_4(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
             ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
             out_theta_im, out_energy, out_steps, out_extremes, out_impact_y):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
                      ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, out_extremes, out_impact_y, 4)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_5(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
             ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
             out_theta_im, out_energy, out_steps, out_extremes, out_impact_y):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
                      ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, out_extremes, out_impact_y, 5)


@njit(cache=True, nogil=True, error_model="numpy")
def _batch_6(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
             ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
             out_theta_im, out_energy, out_steps, out_extremes, out_impact_y):
    return _run_batch(dt, t_end, post_impact, y0, buffer, layout, floats, stiffened, knot_t, knot_v, n_knots, table,
                      ev_params, ev_weights, impact_row, theta_row, energy_check, out_ev_t, out_diverged, out_hv,
                      out_theta_im, out_energy, out_steps, out_extremes, out_impact_y, 6)


BATCH_LOOPS = {1: _batch_1, 2: _batch_2, 3: _batch_3, 4: _batch_4, 5: _batch_5, 6: _batch_6}
# --- end of generated entry points ---
