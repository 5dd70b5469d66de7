"""Many swings of one club at once: batched torques, events and headline figures only.

:func:`run_batch` (trapezoids as arrays) and :func:`run_torques` (any ``TorqueProfile`` or
``TrapezoidTorque``) are the numeric core (numpy arrays in, a dict of numpy arrays out):
the swings of one :class:`~flexswing.swing.PreparedSwing`, side by side in the compiled
batched loop (``kernels.BATCH_LOOPS``: the scalar loop's own kernels on SIMD lanes, any
piecewise-linear torque as knots per lane, every release rule of the protocol) when the
integrator is RK4, one by one through the scalar loop otherwise. :func:`simulate_many` is
the same as a pandas DataFrame, with each swing's validity warnings. Each row equals
:func:`flexswing.simulate` of that swing (same events, to 1e-12; tests/test_batch.py).
"""

from __future__ import annotations

import math

import numpy as np

from . import compiled
from flexswing.core.kernels import BATCH_LOOPS, LANES, N_EXTREMES
from .integrators import RK4
from .protocol import IMPACT, RELEASE, THETA_IM
from .histories import tip_readouts
from .result import DELIVERY_COLUMNS, SwingStatus, delivery_of
from flexswing.common.errors import is_sequence
from flexswing.core.impact import ball_speed_mps
from flexswing.core.specs import Club, ReleaseRule, Robot, SimulationOptions, SpecError
from .status import classify
from .swing import PreparedSwing
from flexswing.core.torque import (DEFAULT_TE_S, DEFAULT_TMAX_NM, DEFAULT_TU_S, TorqueProfile, TrapezoidTorque,
                                   trapezoid_arrays, trapezoid_knots)
from flexswing.core.validity import validity_warnings

# The columns of a batch, in order (units in their names); ``status`` holds SwingStatus values,
# ``warnings`` each swing's validity warnings (a tuple of strings, as ``simulate --json`` gives them);
# then the delivery at impact under simulate --json's keys and units (result.DELIVERY_COLUMNS: mm, deg, m/s, s).
RESULT_COLUMNS = ("head_speed_mps", "theta_im_rad", "release_time_s", "impact_time_s", "theta_im_time_s", "status",
                  "energy_error", "max_tip_deflection_m", "max_tip_slope_rad") + DELIVERY_COLUMNS
# ``ball_speed_mps``, last: the ball's speed from the head's at impact (flexswing.core.impact; NaN without impact).
BATCH_COLUMNS = ("tmax_nm", "tu_s", "te_s") + RESULT_COLUMNS + ("warnings", "ball_speed_mps")
TORQUE_COLUMNS = ("torque",) + RESULT_COLUMNS + ("warnings", "ball_speed_mps")   # simulate_many(torques=[...])
STATUS_CODES = tuple(s.value for s in SwingStatus)   # the batched kernel's status codes index this


def _run_scalar(prepared: PreparedSwing, torques) -> dict[str, np.ndarray]:
    """The reference path: each swing through PreparedSwing.simulate(keep='events')."""
    n = len(torques)
    out = {name: np.full(n, math.nan) for name in RESULT_COLUMNS if name != "status"}
    out["steps"], out["diverged"] = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_)
    status = np.empty(n, dtype=object)
    for k, torque in enumerate(torques):
        r = prepared.simulate(torque, keep="events")
        delivery = r.delivery.summary()
        for name in RESULT_COLUMNS:
            if name in delivery:
                out[name][k] = math.nan if delivery[name] is None else delivery[name]
            elif name != "status":
                out[name][k] = getattr(r, name)
        out["steps"][k] = r.steps
        out["diverged"][k] = r.status is SwingStatus.DIVERGED
        status[k] = r.status.value
    out["status"] = status
    return out


def _trapezoids(tmax, tu, te) -> list[TrapezoidTorque]:
    return [TrapezoidTorque(float(a), float(b), float(c)) for a, b, c in zip(tmax, tu, te)]


