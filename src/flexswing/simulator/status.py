"""Why a swing ended: one classifier for the scalar, the batched and the exact path.

:func:`classify` takes what a run found (numpy arrays, one entry per swing: whether it
blew up, its release and impact times, its energy balance) and decides every swing's
:class:`~flexswing.result.SwingStatus` at once; :meth:`Statuses.message` gives a swing's
one-line message. The batched loop (:mod:`flexswing.batch`) calls it with the whole
batch; the scalar loop (:mod:`flexswing.swing`) and the exact engine
(:mod:`flexswing.exact`) with one swing's numbers, which go through the same elementwise
expressions; so the three paths cannot disagree.

The decisions, in order: a run that blew up is ``diverged``; one whose release rule did
not fire is ``never_released``, and so is one whose release came after the impact (the
protocol keeps watching after the impact, so a rule can fire there; the head's speed at
impact is then the locked wrist's, and the result must say so rather than report a
release); one without an impact is ``no_impact``; else ``impact``. Any swing that did not
diverge and whose energy balance is off by more than :data:`ENERGY_TOLERANCE` is
``inaccurate``. Numbers only: no I/O.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from .result import SwingStatus

#: The energy balance a swing must keep: gained energy minus the shoulder's work, relative
#: to that work (or the kinetic energy). Sound swings keep it to 2e-5 (linear) and 2e-4
#: (stiffened) at the default 1 ms step; a swing beyond 0.5 % is reported as inaccurate.
ENERGY_TOLERANCE = 5.0e-3

#: The statuses by code: ``Statuses.codes`` index this tuple.
STATUSES = tuple(SwingStatus)
IMPACT, NEVER_RELEASED, NO_IMPACT, DIVERGED, INACCURATE = (STATUSES.index(s) for s in (
    SwingStatus.IMPACT, SwingStatus.NEVER_RELEASED, SwingStatus.NO_IMPACT, SwingStatus.DIVERGED,
    SwingStatus.INACCURATE))


def release_after_impact(release_time_s, impact_time_s):
    """Where a release came after the impact (that swing was never released: drop its release)."""
    rel, imp = _array(release_time_s), _array(impact_time_s)
    return (rel == rel) & (imp == imp) & (rel > imp)   # (x == x: not NaN)


def _array(values, dtype=float):
    """A list or tuple as a numpy array; a number or an array as it is."""
    return np.asarray(values, dtype=dtype) if isinstance(values, (list, tuple)) else values


def _entry(values, k: int):
    """Entry k of a per-swing value given as an array, or the value given as a number (None: NaN)."""
    if values is None:
        return np.nan
    if isinstance(values, np.ndarray):
        return values[k] if values.ndim else values[()]
    return values[k] if isinstance(values, (list, tuple)) else values


_VALUES = np.array([s.value for s in STATUSES], dtype=object)


class Statuses(NamedTuple):
    """The classifier's verdict on a batch of swings (or one), with what their messages need.

    Each field is an array over the swings, or a number where :func:`classify` was given numbers.
    """

    codes: Any                     # int: index into STATUSES
    base_codes: Any                # int: the status before the energy check (an inaccurate swing's message says it)
    late_release: Any              # bool: a release after the impact, to be dropped
    checked_energy_error: Any      # the energy balance as given (see energy_error)
    release_time_s: Any            # as the run found it (a late release included)
    impact_time_s: Any
    theta_im_time_s: Any           # shapes the messages only
    last_time_s: Any               # the last time integrated (for a blown-up run's message)
    divergence: Any                # a string per swing, or one (None, ''): why it diverged
    end_time_s: float

    def status(self, k: int = 0) -> SwingStatus:
        return STATUSES[int(_entry(self.codes, k))]

    def values(self) -> np.ndarray:
        """Every swing's status as its string value (an object array, as batch tables hold)."""
        return _VALUES[np.asarray(self.codes)]

    @property
    def energy_error(self):
        """The energy balance, NaN where the swing diverged (not checked)."""
        if not isinstance(self.base_codes, np.ndarray):   # one swing's numbers
            return np.nan if self.base_codes == DIVERGED else self.checked_energy_error
        return np.where(self.base_codes == DIVERGED, np.nan, self.checked_energy_error)

    @property
    def kept_release_time_s(self):
        """The release times a result reports: NaN where there was none or it came after the impact."""
        return np.where(self.late_release, np.nan, self.release_time_s)

    def message(self, k: int = 0) -> str:
        """Swing k's one-line message."""
        rel, imp = float(_entry(self.release_time_s, k)), float(_entry(self.impact_time_s, k))
        base = int(_entry(self.base_codes, k))
        if _entry(self.late_release, k):
            msg = (f"the wrist was never released before impact: its release rule fired at "
                   f"{rel * 1e3:.1f} ms, after the impact at {imp * 1e3:.1f} ms (Hv is the locked wrist's)")
        elif base == DIVERGED:
            msg = ("" if self.divergence is None else _entry(self.divergence, k)) or f"the state blew up at t = {float(_entry(self.last_time_s, k)):.4f} s"
        elif base == NEVER_RELEASED:
            where = "before impact" if math.isfinite(imp) else f"before the end time {self.end_time_s:g} s"
            msg = f"the wrist was never released {where}"
        elif base == NO_IMPACT:
            msg = f"the head did not reach the Y0 axis before the end time {self.end_time_s:g} s"
        else:
            msg = f"impact at t = {imp:.4f} s"
            if not math.isfinite(float(_entry(self.theta_im_time_s, k))):
                msg += "; theta1 = theta2 was not reached (the arm leads the club)"
        if int(_entry(self.codes, k)) == INACCURATE:
            drift = abs(float(_entry(self.checked_energy_error, k)))
            msg = (f"the energy balance is off by {100 * drift:.2g} % (tolerance "
                   f"{100 * ENERGY_TOLERANCE:g} %): the step is too coarse for this club; try a smaller "
                   f"--dt or --method adaptive ({msg})")
        return msg


