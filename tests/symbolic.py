"""Helpers shared by the symbolic derivations of the equations of motion (test_dynamics, test_stiffened)."""

from __future__ import annotations

import numpy as np
import sympy as sp


def unit_along(a):
    """e(a) = (cos a, sin a): the unit vector at angle a."""
    return sp.Matrix([sp.cos(a), sp.sin(a)])


def unit_normal(a):
    """n(a) = (-sin a, cos a): e(a) turned by +90 degrees."""
    return sp.Matrix([-sp.sin(a), sp.cos(a)])


def lagrange(T, V, coords, rates):
    """Mass matrix and -(h + g) of Lagrange's equations for energies T(v, v'), V(v).

    d/dt dT/dv' - dT/dv + dV/dv = Q with d/dt dT/dv' = J v'' + (d(dT/dv')/dv) v' (chain rule).
    """
    Tv = sp.Matrix([T]).jacobian(rates).T       # dT/dv'
    J = Tv.jacobian(rates)
    h = Tv.jacobian(coords) * sp.Matrix(rates) - sp.Matrix([T]).jacobian(coords).T
    g = sp.Matrix([V]).jacobian(coords).T
    return J, -(h + g)


def rel_err(a, b):
    """Component-wise relative error, guarded for entries that are exactly zero in both."""
    scale = np.maximum(np.abs(b), 1e-300)
    return np.where((a == 0) & (b == 0), 0.0, np.abs(a - b) / scale)
