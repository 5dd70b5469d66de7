"""A virtual robot for testing identification and plan correction: a hidden true club and motor.

In a lab the model is never exact: the motor's torque constant is off by a few percent,
the club's EI and head mass are known roughly, and the robot repeats to about 0.5 %. A
:class:`VirtualRobot` swings a *true* club (``club``) with a true torque gain (the torque
it applies is ``torque_gain`` times the one commanded) on the stiffened model or the
geometrically exact engine, and reports what a lab would measure: Hv from a launch
monitor and theta_im from the encoders with noise (:meth:`swing`), or a whole swing
sampled at ``sample_hz`` (:meth:`measure`, a :class:`MeasuredSwing`) with the torque the
controller *believes* it applied (the commanded one: the gain error is what an
identification has to find). The tests identify and correct against it with the model's
parameters wrong, never against the same model with the same parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexswing.common.errors import check_number as _check
from flexswing.core.specs import Club, ReleaseAtZeroCrossing, Robot, SimulationOptions, SpecError
from flexswing.core.torque import DEFAULT_TE_S, TorqueProfile, TrapezoidTorque
from flexswing.lab.measured import MeasuredSwing  # noqa: F401  (MeasuredSwing's home until 0.1.0)


@dataclass(frozen=True)
class VirtualRobot:
    """A robot with a true club, a true torque gain and measurement noise (see the module docstring).

    ``engine`` is "stiffened" (the default) or "exact". Noise: ``hv_noise`` relative (1
    sigma) on Hv, ``theta_noise_rad`` on theta_im, ``angle_noise_rad`` on each sampled
    joint angle, ``deflection_noise_m`` on each sampled tip deflection. ``seed`` makes the
    noise repeatable; each call draws new noise.
    """

    club: Club = field(default_factory=Club)
    robot: Robot = field(default_factory=Robot)
    torque_gain: float = 1.0
    hv_noise: float = 0.0
    theta_noise_rad: float = 0.0
    angle_noise_rad: float = 0.0
    deflection_noise_m: float = 0.0
    sample_hz: float = 1000.0
    engine: str = "stiffened"
    seed: int = 0
    _rng: np.random.Generator = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "torque_gain", _check("VirtualRobot.torque_gain", self.torque_gain, 0.1, 10.0))
        for name in ("hv_noise", "theta_noise_rad", "angle_noise_rad", "deflection_noise_m"):
            object.__setattr__(self, name, _check(f"VirtualRobot.{name}", getattr(self, name), 0.0, 1.0))
        object.__setattr__(self, "sample_hz", _check("VirtualRobot.sample_hz", self.sample_hz, 50.0, 1e6, unit="Hz"))
        if self.engine not in ("stiffened", "exact"):
            raise SpecError("VirtualRobot.engine", self.engine, "'stiffened' or 'exact'")
        object.__setattr__(self, "_rng", np.random.default_rng(self.seed))

    def _options(self) -> SimulationOptions:
        return SimulationOptions(shaft_model=self.engine)

    def applied(self, torque):
        """The torque the motor really applies for a commanded one: ``torque_gain`` times it.

        A trapezoid stays a trapezoid (Tmax scaled), any other torque is its profile scaled.
        """
        if isinstance(torque, TrapezoidTorque):
            return TrapezoidTorque(self.torque_gain * torque.tmax_nm, torque.tu_s, torque.te_s)
        profile = torque.profile()
        return TorqueProfile(profile.times_s, tuple(self.torque_gain * v for v in profile.values_nm))

    def true_swing(self, torque):
        """The swing the robot really makes for a commanded torque of any shape (no measurement noise).

        The modal engine runs at a stable step for the true club (the planner's choice) and
        integrates the applied torque's profile; the exact engine takes the applied torque
        as it is (a trapezoid, or a profile where the engine takes one).
        """
        from flexswing.simulator.swing import simulate, simulate_exact_result, stable_options

        applied = self.applied(torque)
        if self.engine == "exact":
            return simulate_exact_result(self.club, applied, self.robot, ReleaseAtZeroCrossing(), self._options())
        options, _ = stable_options(self.robot, self.club, self._options())
        return simulate(club=self.club, torque=applied.profile(), robot=self.robot, release=ReleaseAtZeroCrossing(),
                        options=options)

    def trial(self, torque) -> tuple[float, float]:
        """One trial of any torque: (Hv [m/s] from a launch monitor, theta_im [rad] from the encoders), with noise."""
        r = self.true_swing(torque)
        hv, th = r.head_speed_mps, r.theta_im_rad
        return (hv * (1.0 + self.hv_noise * self._rng.standard_normal()),
                th + self.theta_noise_rad * self._rng.standard_normal())

    def swing(self, tmax_nm: float, tu_s: float, te_s: float = DEFAULT_TE_S) -> tuple[float, float]:
        """One trial of a trapezoid (the ``measure`` of :func:`flexswing.correct_plan`)."""
        return self.trial(TrapezoidTorque(tmax_nm, tu_s, te_s))

    def measure_of(self, family):
        """``measure(*values)`` for :func:`flexswing.correct_plan` with ``family``: a trial of its torque."""
        return lambda *values: self.trial(family.build(*values))

    def measure(self, torque, *, deflection: bool = True) -> MeasuredSwing:
        """One swing sampled at ``sample_hz`` up to the impact, with the commanded torque as logged."""
        r = self.true_swing(torque)
        end = r.impact_time_s if math.isfinite(r.impact_time_s) else float(r.history("time_s")[-1])
        t = np.arange(0.0, end, 1.0 / self.sample_hz)
        h = r.histories
        th1 = np.interp(t, h["time_s"], h["theta1_rad"])
        th2 = np.interp(t, h["time_s"], h["theta2_rad"])
        tip = np.interp(t, h["time_s"], h["tip_deflection_m"]) if "tip_deflection_m" in h else None
        if r.dense is not None:   # the step's own interpolant, not a chord, where the swing has one
            from flexswing.core.modes import shaft_modes

            states = r.at(t)
            th1, th2 = states[:, 0], states[:, 1]
            n = r.options.n_modes
            tip = states[:, 2:2 + n] @ shaft_modes(r.club, n).tip_deflection
        noise = self._rng.standard_normal
        th1 = th1 + self.angle_noise_rad * noise(t.size)
        th2 = th2 + self.angle_noise_rad * noise(t.size)
        if tip is not None and deflection:
            tip = tip + self.deflection_noise_m * noise(t.size)
        else:
            tip = None
        logged = np.array([torque.profile()(float(x)) for x in t])
        release = r.release_time_s if math.isfinite(r.release_time_s) else None
        return MeasuredSwing(t, th1, th2, logged, tip, release)


# The sample measured swing (``flexswing identify --example-file``): the hidden truth against the guess,
# as in docs/identification.md's club A. The motor gives 6 % more torque than it logs.
EXAMPLE_ERRORS = {"ei": 1.08, "head_mass": 1.05, "torque_gain": 1.06}
EXAMPLE_ANGLE_NOISE_RAD = 1.0e-4
EXAMPLE_TIP_NOISE_M = 1.0e-4
EXAMPLE_SEED = 1


def example_swing(guess: Club | None = None, robot: Robot | None = None) -> tuple[MeasuredSwing, list[str]]:
    """A sample measured swing and the lines that state its hidden errors.

    The virtual robot swings ``guess`` (``Club()`` unless given) with EI, head mass and
    torque gain off by :data:`EXAMPLE_ERRORS`, the paper's trapezoid (logged as commanded),
    at 1 kHz with :data:`EXAMPLE_ANGLE_NOISE_RAD` on each angle and
    :data:`EXAMPLE_TIP_NOISE_M` on the tip deflection. An identification from ``guess``
    should find the truth the lines name.
    """
    from flexswing.lab.identify import club_with

    guess = Club() if guess is None else guess
    robot = Robot() if robot is None else robot
    e = EXAMPLE_ERRORS
    truth = club_with(guess, e["ei"], guess.head_mass_kg * e["head_mass"])
    torque = TrapezoidTorque()
    vr = VirtualRobot(club=truth, robot=robot, torque_gain=e["torque_gain"], angle_noise_rad=EXAMPLE_ANGLE_NOISE_RAD,
                      deflection_noise_m=EXAMPLE_TIP_NOISE_M, seed=EXAMPLE_SEED)
    measured = vr.measure(torque)
    pct = lambda f: f"{100 * (f - 1):+.0f} %"  # noqa: E731
    notes = [
        "a sample measured swing from flexswing's virtual robot (flexswing identify --example-file)",
        f"hidden truth: EI {truth.shaft_ei_nm2:.4g} N m^2 (the guess's {guess.shaft_ei_nm2:.4g} {pct(e['ei'])}), "
        f"head {1e3 * truth.head_mass_kg:.4g} g ({1e3 * guess.head_mass_kg:.4g} g {pct(e['head_mass'])}), "
        f"torque gain {e['torque_gain']:g} (the motor applies {e['torque_gain']:g} times the torque it logs)",
        f"the swing: Tmax {torque.tmax_nm:g} N m, Tu {1e3 * torque.tu_s:g} ms, Te {1e3 * torque.te_s:g} ms, "
        f"{measured.time_s.size} samples at {vr.sample_hz:g} Hz up to the impact; noise "
        f"{1e3 * EXAMPLE_ANGLE_NOISE_RAD:g} mrad on each angle, {1e3 * EXAMPLE_TIP_NOISE_M:g} mm on the tip deflection",
    ]
    return measured, notes


__all__ = ["MeasuredSwing", "VirtualRobot", "example_swing", "EXAMPLE_ERRORS", "EXAMPLE_ANGLE_NOISE_RAD",
           "EXAMPLE_TIP_NOISE_M", "EXAMPLE_SEED"]
