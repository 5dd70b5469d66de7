"""A sweep's inputs made ready: their canonical form and digest, and the chunks they cut into (:func:`prepare_sweep`)."""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import itertools
import math
import os
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from flexswing.common.errors import check_instance
from flexswing.core.impact import DEFAULT_COR, ball_speed_mps
from flexswing.core.specs import (DEFAULT_RELEASE, Club, ReleaseAtZeroCrossing, ReleaseRule, Robot, ShaftModel,
                                  SimulationOptions, SpecError)
from flexswing.core.swingers import Swinger
from flexswing.core.torque import TorqueFamily
from flexswing.sweeps.designs import (CATALOG_CHUNK_CLUBS, CATALOG_COLUMNS, DEFAULT_TORQUE,
                                      GRID_CHUNK_SWINGS, READ_COLUMNS, GridSpecError, SweepError, axis_name, axis_values,
                                      check_values, checked_int, grid_axes, grid_columns, grid_points, lhs_points,
                                      parse_values, points_from, range_pair, sweep_family, sweep_parameters,
                                      trapezoid_sweep)
from flexswing.sweeps.catalogs import CatalogClub, read_catalog
from flexswing.sweeps.chunks import CatalogChunk, TorqueChunk
from flexswing.sweeps.fits import (FIT_CHUNK_CLUBS, MAX_FIT_CLUBS, FitChunk, axis_rule, fit_axis_values, fit_chunks,
                                   fit_columns)


