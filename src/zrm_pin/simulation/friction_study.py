"""What joint friction does to the base moment of a reactionless motion, compensated and not, and why.

:func:`friction_study` plans an arm's reactionless motion (by default the exact design from A = (0.50,
0.50) m to B = (0.55, 0.90) m on b = 2.4 rad in 1.5 s, the paper's motion), simulates it under computed
torque with and without joint friction, and returns a :class:`FrictionStudy`: the peak base moment, the
tracking error and how far the run strays off its plane, for

* ``frictionless``: the ideal joints, the reference figure (rounding level);
* ``compensated``: friction, and the controller compensates exactly the same friction model;
* ``half compensated``: the controller's nominal model is half the true friction;
* ``uncompensated``: friction and no compensation;
* ``base joints only``, ``passive joints only``: the uncompensated friction on the three motor joints, or
  on the six passive joints, alone.

The mechanism. The moment on the base about O is minus the rate of the arm's angular momentum about O;
on the exact design that momentum is ``h11 lambda . qd``, so ``n_z = -h11 lambda . qdd``. Under the
computed-torque law on an exact model the tracking error ``e = q - q_ref`` obeys
``e'' + Kd e' + Kp e = H^-1 S^T tau_f`` (the friction the law does not cancel), and as
``H = h11 diag(lambda)``, ``lambda . H^-1 S^T tau_f = 1^T S^T tau_f / h11 = f_base / h11``, where
``f_base`` is the friction at the three motor joints alone (``S 1`` is 1 on the joints to the base and 0 on
the passive joints, which only turn links against each other). So the passive joints' friction moves the
arm along its plane and never puts a moment on the base, while

    ``n_z = -HP(f_base)``, ``HP(s) = s^2 / (s^2 + Kd s + Kp)``:

the base feels the motor joints' friction through a high-pass at the feedback's bandwidth (sqrt(Kp) = 20
rad/s by default): a sudden change (Coulomb friction switching on as the motors start, off as they stop,
a motor reversing) reaches the base in full, then the feedback builds a steady tracking error that takes
the torque over and the moment decays in about 1 / sqrt(Kp); the slow part (viscous friction following
the smooth speed profile) it absorbs. :attr:`FrictionStudy.predicted` is this high-pass applied to the
base joints' friction on the uncompensated run's rates (scipy's ``lsim``, independent of the multibody
model); :attr:`FrictionStudy.predicted_from_reference` the same on the reference's rates, known before
any simulation.

Exact compensation cancels the friction at every control instant, but the compensation is held over the
period while the friction changes with the rates, so a residual of about ``dt / 2`` times the rate of
change of the friction is left (first order in ``dt``: halving ``dt`` halves it), largest where the smooth
sign is steepest, as the motors start (see :mod:`~zrm_pin.simulation.friction`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from .._checks import finite, point, shown
from ..arm import Arm
from ..errors import SimulationError
from ..model.hardware import Friction
from .control import Gains
from .friction import SMOOTHING, TreeFriction
from .simulator import simulate

if TYPE_CHECKING:
    from .result import SimulationResult

__all__ = ["CASES", "DEFAULT_FRICTION", "SETTLE", "FrictionCase", "FrictionStudy", "friction_study"]

#: The friction of small direct-drive joints the study assumes by default, on all nine joints: Coulomb
#: 0.005 N m (the drag of a small preloaded ball-bearing pair and of a slotless motor's seals) and viscous
#: 0.01 N m s/rad (bearing grease and the motor's eddy-current losses).
DEFAULT_FRICTION = Friction(coulomb=(0.005,) * 9, viscous=(0.01,) * 9)

#: Time the runs go on after the motion [s], holding the goal: the motors stop and friction switches off.
SETTLE = 0.5

#: The study's runs, in order (see the module docstring).
CASES = ("frictionless", "compensated", "half compensated", "uncompensated", "base joints only",
         "passive joints only")

#: The paper's motion: from A to B [m] on the plane b [rad] in 1.5 s.
PAPER_MOTION = ((0.50, 0.50), (0.55, 0.90), 2.4, 1.5)


@dataclass(frozen=True)
class FrictionCase:
    """One run of the study.

    Attributes:
        name: One of :data:`CASES`.
        peak_base_moment: ``max |n_z|`` [N m].
        peak_time: When it occurs [s].
        start_peak, stop_peak: The peak over the motion's first half (the motors start) and over the rest
            with the settling (they stop) [N m].
        max_tracking_error: ``max |q - q_ref|`` [rad].
        run_off_plane: ``max |lambda . q - b|`` of the run [rad].
        friction_mismatch: Peak friction at the motors the controller does not cancel [N m].
        result: The simulated run.
    """

    name: str
    peak_base_moment: float
    peak_time: float
    start_peak: float
    stop_peak: float
    max_tracking_error: float
    run_off_plane: float
    friction_mismatch: float
    result: SimulationResult

    def summary(self) -> dict[str, Any]:
        """Return the case's figures (SI units), without the run."""
        return {"peak_base_moment": self.peak_base_moment, "peak_time": self.peak_time,
                "start_peak": self.start_peak, "stop_peak": self.stop_peak,
                "max_tracking_error": self.max_tracking_error, "run_off_plane": self.run_off_plane,
                "friction_mismatch": self.friction_mismatch}


