"""A geometrically exact reference engine for the swing, built on Exudyn.

The package's shaft model (``docs/model.md``) is modal and linear in the deflection. This
module swings the same robot and club with a geometrically exact shaft: planar ANCF cable
elements (``ObjectANCFCable2D``, Euler-Bernoulli, material curvature, no rotary inertia
of the sections, as the modal model) from the maintained flexible-multibody library
Exudyn. It is a reference to check the modal model against, not a fast path: see
``docs/exact-engine.md`` for its convergence, energy balance and the comparison.

Bodies (all in the swing plane, gravity ``robot.in_plane_gravity_mps2`` along -Y):

- arm: rigid body, node at the shoulder ``O`` (revolute joint to the ground), centre of
  mass at ``L1/2``, inertia ``I1`` about the shoulder; driven by the shoulder torque;
- grip part: rigid body, node at the wrist ``W`` (revolute joint to the arm's end),
  centre of mass at ``L2/2``, inertia ``I2`` about the wrist;
- shaft: ``n_elements`` ANCF cable elements from the shaft root ``O'`` (clamped to the
  grip part's end: position and tangent) to the tip, uniform ``EI``, ``M3/L3`` per metre
  and a high axial stiffness ``EA`` (the model's shaft is inextensible);
- head: rigid body (``Mp``, own inertia ``Ip``) whose centre lies ``Rp`` beyond the tip
  along the tip tangent, clamped to the last node's position and tangent.

The wrist lock is a coordinate constraint ``theta2 - theta1 = const`` that is switched off
(``activeConnector``) at the release; after it the wrist torque is zero. Exudyn's implicit
trapezoidal rule (Newmark, beta 1/4, gamma 1/2, no numerical damping) integrates with a
fixed step, restarted exactly at each knot of the torque (any :class:`TorqueProfile`), at
each clock row of the protocol and at a located release.

The protocol is the compiled loop's event table (:func:`flexswing.protocol.swing_protocol`):
the same rows, phases, directions, guards and actions, each row's watched value taken from
the Exudyn state after each step (a modal row watches the deflection it stands for) and
located on the cubic Hermite interpolant of its value and rate on the step. The status is
decided by :func:`flexswing.status.classify`, as for the modal paths.

Exudyn is an optional dependency (``pip install -e ".[exact]"``), imported only when a
swing is run. This module takes the specs, the torque, the protocol table (and the kernels'
table codes and torque formula), the one-mode shapes that protocol is built on, and the
status classifier from flexswing; nothing of the modal integrators.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np
from scipy.optimize import brentq

from flexswing.core import kernels as K
from flexswing.core.modes import shaft_modes
from .protocol import IMPACT, RELEASE, THETA_IM, Protocol, swing_protocol
from flexswing.core.specs import (DEFAULT_RELEASE, Club, DeflectionSignal, InitialShaft, Robot, SimulationOptions,
                                  SpecError)
from .result import SwingStatus
from .status import classify
from flexswing.core.torque import TorqueProfile, TrapezoidTorque

#: Defaults chosen from the convergence study in docs/exact-engine.md.
DEFAULT_N_ELEMENTS = 16
DEFAULT_DT_S = 5.0e-5
#: The model's shaft is inextensible; the cable's axial stiffness EA defaults to
#: min(1e7 N, 1e5 EI / L3^2): the strain stays below ~1e-4 at the tensions of a swing
#: (a few hundred N), and Newton's residual stays above round-off (a stiffer EA, or
#: EA le^2 / EI above ~2e3, stalls the solver). Its effect: docs/exact-engine.md.
DEFAULT_AXIAL_STIFFNESS_N = 1.0e7
DEFAULT_AXIAL_TO_BENDING = 1.0e5

#: Exudyn's Newton tolerance; 1e-10 stalls on round-off, the default 1e-8 is converged
#: (docs/exact-engine.md).
NEWTON_RELATIVE_TOLERANCE = 1e-8

#: The statuses an exact swing can have (its energy balance is absolute, ``energy_drift_j``: never 'inaccurate').
STATUSES = tuple(st.value for st in SwingStatus if st is not SwingStatus.INACCURATE)
_DIVERGENCE_LIMIT = 1.0e6

HISTORY_UNITS: Mapping[str, str] = MappingProxyType({
    "time_s": "s",
    "theta1_rad": "rad", "theta2_rad": "rad",
    "omega1_rad_s": "rad/s", "omega2_rad_s": "rad/s",
    "tip_deflection_m": "m", "head_deflection_m": "m", "tip_slope_rad": "rad", "tip_deflection_rate_mps": "m/s",
    "head_x_m": "m", "head_y_m": "m", "head_speed_mps": "m/s",
    "torque_nm": "N m",
    "kinetic_energy_j": "J", "gravity_energy_j": "J", "strain_energy_j": "J",
    "total_energy_j": "J", "work_j": "J",
    "root_tension_n": "N",
    "wrist_locked": "-",
})


def _import_exudyn():
    """Import Exudyn, or say how to install it."""
    try:
        import exudyn  # noqa: F401
        import exudyn.itemInterface  # noqa: F401
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the exact shaft model needs Exudyn, an optional dependency: "
            'pip install -e ".[exact]" (or pip install exudyn)') from exc
    return exudyn


@dataclass(frozen=True, eq=False)
class ExactSwing:
    """One geometrically exact swing: status, events, headline figures, histories.

    Times in s, angles in rad, positions in m, speeds in m/s, energies in J. An event that
    was not reached is NaN (positions: NaN pair). ``max_tip_deflection_m`` and
    ``max_tip_slope_rad`` (the tip tangent against the root tangent) are the largest
    magnitudes up to impact (the whole run without one); ``energy_drift_j`` is the largest
    ``|E - E(0) - W|`` over the run, E = kinetic + gravity + strain energy, W the shoulder's
    work. ``histories`` maps the names of ``HISTORY_UNITS`` to read-only arrays, one row per
    integrator step, the located release included; ``root_tension_n`` is the axial force
    of the shaft's first element.
    """

    status: str
    message: str
    release_time_s: float
    impact_time_s: float
    theta_im_time_s: float
    head_speed_mps: float
    theta_im_rad: float
    head_position_m: tuple[float, float]
    max_tip_deflection_m: float
    max_tip_slope_rad: float
    energy_drift_j: float
    n_elements: int
    dt_s: float
    axial_stiffness_n: float
    wall_time_s: float
    histories: Mapping[str, np.ndarray] = field(repr=False)

    @staticmethod
    def unit_of(name: str) -> str:
        return HISTORY_UNITS[name]

    def history(self, name: str) -> np.ndarray:
        if name not in self.histories:
            raise KeyError(f"unknown history {name!r}; known: {', '.join(self.histories)}")
        return self.histories[name]

    def summary(self) -> dict[str, Any]:
        """The headline figures as JSON-ready values (None where not reached)."""
        def num(x):
            return None if x is None or not math.isfinite(x) else float(x)
        hx, hy = self.head_position_m
        return {
            "status": self.status, "message": self.message, "method": "exact",
            "head_speed_mps": num(self.head_speed_mps),
            "release_time_s": num(self.release_time_s),
            "impact_time_s": num(self.impact_time_s),
            "theta_im_rad": num(self.theta_im_rad),
            "theta_im_time_s": num(self.theta_im_time_s),
            "head_position_m": None if num(hx) is None else [float(hx), float(hy)],
            "max_tip_deflection_m": num(self.max_tip_deflection_m),
            "max_tip_slope_rad": num(self.max_tip_slope_rad),
            "energy_drift_j": num(self.energy_drift_j),
            "n_elements": self.n_elements, "dt_s": self.dt_s,
            "axial_stiffness_n": self.axial_stiffness_n,
        }


# --- ANCF element integrals (cubic Hermite shape functions of ObjectANCFCable2D) ---------

def _shape(xi: np.ndarray, le: float):
    """S1..S4 and their first and second x-derivatives at xi in [0, 1], element length le."""
    xi = np.asarray(xi, dtype=float)
    s = np.stack([1 - 3 * xi**2 + 2 * xi**3, le * (xi - 2 * xi**2 + xi**3),
                  3 * xi**2 - 2 * xi**3, le * (-xi**2 + xi**3)])
    ds = np.stack([(-6 * xi + 6 * xi**2) / le, 1 - 4 * xi + 3 * xi**2,
                   (6 * xi - 6 * xi**2) / le, -2 * xi + 3 * xi**2])
    dds = np.stack([(-6 + 12 * xi) / le**2, (-4 + 6 * xi) / le,
                    (6 - 12 * xi) / le**2, (-2 + 6 * xi) / le])
    return s, ds, dds


def _gauss(n: int):
    """Gauss-Legendre points on [0, 1] and weights summing to 1."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


