"""Small numeric helpers the planner, the study and the command line share (pure: no I/O).

``finite_or_none`` / ``finite_float``  NaN and infinities to None, for strict JSON.
``sign_changes`` / ``scan_roots``      scan a grid, then refine each sign change by Brent's method.
``crossing``                           the same on tabulated data: a linearly interpolated level crossing.
``FittedLine`` / ``fit_line``          least-squares lines with R^2.
``rising_runs`` / ``first_rising_stretch``  the stretches where a sequence grows.
``forward_jacobian`` / ``broyden_update``   the quasi-Newton pieces of the planner and of plan correction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Sequence

import numpy as np


# --- strict JSON ----------------------------------------------------------------------------
def finite_float(x: float | None) -> float | None:
    """``float(x)``, or None for None, NaN and infinities.

    >>> finite_float(2), finite_float(float("nan")), finite_float(None)
    (2.0, None, None)
    """
    return None if x is None or not math.isfinite(x) else float(x)


def finite_or_none(obj: Any) -> Any:
    """Replace NaN and infinities by None, recursively (dicts, lists, tuples), so the output is strict JSON.

    Tuples become lists; everything else is returned as it is.

    >>> finite_or_none({"a": [1.0, float("inf")], "b": (float("nan"), "x")})
    {'a': [1.0, None], 'b': [None, 'x']}
    """
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_none(v) for v in obj]
    return obj


# --- roots ----------------------------------------------------------------------------------
def sign_changes(values: Sequence[float]) -> Iterator[int]:
    """Indices i where values[i] and values[i + 1] are finite and of opposite sign, or one is zero.

    >>> list(sign_changes([1.0, -1.0, float("nan"), 2.0, 0.0, 3.0]))
    [0, 3, 4]
    """
    for i in range(len(values) - 1):
        a, b = values[i], values[i + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b <= 0.0:
            yield i


@dataclass(frozen=True)
class BracketedRoot:
    """A root of f found between two neighbouring scan points a < b, with f there."""

    x: float
    a: float
    b: float
    f_a: float
    f_b: float

    @property
    def rising(self) -> bool:
        """f goes from negative to positive through the root."""
        return bool(self.f_a < 0.0)


def scan_roots(f: Callable[[float], float], x: Sequence[float], *, xtol: float, rtol: float = 1e-12,
               hold_nonfinite: bool = False, values: Sequence[float] | None = None,
               rising_first: bool = False) -> Iterator[BracketedRoot]:
    """Scan f on the grid ``x``, then refine each sign change by Brent's method, in grid order
    (``rising_first``: the rising ones, f from negative to positive, in grid order, then the others).

    f is evaluated on the whole grid first; each root is then refined lazily, as the caller
    takes it. A grid point where f is exactly zero is the root itself (and, lying in two
    neighbouring brackets, is found from both). With
    ``hold_nonfinite``, a NaN or infinity of f inside a bracket counts as f(a) (a function
    with gaps, such as theta_im where theta1 = theta2 is not reached, can still be bracketed).
    A sign change across a jump gives a "root" at the jump: callers check f there.
    ``values``: f on the grid, computed beforehand (for example by a batched evaluation).

    >>> [round(r.x, 9) for r in scan_roots(lambda t: t * t - 2.0, [-2.0, 0.0, 2.0], xtol=1e-12)]
    [-1.414213562, 1.414213562]
    """
    from scipy.optimize import brentq   # here, not at the top: the command line parses without scipy

    xs = list(x)
    values = np.array([f(v) for v in xs]) if values is None else np.asarray(values, dtype=float)
    brackets = list(sign_changes(values))
    if rising_first:   # (a bracket's direction is known from the scan, before its root is refined)
        brackets = [i for i in brackets if values[i] < 0.0] + [i for i in brackets if not values[i] < 0.0]
    for i in brackets:
        a, b, fa, fb = xs[i], xs[i + 1], values[i], values[i + 1]
        if fa == 0.0:
            root = a
        else:
            g = (lambda t, fa=fa: _finite_or(f(t), fa)) if hold_nonfinite else f
            root = brentq(g, a, b, xtol=xtol, rtol=rtol)
        yield BracketedRoot(root, a, b, fa, fb)


def _finite_or(x: float, fallback: float) -> float:
    return x if math.isfinite(x) else fallback


def crossing(x: Sequence[float], y: Sequence[float], level: float) -> dict | None:
    """The first upward crossing of ``level`` by tabulated y(x) (else the first of any), linearly interpolated.

    Returns x at the crossing, the local slope dy/dx of the bracketing segment, its index and
    whether it is upward; None when y never crosses (a segment lying on the level is no crossing).

    >>> crossing([0.0, 1.0, 2.0, 3.0], [3.0, 1.0, 2.0, 4.0], 1.5)
    {'x': 1.5, 'slope': 1.0, 'index': 1, 'upward': True}
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    found = []
    for i in sign_changes(y - level):
        a, b = y[i] - level, y[i + 1] - level
        if a == 0.0 and b == 0.0:
            continue
        w = 0.0 if a == b else a / (a - b)
        found.append({"x": float(x[i] + w * (x[i + 1] - x[i])), "slope": float((y[i + 1] - y[i]) / (x[i + 1] - x[i])),
                      "index": i, "upward": bool(b > a)})
    up = [f for f in found if f["upward"]]
    return (up or found or [None])[0]


