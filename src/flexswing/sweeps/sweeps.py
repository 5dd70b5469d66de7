"""flexswing.sweep(): many swings of a club, or many clubs planned at many speeds, in resumable chunks (the package docstring says how)."""

from __future__ import annotations

import os
from typing import Any, Mapping


from flexswing.core.specs import Club, ReleaseRule, Robot, SimulationOptions, SpecError
from flexswing.sweeps.work import prepare_sweep
from flexswing.sweeps.executors import run_sweep


def sweep(grid: Mapping[str, Any] | None = None, *, lhs: int | None = None, ranges: Mapping[str, Any] | None = None,
          seed: int = 0, points=None, catalog=None, head_speeds_mps=None, club: Club | None = None,
          robot: Robot | None = None, release: ReleaseRule | None = None, options: SimulationOptions | None = None,
          tmax_nm: float | None = None, tu_s: float | None = None, te_s: float | None = None,
          method: str | None = None, bounds=None, out: str | os.PathLike | None = None,
          chunk_size: int | None = None, force: bool = False, dask_local: int | None = None, scheduler=None,
          progress="auto", family=None):
    """Many swings of a club, or a catalog of clubs planned at many speeds, as a pandas DataFrame.

    One kind of work:

    ``grid``
        name -> values (``"20:200:10"``, ``"0.1,0.12"``, a number or numbers) for tmax
        (N m), tu and te (s); every combination is swung (tmax-major, te fastest). One row
        per swing: ``tmax_nm, tu_s, te_s, head_speed_mps, theta_im_rad, release_time_s,
        impact_time_s, status, theta_im_time_s, energy_error, max_tip_deflection_m,
        max_tip_slope_rad, warnings, swing`` (its index), ``ball_speed_mps`` (the ball's
        speed from Hv at ``options.cor``, appended when the rows are read: docs/sweeps.md).
    ``lhs=N`` with ``ranges`` (name -> (low, high) or ``"LOW:HIGH"``) and ``seed``
        a Latin hypercube design of N swings (``scipy.stats.qmc.LatinHypercube``).
    ``points``
        the swings one by one: a mapping or DataFrame with columns tmax_nm, tu_s, te_s.
    ``catalog`` with ``head_speeds_mps``
        a CSV path (or DataFrame), one club per row (:func:`read_catalog`), each planned at
        every speed (numbers, or ``"35:45:1"``). One row per plan: ``name,
        head_speed_cmd_mps, tmax_nm, tu_s, te_s, head_speed_mps, theta_im_rad,
        e_hv_percent, status`` (``ok``, ``posture_not_met``, ``out_of_reach``,
        ``not_converged``), then ``theta_im_error_rad, release_time_s, impact_time_s,
        max_tip_deflection_m, max_tip_slope_rad, warnings`` (the plan's final swing's, as
        ``simulate`` gives them), ``simulations`` (swings of the plan), ``calibration_simulations`` (of the club, once),
        ``catalog_row, message``, then the club's ``shaft_ei_nm2, frequency_cpm, swingweight,
        swingweight_gin, moi_butt_kgcm2`` (``flexswing club --json``'s keys and values), ``ball_speed_mps``.

    A torque sweep swings ``club`` on ``robot`` with ``release`` and ``options``; the
    parameters not swept are ``tmax_nm``, ``tu_s``, ``te_s`` (default 100 N m, 0.116 s,
    0.05 s); ``method`` "rk4" (default) or "adaptive". ``family`` (a TorqueFamily, default
    TrapezoidFamily()) is what a torque sweep grids: the names of ``grid``, ``ranges`` and
    ``points`` are its ``sweep_parameters`` (``TwoStepFamily``: t1_nm, t2_nm, switch_s, tu_s,
    ramp_s; short names without the unit suffix too), each checked against its bounds; a
    parameter not swept takes its ``sweep_default`` (a fixed one: its bound); each swing's
    torque is ``family.sweep_torque(...)``; the rows' first columns are the parameters. A
    catalog plans with ``method`` "exact" (default) or "paper", plateau ``te_s`` (0.05 s)
    and ``bounds`` (a PlanBounds).

    ``out=DIR`` keeps the work in DIR (resumable: see the module docstring and
    docs/sweeps.md); ``out=None`` keeps everything in memory (anything but a str or
    os.PathLike path, or None, is a SpecError on ``out``). ``chunk_size``: swings per
    chunk of a torque sweep (default 5,000), clubs per chunk of a catalog (default 4); when it
    is not given, a sweep on Dask splits the default evenly among the cluster's workers where
    it would leave one idle (5,000 swings on 2 workers: 2 chunks of 2,500), and a DIR holding
    this sweep cut another way resumes as it was cut.
    ``force``: discard what DIR holds. DIR is locked while a sweep writes it: a sweep into it
    meanwhile is a SweepError naming the writer's pid and host; a link inside DIR where the
    sweep writes is an OSError (nothing is written through it). ``dask_local=N`` runs the
    chunks on a local Dask cluster of N worker processes (at most one per core and per 512
    MiB of memory: a WorkersCappedWarning says what was capped), ``scheduler`` on an existing
    one (an address such as ``tcp://host:8786``, or a ``dask.distributed.Client``).
    ``progress``: "auto" (a bar on a terminal), "bar", "lines" (a line per chunk on stderr),
    "none".

    The frame's ``attrs["sweep"]`` holds the digest, the chunk counts of this run and the cost.
    """
    if out is not None and not (isinstance(out, os.PathLike) or (isinstance(out, str) and out.strip())):
        raise SpecError("out", out, "a folder's path (a str or os.PathLike), or None to keep the sweep in memory")
    work = prepare_sweep(grid, lhs=lhs, ranges=ranges, seed=seed, points=points, catalog=catalog,
                         head_speeds_mps=head_speeds_mps, club=club, robot=robot, release=release, options=options,
                         tmax_nm=tmax_nm, tu_s=tu_s, te_s=te_s, method=method, bounds=bounds, chunk_size=chunk_size,
                         family=family)
    return run_sweep(work, out, force=force, dask_local=dask_local, scheduler=scheduler, progress=progress)


__all__ = ["sweep"]
