"""flexswing.core.kernels, the compiled core: its packed system, its polynomial sine, its independence of the package.

The equations of motion, the integrators and the protocol loop are checked through their
callers (test_dynamics, test_stiffened, test_integrators, test_protocol, test_batch) and
against the stored reference swings.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from flexswing import Club, Robot, TrapezoidTorque
from flexswing.core import kernels as K
from flexswing.simulator.dynamics import modal_system
from flexswing.core.modes import shaft_modes


def test_the_kernels_import_nothing_from_the_package():
    """numba's on-disk cache is keyed on kernels.py alone: an import of the package would let it go stale."""
    tree = ast.parse(Path(K.__file__).read_text())
    imported = [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    imported += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    assert not [m for m in imported if m.startswith("flexswing")]
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level > 0]


def test_polynomial_sine_and_cosine_are_within_two_ulps_of_libm():
    rng = np.random.default_rng(3)
    x = np.concatenate([rng.uniform(-30.0, 30.0, 20000), np.arange(-40, 41) * (math.pi / 4),
                        np.arange(-40, 41) * (math.pi / 4) + 1e-12, [0.0, -0.0, 1e-300, 4.71238898038469]])
    s, c = np.empty_like(x), np.empty_like(x)
    K.sincos_array(x, s, c)
    ulp = np.spacing(1.0)   # absolute: |sin|, |cos| <= 1
    assert np.max(np.abs(s - np.sin(x))) <= 2 * ulp
    assert np.max(np.abs(c - np.cos(x))) <= 2 * ulp


@pytest.mark.parametrize("shaft_model, damping", [("linear", 0.0), ("stiffened", 0.02)])
def test_packed_system_rebuilds_every_term(shaft_model, damping):
    """The compiled loop's one-buffer form of the modal terms gives back each field of the ModalSystem."""
    club = Club(shaft_ei_nm2=90.0)
    system = modal_system(Robot(), club, shaft_modes(club, 3), TrapezoidTorque(), damping_ratio=damping,
                          shaft_model=shaft_model)
    packed = K.pack_system(system)
    back = K.unpack_system_call(packed.buffer, packed.layout, packed.floats, packed.stiffened,
                                system.torque_times_s, system.torque_values_nm)
    assert set(K.SYSTEM_FLOAT_FIELDS) | set(K.SYSTEM_ARRAY_FIELDS) | {"stiffened", "torque_times_s",
                                                                      "torque_values_nm"} == set(K.ModalSystem._fields)
    for name in K.ModalSystem._fields:
        a, b = getattr(system, name), getattr(back, name)
        if isinstance(a, np.ndarray):
            assert a.shape == b.shape and np.array_equal(a, b), name
        else:
            assert a == b, name


def test_uncompiled_is_the_python_function_compiled_or_not():
    """The Python-side callers reach a kernel's own function the same way with and without NUMBA_DISABLE_JIT."""
    from flexswing.core import kernels as K

    assert K.uncompiled(K.torque_at) is K.torque_at.py_func
    plain = K.torque_at.py_func
    assert K.uncompiled(plain) is plain
