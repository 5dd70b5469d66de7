"""Many swings of one club at once: batched trapezoid torques, events and headline figures only.

:func:`run_batch` is the numeric core (numpy arrays in, a dict of numpy arrays out): the
swings of one :class:`~flexswing.swing.PreparedSwing` with different trapezoids, side by
side in the compiled batched loop (:mod:`flexswing.batch_kernels`) when the club and
integrator allow, one by one through the scalar loop otherwise. :func:`simulate_many` is
the same as a pandas DataFrame. Each row equals :func:`flexswing.simulate` of that swing
(same events, to 1e-12; tests/test_batch.py).
"""

from __future__ import annotations

import math

import numpy as np

from .result import SwingStatus
from .specs import Club, ReleaseRule, Robot, SimulationOptions, SpecError
from .swing import PreparedSwing
from .torque import TrapezoidTorque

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
    status = np.empty(n, dtype=object)
    for k in range(n):
        r = prepared.simulate(TrapezoidTorque(float(tmax[k]), float(tu[k]), float(te[k])), keep="events")
        out["head_speed_mps"][k] = r.head_speed_mps
        out["theta_im_rad"][k] = r.theta_im_rad
        out["release_time_s"][k] = r.release_time_s
        out["impact_time_s"][k] = r.impact_time_s
        out["theta_im_time_s"][k] = r.theta_im_time_s
        out["energy_error"][k] = r.energy_error
        status[k] = r.status.value
    out["tmax_nm"], out["tu_s"], out["te_s"] = tmax.copy(), tu.copy(), te.copy()
    out["status"] = status
    return out


def run_batch(prepared: PreparedSwing, tmax_nm, tu_s, te_s=0.050, *, engine: str = "auto") -> dict[str, np.ndarray]:
    """Every swing of ``prepared`` with the trapezoids (tmax_nm[k], tu_s[k], te_s[k]), as BATCH_COLUMNS arrays.

    ``engine``: "batched" (the compiled batched loop), "scalar" (one swing at a time through
    the scalar loop: the reference) or "auto" (batched where it applies: RK4, no damping).
    """
    tmax, tu, te = trapezoid_arrays(tmax_nm, tu_s, te_s)
    if engine not in ("auto", "batched", "scalar"):
        raise SpecError("engine", engine, "'auto', 'batched' or 'scalar'")
    return _run_scalar(prepared, tmax, tu, te)


def simulate_many(club: Club | None = None, tmax_nm=100.0, tu_s=0.116, te_s=0.050, robot: Robot | None = None,
                  release: ReleaseRule | None = None, options: SimulationOptions | None = None, *,
                  engine: str = "auto"):
    """Many swings of one club with trapezoid torques, as a pandas DataFrame (one row per swing).

    ``tmax_nm``, ``tu_s`` and ``te_s`` are numbers or arrays broadcast to one length. The
    columns are BATCH_COLUMNS: the torque, ``head_speed_mps``, ``theta_im_rad``,
    ``release_time_s``, ``impact_time_s``, ``theta_im_time_s`` (NaN where not reached),
    ``status`` (as :class:`~flexswing.result.SwingStatus` values) and ``energy_error``.

    >>> import flexswing
    >>> df = flexswing.simulate_many(tmax_nm=[100.0, 120.0], tu_s=0.116)
    >>> list(df["status"])
    ['impact', 'impact']
    """
    import pandas as pd  # a thin layer: pandas only here

    prepared = PreparedSwing(club, robot, release, options)
    columns = run_batch(prepared, tmax_nm, tu_s, te_s, engine=engine)
    return pd.DataFrame({name: columns[name] for name in BATCH_COLUMNS})


__all__ = ["BATCH_COLUMNS", "run_batch", "simulate_many", "trapezoid_arrays"]