# --- inputs, digest, manifest ------------------------------------------------------------------------
def _canon(x) -> Any:
    """A JSON-ready description of specs and values (floats exact), for the manifest and the digest."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {"type": type(x).__name__, **{f.name: _canon(getattr(x, f.name)) for f in dataclasses.fields(x)}}
    if isinstance(x, enum.Enum):
        return x.value
    if x is None or isinstance(x, (bool, str)):
        return x
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        return f if math.isfinite(f) else repr(f)
    if isinstance(x, Mapping):
        return {str(k): _canon(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_canon(v) for v in x]
    if isinstance(x, os.PathLike):
        return os.fspath(x)
    return repr(x)


def _canon_options(options: SimulationOptions) -> dict:
    """The options as the digest covers them: all but ``cor``, which is no part of the dynamics (the ball
    speed's column is computed from the rows when they are read: :meth:`SweepWork.with_read_columns`), so
    that a folder answers any --cor and a folder made before the ball speed resumes."""
    out = _canon(options)
    out.pop("cor", None)
    return out


def _digest(inputs: Mapping[str, Any]) -> str:
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _array_digest(points: Mapping[str, np.ndarray]) -> str:
    """The swings' parameter values, column by column in the family's order."""
    h = hashlib.sha256()
    for c in points:
        h.update(c.encode())
        h.update(np.ascontiguousarray(points[c], dtype="<f8").tobytes())
    return h.hexdigest()


def _version() -> str:
    from flexswing.common.version import __version__

    return __version__


@dataclass
class SweepWork:
    """A sweep made ready: its kind, its inputs (what the digest covers), its chunks and their columns."""

    kind: str                       # "torques", "catalog" or "fit"
    inputs: dict
    digest: str
    chunks: list
    columns: tuple[str, ...]
    rows: int
    unit: str                       # what a row is: "swings" or "plans"
    about: dict = dataclasses.field(default_factory=dict)   # shown in the manifest, not digested
    chunk_size_given: bool = True   # False: the default size, which run_sweep may cut again (with_chunk_size)
    cor: float = DEFAULT_COR        # the ball speed's coefficient of restitution: not digested (with_read_columns)
    results_stem: str = "results"   # the rows' files in DIR: <stem>.parquet and <stem>.csv ("fit" for a fit)

    @property
    def result_columns(self) -> tuple[str, ...]:
        """The rows' columns: the chunks' (:attr:`columns`), then READ_COLUMNS, computed when the rows are read."""
        return self.columns + READ_COLUMNS

    def with_read_columns(self, table):
        """The rows with READ_COLUMNS appended: ``ball_speed_mps``, the ball's speed from each row's
        ``head_speed_mps`` and its club's head mass at :attr:`cor` (:func:`flexswing.core.impact.ball_speed_mps`;
        NaN where the head speed is). Computed here, not in the chunks, so that no chunk depends on ``cor``."""
        hv = table["head_speed_mps"].to_numpy(dtype=float)
        if "head_mass_kg" in table:   # a fit's rows carry their club's head mass
            mass = table["head_mass_kg"].to_numpy(dtype=float)
        elif self.kind == "catalog":
            masses = {entry.row: entry.club.head_mass_kg for chunk in self.chunks for entry in chunk.clubs}
            mass = table["catalog_row"].map(masses).to_numpy(dtype=float)
        else:
            mass = self.chunks[0].club.head_mass_kg if self.chunks else math.nan
        table = table.copy()
        table["ball_speed_mps"] = np.asarray(ball_speed_mps(hv, mass, self.cor), dtype=float).reshape(len(table))
        return table

    def check(self) -> None:
        """The checks that build the club's swing (its modes, the step's stability: SpecError): made by
        :func:`~flexswing.sweeps.run_sweep` once, before the first chunk runs and after the folder's sweep
        was compared with this one, so that a rerun with nothing to do, or a refused one, pays nothing for
        them. A catalog's clubs were checked as they were read."""
        if self.kind == "torques" and self.chunks:
            from flexswing.simulator.swing import PreparedSwing

            c = self.chunks[0]   # every chunk swings the same club, robot, release, options and method
            PreparedSwing(c.club, c.robot, c.release, c.options, c.method)

    def default_chunk_size(self, workers: int = 1) -> int:
        """The chunk size when none is given: GRID_CHUNK_SWINGS swings (CATALOG_CHUNK_CLUBS clubs), or fewer
        where that leaves one of ``workers`` parallel workers idle: the work split evenly among them."""
        if self.kind == "catalog":
            return max(1, min(CATALOG_CHUNK_CLUBS, math.ceil(len(self.inputs["clubs"]) / max(1, workers))))
        if self.kind == "fit":
            return max(1, min(FIT_CHUNK_CLUBS, math.ceil(self.rows / max(1, workers))))
        return max(1, min(GRID_CHUNK_SWINGS, math.ceil(self.rows / max(1, workers))))

    def with_chunk_size(self, size: int) -> "SweepWork":
        """The same work cut into chunks of ``size`` (swings of a torque sweep, clubs of a catalog), with the
        digest that size gives; the rows are the same, bit for bit."""
        if size == self.inputs["chunk_size"] or not self.chunks:
            return self
        first = self.chunks[0]
        if self.kind == "catalog":
            chunks = _catalog_chunks(first, [e for c in self.chunks for e in c.clubs], size)
        elif self.kind == "fit":
            chunks = fit_chunks(first, [item for c in self.chunks for item in c.items], size)
        else:
            chunks = _torque_chunks(first, {n: np.concatenate([c.values[n] for c in self.chunks]) for n in first.values},
                                    size)
        inputs = {**self.inputs, "chunk_size": size}
        return dataclasses.replace(self, inputs=inputs, digest=_digest(inputs), chunks=chunks)

    def describe_chunk(self, stats: Mapping[str, Any]) -> str:
        if self.kind == "fit":
            return f"{stats['rows']} clubs at capacity ({stats['swings']} swings)"
        if self.kind == "catalog":
            clubs = len(self.chunks[stats["index"]].clubs)
            return f"{clubs} club{'s' if clubs != 1 else ''}, {stats['rows']} plans ({stats['swings']} swings)"
        return f"{stats['rows']} swings"