class _Model:
    """The Exudyn system of one robot and club, with index maps to read it back."""

    def __init__(self, exu, robot: Robot, club: Club, options: SimulationOptions,
                 n_elements: int, axial_stiffness_n: float):
        from exudyn import itemInterface as ii

        self.exu = exu
        self.robot, self.club = robot, club
        self.n = n_elements
        r, c = robot, club
        self.L1, self.M1, self.I1 = r.arm_length_m, r.arm_mass_kg, r.arm_inertia_kgm2
        self.L2, self.M2, self.I2 = r.grip_length_m, r.grip_mass_kg, r.grip_inertia_kgm2
        # The club's part inside the grip part (Club.clamped_*) is rigid with it.
        mc, fc, ic = c.clamped_mass_kg, c.clamped_first_moment_kgm, c.clamped_second_moment_kgm2
        self.M2 = self.M2 + mc
        self.grip_com = (0.5 * r.grip_mass_kg * self.L2 + mc * self.L2 + fc) / self.M2
        self.I2 = self.I2 + mc * self.L2**2 + 2.0 * self.L2 * fc + ic
        self.L3, self.M3 = c.shaft_length_m, c.shaft_mass_kg
        self.Mp, self.Rp, self.Ip = c.head_mass_kg, c.head_radius_m, c.head_inertia_kgm2
        self.EA = axial_stiffness_n
        self.le = self.L3 / n_elements
        # Per element: uniform, or the element means of a station table (exact for a linear piece).
        if c.shaft_profile is None:
            self.rhoA = np.full(n_elements, self.M3 / self.L3)
            self.EI = np.full(n_elements, c.shaft_ei_nm2)
        else:  # each element's exact means of the piecewise-linear table
            prof = c.shaft_profile
            cuts = [prof.stations_between(i * self.le, min((i + 1) * self.le, self.L3)) for i in range(n_elements)]
            self.rhoA = np.array([np.trapezoid(prof.mass_at(xs), xs) for xs in cuts]) / self.le
            self.EI = np.array([np.trapezoid(prof.ei_at(xs), xs) for xs in cuts]) / self.le
        self.g = r.in_plane_gravity_mps2
        th1, th2 = options.start_theta1_rad, options.start_theta2_rad

        self.SC = SC = exu.SystemContainer()
        self.mbs = mbs = SC.AddSystem()
        grav = [0.0, -self.g, 0.0]
        ground = mbs.AddObject(ii.ObjectGround())
        # Arm and grip part: 2D rigid bodies whose nodes sit at their joints; the reference
        # configuration is the start posture, so the displacement coordinates start at 0.
        self.nA = mbs.AddNode(ii.NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, th1]))
        oA = mbs.AddObject(ii.ObjectRigidBody2D(mass=self.M1, inertia=self.I1,
                                                centerOfMass=[0.5 * self.L1, 0.0], nodeNumber=self.nA))
        w = np.array([self.L1 * math.cos(th1), self.L1 * math.sin(th1)])
        self.nB = mbs.AddNode(ii.NodeRigidBody2D(referenceCoordinates=[w[0], w[1], th2]))
        oB = mbs.AddObject(ii.ObjectRigidBody2D(mass=self.M2, inertia=self.I2,
                                                centerOfMass=[self.grip_com, 0.0], nodeNumber=self.nB))
        e2 = np.array([math.cos(th2), math.sin(th2)])
        root = w + self.L2 * e2
        # Shaft: straight in the reference configuration, along the grip axis.
        self.cable_nodes = [mbs.AddNode(ii.NodePoint2DSlope1(
            referenceCoordinates=[*(root + i * self.le * e2), *e2])) for i in range(n_elements + 1)]
        self.cable_elements = [mbs.AddObject(ii.ObjectANCFCable2D(
            length=self.le, massPerLength=float(self.rhoA[i]), bendingStiffness=float(self.EI[i]),
            axialStiffness=self.EA, nodeNumbers=[self.cable_nodes[i], self.cable_nodes[i + 1]]))
            for i in range(n_elements)]
        head = root + (self.L3 + self.Rp) * e2
        self.nH = mbs.AddNode(ii.NodeRigidBody2D(referenceCoordinates=[head[0], head[1], th2]))
        oH = mbs.AddObject(ii.ObjectRigidBody2D(mass=self.Mp, inertia=self.Ip, nodeNumber=self.nH))

        # Joints: shoulder and wrist revolute; shaft root clamped to the grip part's end
        # (x, y and the rotation about z); head clamped to the last node, Rp behind its centre.
        clamp = [1, 1, 0, 0, 0, 1]
        mbs.AddObject(ii.ObjectJointRevolute2D(markerNumbers=[
            mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0])),
            mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=oA, localPosition=[0.0, 0.0, 0.0]))]))
        mbs.AddObject(ii.ObjectJointRevolute2D(markerNumbers=[
            mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=oA, localPosition=[self.L1, 0.0, 0.0])),
            mbs.AddMarker(ii.MarkerBodyPosition(bodyNumber=oB, localPosition=[0.0, 0.0, 0.0]))]))
        mbs.AddObject(ii.ObjectJointGeneric(constrainedAxes=clamp, markerNumbers=[
            mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=oB, localPosition=[self.L2, 0.0, 0.0])),
            mbs.AddMarker(ii.MarkerNodeRigid(nodeNumber=self.cable_nodes[0]))]))
        mbs.AddObject(ii.ObjectJointGeneric(constrainedAxes=clamp, markerNumbers=[
            mbs.AddMarker(ii.MarkerNodeRigid(nodeNumber=self.cable_nodes[-1])),
            mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=oH, localPosition=[-self.Rp, 0.0, 0.0]))]))

        # Wrist lock: theta2 - theta1 = its start value (displacement coordinates are equal).
        m_phi_arm = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=self.nA, coordinate=2))
        m_phi_grip = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=self.nB, coordinate=2))
        self.lock = mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[m_phi_arm, m_phi_grip]))
        # Hold: theta1 fixed, only for the static solve of the start shape.
        n_fixed = mbs.AddNode(ii.NodePointGround())
        m_fixed = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=n_fixed, coordinate=0))
        self.hold = mbs.AddObject(ii.ObjectConnectorCoordinate(markerNumbers=[m_fixed, m_phi_arm],
                                                               activeConnector=False))

        for body in [oA, oB, oH, *self.cable_elements]:
            marker = mbs.AddMarker(ii.MarkerBodyMass(bodyNumber=body))
            mbs.AddLoad(ii.LoadMassProportional(markerNumber=marker, loadVector=grav))
        self.torque = None  # a TrapezoidTorque, set by the driver; None = no torque

        def shoulder_torque(mbs_, t, load):
            return [0.0, 0.0, 0.0 if self.torque is None else self.torque(t)]

        mbs.AddLoad(ii.LoadTorqueVector(
            markerNumber=mbs.AddMarker(ii.MarkerBodyRigid(bodyNumber=oA, localPosition=[0.0, 0.0, 0.0])),
            loadVector=[0.0, 0.0, 0.0], loadVectorUserFunction=shoulder_torque))
        mbs.Assemble()

        idx = mbs.GetNodeODE2Index
        self.iA, self.iB, self.iH = idx(self.nA), idx(self.nB), idx(self.nH)
        self.iC = np.array([idx(nd) for nd in self.cable_nodes])
        self.iT = int(self.iC[-1])
        self.q_ref = np.array(mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Reference))
        # Element integrals for the energies (per unit of rho A and of the element).
        xm, wm = _gauss(4)
        s, _, _ = _shape(xm, self.le)
        self.mass_ij = self.le * np.einsum("ip,jp,p->ij", s, s, wm)     # per unit rho A; exact (cubic)
        self.first_i = self.le * (s @ wm)
        xa, self.wa = _gauss(5)   # ObjectANCFCable2D: Gauss order 9 for the axial strain,
        xb, self.wb = _gauss(3)   # order 5 for the bending moment (useReducedOrderIntegration=0)
        self.dsa = _shape(xa, self.le)[1]
        self.dsb, self.ddsb = _shape(xb, self.le)[1:]

    # --- reading the state back --------------------------------------------------------
    def read(self):
        """Total coordinates, velocities and accelerations of the current configuration."""
        sd = self.mbs.systemData
        return (np.asarray(sd.GetODE2Coordinates(), dtype=float) + self.q_ref,
                np.asarray(sd.GetODE2Coordinates_t(), dtype=float),
                np.asarray(sd.GetODE2Coordinates_tt(), dtype=float))

    def set_initial(self, q_total: np.ndarray, v: np.ndarray) -> None:
        sd = self.mbs.systemData
        init = self.exu.ConfigurationType.Initial
        sd.SetODE2Coordinates(q_total - self.q_ref, configuration=init)
        sd.SetODE2Coordinates_t(v, configuration=init)

    def kinematics(self, Q: np.ndarray, V: np.ndarray, A: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Angles, rates, grip-frame deflections and their rates, head motion; rows = states."""
        Q, V = np.atleast_2d(Q), np.atleast_2d(V)
        A = np.zeros_like(V) if A is None else np.atleast_2d(A)
        iA, iB, iH, iT = self.iA, self.iB, self.iH, self.iT
        th1, th2 = Q[:, iA + 2], Q[:, iB + 2]
        w1, w2 = V[:, iA + 2], V[:, iB + 2]
        e = np.stack([np.cos(th2), np.sin(th2)], axis=1)
        n = np.stack([-e[:, 1], e[:, 0]], axis=1)
        root = Q[:, iB:iB + 2] + self.L2 * e
        v_root = V[:, iB:iB + 2] + self.L2 * w2[:, None] * n

        def grip_frame_y(p, v):
            d = p - root
            return np.sum(d * n, axis=1), np.sum((v - v_root) * n, axis=1) - w2 * np.sum(d * e, axis=1)

        y_tip, yd_tip = grip_frame_y(Q[:, iT:iT + 2], V[:, iT:iT + 2])
        head, v_head = Q[:, iH:iH + 2], V[:, iH:iH + 2]
        y_head, yd_head = grip_frame_y(head, v_head)
        slope = Q[:, iT + 2:iT + 4]
        tip_slope = np.arctan2(e[:, 0] * slope[:, 1] - e[:, 1] * slope[:, 0], np.sum(e * slope, axis=1))
        return {"theta1": th1, "theta2": th2, "omega1": w1, "omega2": w2,
                "y_tip": y_tip, "yd_tip": yd_tip, "y_head": y_head, "yd_head": yd_head,
                "tip_slope": tip_slope, "head_x": head[:, 0], "head_y": head[:, 1],
                "head_vx": v_head[:, 0], "head_vy": v_head[:, 1],
                "head_ax": A[:, iH], "head_ay": A[:, iH + 1]}

    def energies(self, Q: np.ndarray, V: np.ndarray):
        """Kinetic, gravitational (zero at Y = 0) and strain energy [J] of each state row,
        and the axial force of the root element [N] (EA times its mean axial strain)."""
        Q, V = np.atleast_2d(Q), np.atleast_2d(V)
        g = self.g
        ke = np.zeros(Q.shape[0])
        pg = np.zeros(Q.shape[0])
        for i0, m, inertia, com in ((self.iA, self.M1, self.I1, 0.5 * self.L1),
                                    (self.iB, self.M2, self.I2, self.grip_com),
                                    (self.iH, self.Mp, self.Ip, 0.0)):
            phi, w = Q[:, i0 + 2], V[:, i0 + 2]
            v = V[:, i0:i0 + 2]
            # node at the reference point, centre of mass at distance com along the body axis
            w_cross_c = com * w[:, None] * np.stack([-np.sin(phi), np.cos(phi)], axis=1)
            ke += 0.5 * m * np.sum(v * v, axis=1) + m * np.sum(v * w_cross_c, axis=1) + 0.5 * inertia * w**2
            pg += m * g * (Q[:, i0 + 1] + com * np.sin(phi))
        # Cable: element coordinates [r0, r0', r1, r1'] as (rows, elements, 4, 2).
        ic = self.iC
        cq = np.stack([Q[:, np.add.outer(ic, k)] for k in range(4)], axis=-1)   # (rows, nodes, 4)
        cv = np.stack([V[:, np.add.outer(ic, k)] for k in range(4)], axis=-1)
        def element_dofs(c):
            # node j: [x, y, x', y'] -> element [r0, r0', r1, r1'] each (x, y)
            pos, slo = c[..., 0:2], c[..., 2:4]
            return np.stack([pos[:, :-1], slo[:, :-1], pos[:, 1:], slo[:, 1:]], axis=2)
        eq, ev = element_dofs(cq), element_dofs(cv)                               # (rows, el, 4, 2)
        ke += 0.5 * np.einsum("e,ij,reid,rejd->r", self.rhoA, self.mass_ij, ev, ev)
        pg += g * np.einsum("e,i,rei->r", self.rhoA, self.first_i, eq[..., 1])
        r1a = np.einsum("ip,reid->repd", self.dsa, eq)
        eps = np.linalg.norm(r1a, axis=-1) - 1.0
        r1b = np.einsum("ip,reid->repd", self.dsb, eq)
        r2b = np.einsum("ip,reid->repd", self.ddsb, eq)
        kappa = (r1b[..., 0] * r2b[..., 1] - r1b[..., 1] * r2b[..., 0]) / np.sum(r1b * r1b, axis=-1)
        pe = 0.5 * self.le * (self.EA * np.einsum("rep,p->r", eps**2, self.wa)
                              + np.einsum("e,rep,p->r", self.EI, kappa**2, self.wb))
        return ke, pg, pe, self.EA * (eps[:, 0, :] @ self.wa)


# --- events -----------------------------------------------------------------------------

def _hermite(y0, d0, y1, d1, h, s):
    """Cubic Hermite interpolant at fraction s of a step of length h."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * d0
            + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * h * d1)