def run_divergence(raw) -> str:
    """Why a run of the compiled loop (an :class:`~flexswing.integrators.RawSwing`) diverged; '' if it did not."""
    t_end = raw.time_s[-1]
    if raw.diverged:
        return f"the state blew up at t = {t_end:.4f} s"
    if raw.ran_out_of_storage:
        return "the run used more steps than its end time allows"
    if raw.step_too_small:
        return f"the adaptive step fell below 1e-14 s at t = {t_end:.4f} s"
    return ""


def classify(*, diverged, release_time_s, impact_time_s, energy_error, releases: bool, end_time_s: float,
             theta_im_time_s=None, last_time_s=None, divergence=None) -> Statuses:
    """Every swing's status from what its run found: numpy arrays over a batch, or one swing's numbers.

    NaN marks an event not reached. ``diverged``: the run blew up (or its solver failed);
    ``divergence`` optionally says why (a string per swing, or one). ``releases``: the
    protocol can free the wrist (False under NeverRelease, whose swings are not 'never
    released'). ``energy_error``: the relative energy balance (NaN where it is not checked:
    a damped swing, the exact engine). ``theta_im_time_s`` and ``last_time_s`` only shape
    the messages. Written as elementwise arithmetic, so that one swing's numbers go through
    the same expressions as a batch's arrays at Python's speed (length-one arrays would
    cost a scalar swing some 8 % of its time).
    """
    rel, imp, drift = _array(release_time_s), _array(impact_time_s), _array(energy_error)
    diverged = _array(diverged, bool)
    released, impact = rel == rel, imp == imp           # (x == x: not NaN)
    late = release_after_impact(rel, imp)
    never = ((released ^ True) & releases) | late
    base = IMPACT * impact + NO_IMPACT * (impact ^ True)
    base = base + (NEVER_RELEASED - base) * never
    base = base + (DIVERGED - base) * (diverged & (late ^ True))
    inaccurate = (base != DIVERGED) & (abs(drift) > ENERGY_TOLERANCE)   # (NaN compares False: not checked)
    codes = base + (INACCURATE - base) * inaccurate
    return Statuses(codes, base, late, drift, rel, imp, theta_im_time_s, last_time_s, divergence, float(end_time_s))


__all__ = ["ENERGY_TOLERANCE", "STATUSES", "Statuses", "classify", "release_after_impact", "run_divergence"]
