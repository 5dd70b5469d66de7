"""The swing protocol as data: a small table of events that one compiled loop runs.

A swing starts with the wrist locked. Each :class:`EventRule` says what is watched (a
modal deflection signal, theta1 - theta2, the head's X, or the clock), in which direction
a crossing counts, in which wrist phases it is watched, what it does (free the wrist,
record, or mark the impact, after which the run goes on ``post_impact_s``), whether it
needs the head below the X0 axis, and whether the run may stop once it is found. The
paper's protocol is :func:`swing_protocol`: the release by its rule, theta_im
(theta1 = theta2 after the release) and the impact. A release rule says what it watches
(``ReleaseRule.release_watch``) and :func:`release_event` makes that its row, so a new
rule is a new class in specs.py; the loop (:func:`flexswing.kernels.run_protocol`) does not change.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from flexswing.core import kernels as K
from flexswing.core.modes import ShaftModes
from flexswing.core.specs import RELEASE_RULES, DeflectionSignal, ReleaseRule, SpecError

RELEASE, THETA_IM, IMPACT = "release", "theta_im", "impact"


@dataclass(frozen=True, eq=False)
class EventRule:
    """One row of the protocol: a watched scalar, its crossing direction, its phases and its action."""

    name: str
    watch: int                    # kernels.WATCH_*
    direction: int                # +1: from below to zero or above; -1: from above to zero or below
    phases: int                   # kernels.PHASE_* bits: when it is watched
    action: int                   # kernels.ACTION_*
    guard: int = K.GUARD_NONE     # kernels.GUARD_*
    needed_to_stop: bool = False  # the run stops once every such event is found
    time_s: float = 0.0           # for a clock event
    weights: np.ndarray | None = None  # for a modal signal: the watched value is weights . q
    signal: DeflectionSignal | None = None  # for a modal signal: the deflection the weights measure (an engine
    #                                         without modes, flexswing.exact, watches it directly)


@dataclass(frozen=True, eq=False)
class Protocol:
    """A swing protocol as the compiled loop takes it (and the events' names, by row)."""

    names: tuple[str, ...]
    table: np.ndarray             # (rows, kernels.N_EVENT_COLUMNS) int64
    params: np.ndarray            # (rows,) clock times
    weights: np.ndarray           # (rows, n_modes)
    break_times_s: tuple[float, ...]  # times the integrator must step onto (clock events)
    signals: tuple[DeflectionSignal | None, ...] = ()  # by row: a modal row's deflection (EventRule.signal)

    @functools.cached_property
    def releases(self) -> bool:
        """Whether a row frees the wrist (a swing without one, NeverRelease, is not 'never released')."""
        return bool(np.any(self.table[:, K.EV_ACTION] == K.ACTION_RELEASE))

    @classmethod
    def from_rules(cls, rules: tuple[EventRule, ...], n_modes: int) -> "Protocol":
        table = np.zeros((len(rules), K.N_EVENT_COLUMNS), dtype=np.int64)
        weights = np.zeros((len(rules), n_modes))
        for r, rule in enumerate(rules):
            table[r, K.EV_WATCH], table[r, K.EV_DIRECTION] = rule.watch, rule.direction
            table[r, K.EV_PHASES], table[r, K.EV_ACTION] = rule.phases, rule.action
            table[r, K.EV_GUARD], table[r, K.EV_STOP] = rule.guard, int(rule.needed_to_stop)
            if rule.weights is not None:
                weights[r] = rule.weights
        params = np.array([rule.time_s for rule in rules], dtype=float)
        breaks = tuple(rule.time_s for rule in rules if rule.watch == K.WATCH_TIME and rule.time_s > 0.0)
        return cls(tuple(rule.name for rule in rules), table, params, np.ascontiguousarray(weights), breaks,
                   tuple(rule.signal for rule in rules))


# The kernels' code of each watch a release rule may name (specs.RELEASE_WATCHES).
_RELEASE_WATCH_CODES = {"modal": K.WATCH_MODAL, "time": K.WATCH_TIME}


def release_event(release: ReleaseRule, modes: ShaftModes) -> EventRule | None:
    """The event that frees the wrist under a release rule (None: never).

    The rule says what it watches (:meth:`~flexswing.specs.ReleaseRule.release_watch`);
    the row frees the wrist on that crossing while the wrist is locked.
    """
    if not isinstance(release, ReleaseRule):
        raise SpecError("release", release, ", ".join(RELEASE_RULES))
    watch = release.release_watch(modes)
    if watch is None:
        return None
    return EventRule(RELEASE, _RELEASE_WATCH_CODES[watch.watch], watch.direction, K.PHASE_LOCKED, K.ACTION_RELEASE,
                     time_s=watch.time_s, weights=watch.weights, signal=watch.signal)


def swing_protocol(release: ReleaseRule, modes: ShaftModes) -> Protocol:
    """The paper's protocol: release by its rule; theta_im once free; impact with the head below X0."""
    rules = []
    rel = release_event(release, modes)
    if rel is not None:
        rules.append(rel)
    rules.append(EventRule(THETA_IM, K.WATCH_ARM_MINUS_CLUB, -1, K.PHASE_FREE, K.ACTION_RECORD,
                           needed_to_stop=True))
    rules.append(EventRule(IMPACT, K.WATCH_HEAD_X, +1, K.PHASE_LOCKED | K.PHASE_FREE, K.ACTION_IMPACT,
                           guard=K.GUARD_HEAD_BELOW_AXIS, needed_to_stop=True))
    return Protocol.from_rules(tuple(rules), modes.n_modes)


__all__ = ["EventRule", "Protocol", "release_event", "swing_protocol", "RELEASE", "THETA_IM", "IMPACT"]
