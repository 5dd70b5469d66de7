"""Many swings of one club at once: batched trapezoid torques, events and headline figures only.

:func:`run_batch` is the numeric core (numpy arrays in, a dict of numpy arrays out): the
swings of one :class:`~flexswing.simulator.swing.PreparedSwing` with different trapezoids, side by
side in the compiled batched loop (``kernels.BATCH_LOOPS``) when the club and
integrator allow, one by one through the scalar loop otherwise. :func:`simulate_many` is
the same as a pandas DataFrame. Each row equals :func:`flexswing.simulate` of that swing
(same events, to 1e-12; tests/test_batch.py).
"""

from __future__ import annotations

import math

import numpy as np

from flexswing.core import kernels as K
from . import compiled
from flexswing.core.kernels import BATCH_LOOPS, LANES
from .integrators import RK4
from .protocol import IMPACT, RELEASE, THETA_IM
from .result import SwingStatus
from flexswing.core.specs import Club, ReleaseRule, Robot, SimulationOptions, SpecError
from .status import classify
from .swing import PreparedSwing
from flexswing.core.torque import TrapezoidTorque

# The columns of a batch, in order (units in their names); ``status`` holds SwingStatus values.
BATCH_COLUMNS = ("tmax_nm", "tu_s", "te_s", "head_speed_mps", "theta_im_rad", "release_time_s", "impact_time_s",
                 "theta_im_time_s", "status", "energy_error")
STATUS_CODES = tuple(s.value for s in SwingStatus)   # the batched kernel's status codes index this