def _crossing(y0, d0, y1, d1, h) -> float:
    """Fraction in [0, 1] of the step where the Hermite interpolant crosses zero upward."""
    f = lambda s: _hermite(y0, d0, y1, d1, h, s)  # noqa: E731
    if y1 == 0.0:
        return 1.0
    if f(0.0) * f(1.0) > 0.0:  # the cubic crosses twice or not at all: fall back to linear
        return float(np.clip(y0 / (y0 - y1), 0.0, 1.0))
    return float(brentq(f, 0.0, 1.0, xtol=1e-14, rtol=1e-14))


def _watched(protocol: Protocol, e: int, kin: dict, t: float) -> tuple[float, float]:
    """Row e's watched value and its rate at one state, from the engine's kinematics: what
    :func:`flexswing.kernels.event_values` takes from a modal state (a modal row watches its
    deflection, ``Protocol.signals``; a clock row is snapped onto a step that lands on it)."""
    watch = protocol.table[e, K.EV_WATCH]
    if watch == K.WATCH_MODAL:
        key = "tip" if protocol.signals[e] is DeflectionSignal.TIP else "head"
        return kin["y_" + key], kin["yd_" + key]
    if watch == K.WATCH_ARM_MINUS_CLUB:
        return kin["theta1"] - kin["theta2"], kin["omega1"] - kin["omega2"]
    if watch == K.WATCH_HEAD_X:
        return kin["head_x"], kin["head_vx"]
    d = t - float(protocol.params[e])
    return (0.0 if abs(d) <= 1e-12 else d), 1.0


