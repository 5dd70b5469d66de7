"""Where the robot and the club are: the points of a stick figure for one state (pure numpy).

The state is the integrator's (theta1, theta2, q_1..q_n, ...): the arm at angle theta1 from
the shoulder (the origin), the grip part and the shaft along theta2, the shaft deflected
by y(x) = sum_i q_i phi_i(x) normal to it. Nothing here draws; :mod:`flexswing.plot` does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from flexswing.core.modes import ShaftModes, uniform_shaft_modes
from flexswing.core.specs import Club, Robot, ShaftModel

STICK_POINTS = ("shoulder", "wrist", "shaft_root", "shaft", "head_centre")


_SLOPE_NODES, _SLOPE_WEIGHTS = np.polynomial.legendre.leggauss(48)


@dataclass(frozen=True)
class ShaftBasis:
    """What a shaft's drawn points need of its modes, computed once per club and reused for every
    frame (a profiled shaft's shapes cost about 0.1 ms a point): the points ``x_m`` [m], the mode
    shapes there ``phi`` (n_modes, n_x) and the foreshortening matrices ``shortening``
    (n_x, n_modes, n_modes) [1/m], the point's inward shift being q S q."""

    x_m: np.ndarray
    phi: np.ndarray
    shortening: np.ndarray


def shaft_basis(modes: ShaftModes, x_points: np.ndarray) -> ShaftBasis:
    """The :class:`ShaftBasis` of ``modes`` at ``x_points``: S(x) = 1/2 int_0^x phi'(s) phi'(s)^T ds
    by Gauss-Legendre on [0, x], every point's nodes in one mode-shape call."""
    x = np.asarray(x_points, float)
    n = modes.n_modes
    if n == 0:
        return ShaftBasis(x, np.zeros((0, x.size)), np.zeros((x.size, 0, 0)))
    s = 0.5 * x[:, None] * (_SLOPE_NODES + 1.0)[None, :]
    dphi = modes.shape(s.ravel(), derivative=1).reshape(n, *s.shape)          # (n, n_x, nodes)
    shortening = 0.25 * x[:, None, None] * np.einsum("ikj,lkj,j->kil", dphi, dphi, _SLOPE_WEIGHTS)
    return ShaftBasis(x, modes.shape(x), shortening)


def shortening_m(modes: ShaftModes, q: np.ndarray, x_points: np.ndarray, basis: ShaftBasis | None = None) -> np.ndarray:
    """How far each shaft point x moves inward along the shaft: 1/2 int_0^x y'(s)^2 ds [m]
    (the inextensible shaft's foreshortening, docs/stiffened-model.md); ``basis``, when given, is
    :func:`shaft_basis` at these points."""
    basis = basis if basis is not None else shaft_basis(modes, x_points)
    if modes.n_modes == 0:
        return np.zeros(basis.x_m.size)
    q = np.asarray(q, float)
    return np.einsum("i,kil,l->k", q, basis.shortening, q)


def stick_geometry(robot: Robot, club: Club, modes: ShaftModes, state: np.ndarray,
                   x_points: np.ndarray, foreshortened: bool = False,
                   basis: ShaftBasis | None = None) -> dict[str, np.ndarray]:
    """Shoulder, wrist, shaft root, deflected shaft polyline and head centre for one state [m].

    ``x_points`` are distances along the undeflected shaft from its root (0 to the shaft
    length); ``modes`` are the club's shaft modes (``uniform_shaft_modes(club, n_modes)``),
    as many as the state carries. The shoulder is at the origin, the wrist at
    ``arm_length_m`` along theta1, the shaft root ``grip_length_m`` further along theta2; a
    shaft point sits at x along theta2 plus y(x) along the normal (theta2 + pi/2); the head
    centre at (shaft length + head radius) along theta2 plus the head-centre deflection
    ``q @ modes.head_deflection``. ``foreshortened`` (the stiffened model) also moves each
    point inward along the shaft by :func:`shortening_m`, and the head centre by
    1/2 q P q. ``basis``: :func:`shaft_basis` at ``x_points``, computed here when not given
    (a caller drawing many frames gives it once). Returns 2-vectors, and an (len(x_points), 2)
    array for ``"shaft"``.
    """
    n = modes.n_modes
    th1, th2 = float(state[0]), float(state[1])
    q = np.asarray(state[2:2 + n], float)
    e1 = np.array([math.cos(th1), math.sin(th1)])
    e2 = np.array([math.cos(th2), math.sin(th2)])
    n2 = np.array([-math.sin(th2), math.cos(th2)])
    wrist = robot.arm_length_m * e1
    root = wrist + robot.grip_length_m * e2
    x_points = np.asarray(x_points, float)
    basis = basis if basis is not None else shaft_basis(modes, x_points)
    y = q @ basis.phi if n else np.zeros_like(x_points)
    along = x_points - (shortening_m(modes, q, x_points, basis) if foreshortened else 0.0)
    shaft = root[None, :] + along[:, None] * e2[None, :] + y[:, None] * n2[None, :]
    yp = float(q @ modes.head_deflection) if n else 0.0
    head_along = club.shaft_length_m + club.head_radius_m
    if foreshortened and n:
        head_along -= 0.5 * float(q @ modes.head_shortening_per_m @ q)
    head = root + head_along * e2 + yp * n2
    return {"shoulder": np.zeros(2), "wrist": wrist, "shaft_root": root, "shaft": shaft, "head_centre": head}


def sampled_states(result, every_s: float, events: Sequence[str] = ("release", "impact")) -> list[tuple[str, float, np.ndarray]]:
    """(kind, time [s], state) every ``every_s`` from the start to impact, then the named events.

    A sampled frame is the stored step nearest to each multiple of ``every_s`` before impact
    (the end of the run without an impact), kind ``"swing"``; an event is added, with its
    own name as the kind, when it happened by then.
    """
    t = result.time_s
    t_end = result.impact_time_s if math.isfinite(result.impact_time_s) else float(t[-1])
    out: list[tuple[str, float, np.ndarray]] = []
    for tf in np.arange(0.0, t_end, every_s):
        i = int(np.argmin(np.abs(t - tf)))
        out.append(("swing", float(t[i]), np.asarray(result.states[i])))
    for name in events:
        ev = result.events.get(name)
        if ev is not None and ev.time_s <= t_end + 1e-12:
            out.append((name, ev.time_s, np.asarray(ev.state)))
    return out


def stick_frames(result, every_s: float = 0.010, n_points: int = 31,
                 events: Sequence[str] = ("release", "impact")) -> list[dict]:
    """The stick figure of a swing every ``every_s`` (see :func:`sampled_states`), on ``n_points`` shaft points.

    Each frame is ``{"kind", "time_s"}`` and the points of :func:`stick_geometry`.
    """
    club = result.club
    modes = uniform_shaft_modes(club, result.options.n_modes)
    x = np.linspace(0.0, club.shaft_length_m, n_points)
    foreshortened = result.options.shaft_model is ShaftModel.STIFFENED
    basis = shaft_basis(modes, x)
    return [{"kind": kind, "time_s": t, **stick_geometry(result.robot, club, modes, state, x, foreshortened, basis)}
            for kind, t, state in sampled_states(result, every_s, events)]


def states_at(result, times_s: np.ndarray) -> np.ndarray:
    """The state at each of ``times_s`` [s] (within the run): the step's own interpolant
    (:meth:`SwingResult.at`), or, for a result without one (the exact engine's), the stored
    states interpolated linearly. Shape (len(times_s), dim)."""
    times_s = np.asarray(times_s, float)
    if result.dense is not None:
        return np.atleast_2d(result.at(times_s))
    states = np.asarray(result.states, float)
    return np.stack([np.interp(times_s, result.time_s, states[:, j]) for j in range(states.shape[1])], axis=1)


def drawn_end_s(result) -> float:
    """Where a picture of a swing ends [s]: its impact, or without one the last step whose state is
    finite (the end of the run, unless it diverged)."""
    if math.isfinite(result.impact_time_s):
        return float(result.impact_time_s)
    finite = np.flatnonzero(np.isfinite(np.asarray(result.states, float)).all(axis=1))
    return float(result.time_s[finite[-1]]) if finite.size else 0.0


def frame_count(end_s: float, step_s: float) -> int:
    """How many frames :func:`frame_times` gives (without building them)."""
    return max(0, math.ceil(end_s / step_s - 1e-9)) + 1


def frame_times(end_s: float, step_s: float) -> np.ndarray:
    """A picture's frame times [s]: 0, step_s, 2 step_s, ... before ``end_s``, then ``end_s`` itself
    (the impact is a frame)."""
    return np.append(np.arange(frame_count(end_s, step_s) - 1) * step_s, end_s)


def frames_at(result, times_s: Sequence[float], n_points: int = 31, deflection_scale: float = 1.0) -> list[dict]:
    """The stick figure (:func:`stick_geometry`) of ``result`` at each of ``times_s`` [s], on
    ``n_points`` shaft points: the frames of an animation or a viewer, ``{"time_s", ...points}``.

    ``deflection_scale`` K > 1 draws the shaft's deflection exaggerated: the modal coordinates
    q are multiplied by K before the geometry is built (the arm and the grip are the state's;
    the foreshortening grows as K^2, as that of a K times deflected inextensible shaft would);
    at 1, the default, the state is used as it is (the real shape)."""
    club = result.club
    modes = uniform_shaft_modes(club, result.options.n_modes)
    x = np.linspace(0.0, club.shaft_length_m, n_points)
    foreshortened = result.options.shaft_model is ShaftModel.STIFFENED
    states = states_at(result, times_s)
    if states.shape[1] < 4 + 2 * modes.n_modes:   # (theta1, theta2, q, their rates, ...): a modal model's state
        raise ValueError(f"frames_at draws a modal shaft: a state of {states.shape[1]} numbers is not one of "
                         f"{modes.n_modes} modes (the exact engine's shaft is not modal)")
    if deflection_scale != 1.0:
        states = states.copy()
        states[:, 2:2 + modes.n_modes] *= float(deflection_scale)
    basis = shaft_basis(modes, x)
    return [{"time_s": float(t), **stick_geometry(result.robot, club, modes, state, x, foreshortened, basis)}
            for t, state in zip(np.asarray(times_s, float), states)]


__all__ = ["STICK_POINTS", "ShaftBasis", "shaft_basis", "shortening_m", "stick_geometry", "sampled_states",
           "stick_frames", "states_at", "frames_at", "drawn_end_s", "frame_count", "frame_times"]
