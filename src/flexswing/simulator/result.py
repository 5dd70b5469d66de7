"""SwingResult: an immutable, self-describing record of one simulated swing that stands alone.

A result holds its inputs, its events, its status with a message, its headline figures
and its time histories with units, and each step's own interpolant (dense output:
:meth:`SwingResult.at`); it calls no kernel, so it can be written to JSON and rebuilt from
it (:meth:`SwingResult.to_dict` / :meth:`SwingResult.from_dict`). What it keeps is a
choice made when simulating: every step (the default) or the events only (sweeps).
"""

from __future__ import annotations

import csv
import enum
import io
import json
import math
import os
from dataclasses import asdict, dataclass, field
from types import MappingProxyType, SimpleNamespace
from typing import Any, Callable, Mapping

import numpy as np

from flexswing.core import kernels as K
from flexswing.common.files import atomic_write, open_input
from .integrators import RK4, ExactEngine, Integrator, integrator_from_dict
from flexswing.common.numerics import finite_float, readonly
from flexswing.core.impact import ball_speed_mps, efficiency_index
from flexswing.core.specs import Club, ReleaseRule, Robot, SimulationOptions, SpecError
from flexswing.core.torque import Torque, torque_from_dict, torque_to_dict
from .delivery import (DELIVERY_COLUMNS, DELIVERY_KEYS, DELIVERY_SHOWN, Delivery, float_or_nan,  # noqa: F401
                       delivery_cell, delivery_of)


class SwingStatus(str, enum.Enum):
    """Why a run ended."""

    IMPACT = "impact"
    NEVER_RELEASED = "never_released"
    NO_IMPACT = "no_impact"
    DIVERGED = "diverged"
    INACCURATE = "inaccurate"   # the energy balance is off by more than ENERGY_TOLERANCE: the step is too coarse


class Keep(str, enum.Enum):
    """What a result keeps: every step (histories and dense output) or the events only."""

    STEPS = "steps"
    EVENTS = "events"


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
    "tip_slope_rad": "rad", "tip_deflection_rate_mps": "m/s",
    "root_tension_n": "N",   # the exact engine's
})


# --- CSV: one header convention ("theta1 [rad]") and numbers without float noise -------------
CSV_SIGNIFICANT_DIGITS = 12

# the unit of a history -> the suffix its name carries ("theta1_rad" -> "theta1", unit rad)
_NAME_SUFFIX = {"s": "_s", "rad": "_rad", "rad/s": "_rad_s", "m": "_m", "m/s": "_mps", "N m": "_nm", "J": "_j",
                "N": "_n"}


def csv_number(x: float) -> str:
    """A float as a CSV cell: rounded to CSV_SIGNIFICANT_DIGITS (12) significant digits, then written
    as the shortest text that reads back as that value, so that float noise from sums of steps
    does not show (0.30000000000000004 -> "0.3"); "nan", "inf" and "-inf" as Python writes them.

    Twelve digits are far beyond what a simulated swing is accurate to (its JSON keeps every digit).
    """
    x = float(x)
    if not math.isfinite(x):
        return repr(x)
    return repr(float(f"{x:.{CSV_SIGNIFICANT_DIGITS}g}"))


def csv_cell(value: Any) -> Any:
    """A table value as a CSV cell: floats by :func:`csv_number`, booleans as True/False, None empty."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (float, np.floating)):
        return csv_number(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


def csv_column(name: str, unit: str) -> str:
    """The CSV header cell of a quantity, "name [unit]", the unit suffix of a history name dropped:
    ("theta1_rad", "rad") -> "theta1 [rad]", ("head_speed_mps", "m/s") -> "head_speed [m/s]",
    ("wrist_locked", "-") -> "wrist_locked [-]"."""
    suffix = _NAME_SUFFIX.get(unit)
    if suffix and name.endswith(suffix) and len(name) > len(suffix):
        name = name[:-len(suffix)]
    return f"{name} [{unit}]"


@dataclass(frozen=True, eq=False)
class DenseOutput:
    """Each step's own interpolant: step j covers [time_s[j], time_s[j + 1]] as t = time_s[j] + s h_j."""

    kind: int                  # kernels.INTEGRATOR_*
    time_s: np.ndarray         # (k,)
    coefficients: np.ndarray   # (k - 1, rows, dim)
    step_s: np.ndarray         # (k - 1,)

    def state_at(self, t_s: float) -> np.ndarray:
        t = float(t_s)
        ts = self.time_s
        if not ts[0] <= t <= ts[-1]:
            raise ValueError(f"t = {t!r} s is outside the swing's [{ts[0]:g}, {ts[-1]:.6g}] s")
        j = min(max(int(np.searchsorted(ts, t, side="right")) - 1, 0), self.step_s.shape[0] - 1)
        out = np.empty(self.coefficients.shape[2])
        K.uncompiled(K.interpolate)(self.kind, self.coefficients[j], self.step_s[j], (t - ts[j]) / self.step_s[j], out)
        return out