class _Recorder:
    """Collects the state after each step and applies the protocol's event table to it.

    The rows, their phases, directions, guards and actions are the compiled loop's
    (:func:`flexswing.kernels.handle_crossings`): a release row that crosses inside a step
    makes the driver redo the step up to the crossing and free the wrist there; every
    other row watched in the phase is located inside the step (cubic Hermite of its value
    and rate, as the RK4 loop interpolates) and recorded if its guard holds; an impact row
    sets the stop time; the run stops once every row needed to stop is found.
    """

    def __init__(self, model: _Model, protocol: Protocol, post_impact_s: float, end_time_s: float):
        self.model = model
        self.protocol = protocol
        self.post_impact_s = post_impact_s
        self.t_stop = end_time_s
        self.t: list[float] = []
        self.q: list[np.ndarray] = []
        self.v: list[np.ndarray] = []
        self.locked: list[bool] = []
        self.is_locked = True
        rows = protocol.table.shape[0]
        self.found = np.zeros(rows, dtype=bool)
        self.times = np.full(rows, math.nan)
        self.brackets: list = [None] * rows   # (kin before, kin after, fraction, step) of a located row
        self.suspended = -1                   # a release row not watched while its step is redone
        self.pending_release = None           # (row, time) of a release the driver has to step onto
        self.diverged = False
        self._kin_prev = None

    def _watching(self, e: int, phase: int) -> bool:
        return not self.found[e] and (self.protocol.table[e, K.EV_PHASES] & phase) != 0 and e != self.suspended

    def _locate(self, e: int, prev: dict, kin: dict, t_prev: float, t: float) -> float | None:
        """Fraction of the step where row e crosses zero in its direction, or None if it does not."""
        direction = float(self.protocol.table[e, K.EV_DIRECTION])
        y0, d0 = _watched(self.protocol, e, prev, t_prev)
        y1, d1 = _watched(self.protocol, e, kin, t)
        if not (direction * y0 < 0.0 and direction * y1 >= 0.0):   # kernels.crossed
            return None
        h = t - t_prev
        if self.protocol.table[e, K.EV_WATCH] == K.WATCH_TIME:   # located exactly
            return min(1.0, max(0.0, (float(self.protocol.params[e]) - t_prev) / h))
        return _crossing(direction * y0, direction * d0, direction * y1, direction * d1, h)

    def free_wrist(self, e: int, t: float) -> None:
        """Record release row e at t (the driver switches the wrist lock off)."""
        self.is_locked = False
        self.found[e], self.times[e] = True, t

    def done(self) -> bool:
        """Every row needed to stop is found (kernels.handle_crossings' rule)."""
        needed = self.protocol.table[:, K.EV_STOP] != 0
        return bool(needed.any() and self.found[needed].all())

    def add(self, t: float, q: np.ndarray, v: np.ndarray, a: np.ndarray, check: bool = True) -> bool:
        """Record a state; return False when the run should stop after this step."""
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))
                and np.max(np.abs(v)) < _DIVERGENCE_LIMIT):
            self.diverged = True
            return False
        kin = {k: float(x[0]) for k, x in self.model.kinematics(q, v, a).items()}
        prev, t_prev = self._kin_prev, (self.t[-1] if self.t else None)
        if t_prev is not None and t <= t_prev + 1e-13:
            # A restart (segment start) reports its start state again: same position and
            # velocity, accelerations of the new phase. Keep those for the next step only.
            self._kin_prev = kin
            return True
        table = self.protocol.table
        released = -1
        if check and prev is not None:
            h = t - t_prev
            phase = K.PHASE_LOCKED if self.is_locked else K.PHASE_FREE
            for e in range(table.shape[0]):
                if table[e, K.EV_ACTION] == K.ACTION_RELEASE and released < 0 and self._watching(e, phase):
                    s = self._locate(e, prev, kin, t_prev, t)
                    if s is not None:
                        if t_prev + s * h < t - 1e-12:
                            # Stop here: the driver redoes this step up to the crossing and releases.
                            self.pending_release = (e, t_prev + s * h)
                            return False
                        released = e   # at the step's end: keep the step, release after it
            for e in range(table.shape[0]):
                if table[e, K.EV_ACTION] == K.ACTION_RELEASE or not self._watching(e, phase):
                    continue
                s = self._locate(e, prev, kin, t_prev, t)
                if s is None:
                    continue
                if table[e, K.EV_GUARD] == K.GUARD_HEAD_BELOW_AXIS and not (
                        _hermite(prev["head_y"], prev["head_vy"], kin["head_y"], kin["head_vy"], h, s) < 0.0):
                    continue
                self.found[e], self.times[e], self.brackets[e] = True, t_prev + s * h, (prev, kin, s, h)
                if table[e, K.EV_ACTION] == K.ACTION_IMPACT:
                    self.t_stop = min(self.t_stop, self.times[e] + self.post_impact_s)
        self.t.append(t)
        self.q.append(q)
        self.v.append(v)
        self.locked.append(self.is_locked)
        self._kin_prev = kin
        if released >= 0:
            self.pending_release = (released, t)
            return False
        if self.done():
            return False
        return t < self.t_stop - 1e-12


