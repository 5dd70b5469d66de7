"""Why a swing ended: one classifier for the scalar, the batched and the exact path.

:func:`classify` takes what a run found (numpy arrays, one entry per swing: whether it
blew up, its release and impact times, its energy balance) and decides every swing's
:class:`~flexswing.result.SwingStatus` at once; :meth:`Statuses.message` gives a swing's
one-line message. The scalar loop (:mod:`flexswing.swing`) and the exact engine
(:mod:`flexswing.exact`) call it with arrays of length one, the batched loop
(:mod:`flexswing.batch`) with the whole batch, so the three paths cannot disagree.

The decisions, in order: a run that blew up is ``diverged``; one whose release rule did
not fire is ``never_released``, and so is one whose release came after the impact (the
protocol keeps watching after the impact, so a rule can fire there; the head's speed at
impact is then the locked wrist's, and the result must say so rather than report a
release); one without an impact is ``no_impact``; else ``impact``. Any swing that did not
diverge and whose energy balance is off by more than :data:`ENERGY_TOLERANCE` is
``inaccurate``. Numbers only: no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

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


def release_after_impact(release_time_s, impact_time_s) -> np.ndarray:
    """Where a release came after the impact (that swing was never released: drop its release)."""
    rel, imp = np.asarray(release_time_s, dtype=float), np.asarray(impact_time_s, dtype=float)
    return np.isfinite(rel) & np.isfinite(imp) & (rel > imp)


@dataclass(frozen=True, eq=False)
class Statuses:
    """The classifier's verdict on a batch of swings, with what their messages need."""

    codes: np.ndarray              # (n,) int: index into STATUSES
    base_codes: np.ndarray         # (n,) int: the status before the energy check (an inaccurate swing's message says it)
    late_release: np.ndarray       # (n,) bool: a release after the impact, to be dropped
    energy_error: np.ndarray       # (n,) the energy balance, NaN where diverged (not checked)
    release_time_s: np.ndarray     # (n,) as the run found it (a late release included)
    impact_time_s: np.ndarray
    theta_im_found: np.ndarray     # (n,) bool
    last_time_s: np.ndarray        # (n,) the last time integrated (for a blown-up run's message)
    divergence: tuple[str, ...]    # per swing: why it diverged ('': the state blew up)
    end_time_s: float

    def status(self, k: int = 0) -> SwingStatus:
        return STATUSES[int(self.codes[k])]

    def values(self) -> np.ndarray:
        """Every swing's status as its string value (an object array, as batch tables hold)."""
        return np.array([s.value for s in STATUSES], dtype=object)[self.codes]

    @property
    def kept_release_time_s(self) -> np.ndarray:
        """The release times a result reports: NaN where there was none or it came after the impact."""
        return np.where(self.late_release, np.nan, self.release_time_s)

    def message(self, k: int = 0) -> str:
        """Swing k's one-line message."""
        rel, imp = float(self.release_time_s[k]), float(self.impact_time_s[k])
        base = int(self.base_codes[k])
        if self.late_release[k]:
            msg = (f"the wrist was never released before impact: its release rule fired at "
                   f"{rel * 1e3:.1f} ms, after the impact at {imp * 1e3:.1f} ms (Hv is the locked wrist's)")
        elif base == DIVERGED:
            msg = self.divergence[k] or f"the state blew up at t = {float(self.last_time_s[k]):.4f} s"
        elif base == NEVER_RELEASED:
            where = "before impact" if np.isfinite(imp) else f"before the end time {self.end_time_s:g} s"
            msg = f"the wrist was never released {where}"
        elif base == NO_IMPACT:
            msg = f"the head did not reach the Y0 axis before the end time {self.end_time_s:g} s"
        else:
            msg = f"impact at t = {imp:.4f} s"
            if not self.theta_im_found[k]:
                msg += "; theta1 = theta2 was not reached (the arm leads the club)"
        if int(self.codes[k]) == INACCURATE:
            msg = (f"the energy balance is off by {100 * abs(float(self.energy_error[k])):.2g} % (tolerance "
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
    """Every swing's status from what its run found (arrays of one length; NaN: not reached).

    ``diverged``: the run blew up (or its solver failed); ``divergence`` optionally says
    why, per swing. ``releases``: the release rule can free the wrist (False for
    NeverRelease, whose swings are not 'never released'). ``energy_error``: the relative
    energy balance (NaN where it is not checked: a damped swing, the exact engine).
    ``theta_im_time_s`` and ``last_time_s`` only shape the messages.
    """
    diverged = np.array(diverged, dtype=bool, ndmin=1)
    n = diverged.shape[0]

    def column(values):   # (plain numpy on short arrays: the scalar path calls this once a swing)
        a = np.array(np.nan if values is None else values, dtype=float, ndmin=1)
        return a if a.shape[0] == n else np.full(n, a[0])

    rel, imp, drift = column(release_time_s), column(impact_time_s), column(energy_error)
    released, impact = np.isfinite(rel), np.isfinite(imp)
    late = release_after_impact(rel, imp)
    codes = np.where(impact, IMPACT, NO_IMPACT)
    if releases:
        codes[~released] = NEVER_RELEASED
    codes[diverged] = DIVERGED
    codes[late] = NEVER_RELEASED
    base = codes.copy()
    drift[base == DIVERGED] = np.nan
    codes[np.abs(drift) > ENERGY_TOLERANCE] = INACCURATE   # (NaN compares False: not checked)
    return Statuses(codes, base, late, drift, rel, imp, np.isfinite(column(theta_im_time_s)), column(last_time_s),
                    ("",) * n if divergence is None else tuple(divergence), float(end_time_s))


__all__ = ["ENERGY_TOLERANCE", "STATUSES", "Statuses", "classify", "release_after_impact", "run_divergence"]