@dataclass(frozen=True, eq=False)
class SwingResult:
    """One swing: inputs, events, status, headline figures, and time histories with units.

    ``head_speed_mps`` (Hv) is the head-centre speed at impact in the fixed frame (NaN
    without impact); ``ball_speed_mps`` the ball's speed from a collinear impact with the
    head at Hv (:func:`~flexswing.core.impact.ball_speed_mps`, e = ``options.cor``; NaN
    without impact); ``theta_im_rad`` the arm angle when theta1 = theta2 after the release
    (NaN when not reached). Modal coordinates ``q{i}_m`` and their rates ``q{i}dot_mps``
    are histories too. With ``keep="events"`` there are no histories and no dense output.
    ``max_tip_deflection_m`` and ``max_tip_slope_rad`` are the largest |tip deflection| and
    |tip slope| up to impact; ``warnings`` say when they leave the range where the shaft
    model was validated (:mod:`flexswing.core.validity`). A swing of the exact engine has no
    modal states: its events' states are (theta1, theta2, omega1, omega2), and no dense output.
    """

    robot: Robot
    club: Club
    torque: Torque
    release: ReleaseRule
    options: SimulationOptions
    integrator: Integrator
    status: SwingStatus
    message: str
    events: Mapping[str, SwingEvent]
    head_speed_mps: float
    head_position_m: tuple[float, float]
    natural_frequencies_hz: tuple[float, ...]
    stored_histories: Mapping[str, np.ndarray] | None = field(repr=False)
    states: np.ndarray = field(repr=False)
    dense: DenseOutput | None = field(repr=False, default=None)
    steps: int = 0
    history_source: Callable[[], Mapping[str, np.ndarray]] | None = field(repr=False, default=None, compare=False)
    max_tip_deflection_m: float = math.nan
    max_tip_slope_rad: float = math.nan
    warnings: tuple[str, ...] = ()
    energy_error: float = math.nan   # (E - E0 - W) / max(|W|, kinetic energy, 1 mJ) at the impact (or the end)
    stored_delivery: Delivery | None = field(repr=False, default=None, compare=False)
    # the loop's own most negative tip deflection at its steps up to the release (or impact) and its time
    # (integrators.RawSwing): the largest lag of a modal result that kept the events only
    least_tip_deflection_m: float = field(repr=False, default=math.nan, compare=False)
    least_tip_deflection_time_s: float = field(repr=False, default=math.nan, compare=False)

    @property
    def histories(self) -> Mapping[str, np.ndarray]:
        """All time histories by name (units in HISTORY_UNITS, plus q{i}_m and q{i}dot_mps).

        Computed on first use from the states (``history_source``, given by the swing that
        made the result) and kept; a result read from JSON carries them already.
        """
        if self.stored_histories is None:
            computed = self.history_source() if self.history_source is not None else {}
            object.__setattr__(self, "stored_histories", MappingProxyType(dict(computed)))
        return self.stored_histories

    # --- headline figures -------------------------------------------------------------
    @property
    def delivery(self) -> Delivery:
        """The delivery at impact in a fitter's words (:class:`Delivery`), computed once on first use.

        The figures at impact are the impact row's (:meth:`impact_row`: the tip deflection, the
        tip slope and the tip deflection rate there); the largest lag is the histories'. A
        result that kept the events only has its impact figures from the impact event's state
        and its largest lag from the loop's own read-out at the same steps
        (``least_tip_deflection_m``; NaN without one: the exact engine's); one read from JSON
        without histories, the figures it was written with. :func:`delivery_of` makes them, as it
        makes the batched loop's.
        """
        if self.stored_delivery is None:
            object.__setattr__(self, "stored_delivery", self._compute_delivery())
        return self.stored_delivery

    def _compute_delivery(self) -> Delivery:
        row = self.impact_row() if self.histories else self._modal_impact_row(locked=0.0)
        least, least_t = self.least_tip_deflection_m, self.least_tip_deflection_time_s
        h = self.histories
        if "tip_deflection_m" in h and h["time_s"].size:   # from the samples
            release, impact = self.release_time_s, self.impact_time_s
            # (the same stretch as the loops' kernels.lag_window_end: a kept release is never after the impact)
            end = release if math.isfinite(release) else impact if math.isfinite(impact) else math.inf
            before = h["time_s"] <= end
            least, least_t = math.nan, math.nan
            if before.any():
                y = h["tip_deflection_m"][before]
                j = int(np.argmin(y))
                least, least_t = float(y[j]), float(h["time_s"][before][j])
        return delivery_of(row or {}, least, least_t, self.release_time_s, self.impact_time_s)

    def _event_time(self, name: str) -> float:
        ev = self.events.get(name)
        return math.nan if ev is None else ev.time_s

    @property
    def method(self) -> str:
        """'rk4', 'adaptive' or 'exact' (the integrator's family, as the command line names it)."""
        if isinstance(self.integrator, ExactEngine):
            return "exact"
        return "rk4" if isinstance(self.integrator, RK4) else "adaptive"

    @property
    def shaft_model(self) -> str:
        """'linear', 'stiffened' or 'exact'."""
        return self.options.shaft_model.value

    @property
    def ball_speed_mps(self) -> float:
        """The ball's speed [m/s] after a collinear impact of the head at Hv (NaN without impact):
        Hv (1 + e) M / (M + m_ball), M the club's head mass, e ``options.cor``
        (:func:`flexswing.core.impact.ball_speed_mps`)."""
        return ball_speed_mps(self.head_speed_mps, self.club.head_mass_kg, self.options.cor)

    @property
    def shoulder_work_at_impact_j(self) -> float:
        """The shoulder torque's work [J] from the start to the impact (NaN without impact): a modal
        swing's ``work_j`` state at the impact event, the exact engine's ``work_j`` history at the
        impact instant (:meth:`impact_row`)."""
        ev = self.events.get("impact")
        if ev is None:
            return math.nan
        if not isinstance(self.integrator, ExactEngine) and ev.state.shape == (len(self.state_names()),):
            return float(ev.state[-1])
        row = self.impact_row()
        return math.nan if row is None or "work_j" not in row else float(row["work_j"])

    @property
    def efficiency(self) -> float:
        """The efficiency index: the head's kinetic energy at impact (M Hv^2 / 2, the head a point mass
        as the ball speed has it) over the shoulder's work up to impact
        (:func:`flexswing.core.impact.efficiency_index`); NaN without impact."""
        return efficiency_index(self.head_speed_mps, self.club.head_mass_kg, self.shoulder_work_at_impact_j)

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

    @property
    def theta_im_after_impact(self) -> bool:
        """Whether theta1 = theta2 came only after the impact (kept for the planner's continuity;
        the posture at impact is then the arm's lead, not a catch-up)."""
        return (math.isfinite(self.theta_im_time_s) and math.isfinite(self.impact_time_s)
                and self.theta_im_time_s > self.impact_time_s)

    @property
    def n_modes(self) -> int:
        return self.options.n_modes

    @property
    def time_s(self) -> np.ndarray:
        """Sample times [s] (the dense output's, or the histories' for a result read from JSON)."""
        if self.dense is not None:
            return self.dense.time_s
        return self.histories["time_s"] if "time_s" in self.histories else np.zeros(0)

    @property
    def wrist_locked(self) -> np.ndarray:
        """Whether the wrist was braked at each sample (read-only)."""
        h = self.histories
        return readonly(h["wrist_locked"] if "wrist_locked" in h else np.zeros(0), dtype=bool)

    # --- histories and dense output -----------------------------------------------------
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
            known = ", ".join(h) if h else "none: this result kept the events only"
            raise KeyError(f"unknown history {name!r}; known: {known}")
        return h[name]

    def state_names(self) -> tuple[str, ...]:
        """Names of the state vector's entries, as :meth:`at` returns them."""
        if isinstance(self.integrator, ExactEngine):
            return ("theta1_rad", "theta2_rad", "omega1_rad_s", "omega2_rad_s")
        n = self.n_modes
        return (("theta1_rad", "theta2_rad") + tuple(f"q{i + 1}_m" for i in range(n))
                + ("omega1_rad_s", "omega2_rad_s") + tuple(f"q{i + 1}dot_mps" for i in range(n)) + ("work_j",))

    def at(self, t_s):
        """The state at time(s) t_s [s] from the step's own interpolant (see :meth:`state_names`).

        A scalar gives shape (dim,), an array shape (len, dim). Needs ``keep="steps"``.
        """
        if self.dense is None:
            why = ("the exact engine's results have none" if isinstance(self.integrator, ExactEngine)
                   else "this result kept the events only (keep='events')")
            raise ValueError(f"{why}: it has no dense output")
        if np.ndim(t_s) == 0:
            return self.dense.state_at(float(t_s))
        return np.array([self.dense.state_at(float(t)) for t in np.asarray(t_s, dtype=float)])

    # --- export ------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The headline figures as plain JSON-ready values."""
        hx, hy = self.head_position_m
        return {
            "status": self.status.value,
            "message": self.message,
            "method": self.method,
            "head_speed_mps": finite_float(self.head_speed_mps),
            "ball_speed_mps": finite_float(self.ball_speed_mps),
            "efficiency": finite_float(self.efficiency),
            "release_time_s": finite_float(self.release_time_s),
            "impact_time_s": finite_float(self.impact_time_s),
            "theta_im_rad": finite_float(self.theta_im_rad),
            "theta_im_time_s": finite_float(self.theta_im_time_s),
            "theta_im_after_impact": self.theta_im_after_impact,
            "head_position_m": None if finite_float(hx) is None else [float(hx), float(hy)],
            "shaft_model": self.shaft_model,
            "max_tip_deflection_m": finite_float(self.max_tip_deflection_m),
            "max_tip_deflection_fraction": finite_float(self.max_tip_deflection_m / self.club.shaft_length_m),
            "max_tip_slope_rad": finite_float(self.max_tip_slope_rad),
            **self.delivery.summary(),
            "energy_error": finite_float(self.energy_error),
            "warnings": list(self.warnings),
            "natural_frequencies_hz": [float(f) for f in self.natural_frequencies_hz],
            "natural_frequencies_cpm": [float(f) * 60.0 for f in self.natural_frequencies_hz],
            "inputs": {
                "robot": spec_dict(self.robot), "club": spec_dict(self.club),
                "club_moment_of_inertia_kgm2": self.club.moment_of_inertia_kgm2,
                "torque": _torque_summary(self.torque), "release": release_dict(self.release),
                "options": spec_dict(self.options), "integrator": self.integrator.to_dict(),
            },
        }

    def to_dict(self, *, include_histories: bool = True) -> dict[str, Any]:
        """Everything needed to rebuild the result (:meth:`from_dict`), JSON-ready."""
        data = self.summary()
        data["events"] = {name: {"time_s": ev.time_s, "state": ev.state.tolist()} for name, ev in self.events.items()}
        data["steps"] = self.steps
        if include_histories and self.histories:
            data["histories"] = {k: v.tolist() for k, v in self.histories.items()}
            data["history_units"] = {k: self.unit_of(k) for k in self.histories}
            data["states"] = self.states.tolist()
            if self.dense is not None:
                data["dense_output"] = {"kind": self.dense.kind, "coefficients": self.dense.coefficients.tolist(),
                                        "step_s": self.dense.step_s.tolist()}
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "SwingResult":
        """Rebuild a result from :meth:`to_dict`'s data (or a JSON file's)."""
        inputs = data["inputs"]
        histories = {k: readonly(np.asarray(v, dtype=float)) for k, v in data.get("histories", {}).items()}
        states = readonly(np.asarray(data.get("states", []), dtype=float))
        dense = None
        if "dense_output" in data and histories:
            d = data["dense_output"]
            dense = DenseOutput(int(d["kind"]), histories["time_s"], readonly(np.asarray(d["coefficients"], float)),
                                readonly(np.asarray(d["step_s"], float)))
        events = {name: SwingEvent(name, float(ev["time_s"]), readonly(np.asarray(ev["state"], float)))
                  for name, ev in data.get("events", {}).items()}
        hp = data.get("head_position_m")
        hv = data.get("head_speed_mps")
        club = {k: v for k, v in inputs["club"].items()}
        return cls(
            robot=Robot.from_dict(inputs["robot"]), club=Club.from_dict(club),
            torque=torque_from_dict(inputs["torque"]), release=release_from_dict(inputs["release"]),
            options=SimulationOptions.from_dict(inputs["options"]),
            integrator=integrator_from_dict(inputs.get("integrator", {"name": "rk4"})),
            status=SwingStatus(data["status"]), message=str(data["message"]), events=MappingProxyType(events),
            head_speed_mps=math.nan if hv is None else float(hv),
            head_position_m=(math.nan, math.nan) if hp is None else (float(hp[0]), float(hp[1])),
            natural_frequencies_hz=tuple(float(f) for f in data.get("natural_frequencies_hz", [])),
            stored_histories=MappingProxyType(histories), states=states, dense=dense, steps=int(data.get("steps", 0)),
            max_tip_deflection_m=float_or_nan(data.get("max_tip_deflection_m")),
            max_tip_slope_rad=float_or_nan(data.get("max_tip_slope_rad")),
            warnings=tuple(str(w) for w in data.get("warnings", ())),
            energy_error=float_or_nan(data.get("energy_error")),
            stored_delivery=Delivery.from_summary(data) if any(k in data for k in DELIVERY_KEYS) else None)

    def to_json(self, path: str | os.PathLike, *, include_histories: bool = False) -> None:
        """Write the summary (and optionally the histories and dense output) as JSON, atomically."""
        data = self.to_dict(include_histories=include_histories) if include_histories else self.summary()
        atomic_write(path, json.dumps(data, indent=2) + "\n")

    @classmethod
    def from_json(cls, path: str | os.PathLike) -> "SwingResult":
        """Read a result written by :meth:`to_json` (with histories for a full round trip)."""
        with open_input(path, text=True) as fh:
            return cls.from_dict(json.load(fh))

    def impact_row(self) -> dict[str, float] | None:
        """Every time history at the impact instant (same names as :attr:`histories`), or None
        without an impact or without histories.

        A modal swing's row is computed from the impact event's own state, by the same function
        that computes the histories from the steps, so its ``head_speed_mps`` is
        :attr:`head_speed_mps` and its angles the event's; the wrist's state is the one of
        the last step before the impact. The exact engine's (which has no modal state) is
        interpolated linearly between its steps, as its events are, but for the head's speed and
        position, which are the engine's own at impact (:attr:`head_speed_mps`, :attr:`head_position_m`).
        """
        ev = self.events.get("impact")
        h = self.histories
        if ev is None or "time_s" not in h or h["time_s"].size == 0:
            return None
        t = float(ev.time_s)
        ts = h["time_s"]
        before = max(int(np.searchsorted(ts, t, side="right")) - 1, 0)
        locked = h["wrist_locked"][before] if "wrist_locked" in h else 0.0
        row = self._modal_impact_row(locked)
        if row is not None:
            return {name: row[name] if name in row else float(np.interp(t, ts, h[name])) for name in h}
        row = {name: float(np.interp(t, ts, v)) for name, v in h.items()}
        row["time_s"] = t
        if "wrist_locked" in row:
            row["wrist_locked"] = float(locked)
        # the headline figures at impact are the engine's own
        for name, value in (("head_speed_mps", self.head_speed_mps), ("head_x_m", self.head_position_m[0]),
                            ("head_y_m", self.head_position_m[1])):
            if name in row and math.isfinite(value):
                row[name] = float(value)
        return row

    def _modal_impact_row(self, locked: float) -> dict[str, float] | None:
        """A modal swing's histories at impact from the impact event's own state (the wrist braked
        when ``locked`` > 0.5), by the function that computes the histories; None without an
        impact, or on the exact engine (which has no modal state)."""
        ev = self.events.get("impact")
        if ev is None or isinstance(self.integrator, ExactEngine) or self.states.ndim != 2 \
                or ev.state.shape != self.states.shape[1:]:
            return None
        from flexswing.simulator.dynamics import swing_system, with_torque
        from flexswing.simulator.histories import history_table

        _, system = swing_system(self.robot, self.club, self.options)
        one = SimpleNamespace(time_s=np.array([float(ev.time_s)]), states=np.asarray(ev.state, float)[None, :],
                              wrist_locked=np.array([bool(locked > 0.5)]))
        return {name: float(v[0]) for name, v in history_table(one, with_torque(system, self.torque)).items()}

    def history_at(self, name: str, times_s) -> np.ndarray:
        """The history ``name`` at ``times_s`` [s] (within the run), linear between the rows of
        :meth:`histories_with_impact`: the stored steps and the impact's own row, so that a time at the
        impact gives its figure (Hv, the tip deflection there) exactly. Needs the histories."""
        h = self.histories_with_impact()
        return np.interp(np.asarray(times_s, float), h["time_s"], h[name])

    def histories_with_impact(self) -> dict[str, np.ndarray]:
        """The time histories with a row at the impact instant (:meth:`impact_row`) inserted in time
        order: what :meth:`to_csv` writes. The steps themselves (:attr:`histories`, the dense
        output, the JSON) are left as integrated. No row is added without an impact, or where a
        step already lies on the impact (within 1e-12 s, which the CSV's 12 digits could not tell apart).
        """
        h = {name: np.asarray(v) for name, v in self.histories.items()}
        row = self.impact_row()
        if row is None:
            return h
        ts = h["time_s"]
        t = row["time_s"]
        j = int(np.searchsorted(ts, t))
        if any(abs(ts[k] - t) <= 1.0e-12 * max(1.0, abs(t)) for k in (j - 1, j) if 0 <= k < ts.size):
            return h
        return {name: np.insert(np.asarray(v, dtype=float), j, row[name]) for name, v in h.items()}

    def to_csv(self, path: str | os.PathLike) -> None:
        """Write every time history as CSV: a header of quantities with units ("time [s]",
        "theta1 [rad]", "head_speed [m/s]"), one row per step plus a row at the impact instant
        (:meth:`histories_with_impact`), numbers to 12 significant digits (:func:`csv_number`)."""
        h = self.histories_with_impact()
        names = list(h)
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow([csv_column(n, self.unit_of(n)) for n in names])
        w.writerows([csv_number(x) for x in row] for row in np.column_stack([h[n] for n in names]))
        atomic_write(path, buf.getvalue())