def _at_event(bracket, name: str, rate: str) -> float:
    """A kinematic quantity at a located event, from its Hermite interpolant on the event's step."""
    prev, kin, s, h = bracket
    return _hermite(prev[name], prev[rate], kin[name], kin[rate], h, s)


def _impact_figures(bracket):
    """Hv and the head position at impact, from the Hermite interpolant of the head motion."""
    x, y = _at_event(bracket, "head_x", "head_vx"), _at_event(bracket, "head_y", "head_vy")
    vx, vy = _at_event(bracket, "head_vx", "head_ax"), _at_event(bracket, "head_vy", "head_ay")
    return math.hypot(vx, vy), (x, y)


# --- the driver -------------------------------------------------------------------------

def _settings(exu, dt_s: float):
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    ti = ss.timeIntegration
    ti.verboseMode = 0
    ti.generalizedAlpha.useNewmark = True       # trapezoidal rule: no numerical damping
    ti.generalizedAlpha.useIndex2Constraints = False
    ti.generalizedAlpha.newmarkBeta = 0.25
    ti.generalizedAlpha.newmarkGamma = 0.5
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    ti.newton.absoluteTolerance = 1e-10
    ti.newton.useModifiedNewton = True
    ti.adaptiveStep = True
    ti.minimumStepSize = dt_s / 64.0
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.newton.relativeTolerance = NEWTON_RELATIVE_TOLERANCE
    ss.staticSolver.newton.absoluteTolerance = 1e-10
    return ss