@dataclass(frozen=True)
class FrictionStudy:
    """The study's runs and the mechanism's prediction (see the module docstring).

    Attributes:
        arm: The arm's name.
        friction: The true friction.
        smoothing: ``eps`` of the smooth sign the runs used [rad/s].
        dt: Control period [s].
        gains: The computed-torque gains.
        b: The plane [rad].
        duration: The motion's duration [s] (the runs go on :data:`SETTLE` s more).
        cases: The runs, by name, in the order of :data:`CASES`.
        predicted: ``-HP(f_base)`` on the uncompensated run's rates, at its samples [N m], (N,).
        predicted_from_reference: The same on the reference's rates (before any simulation) [N m], (N,).
        base_joint_friction: ``f_base``, the friction at the three motor joints on the uncompensated run [N m], (N,).
    """

    arm: str
    friction: Friction
    smoothing: float
    dt: float
    gains: Gains
    b: float
    duration: float
    cases: dict[str, FrictionCase]
    predicted: NDArray[np.float64]
    predicted_from_reference: NDArray[np.float64]
    base_joint_friction: NDArray[np.float64]

    @property
    def prediction_error(self) -> float:
        """Largest ``|n_z - predicted|`` over the uncompensated run [N m]."""
        return float(np.abs(self.cases["uncompensated"].result.wrench[:, 5] - self.predicted).max())

    @property
    def compensation_gain(self) -> float:
        """How many times smaller exact compensation makes the peak base moment [-]."""
        return self.cases["uncompensated"].peak_base_moment / self.cases["compensated"].peak_base_moment

    def summary(self) -> dict[str, Any]:
        """Return the figures (SI units): the set-up, each case's :meth:`FrictionCase.summary` and the prediction."""
        return {
            "arm": self.arm, "coulomb": list(self.friction.coulomb), "viscous": list(self.friction.viscous),
            "smoothing": self.smoothing, "dt": self.dt, "Kp": self.gains.Kp, "Kd": self.gains.Kd, "b": self.b,
            "duration": self.duration, "settle": SETTLE,
            "cases": {name: case.summary() for name, case in self.cases.items()},
            "predicted_peak": float(np.abs(self.predicted).max()),
            "predicted_peak_from_reference": float(np.abs(self.predicted_from_reference).max()),
            "prediction_error": self.prediction_error,
            "peak_base_joint_friction": float(np.abs(self.base_joint_friction).max()),
            "compensation_gain": self.compensation_gain,
        }

    def lines(self) -> list[str]:
        """Return the study as lines of text for a report: one per case, then the mechanism in figures."""
        def fig(x: float, unit: str) -> str:
            return f"{x:.3g} {unit}"

        out = [f"{name}: peak base moment {fig(c.start_peak, 'N m')} as the motors start, "
               f"{fig(c.stop_peak, 'N m')} as they stop, tracking error {fig(c.max_tracking_error, 'rad')}, "
               f"off the plane {fig(c.run_off_plane, 'rad')}" for name, c in self.cases.items()]
        s = self.summary()
        out.append(f"the passive joints' friction moves the arm along its plane only; the base feels the motor "
                   f"joints' friction (up to {fig(s['peak_base_joint_friction'], 'N m')}) through the feedback's "
                   f"high-pass s^2 / (s^2 + {self.gains.Kd:g} s + {self.gains.Kp:g}): predicted peak "
                   f"{fig(s['predicted_peak'], 'N m')} (simulated "
                   f"{fig(self.cases['uncompensated'].peak_base_moment, 'N m')}, "
                   f"largest difference {fig(s['prediction_error'], 'N m')})")
        out.append(f"exact compensation makes the peak {self.compensation_gain:.3g} times smaller; what is left is "
                   f"the compensation held over the {fig(self.dt, 's')} period while the friction changes")
        return out