def _torque_chunks(spec: TorqueChunk, pts: Mapping[str, np.ndarray], size: int) -> list[TorqueChunk]:
    """The swings ``pts`` (the family's values, by name) cut into chunks of ``size``, each swinging as ``spec``."""
    n = len(next(iter(pts.values())))
    return [dataclasses.replace(spec, index=k, first=lo, values={c: np.asarray(v[lo:lo + size]).copy()
                                                                 for c, v in pts.items()})
            for k, lo in enumerate(range(0, n, size))]


def _catalog_chunks(spec: CatalogChunk, clubs, size: int) -> list[CatalogChunk]:
    """The clubs cut into chunks of ``size``, each planned as ``spec`` (speeds, robot, options, ...)."""
    return [dataclasses.replace(spec, index=k, clubs=tuple(clubs[lo:lo + size]))
            for k, lo in enumerate(range(0, len(clubs), size))]


def _chunk_size(value, default: int, what: str) -> int:
    if value is None:
        return default
    return checked_int(value, "chunk_size", 1, 10_000_000 if what == "swings" else 100_000)


def prepare_sweep(grid: Mapping[str, Any] | None = None, *, lhs: int | None = None,
                  ranges: Mapping[str, Any] | None = None, seed: int = 0, points=None, catalog=None,
                  head_speeds_mps=None, club: Club | None = None, robot: Robot | None = None,
                  release: ReleaseRule | None = None, options: SimulationOptions | None = None,
                  tmax_nm: float | None = None, tu_s: float | None = None, te_s: float | None = None,
                  method: str | None = None, bounds=None, chunk_size: int | None = None,
                  family: TorqueFamily | None = None) -> SweepWork:
    """The work of a sweep, checked, described and cut into chunks (see :func:`sweep` for the arguments).

    Every input is checked here but the club's swing (its modes and the step's stability), which
    :meth:`SweepWork.check` builds when the sweep runs: the digest comes first, so that a folder
    holding this sweep or another answers at once.
    """
    kinds = [k for k, v in (("grid", grid), ("lhs", lhs), ("points", points), ("catalog", catalog)) if v is not None]
    if len(kinds) != 1:
        raise SweepError("give one kind of work: grid=, lhs= (with ranges=), points= or catalog="
                         + (f" (not {' and '.join(kinds)})" if kinds else ""))
    robot = robot if robot is not None else Robot()
    options = options if options is not None else SimulationOptions()
    for name, value, kind in (("robot", robot, Robot), ("options", options, SimulationOptions)):
        check_instance(name, value, kind)
    version = _version()
    if kinds[0] == "catalog":
        if family is not None:
            raise SweepError("family= is for a torque sweep: a catalog's plans are trapezoids (te_s=)")
        return _prepare_catalog(catalog, head_speeds_mps, club=club, robot=robot, release=release, options=options,
                                tmax_nm=tmax_nm, tu_s=tu_s, te_s=te_s, method=method, bounds=bounds,
                                chunk_size=chunk_size, version=version, ranges=ranges)
    if head_speeds_mps is not None:
        raise SweepError("head_speeds_mps is for a catalog: a torque sweep sets tmax, tu and te")
    if ranges is not None and lhs is None:
        raise SweepError("ranges= go with lhs=N (a Latin hypercube design of N swings)")
    club = club if club is not None else Club()
    release = release if release is not None else ReleaseAtZeroCrossing()
    method = "rk4" if method is None else method
    if method not in ("rk4", "adaptive"):
        raise SpecError("method", method, "'rk4' or 'adaptive' for a torque sweep ('exact' or 'paper' plan a catalog)")
    if options.shaft_model is ShaftModel.EXACT:
        raise SpecError("SimulationOptions.shaft_model", "exact",
                        "'linear' or 'stiffened' for a torque sweep (the exact engine swings one at a time: "
                        "flexswing simulate --shaft-model exact)")
    family = sweep_family(family)
    names = tuple(sweep_parameters(family))
    fixed = _fixed_arguments(family, tmax_nm=tmax_nm, tu_s=tu_s, te_s=te_s)
    if grid is not None:
        pts = grid_points(grid, fixed, family=family)
        axes = grid_axes(grid, family=family)
        design = {"grid": {c: _canon(axes[c]) for c in names if c in axes},
                  "fixed": {c: float(pts[c][0]) for c in names if c not in axes}}
    elif lhs is not None:
        pts = lhs_points(lhs, ranges or {}, seed, fixed, family=family)
        import scipy

        bounds_of = {}
        for k, v in (ranges or {}).items():
            column = axis_name(k, "range", family)
            bounds_of[column] = range_pair(v, column, "range", family)
        design = {"lhs": {"n": int(lhs), "seed": int(seed), "ranges": {c: list(bounds_of[c]) for c in names
                                                                          if c in bounds_of},
                          "sampler": "scipy.stats.qmc.LatinHypercube", "scipy_version": scipy.__version__},
                  "fixed": {c: float(pts[c][0]) for c in names if c not in bounds_of}}
    else:
        pts = points_from(points, family)
        design = {"points": {"n": len(pts[names[0]])}}
    _check_torques(family, pts)
    n = len(pts[names[0]])
    size = _chunk_size(chunk_size, GRID_CHUNK_SWINGS, "swings")
    inputs = {"kind": "torques", "flexswing_version": version, "design": design,
              "points_sha256": _array_digest(pts), "swings": n,
              "club": _canon(club), "robot": _canon(robot), "release": _canon(release), "options": _canon_options(options),
              "method": method, "chunk_size": size}
    if not trapezoid_sweep(family):   # the trapezoid's inputs (and digest) as before families
        inputs["family"] = _canon(family.to_dict())
    spec = TorqueChunk(index=0, first=0, club=club, robot=robot, release=release, options=options, method=method,
                       family=family, values={})
    chunks = _torque_chunks(spec, {c: pts[c] for c in names}, size)
    return SweepWork("torques", inputs, _digest(inputs), chunks, grid_columns(family), n, "swings",
                     chunk_size_given=chunk_size is not None, cor=options.cor)