def default_axial_stiffness_n(club: Club) -> float:
    """The cable's default EA [N] for a club: min(1e7 N, 1e5 EI / L3^2)."""
    return min(DEFAULT_AXIAL_STIFFNESS_N, DEFAULT_AXIAL_TO_BENDING * club.shaft_ei_nm2 / club.shaft_length_m**2)


def _check_inputs(club, torque, robot, options, n_elements, dt_s, axial_stiffness_n):
    for name, value, kind in (("club", club, Club), ("torque", torque, (TrapezoidTorque, TorqueProfile)),
                              ("robot", robot, Robot), ("options", options, SimulationOptions)):
        if not isinstance(value, kind):
            raise SpecError(name, value, "a TrapezoidTorque or a TorqueProfile" if name == "torque"
                            else f"a {kind.__name__}")
    if isinstance(n_elements, bool) or not isinstance(n_elements, (int, np.integer)) or not 1 <= n_elements <= 256:
        raise SpecError("n_elements", n_elements, "an integer in [1, 256]")
    if not (isinstance(dt_s, (int, float)) and 1e-7 <= dt_s <= 1e-3):
        raise SpecError("dt_s", dt_s, "[1e-07, 0.001] s")
    if options.end_time_s / dt_s > 2_000_000:
        raise SpecError("dt_s", dt_s, f"[{options.end_time_s / 2e6:.3g}, 0.001] s for end_time_s = "
                                      f"{options.end_time_s:g} s (at most 2e6 steps)")
    if axial_stiffness_n is not None and not (isinstance(axial_stiffness_n, (int, float))
                                              and 0.0 < axial_stiffness_n <= 1e12):
        raise SpecError("axial_stiffness_n", axial_stiffness_n, "(0, 1e12] N")