def friction_study(arm: Arm | None = None, friction: Friction | None = None, *, start: ArrayLike = PAPER_MOTION[0],
                   goal: ArrayLike = PAPER_MOTION[1], b: float = PAPER_MOTION[2], duration: float = PAPER_MOTION[3],
                   dt: float = 1e-3, gains: Gains | None = None, smoothing: float | None = None) -> FrictionStudy:
    """Simulate a reactionless motion with joint friction, compensated and not (see the module docstring).

    Args:
        arm: The arm (default :meth:`Arm.exact() <zrm_pin.arm.Arm.exact>`); the motion is planned, controlled
            and run on it (its own friction is replaced by ``friction``).
        friction: The true friction (default: the arm's if it has some, else :data:`DEFAULT_FRICTION`).
        start, goal: The motion's end points [m].
        b: Its plane [rad].
        duration: Its duration [s]; each run goes on :data:`SETTLE` s more, holding the goal.
        dt: Control period [s].
        gains: Computed-torque gains (default :class:`~zrm_pin.simulation.control.Gains`).
        smoothing: ``eps`` of the smooth sign [rad/s]; default as :func:`simulate`'s ``friction_smoothing``
            (1e-3 rad/s, or what the step needs).

    Raises:
        SimulationError: Not an arm, a friction that is not a :class:`~zrm_pin.model.hardware.Friction`
            or is all zero, or bad gains, smoothing or ``dt`` (as :func:`simulate`).
        PlanningError, TimingError: The motion cannot be planned (as :func:`zrm_pin.motion.plan`).
    """
    from ..motion import plan

    arm = Arm.exact() if arm is None else arm
    if not isinstance(arm, Arm):
        raise SimulationError(f"arm is a {type(arm).__name__}, not an Arm; give zrm_pin.Arm.exact() or another Arm")
    if friction is None:
        friction = getattr(arm, "friction", None) or DEFAULT_FRICTION
    if not isinstance(friction, Friction) or friction.is_zero:
        raise SimulationError(f"friction = {shown(friction)} is not a friction model with some friction; give "
                              "zrm_pin.model.hardware.Friction(coulomb=[N m], viscous=[N m s/rad])")
    gains = Gains() if gains is None else gains
    b = finite(b, "b", SimulationError)
    motion = plan(arm, point(start, "start"), point(goal, "goal"), b=b, duration=duration)
    ref = motion.trajectory
    half = Friction(coulomb=tuple(0.5 * c for c in friction.coulomb), viscous=tuple(0.5 * v for v in friction.viscous))
    base = np.isin(arm.robot.joint_names, arm.robot.mechanism.motors)
    runs: dict[str, dict[str, Any]] = {
        "frictionless": {"friction": Friction()},
        "compensated": {"friction": friction, "compensation": friction},
        "half compensated": {"friction": friction, "compensation": half},
        "uncompensated": {"friction": friction},
        "base joints only": {"friction": _only(friction, base)},
        "passive joints only": {"friction": _only(friction, ~base)},
    }
    cases = {}
    for name, kw in runs.items():
        res = simulate(arm, ref, dt=dt, gains=gains, t_end=ref.duration + SETTLE, friction_smoothing=smoothing, **kw)
        nz = np.abs(res.wrench[:, 5])
        first = res.t <= 0.5 * ref.duration
        v = res.reaction
        cases[name] = FrictionCase(name, v.peak_base_moment, float(res.t[np.argmax(nz)]), float(nz[first].max()),
                                   float(nz[~first].max()), float(v.tracking_error or 0.0),
                                   float(v.run_off_plane or 0.0), v.friction_mismatch, res)
    run = cases["uncompensated"].result
    eps = run.friction_smoothing if run.friction_smoothing is not None else SMOOTHING
    law = TreeFriction._on(arm.robot, friction, eps)
    f_base = _base_friction(law, run.qd)
    _, qd_ref, _ = ref.sample(np.minimum(run.t, ref.duration))
    qd_ref[run.t > ref.duration] = 0.0
    return FrictionStudy(arm.name, friction, eps, float(dt), gains, b, float(ref.duration), cases,
                         predicted=-_high_pass(f_base, run.t, gains),
                         predicted_from_reference=-_high_pass(_base_friction(law, qd_ref), run.t, gains),
                         base_joint_friction=f_base)


def _only(friction: Friction, keep: NDArray[np.bool_]) -> Friction:
    """Return the friction on the joints ``keep`` marks (in ``joint_names`` order), none on the others."""
    return Friction(coulomb=tuple(np.where(keep, friction.coulomb, 0.0).tolist()),
                    viscous=tuple(np.where(keep, friction.viscous, 0.0).tolist()))


def _base_friction(law: TreeFriction, qd: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``f_base = 1^T S^T tau_f(S qd)`` [N m] per row of motor rates: the friction at the motor joints."""
    return (law._torques(qd @ law.S.T) @ law.S).sum(axis=1)


def _high_pass(x: NDArray[np.float64], t: NDArray[np.float64], gains: Gains) -> NDArray[np.float64]:
    """Return ``x`` through ``s^2 / (s^2 + Kd s + Kp)`` from rest, sampled at ``t`` [s] (linear between samples)."""
    system = signal.lti([1.0, 0.0, 0.0], [1.0, gains.Kd, gains.Kp])
    _, y, _ = signal.lsim(system, x, t)
    return np.asarray(y, dtype=np.float64)
