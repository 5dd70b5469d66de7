"""SwingResult: an immutable, self-describing record of one simulated swing."""

from __future__ import annotations

import csv
import enum
import functools
import io
import json
import math
import os
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

from . import kernels as K
from .dynamics import SystemArrays
from .files import atomic_write
from .modes import ShaftModes
from .specs import Club, ReleaseRule, Robot, SimulationOptions, TrapezoidTorque


class SwingStatus(str, enum.Enum):
    """Why a run ended."""

    IMPACT = "impact"
    NEVER_RELEASED = "never_released"
    NO_IMPACT = "no_impact"
    DIVERGED = "diverged"


@dataclass(frozen=True)
class SwingEvent:
    """A located event: its time and the full state there (read-only)."""

    name: str
    time_s: float
    state: np.ndarray = field(repr=False)


# name -> unit of every time history a result offers.
HISTORY_UNITS: Mapping[str, str] = MappingProxyType({
    "time_s": "s",
    "theta1_rad": "rad", "theta2_rad": "rad",
    "omega1_rad_s": "rad/s", "omega2_rad_s": "rad/s",
    "tip_deflection_m": "m", "head_deflection_m": "m",
    "head_x_m": "m", "head_y_m": "m", "head_speed_mps": "m/s",
    "torque_nm": "N m",
    "kinetic_energy_j": "J", "gravity_energy_j": "J", "strain_energy_j": "J",
    "total_energy_j": "J", "work_j": "J",
    "wrist_locked": "-",
})


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class SwingResult:
    """One swing: inputs, events, headline figures and time histories with units.

    ``head_speed_mps`` (Hv) is the head-centre speed in the fixed frame at impact;
    ``theta_im_rad`` the arm angle when theta1 = theta2 (NaN when not reached). Modal
    coordinates ``q{i}_m`` and their rates ``q{i}dot_mps`` are histories too.
    """

    robot: Robot
    club: Club
    torque: TrapezoidTorque
    release: ReleaseRule
    options: SimulationOptions
    method: str
    status: SwingStatus
    message: str
    events: Mapping[str, SwingEvent]
    natural_frequencies_hz: tuple[float, ...]
    time_s: np.ndarray = field(repr=False)
    states: np.ndarray = field(repr=False)
    wrist_locked: np.ndarray = field(repr=False)
    _arrays: SystemArrays = field(repr=False)
    modes: ShaftModes = field(repr=False)

    # --- headline figures -------------------------------------------------------------
    def _event_time(self, name: str) -> float:
        ev = self.events.get(name)
        return math.nan if ev is None else ev.time_s

    @property
    def release_time_s(self) -> float:
        return self._event_time("release")

    @property
    def impact_time_s(self) -> float:
        return self._event_time("impact")

    @property
    def theta_im_time_s(self) -> float:
        return self._event_time("theta_im")

    @property
    def theta_im_rad(self) -> float:
        ev = self.events.get("theta_im")
        return math.nan if ev is None else float(ev.state[0])

    @functools.cached_property
    def _impact_kinematics(self) -> tuple[float, float, float, float]:
        ev = self.events.get("impact")
        if ev is None:
            return (math.nan,) * 4
        return K.head_kinematics(ev.state, self._arrays.constants, self._arrays.head_deflection)

    @property
    def head_speed_mps(self) -> float:
        """Hv: head-centre speed at impact in the fixed frame [m/s] (NaN without impact)."""
        _, _, vx, vy = self._impact_kinematics
        return math.hypot(vx, vy)

    @property
    def head_position_m(self) -> tuple[float, float]:
        """Head-centre (X0, Y0) at impact [m]."""
        x, y, _, _ = self._impact_kinematics
        return (x, y)

    @property
    def n_modes(self) -> int:
        return self.options.n_modes

    # --- histories ---------------------------------------------------------------------
    @functools.cached_property
    def histories(self) -> Mapping[str, np.ndarray]:
        """All time histories by name (units in HISTORY_UNITS, plus q{i}_m and q{i}dot_mps)."""
        a = self._arrays
        n = a.n_modes
        m = 2 + n
        ys = self.states
        q, qd = ys[:, 2:m], ys[:, m + 2:2 * m]
        energies = K.history_energies(np.ascontiguousarray(ys), *a.energy_args)
        head = np.array([K.head_kinematics(row, a.constants, a.head_deflection) for row in ys]).reshape(-1, 4)
        torque = np.array([K.shoulder_torque(t, a.constants) for t in self.time_s])
        out: dict[str, np.ndarray] = {
            "time_s": self.time_s,
            "theta1_rad": ys[:, 0], "theta2_rad": ys[:, 1],
            "omega1_rad_s": ys[:, m], "omega2_rad_s": ys[:, m + 1],
            "tip_deflection_m": q @ a.tip_deflection, "head_deflection_m": q @ a.head_deflection,
            "head_x_m": head[:, 0], "head_y_m": head[:, 1], "head_speed_mps": np.hypot(head[:, 2], head[:, 3]),
            "torque_nm": torque,
            "kinetic_energy_j": energies[:, 0], "gravity_energy_j": energies[:, 1],
            "strain_energy_j": energies[:, 2], "total_energy_j": energies.sum(axis=1),
            "work_j": ys[:, 2 * m],
            "wrist_locked": self.wrist_locked.astype(float),
        }
        for i in range(n):
            out[f"q{i + 1}_m"] = q[:, i]
            out[f"q{i + 1}dot_mps"] = qd[:, i]
        return MappingProxyType({k: _readonly(v) for k, v in out.items()})

    @staticmethod
    def unit_of(name: str) -> str:
        if name in HISTORY_UNITS:
            return HISTORY_UNITS[name]
        if name.startswith("q") and name.endswith("dot_mps"):
            return "m/s"
        if name.startswith("q") and name.endswith("_m"):
            return "m"
        raise KeyError(f"unknown history {name!r}; known: {', '.join(HISTORY_UNITS)}, q<i>_m, q<i>dot_mps")

    def history(self, name: str) -> np.ndarray:
        """One time history by name; an unknown name lists the valid ones."""
        h = self.histories
        if name not in h:
            raise KeyError(f"unknown history {name!r}; known: {', '.join(h)}")
        return h[name]

    # --- export ------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The headline figures as plain JSON-ready values."""
        def num(x: float) -> float | None:
            return None if x is None or not math.isfinite(x) else float(x)
        hx, hy = self.head_position_m
        return {
            "status": self.status.value,
            "message": self.message,
            "method": self.method,
            "head_speed_mps": num(self.head_speed_mps),
            "release_time_s": num(self.release_time_s),
            "impact_time_s": num(self.impact_time_s),
            "theta_im_rad": num(self.theta_im_rad),
            "theta_im_time_s": num(self.theta_im_time_s),
            "head_position_m": None if num(hx) is None else [float(hx), float(hy)],
            "natural_frequencies_hz": [float(f) for f in self.natural_frequencies_hz],
            "natural_frequencies_cpm": [float(f) * 60.0 for f in self.natural_frequencies_hz],
            "inputs": {
                "robot": _spec_dict(self.robot), "club": _spec_dict(self.club),
                "club_moment_of_inertia_kgm2": self.club.moment_of_inertia_kgm2,
                "torque": _spec_dict(self.torque), "release": _release_dict(self.release),
                "options": _spec_dict(self.options),
            },
        }

    def to_json(self, path: str | os.PathLike, *, include_histories: bool = False) -> None:
        """Write the summary (and optionally the histories) as JSON, atomically."""
        data = self.summary()
        if include_histories:
            data["histories"] = {k: v.tolist() for k, v in self.histories.items()}
            data["history_units"] = {k: self.unit_of(k) for k in self.histories}
        atomic_write(path, json.dumps(data, indent=2) + "\n")

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write every time history as CSV, units in the column names ("theta1 [rad]")."""
        h = self.histories
        names = list(h)
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([f"{n} [{self.unit_of(n)}]" for n in names])
        w.writerows(np.column_stack([h[n] for n in names]).tolist())
        atomic_write(path, buf.getvalue())


def _spec_dict(spec: Any) -> dict[str, Any]:
    from dataclasses import asdict
    return {k: (v.value if isinstance(v, enum.Enum) else v) for k, v in asdict(spec).items()}


def _release_dict(rule: ReleaseRule) -> dict[str, Any]:
    return {"rule": type(rule).__name__, **_spec_dict(rule)}