def exact_protocol(club: Club, release) -> Protocol:
    """The swing protocol the exact engine runs: the compiled loop's (:func:`swing_protocol`).

    Its modal rows carry their deflection (``Protocol.signals``), which the engine watches
    directly; their modal weights (here of one mode) are not used.
    """
    return swing_protocol(release, shaft_modes(club, 1))


def simulate_exact(club: Club | None = None, torque: TrapezoidTorque | TorqueProfile | None = None,
                   robot: Robot | None = None, release=None, options: SimulationOptions | None = None, *,
                   n_elements: int = DEFAULT_N_ELEMENTS, dt_s: float = DEFAULT_DT_S,
                   axial_stiffness_n: float | None = None, protocol: Protocol | None = None) -> ExactSwing:
    """Swing the robot with a geometrically exact (ANCF) shaft; same protocol as ``simulate``.

    ``torque``: a TrapezoidTorque or any TorqueProfile (the steps land on its knots).
    ``options`` gives the start posture and shape, the end time and ``post_impact_s``; its
    ``dt_s`` and ``n_modes`` belong to the modal model and are not used: the exact engine's
    step is ``dt_s`` here and its discretisation ``n_elements``. ``axial_stiffness_n`` (EA)
    defaults to :func:`default_axial_stiffness_n`. ``protocol``: the event table (default
    :func:`exact_protocol` of the release rule; a modal row needs its ``signal``). The
    defaults are converged to ~1e-5 in Hv and 0.1 us in the release time for the paper's
    clubs (docs/exact-engine.md); one base-case swing takes some 3 s. Raises SpecError for a
    bad input; a swing whose solver fails returns status 'diverged' with the solver's message.
    """
    club = Club() if club is None else club
    torque = TrapezoidTorque() if torque is None else torque
    robot = Robot() if robot is None else robot
    release = DEFAULT_RELEASE if release is None else release
    options = SimulationOptions() if options is None else options
    _check_inputs(club, torque, robot, options, n_elements, dt_s, axial_stiffness_n)
    protocol = exact_protocol(club, release) if protocol is None else protocol
    for e, signal in enumerate(protocol.signals):
        if protocol.table[e, K.EV_WATCH] == K.WATCH_MODAL and signal is None:
            raise SpecError("protocol", protocol.names[e], "rows the exact engine can watch (a modal row needs "
                                                           "its EventRule.signal)")
    if isinstance(dt_s, int):
        dt_s = float(dt_s)
    ea = default_axial_stiffness_n(club) if axial_stiffness_n is None else float(axial_stiffness_n)
    exu = _import_exudyn()
    wall0 = time.perf_counter()
    printing = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        model = _Model(exu, robot, club, options, int(n_elements), ea)
        rec, message = _run(model, torque.profile(), protocol, options, dt_s)
    finally:
        exu.config.printToConsole = printing
    return _result(model, rec, message, torque.profile(), options, int(n_elements), dt_s, ea,
                   time.perf_counter() - wall0)


def _solve(model: _Model, ss, t0: float, t1: float, dt_s: float) -> None:
    """Integrate from t0 to t1 with steps as close to dt_s as divide the interval evenly."""
    steps = max(1, int(math.ceil((t1 - t0) / dt_s - 1e-9)))
    ss.timeIntegration.startTime = t0
    ss.timeIntegration.endTime = t1
    ss.timeIntegration.numberOfSteps = steps
    model.mbs.SolveDynamic(ss, solverType=model.exu.DynamicSolverType.GeneralizedAlpha,
                           updateInitialValues=True)