# --- lines ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class FittedLine:
    """y = slope * x + intercept, fitted by least squares, with R^2 and the residuals."""

    slope: float
    intercept: float
    r_squared: float
    residuals: tuple[float, ...]
    n_points: int

    def __call__(self, x: float) -> float:
        return self.slope * x + self.intercept

    @classmethod
    def fit(cls, x: np.ndarray, y: np.ndarray) -> "FittedLine":
        """The least-squares line through (x, y); R^2 = 1 when y is constant.

        >>> line = FittedLine.fit(np.array([0.0, 1.0, 2.0]), np.array([1.0, 3.0, 5.0]))
        >>> round(line.slope, 12), round(line.intercept, 12), line.r_squared, line(3.0) == line.slope * 3.0 + line.intercept
        (2.0, 1.0, 1.0, True)
        """
        slope, intercept = np.polyfit(x, y, 1)
        res = y - (slope * x + intercept)
        ss_tot = float(np.sum((y - y.mean()) ** 2))
        r2 = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else 1.0
        return cls(float(slope), float(intercept), r2, tuple(float(r) for r in res), int(len(x)))

    def as_dict(self) -> dict:
        """Slope, intercept, R^2 and the number of points, JSON-ready."""
        return {"slope": float(self.slope), "intercept": float(self.intercept), "r_squared": float(self.r_squared),
                "n_points": int(self.n_points)}


def fit_line(x: Sequence[float], y: Sequence[float], min_points: int = 3) -> FittedLine | None:
    """The least-squares line through the finite (x, y) pairs; None with fewer than ``min_points``."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < min_points:
        return None
    return FittedLine.fit(x[ok], y[ok])


# --- rising stretches -----------------------------------------------------------------------
def rising_runs(y: Sequence[float]) -> list[list[int]]:
    """y cut into runs of indices along which y grows strictly.

    >>> rising_runs([1, 2, 3, 2, 5, 1])
    [[0, 1, 2], [3, 4], [5]]
    """
    runs: list[list[int]] = []
    for i, v in enumerate(y):
        if runs and v > y[runs[-1][-1]]:
            runs[-1].append(i)
        else:
            runs.append([i])
    return runs


def first_rising_stretch(y: Sequence[float], keep: Sequence[bool] | None = None, min_points: int = 3) -> list[int]:
    """Indices of the first rising run of y with at least ``min_points`` kept points; the longest otherwise.

    The runs are cut on every point; ``keep`` then drops points from them (the planner keeps
    the points within its speed range), so a dropped point does not join two runs.

    >>> first_rising_stretch([1, 2, 1, 2, 3, 4])
    [2, 3, 4, 5]
    >>> first_rising_stretch([1, 2, 3, 4], keep=[True, True, False, False])
    [0, 1]
    """
    runs = rising_runs(y)
    if keep is not None:
        runs = [[i for i in run if keep[i]] for run in runs]
    for run in runs:
        if len(run) >= min_points:
            return run
    return max(runs, key=len, default=[])


# --- quasi-Newton pieces (the planner, its exact-engine correction, plan correction) ----------
def forward_jacobian(residual: Callable[[np.ndarray], np.ndarray], x: np.ndarray, F: np.ndarray,
                     steps: Sequence[float], hi_x: np.ndarray) -> np.ndarray | None:
    """Forward-difference Jacobian of ``residual`` at x (F = residual(x)).

    Each step ``steps[j]`` is taken backward where it would pass ``hi_x[j]``, so that no
    probe leaves the bounds; None when a probe gives a non-finite residual (a swing
    without an impact or a catch-up has no slope to take).
    """
    Jm = np.empty((F.shape[0], x.shape[0]))
    for j, dx in enumerate(steps):
        xp = x.copy()
        xp[j] += dx if xp[j] + dx <= hi_x[j] else -dx
        Fp = residual(xp)
        if not np.all(np.isfinite(Fp)):
            return None
        Jm[:, j] = (Fp - F) / (xp[j] - x[j])
    return Jm


def broyden_update(Jm: np.ndarray, dx: np.ndarray, dF: np.ndarray) -> np.ndarray:
    """Broyden's good update of the Jacobian ``Jm`` after a step dx that changed the residual by dF.

    The least change of ``Jm`` (Frobenius norm) that fits the secant ``J dx = dF``; a zero
    step leaves it as it is.
    """
    return Jm + np.outer(dF - Jm @ dx, dx) / (dx @ dx) if dx @ dx > 0 else Jm


__all__ = ["finite_float", "finite_or_none", "sign_changes", "BracketedRoot", "scan_roots", "crossing",
           "FittedLine", "fit_line", "rising_runs", "first_rising_stretch",
           "forward_jacobian", "broyden_update"]



def readonly(a, dtype=None) -> np.ndarray:
    """A read-only copy of ``a``: results hand out arrays that a caller cannot change under them."""
    a = np.array(a, copy=True, dtype=dtype)
    a.flags.writeable = False
    return a