def _fixed_arguments(family: TorqueFamily, **given) -> dict[str, Any]:
    """sweep(tmax_nm=, tu_s=, te_s=): each a value of the family's parameter of that name."""
    names = sweep_parameters(family)
    out = {}
    for name, value in given.items():
        if value is None:
            continue
        if name not in names:
            raise SweepError(f"{name}= sets a parameter the {family.name} family does not have (its parameters: "
                             f"{', '.join(names)}); a parameter not swept takes the family's default, or fix it "
                             "with equal bounds")
        out[name] = value
    return out


def _check_torques(family: TorqueFamily, pts: Mapping[str, np.ndarray]) -> None:
    """Every swing's torque checked before any swing: the trapezoids all at once (their own checks), another
    family's torques built one by one (a GridSpecError names the first that cannot be built)."""
    if trapezoid_sweep(family):
        from flexswing.core.torque import trapezoid_arrays

        trapezoid_arrays(pts["tmax_nm"], pts["tu_s"], pts["te_s"])
        return
    for k, row in enumerate(zip(*pts.values())):
        try:
            family.sweep_torque(*(float(v) for v in row))
        except SpecError as exc:
            words = ", ".join(f"{c} {v:g}" for c, v in zip(pts, row))
            raise GridSpecError("torque", words, str(exc.allowed),
                                f"swing {k} ({words}): not a {family.name} torque: {exc}") from None