def _run(model: _Model, torque: TorqueProfile, protocol: Protocol, options: SimulationOptions, dt_s: float):
    """Static start shape, then the swing under the protocol's table; returns the recorder and a message."""
    exu, mbs = model.exu, model.mbs
    ss = _settings(exu, dt_s)
    rec = _Recorder(model, protocol, options.post_impact_s, options.end_time_s)
    breaks = sorted(b for b in set(torque.corner_times_s) | set(protocol.break_times_s) if 0.0 < b < options.end_time_s)

    def free_wrist(e, t):
        mbs.SetObjectParameter(model.lock, "activeConnector", False)
        rec.free_wrist(e, t)

    def post_step(mbs_, t):
        return rec.add(t, *model.read())

    stage = "the static solve of the start shape"
    try:
        if options.initial_shaft is InitialShaft.STATIC:
            # The club held still in the start posture: arm fixed, wrist locked, no torque.
            mbs.SetObjectParameter(model.hold, "activeConnector", True)
            mbs.SolveStatic(ss, updateInitialValues=True)
            mbs.SetObjectParameter(model.hold, "activeConnector", False)
            q, _, _ = model.read()
            model.set_initial(q, np.zeros_like(q))
        stage = "the swing"
        times, values = np.asarray(torque.times_s, dtype=float), np.asarray(torque.values_nm, dtype=float)
        model.torque = lambda t: K.uncompiled(K.torque_at)(float(t), times, values)   # TorqueProfile's formula
        rec.add(0.0, *model.read(), check=False)
        # A clock row at or before the start fires at once (kernels.run_protocol's rule).
        for e in range(protocol.table.shape[0]):
            if (protocol.table[e, K.EV_WATCH] == K.WATCH_TIME and protocol.params[e] <= 0.0
                    and (protocol.table[e, K.EV_PHASES] & K.PHASE_LOCKED) != 0):
                if protocol.table[e, K.EV_ACTION] == K.ACTION_RELEASE:
                    free_wrist(e, 0.0)
                rec.found[e], rec.times[e] = True, 0.0
        mbs.SetPostStepUserFunction(post_step)
        t = 0.0
        while t < rec.t_stop - 1e-12 and not rec.diverged:
            t_next = min([b for b in breaks if b > t + 1e-12] + [rec.t_stop])
            _solve(model, ss, t, t_next, dt_s)
            t = rec.t[-1]
            if rec.diverged:
                break
            if rec.pending_release is not None:
                # Redo the last step up to the located crossing, then free the wrist there.
                (e, t_c), rec.pending_release = rec.pending_release, None
                if t_c > t + 1e-12:
                    model.set_initial(rec.q[-1], rec.v[-1])
                    rec.suspended = e
                    _solve(model, ss, t, t_c, t_c - t)
                    rec.suspended = -1
                t = rec.t[-1]
                free_wrist(e, t)
                continue
            if rec.done():
                break
    except exu.SolverError as exc:  # Newton failed even with the reduced step
        rec.diverged = True
        where = f" at t = {rec.t[-1]:.4f} s" if rec.t else ""
        return rec, f"the solver failed in {stage}{where} ({exc})"
    finally:
        mbs.SetPostStepUserFunction(0)
    return rec, ""


def _row(protocol: Protocol, name: str) -> int:
    return protocol.names.index(name) if name in protocol.names else -1


def _result(model: _Model, rec: _Recorder, message: str, torque: TorqueProfile, options: SimulationOptions,
            n_elements: int, dt_s: float, ea: float, wall_s: float) -> ExactSwing:
    if not rec.t:  # nothing was integrated (the static solve failed)
        rec.add(0.0, *model.read(), check=False)
    Q, V = np.array(rec.q), np.array(rec.v)
    t = np.array(rec.t)
    kin = model.kinematics(Q, V)
    ke, pg, pe, tension = model.energies(Q, V)
    tq = np.array([torque(x) for x in t])
    # Shoulder work, trapezoidal in theta1 (the discrete work of the trapezoidal rule).
    work = np.concatenate([[0.0], np.cumsum(0.5 * (tq[1:] + tq[:-1]) * np.diff(kin["theta1"]))])
    total = ke + pg + pe
    balance = total - total[0] - work
    hist = {
        "time_s": t, "theta1_rad": kin["theta1"], "theta2_rad": kin["theta2"],
        "omega1_rad_s": kin["omega1"], "omega2_rad_s": kin["omega2"],
        "tip_deflection_m": kin["y_tip"], "head_deflection_m": kin["y_head"], "tip_slope_rad": kin["tip_slope"],
        "tip_deflection_rate_mps": kin["yd_tip"],
        "head_x_m": kin["head_x"], "head_y_m": kin["head_y"],
        "head_speed_mps": np.hypot(kin["head_vx"], kin["head_vy"]), "torque_nm": tq,
        "kinetic_energy_j": ke, "gravity_energy_j": pg, "strain_energy_j": pe,
        "total_energy_j": total, "work_j": work, "root_tension_n": tension,
        "wrist_locked": np.array(rec.locked, dtype=float),
    }
    for a in hist.values():
        a.flags.writeable = False
    nan = math.nan
    protocol = rec.protocol
    rel, th, imp = (_row(protocol, name) for name in (RELEASE, THETA_IM, IMPACT))

    def time_of(e):
        return float(rec.times[e]) if e >= 0 else nan

    impact = imp >= 0 and rec.found[imp]
    hv, head_pos = _impact_figures(rec.brackets[imp]) if impact else (nan, (nan, nan))
    theta_im = _at_event(rec.brackets[th], "theta1", "omega1") if th >= 0 and rec.found[th] else nan
    swing = t <= (time_of(imp) if impact else math.inf)   # the extremes are those of the swing up to impact
    verdict = classify(diverged=rec.diverged, release_time_s=time_of(rel), impact_time_s=time_of(imp),
                       theta_im_time_s=time_of(th), energy_error=nan, releases=protocol.releases,
                       end_time_s=options.end_time_s, last_time_s=t[-1], divergence=message)
    return ExactSwing(
        status=verdict.status().value, message=verdict.message(),
        release_time_s=time_of(rel), impact_time_s=time_of(imp),
        theta_im_time_s=time_of(th), head_speed_mps=hv, theta_im_rad=theta_im,
        head_position_m=head_pos,
        max_tip_deflection_m=float(np.max(np.abs(kin["y_tip"][swing]))),
        max_tip_slope_rad=float(np.max(np.abs(kin["tip_slope"][swing]))),
        energy_drift_j=float(np.max(np.abs(balance))),
        n_elements=n_elements, dt_s=dt_s, axial_stiffness_n=ea, wall_time_s=wall_s,
        histories=MappingProxyType(hist))


__all__ = ["ExactSwing", "simulate_exact", "exact_protocol", "default_axial_stiffness_n", "HISTORY_UNITS",
           "DEFAULT_N_ELEMENTS", "DEFAULT_DT_S"]