def spec_dict(spec: Any) -> dict[str, Any]:
    """A frozen spec as plain JSON-ready values (enums by value)."""
    return {k: (v.value if isinstance(v, enum.Enum) else v) for k, v in asdict(spec).items()}


def _torque_summary(torque: Torque) -> dict[str, Any]:
    d = torque_to_dict(torque)
    return {k: v for k, v in d.items() if k != "shape"} if d.get("shape") == "trapezoid" else d


def release_dict(rule: ReleaseRule) -> dict[str, Any]:
    """The rule's JSON form (:meth:`~flexswing.specs.ReleaseRule.to_dict`)."""
    return rule.to_dict()


def release_from_dict(data: Mapping[str, Any]) -> ReleaseRule:
    """Inverse of :func:`release_dict`: the rule named by ``data["rule"]`` (:meth:`~flexswing.specs.ReleaseRule.from_dict`)."""
    return ReleaseRule.from_dict(data)


__all__ = ["SwingResult", "SwingStatus", "Delivery", "DELIVERY_KEYS", "DELIVERY_COLUMNS", "DELIVERY_SHOWN", "delivery_cell", "delivery_of", "SwingEvent", "DenseOutput", "Keep", "HISTORY_UNITS",
           "spec_dict", "release_dict", "release_from_dict", "CSV_SIGNIFICANT_DIGITS", "csv_number", "csv_cell",
           "csv_column"]