def profile_knots(torques) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The knots of torques (TorqueProfile or TrapezoidTorque) as the batched loop takes them:
    (times, values) padded to the most knots (rows of one swing each) and each one's count."""
    profiles = []
    for k, torque in enumerate(torques):
        if not isinstance(torque, (TrapezoidTorque, TorqueProfile)):
            raise SpecError(f"torques[{k}]", torque, "a TorqueProfile or a TrapezoidTorque")
        profiles.append(torque.profile())
    counts = np.array([len(p.times_s) for p in profiles], dtype=np.int64)
    width = int(counts.max()) if len(profiles) else 2
    times, values = np.zeros((len(profiles), width)), np.zeros((len(profiles), width))
    for k, p in enumerate(profiles):
        times[k, :counts[k]], values[k, :counts[k]] = p.times_s, p.values_nm
    return times, values, counts


def trapezoid_knot_arrays(tmax, tu, te) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`profile_knots` of the trapezoids (tmax[k], tu[k], te[k]), built elementwise
    (``torque.trapezoid_knots``, the knots TrapezoidTorque.profile() has)."""
    t, v = trapezoid_knots(tmax, tu, te)
    times = np.ascontiguousarray(np.stack(np.broadcast_arrays(*t), axis=1), dtype=float)
    values = np.ascontiguousarray(np.stack(np.broadcast_arrays(*v), axis=1), dtype=float)
    return times, values, np.full(len(tmax), 4, dtype=np.int64)


def batchable(prepared: PreparedSwing) -> bool:
    """Whether the compiled batched loop runs this club's swings: RK4 and 1 to 6 modes."""
    return isinstance(prepared.integrator, RK4) and prepared.options.n_modes in BATCH_LOOPS


def _row(prepared: PreparedSwing, name: str) -> int:
    names = prepared.protocol.names
    return names.index(name) if name in names else -1


def _run_block(prepared, knot_t, knot_v, n_knots, out):
    """One thread's share: the batched kernel over a contiguous block of swings."""
    p, opt = prepared._packed, prepared.options
    BATCH_LOOPS[opt.n_modes](
        float(prepared.integrator.dt_s), float(opt.end_time_s), float(opt.post_impact_s),
        np.ascontiguousarray(prepared._y0, dtype=float), p.buffer, p.layout, p.floats, p.stiffened, knot_t, knot_v,
        n_knots, prepared.protocol.table, prepared.protocol.params, prepared.protocol.weights, _row(prepared, IMPACT),
        _row(prepared, THETA_IM), not opt.damping_ratio, *out)