def trapezoid_arrays(tmax_nm, tu_s, te_s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three torque parameters broadcast to one length, each checked as TrapezoidTorque checks it."""
    try:
        tmax, tu, te = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (tmax_nm, tu_s, te_s)))
    except (TypeError, ValueError) as err:
        raise SpecError("tmax_nm, tu_s, te_s", "arrays", f"numbers or arrays of one length ({err})") from None
    if tmax.ndim != 1:
        raise SpecError("tmax_nm", f"an array of shape {tmax.shape}", "one-dimensional arrays")
    bad_t = ~((tmax >= 0.0) & (tmax <= 5000.0))
    bad_e = ~((te >= 0.0) & (te <= 5.0))
    bad_u = ~((tu >= te) & (tu <= 5.0) & ((tu > 0.0) | (te > 0.0) | (tu > te)))
    for name, bad, allowed, values in (("tmax_nm", bad_t, "0 to 5000 N m", tmax), ("te_s", bad_e, "0 to 5 s", te),
                                       ("tu_s", bad_u, "te_s to 5 s (and above 0)", tu)):
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise SpecError(name, float(values[k]), f"{allowed} (swing {k} of {len(tmax)})")
    return (np.ascontiguousarray(tmax), np.ascontiguousarray(tu), np.ascontiguousarray(te))


def _run_scalar(prepared: PreparedSwing, tmax: np.ndarray, tu: np.ndarray, te: np.ndarray) -> dict[str, np.ndarray]:
    """The reference path: each swing through PreparedSwing.simulate(keep='events')."""
    n = len(tmax)
    out = {name: np.full(n, math.nan) for name in BATCH_COLUMNS if name != "status"}
    out["steps"], out["diverged"] = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_)
    status = np.empty(n, dtype=object)
    for k in range(n):
        r = prepared.simulate(TrapezoidTorque(float(tmax[k]), float(tu[k]), float(te[k])), keep="events")
        out["head_speed_mps"][k] = r.head_speed_mps
        out["theta_im_rad"][k] = r.theta_im_rad
        out["release_time_s"][k] = r.release_time_s
        out["impact_time_s"][k] = r.impact_time_s
        out["theta_im_time_s"][k] = r.theta_im_time_s
        out["energy_error"][k] = r.energy_error
        out["steps"][k] = r.steps
        out["diverged"][k] = r.status is SwingStatus.DIVERGED
        status[k] = r.status.value
    out["tmax_nm"], out["tu_s"], out["te_s"] = tmax.copy(), tu.copy(), te.copy()
    out["status"] = status
    return out




def batchable(prepared: PreparedSwing) -> bool:
    """Whether the compiled batched loop runs this club's swings: RK4 and no clock events."""
    return (isinstance(prepared.integrator, RK4) and prepared.options.n_modes in BATCH_LOOPS
            and not np.any(prepared.protocol.table[:, K.EV_WATCH] == K.WATCH_TIME))


def _row(prepared: PreparedSwing, name: str) -> int:
    names = prepared.protocol.names
    return names.index(name) if name in names else -1


def _run_block(prepared, tmax, tu, te, out):
    """One thread's share: the batched kernel over a contiguous block of swings."""
    p, opt = prepared._packed, prepared.options
    BATCH_LOOPS[opt.n_modes](
        float(prepared.integrator.dt_s), float(opt.end_time_s), float(opt.post_impact_s),
        np.ascontiguousarray(prepared._y0, dtype=float), p.buffer, p.layout, p.floats, p.stiffened, tmax, tu, te,
        prepared.protocol.table, prepared.protocol.params, prepared.protocol.weights, _row(prepared, IMPACT),
        _row(prepared, THETA_IM), not opt.damping_ratio, bool(prepared.system.damping.shape[0]), *out)


def _run_batched(prepared: PreparedSwing, tmax, tu, te, *, threads: int | None = None):
    import os
    from concurrent.futures import ThreadPoolExecutor

    n = len(tmax)
    n_ev = prepared.protocol.table.shape[0]
    ev_t = np.full((n, n_ev), math.nan)
    diverged = np.zeros(n, dtype=np.bool_)
    hv, theta, energy = np.full(n, math.nan), np.full(n, math.nan), np.full(n, math.nan)
    steps = np.zeros(n, dtype=np.int64)
    threads = threads or os.cpu_count() or 1
    threads = max(1, min(threads, n // (4 * LANES)))   # a thread is worth it from 4 lanes' worth of swings
    cuts = np.linspace(0, n, threads + 1).astype(int)
    blocks = [slice(a, b) for a, b in zip(cuts[:-1], cuts[1:]) if b > a]
    args = [(tmax[b], tu[b], te[b], (ev_t[b], diverged[b], hv[b], theta[b], energy[b], steps[b]))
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
    return {"tmax_nm": tmax.copy(), "tu_s": tu.copy(), "te_s": te.copy(), "head_speed_mps": hv,
            "theta_im_rad": theta, "release_time_s": release_t, "impact_time_s": impact_t.copy(),
            "theta_im_time_s": theta_t.copy(), "status": status, "energy_error": drift, "steps": steps,
            "diverged": diverged}


def run_batch(prepared: PreparedSwing, tmax_nm, tu_s, te_s=0.050, *, engine: str = "auto",
              threads: int | None = None) -> dict[str, np.ndarray]:
    """Every swing of ``prepared`` with the trapezoids (tmax_nm[k], tu_s[k], te_s[k]), as BATCH_COLUMNS arrays.

    ``engine``: "batched" (the compiled batched loop: RK4 and a release by a zero crossing
    or never), "scalar" (one swing at a time through the scalar loop: the reference) or
    "auto" (batched where it applies). ``threads``: the batched loop's threads (default:
    one per core).
    """
    tmax, tu, te = trapezoid_arrays(tmax_nm, tu_s, te_s)
    if engine not in ("auto", "batched", "scalar"):
        raise SpecError("engine", engine, "'auto', 'batched' or 'scalar'")
    if engine == "batched" and not batchable(prepared):
        raise SpecError("engine", engine, "'scalar' or 'auto' for this swing (the batched loop takes RK4 swings "
                        "released by a zero crossing or never)")
    compiled.kernels()    # many swings: wait for a first compile under way rather than run them interpreted
    if engine == "scalar" or not batchable(prepared) or len(tmax) == 0:
        return _run_scalar(prepared, tmax, tu, te)
    return _run_batched(prepared, tmax, tu, te, threads=threads)


def simulate_many(club: Club | None = None, tmax_nm=100.0, tu_s=0.116, te_s=0.050, robot: Robot | None = None,
                  release: ReleaseRule | None = None, options: SimulationOptions | None = None, *,
                  engine: str = "auto", keep: str = "events"):
    """Many swings of one club with trapezoid torques, as a pandas DataFrame (one row per swing).

    ``tmax_nm``, ``tu_s`` and ``te_s`` are numbers or arrays broadcast to one length. The
    columns are BATCH_COLUMNS: the torque, ``head_speed_mps``, ``theta_im_rad``,
    ``release_time_s``, ``impact_time_s``, ``theta_im_time_s`` (NaN where not reached),
    ``status`` (as :class:`~flexswing.simulator.result.SwingStatus` values) and ``energy_error``.
    ``keep="steps"`` adds a column ``result``: each swing's full
    :class:`~flexswing.simulator.result.SwingResult` with its histories (computed one swing at a time).

    >>> import flexswing
    >>> df = flexswing.simulate_many(tmax_nm=[100.0, 120.0], tu_s=0.116)
    >>> list(df["status"])
    ['impact', 'impact']
    """
    import pandas as pd  # a thin layer: pandas only here

    if keep not in ("events", "steps"):
        raise SpecError("keep", keep, "'events' (the events and headline figures) or 'steps' (also every history)")
    prepared = PreparedSwing(club, robot, release, options)
    columns = run_batch(prepared, tmax_nm, tu_s, te_s, engine=engine)
    frame = pd.DataFrame({name: columns[name] for name in BATCH_COLUMNS})
    if keep == "steps":
        frame["result"] = [prepared.simulate(TrapezoidTorque(float(a), float(b), float(c)), keep="steps")
                           for a, b, c in zip(columns["tmax_nm"], columns["tu_s"], columns["te_s"])]
    return frame


__all__ = ["BATCH_COLUMNS", "run_batch", "simulate_many", "trapezoid_arrays"]
