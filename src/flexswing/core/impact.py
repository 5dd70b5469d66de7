"""The ball's launch speed from a simple collinear impact (pure: floats or numpy arrays, SI units).

The head (mass M, speed Hv at impact) strikes a ball at rest (mass m) head-on, along the
line through both centres. Momentum is kept, M Hv = M V + m v, and the restitution sets the
speeds after impact, v - V = e Hv; so the ball leaves at

    v = Hv (1 + e) M / (M + m).

Limits: a very heavy head (M >> m) gives (1 + e) Hv; a head as heavy as the ball gives
(1 + e) Hv / 2. The head is free over the impact: the shaft's share is left out, as it is
negligible over an impact of about 0.5 ms (the shaft's first bending mode has a period of some
0.2 s: in 0.5 ms the shaft's force on the head changes the head's speed by far less than the ball does). Left out too: loft and spin, an off-centre strike (the
head's rotation, gear effect), the ball's and the face's deformation beyond what e sums up, and
the speed dependence of e. docs/model.md gives the model and its limits.
"""

from __future__ import annotations

import numpy as np

BALL_MASS_KG = 0.04593   # the equipment rules' largest ball mass (1.620 oz)
DEFAULT_COR = 0.83       # the equipment rules' limit on the coefficient of restitution of a driver's face


def ball_speed_mps(head_speed_mps, head_mass_kg, cor=DEFAULT_COR, ball_mass_kg=BALL_MASS_KG):
    """The ball's speed [m/s] after a collinear impact of a free head on a ball at rest:
    ``Hv (1 + e) M / (M + m_ball)`` (see the module docstring). NaN head speeds (a swing
    without impact) give NaN. Scalars give a float, arrays an array.

    >>> round(ball_speed_mps(40.0, 0.2), 3)
    59.529
    """
    hv = np.asarray(head_speed_mps, dtype=float)
    mass = np.asarray(head_mass_kg, dtype=float)
    out = hv * (1.0 + cor) * mass / (mass + ball_mass_kg)
    return float(out) if out.ndim == 0 else out


def efficiency_index(head_speed_mps, head_mass_kg, shoulder_work_j):
    """The swing's efficiency index: the head's kinetic energy at impact over the shoulder's work up to impact,
    ``(M Hv^2 / 2) / W``.

    The head counts as the point mass M the ball speed sees (its translational energy: the
    collinear impact takes nothing from the head's spin, which is some 0.03 % of it); W is the
    shoulder torque's work from the start to the impact (the wrist is free and does none).
    Gravity works too (the club falls from the top), so the index may exceed 1. NaN without an
    impact or where the shoulder did no positive work. Scalars give a float, arrays an array.

    >>> round(efficiency_index(40.0, 0.2, 320.0), 3)
    0.5
    """
    hv = np.asarray(head_speed_mps, dtype=float)
    work = np.asarray(shoulder_work_j, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(work > 0.0, 0.5 * np.asarray(head_mass_kg, dtype=float) * hv**2 / work, np.nan)
    return float(out) if out.ndim == 0 else out


__all__ = ["BALL_MASS_KG", "DEFAULT_COR", "ball_speed_mps", "efficiency_index"]