def _run_batched(prepared: PreparedSwing, knot_t, knot_v, n_knots, *, threads: int | None = None):
    import os
    from concurrent.futures import ThreadPoolExecutor

    n = len(n_knots)
    n_ev = prepared.protocol.table.shape[0]
    ev_t = np.full((n, n_ev), math.nan)
    diverged = np.zeros(n, dtype=np.bool_)
    hv, theta, energy = np.full(n, math.nan), np.full(n, math.nan), np.full(n, math.nan)
    steps = np.zeros(n, dtype=np.int64)
    extremes = np.zeros((n, N_EXTREMES))
    impact_y = np.empty((n, prepared._y0.shape[0]))
    threads = threads or os.cpu_count() or 1
    threads = max(1, min(threads, n // (4 * LANES)))   # a thread is worth it from 4 lanes' worth of swings
    cuts = np.linspace(0, n, threads + 1).astype(int)
    blocks = [slice(a, b) for a, b in zip(cuts[:-1], cuts[1:]) if b > a]
    args = [(knot_t[b], knot_v[b], n_knots[b], (ev_t[b], diverged[b], hv[b], theta[b], energy[b], steps[b],
                                                 extremes[b], impact_y[b]))
            for b in blocks]
    if len(blocks) == 1:
        _run_block(prepared, *args[0])
    else:
        with ThreadPoolExecutor(len(blocks)) as pool:   # the kernel releases the GIL
            for f in [pool.submit(_run_block, prepared, *a) for a in args]:
                f.result()
    rel, th, imp = (_row(prepared, name) for name in (RELEASE, THETA_IM, IMPACT))
    nan = np.full(n, math.nan)
    release_t = ev_t[:, rel].copy() if rel >= 0 else nan.copy()
    theta_t = ev_t[:, th] if th >= 0 else nan
    impact_t = ev_t[:, imp] if imp >= 0 else nan
    verdict = classify(diverged=diverged, release_time_s=release_t, impact_time_s=impact_t, energy_error=energy,
                       releases=prepared.protocol.releases, end_time_s=prepared.options.end_time_s)
    status, release_t, drift = verdict.values(), verdict.kept_release_time_s, verdict.energy_error
    delivery = delivery_of(tip_readouts(impact_y, prepared.system), extremes[:, 2], extremes[:, 3], release_t,
                           impact_t)
    return {"head_speed_mps": hv, "theta_im_rad": theta, "release_time_s": release_t,
            "impact_time_s": impact_t.copy(), "theta_im_time_s": theta_t.copy(), "status": status,
            "energy_error": drift, "max_tip_deflection_m": extremes[:, 0].copy(),
            "max_tip_slope_rad": extremes[:, 1].copy(), **delivery.columns(), "steps": steps, "diverged": diverged}


def _engine(prepared: PreparedSwing, engine: str, n: int) -> str:
    """'batched' or 'scalar': the engine a run takes, or SpecError for one that cannot run it."""
    if engine not in ("auto", "batched", "scalar"):
        raise SpecError("engine", engine, "'auto', 'batched' or 'scalar'")
    if engine == "batched" and not batchable(prepared):
        raise SpecError("engine", engine, "'scalar' or 'auto' for this swing (the batched loop takes RK4 swings "
                        "of 1 to 6 modes)")
    compiled.kernels()    # many swings: wait for a first compile under way rather than run them interpreted
    return "scalar" if engine == "scalar" or not batchable(prepared) or n == 0 else "batched"


def run_batch(prepared: PreparedSwing, tmax_nm, tu_s, te_s=DEFAULT_TE_S, *, engine: str = "auto",
              threads: int | None = None) -> dict[str, np.ndarray]:
    """Every swing of ``prepared`` with the trapezoids (tmax_nm[k], tu_s[k], te_s[k]), as arrays by
    BATCH_COLUMNS name (less ``warnings``: see :func:`simulate_many`).

    ``engine``: "batched" (the compiled batched loop: RK4), "scalar" (one swing at a time
    through the scalar loop: the reference) or "auto" (batched where it applies).
    ``threads``: the batched loop's threads (default: one per core).
    """
    tmax, tu, te = trapezoid_arrays(tmax_nm, tu_s, te_s)
    if _engine(prepared, engine, len(tmax)) == "scalar":
        out = _run_scalar(prepared, _trapezoids(tmax, tu, te))
    else:
        out = _run_batched(prepared, *trapezoid_knot_arrays(tmax, tu, te), threads=threads)
    out["tmax_nm"], out["tu_s"], out["te_s"] = tmax.copy(), tu.copy(), te.copy()
    return out


def run_torques(prepared: PreparedSwing, torques, *, engine: str = "auto",
                threads: int | None = None) -> dict[str, np.ndarray]:
    """Every swing of ``prepared`` with the torques (each a TorqueProfile or TrapezoidTorque), as
    arrays by RESULT_COLUMNS name; as :func:`run_batch` for ``engine`` and ``threads``."""
    torques = list(torques)
    knots = profile_knots(torques)   # (checks each torque)
    if _engine(prepared, engine, len(torques)) == "scalar":
        return _run_scalar(prepared, torques)
    return _run_batched(prepared, *knots, threads=threads)


def warnings_of(prepared: PreparedSwing, columns: dict[str, np.ndarray]) -> list[tuple[str, ...]]:
    """Each swing's validity warnings, as ``simulate`` gives them (validity.validity_warnings)."""
    model, length = prepared.options.shaft_model, prepared.club.shaft_length_m
    return [validity_warnings(model, float(a), float(b), length)
            for a, b in zip(columns["max_tip_deflection_m"], columns["max_tip_slope_rad"])]


def simulate_many(club: Club | None = None, tmax_nm=DEFAULT_TMAX_NM, tu_s=DEFAULT_TU_S, te_s=DEFAULT_TE_S,
                  robot: Robot | None = None,
                  release: ReleaseRule | None = None, options: SimulationOptions | None = None, *,
                  torques=None, engine: str = "auto", keep: str = "events"):
    """Many swings of one club, as a pandas DataFrame (one row per swing).

    Either trapezoids: ``tmax_nm``, ``tu_s`` and ``te_s``, numbers or arrays broadcast to one
    length (columns BATCH_COLUMNS); or ``torques``, a sequence of TorqueProfile (any
    piecewise-linear torque) or TrapezoidTorque, one row each (columns TORQUE_COLUMNS, the
    first the torque itself). Then ``head_speed_mps``, ``theta_im_rad``,
    ``release_time_s``, ``impact_time_s``, ``theta_im_time_s`` (NaN where not reached),
    ``status`` (as :class:`~flexswing.result.SwingStatus` values), ``energy_error``,
    ``max_tip_deflection_m``, ``max_tip_slope_rad`` (up to impact) and ``warnings`` (the
    validity warnings ``simulate`` gives); before ``warnings``, the delivery at impact under
    ``simulate --json``'s keys and units (``lead_deflection_mm``, ``shaft_loft_change_deg``,
    ``kick_speed_mps``, ``max_lag_mm``, ``max_lag_time_s``, ``release_to_impact_s``: each
    swing's ``result.delivery.summary()``, NaN where it has None; to 1e-12, the loops summing the
    tip's modal terms in their own order); then ``ball_speed_mps`` (the ball's speed from a
    collinear impact at Hv, e = ``options.cor``: :func:`flexswing.core.impact.ball_speed_mps`;
    NaN without impact). ``keep="steps"`` adds a column ``result``: each
    swing's full :class:`~flexswing.result.SwingResult` with its histories (computed one
    swing at a time).

    >>> import flexswing
    >>> df = flexswing.simulate_many(tmax_nm=[100.0, 120.0], tu_s=0.116)
    >>> list(df["status"])
    ['impact', 'impact']
    >>> two = flexswing.TorqueProfile.two_step(80.0, 140.0, 0.06, 0.12)
    >>> list(flexswing.simulate_many(torques=[two])["status"])
    ['impact']
    """
    import pandas as pd  # a thin layer: pandas only here

    if keep not in ("events", "steps"):
        raise SpecError("keep", keep, "'events' (the events and headline figures) or 'steps' (also every history)")
    prepared = PreparedSwing(club, robot, release, options)
    if torques is None:
        columns = run_batch(prepared, tmax_nm, tu_s, te_s, engine=engine)
        names = BATCH_COLUMNS
        torques = _trapezoids(columns["tmax_nm"], columns["tu_s"], columns["te_s"]) if keep == "steps" else ()
    else:
        if not is_sequence(torques):
            raise SpecError("torques", torques, "a sequence of TorqueProfile or TrapezoidTorque")
        torques = list(torques)
        columns = run_torques(prepared, torques, engine=engine)
        columns["torque"] = np.empty(len(torques), dtype=object)
        columns["torque"][:] = torques
        names = TORQUE_COLUMNS
    columns["warnings"] = warnings_of(prepared, columns)
    columns["ball_speed_mps"] = ball_speed_mps(columns["head_speed_mps"], prepared.club.head_mass_kg,
                                               prepared.options.cor)
    frame = pd.DataFrame({name: columns[name] for name in names})
    if keep == "steps":
        frame["result"] = [prepared.simulate(torque, keep="steps") for torque in torques]
    return frame


__all__ = ["BATCH_COLUMNS", "TORQUE_COLUMNS", "RESULT_COLUMNS", "run_batch", "run_torques", "simulate_many",
           "trapezoid_arrays", "profile_knots"]