def _prepare_catalog(catalog, head_speeds_mps, *, club, robot, release, options, tmax_nm, tu_s, te_s, method,
                     bounds, chunk_size, version, ranges) -> SweepWork:
    from flexswing.planning.planner import PlanBounds

    if club is not None:
        raise SweepError("a catalog gives its clubs: club= is for a torque sweep")
    if ranges is not None:
        raise SweepError("ranges= go with lhs=N, not with a catalog")
    if release is not None and release != ReleaseAtZeroCrossing():
        raise SweepError("the planner releases at the shaft's zero crossing: release= is for a torque sweep")
    if tmax_nm is not None or tu_s is not None:
        raise SweepError("a catalog's plans find Tmax and Tu: give te_s only")
    if head_speeds_mps is None:
        raise SweepError("a catalog needs head_speeds_mps: the commanded head speeds to plan each club for")
    method = "exact" if method is None else method
    if method not in ("exact", "paper"):
        raise SpecError("method", method, "'exact' or 'paper' for a catalog ('rk4' or 'adaptive' sweep torques)")
    if options.n_modes == 0:
        raise SpecError("SimulationOptions.n_modes", 0, "1 to 6 for a catalog: the planner needs a flexible shaft "
                                                        "(its release is the shaft's zero crossing)")
    bounds = bounds if bounds is not None else PlanBounds()
    if not isinstance(bounds, PlanBounds):
        raise SpecError("bounds", bounds, "a PlanBounds")
    te = DEFAULT_TORQUE["te_s"] if te_s is None else te_s
    te = float(axis_values("te_s", [te] if not isinstance(te, str) else te, "", where="te_s")[0])
    if not te < bounds.tu_max_s:
        raise SpecError("te_s", te, f"[0, {bounds.tu_max_s:g}) s (below the largest Tu)")
    if isinstance(head_speeds_mps, str):
        speeds = parse_values(head_speeds_mps, "head_speed_mps", label="head_speeds_mps")
    else:
        try:
            speeds = np.atleast_1d(np.asarray(head_speeds_mps, dtype=float))
        except (TypeError, ValueError):
            raise SpecError("head_speed_mps", head_speeds_mps, "numbers in (0, 150] m/s") from None
        if speeds.ndim != 1 or speeds.size == 0 or not np.all(np.isfinite(speeds)):
            raise SpecError("head_speed_mps", head_speeds_mps, "one or more finite numbers in (0, 150] m/s")
        check_values("head_speed_mps", speeds, "head_speeds_mps", ",".join(f"{v:g}" for v in speeds[:6]))
    speeds = tuple(float(v) for v in speeds)
    clubs = read_catalog(catalog, robot)
    size = _chunk_size(chunk_size, CATALOG_CHUNK_CLUBS, "clubs")
    inputs = {"kind": "catalog", "flexswing_version": version,
              "clubs": [{"row": c.row, "name": c.name, "entries": {k: _canon(v) for k, v in c.entries},
                         "club": _canon(c.club)} for c in clubs],
              "head_speeds_mps": list(speeds), "te_s": te, "method": method, "bounds": _canon(bounds),
              "robot": _canon(robot), "options": _canon_options(options), "chunk_size": size}
    spec = CatalogChunk(index=0, clubs=(), speeds_mps=speeds, robot=robot, options=options, te_s=te, method=method,
                        bounds=bounds)
    chunks = _catalog_chunks(spec, clubs, size)
    about = {"catalog": str(catalog) if not hasattr(catalog, "columns") else "a DataFrame"}
    return SweepWork("catalog", inputs, _digest(inputs), chunks, CATALOG_COLUMNS, len(clubs) * len(speeds), "plans",
                     about=about, chunk_size_given=chunk_size is not None, cor=options.cor)


def prepare_fit(axes: Mapping[str, Any], *, entries: Mapping[str, Any] | None = None,
                swingers: Sequence[Swinger] = (), release: ReleaseRule | None = None,
                options: SimulationOptions | None = None, chunk_size: int | None = None,
                about: Mapping[str, Any] | None = None):
    """The work of a fit (a :class:`~flexswing.sweeps.work.SweepWork` of kind ``"fit"``), every club built.

    ``axes``: club entry key -> its values (an array, or a text ``START:STOP:STEP``), one or more,
    the last varying fastest; ``entries``: the base club's entries (a preset's or file's, the club
    flags': :func:`flexswing.clubs.entries.merge_entries` puts each grid point's on top);
    ``swingers``: one or more :class:`~flexswing.core.swingers.Swinger` (default: the Swinger default, the
    paper's robot). Every club of the grid is built as each swinger holds it before anything runs: a
    point whose club cannot be built is a SweepError naming it.
    """
    from flexswing.clubs.entries import CLUB_KEYS, EntryError, club_from_entries, merge_entries
    from flexswing.clubs.fitting import FittingError
    options = check_instance("options", SimulationOptions() if options is None else options, SimulationOptions)
    release = check_instance("release", DEFAULT_RELEASE if release is None else release, ReleaseRule)
    if options.shaft_model is ShaftModel.EXACT:
        raise SpecError("SimulationOptions.shaft_model", "exact", "'linear' or 'stiffened' for a fit (the exact "
                                                                  "engine swings one at a time)")
    if options.n_modes == 0:
        raise SpecError("SimulationOptions.n_modes", 0, "1 to 6 for a fit: the planner releases at the shaft's zero "
                                                        "crossing")
    swingers = tuple(swingers) or (Swinger(),)
    for s in swingers:
        check_instance("swinger", s, Swinger)
    names = [s.name for s in swingers]
    if len(set(names)) != len(names):
        raise SweepError(f"swinger {next(n for n in names if names.count(n) > 1)!r} is given twice: give each once")
    if not axes:
        raise SweepError("a fit needs at least one gridded club entry (e.g. head_g=185:215:2.5, ei=40:140:5)")
    grid: dict[str, np.ndarray] = {}
    for key, values in axes.items():
        if key not in CLUB_KEYS or key in ("name", "source", "description", "shaft_profile", "swingweight",
                                           "profile_warnings"):
            raise SweepError(f"{key!r} cannot be gridded: a fit grids a club's numeric entries (head_g, ei, shaft_g, "
                             "length_in, cpm, ...)")
        arr = fit_axis_values(key, values) if isinstance(values, str) else np.atleast_1d(np.asarray(values, float))
        check_values(key, arr, f"--{key.replace('_', '-')}", ",".join(f"{v:g}" for v in arr[:6]), rule=axis_rule(key))
        grid[key] = arr
    n_points = math.prod(len(v) for v in grid.values())
    if n_points * len(swingers) > MAX_FIT_CLUBS:
        raise SweepError(f"{n_points:,} clubs x {len(swingers)} swingers is more than {MAX_FIT_CLUBS:,} plans: take "
                         "larger steps")
    base = dict(entries or {})
    keys = tuple(grid)
    items = []
    # Point by point, each swinger in turn: a point's clubs share their shaft's modes (the mode solver's cache),
    # in the analyzer's clamp always and in the swingers' hands where their grip parts are as long.
    for k, values in enumerate(itertools.product(*(grid[c] for c in keys))):
        given = dict(zip(keys, (float(v) for v in values)))
        label = ", ".join(f"{c} {v:g}" for c, v in given.items())
        for swinger in swingers:
            try:
                choice = club_from_entries(merge_entries(base, given), swinger.robot)
            except (SpecError, EntryError, FittingError) as exc:
                raise SweepError(f"the club at {label} (swinger {swinger.name}) cannot be built: {exc}") from None
            club = CatalogClub(row=k + 1, name=label, club=choice.club, entries=tuple(given.items()),
                               warnings=tuple(choice.warnings), build=choice.build, reading=choice.reading)
            items.append((swinger, club, tuple(given.values())))
    size = _chunk_size(chunk_size, FIT_CHUNK_CLUBS, "clubs")
    inputs = {"kind": "fit", "flexswing_version": _version(),
              "axes": [[c, _canon(v)] for c, v in grid.items()],   # a list: the axes' order is the rows'
              "entries": _canon(base), "swingers": [_canon(s) for s in swingers], "release": _canon(release),
              "options": _canon_options(options), "chunk_size": size}
    spec = FitChunk(index=0, items=(), axes=keys, release=release, options=options)
    work = SweepWork("fit", inputs, _digest(inputs), fit_chunks(spec, items, size), fit_columns(keys), len(items),
                     "plans", about=dict(about or {}), chunk_size_given=chunk_size is not None, cor=options.cor,
                     results_stem="fit")
    return work
