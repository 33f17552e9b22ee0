"""A time-optimal timing whose closed-loop torques keep the limits: TOPPRA held on the controller's clock.

Why TOPPRA's own timing breaks its limits in closed loop. The controller (:mod:`~zrm_pin.simulation.control`)
samples the reference at the control instants ``t_k = k dt`` and holds its command over the period. A
TOPPRA timing (:func:`zrm_pin.timing.time_optimal`) is bang-bang in the path acceleration: at a switch
``t_s`` between two instants the reference acceleration jumps by ``dqdd`` while the motors still get the
command of ``t_k``. At the next instant the tracking error is ``dqdd lag`` in rate and ``dqdd lag^2 / 2`` in
angle (``lag = t_(k+1) - t_s``), and the feedback adds ``(Kd lag + Kp lag^2 / 2) dtau`` to a torque already
at its limit (``dtau = H dqdd``, the torque jump of the plan). :func:`diagnose_overrun` measures this three
ways: the closed-loop run, the same run with zero gains (the sampled feedforward alone) and a run at half
the period, and predicts the overrun from the switch's lag.

The fix (:func:`held_time_optimal`). The TOPPRA timing is stretched to a whole number of control periods
(by less than one period) and resampled so that its path acceleration is constant over each period
``[k dt, (k + 1) dt)``: the path velocity keeps TOPPRA's (stretched) value at every instant and the path
parameter follows from it (the trapezoid rule, exact for a constant acceleration; rescaled to end at the
path's end). The controller's held command then equals the reference over the whole period, no tracking
error builds up, and the feedback adds nothing. Over the period holding a switch the acceleration is the
mean of TOPPRA's two values, so the torque stays between theirs. The result is simulated in closed loop;
if the peak torque is still more than ``tolerance`` above a limit (curved paths, gravity: the dynamics
change inside a period), the limits handed to TOPPRA are scaled down by the measured peak ratio and the
timing is made again, at most ``max_iterations`` times.

The timing is made for one control period ``dt`` (and holds for its divisors ``dt / m``); simulated at
another period, its switches fall between instants again.

Units: SI (rad, s, N m).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import count, per_motor, positive, shown
from ..arm import Arm
from ..errors import SimulationError, TimingError
from ..model.robot import Robot
from ..timing import ConstAccelScaling, GeometricPath, Trajectory, time_optimal, torques_at
from ._inputs import robot_of
from .control import Gains
from .result import SimulationResult
from .simulator import simulate

__all__ = ["DEFAULT_TOLERANCE", "MAX_ITERATIONS", "MAX_ITERATIONS_BOUND", "HeldTiming",
           "Overrun", "diagnose_overrun", "held_time_optimal",
           "on_control_clock", "peak_torque_ratio"]

#: Largest accepted excess of the simulated closed-loop peak torque over a limit (fraction).
DEFAULT_TOLERANCE = 0.01

#: Most timings :func:`held_time_optimal` makes and simulates before giving up.
MAX_ITERATIONS = 5

#: The largest ``max_iterations`` taken (each iteration is a TOPPRA solve and a closed-loop run).
MAX_ITERATIONS_BOUND = 50


def peak_torque_ratio(run: SimulationResult, tau_max: ArrayLike) -> float:
    """Return ``max_j max_t |tau_j| / tau_max_j`` of a simulated run's applied torques [-].

    Args:
        run: The simulated run.
        tau_max: The motor torque limits [N m] (three, or one for all).

    Raises:
        TimingError: ``run`` is not a :class:`~zrm_pin.simulation.SimulationResult`, or bad limits.
    """
    if not isinstance(run, SimulationResult):
        raise TimingError(f"run is a {type(run).__name__}, not a SimulationResult; give what "
                          "zrm_pin.simulation.simulate returns")
    lim = per_motor(tau_max, "tau_max", "N m", TimingError)
    return float(np.max(np.abs(run.tau).max(axis=0) / lim))


class _ClockScaling(ConstAccelScaling):
    """A constant path acceleration over each control period ``[k dt, (k + 1) dt)``.

    :class:`~zrm_pin.timing.ConstAccelScaling` through ``(s_k, sd_k)`` whose grid times are pinned to
    ``k dt`` exactly (they equal it to rounding, the trapezoid rule making ``s``): the controller's
    instants ``np.arange(n + 1) * dt`` then fall on the grid points, never a rounding error before them.
    """

    def __init__(self, dt: float, s: NDArray[np.float64], sd: NDArray[np.float64]) -> None:
        super().__init__(s, sd)
        self.t_grid = np.arange(len(s)) * dt
        self.duration = float(self.t_grid[-1])


def on_control_clock(traj: Trajectory, dt: float) -> Trajectory:
    """Return a timing stretched to whole control periods, its path acceleration constant over each.

    Args:
        traj: A rest-to-rest timing of a path (e.g. from :func:`~zrm_pin.timing.time_optimal`).
        dt: The control period [s].

    Returns:
        The trajectory (``kind == "toppra-held"``) on the same path, of duration ``ceil(T / dt) dt``.

    Raises:
        TimingError: ``traj`` is not a :class:`~zrm_pin.timing.Trajectory`, or ``dt`` is not a positive number.
    """
    _trajectory(traj)
    dt = positive(dt, "dt", "s", TimingError)
    T = traj.duration
    n = max(1, math.ceil(T / dt - 1e-9))
    stretch = n * dt / T
    times = np.arange(n + 1) * dt / stretch
    times[-1] = T
    sd = traj.sd(times) / stretch
    s = np.concatenate([[0.0], np.cumsum(0.5 * (sd[1:] + sd[:-1]) * dt)])
    s0, s1 = (float(v) for v in traj.path.path_interval)
    fit = (s1 - s0) / s[-1]  # 1 to rounding, except near a switch (the trapezoid against TOPPRA's s)
    return Trajectory(traj.path, _ClockScaling(dt, s0 + fit * s, fit * sd), kind="toppra-held")


def _trajectory(traj: object) -> Trajectory:
    """Return ``traj`` if it is a :class:`~zrm_pin.timing.Trajectory`, else raise TimingError."""
    if not isinstance(traj, Trajectory):
        raise TimingError(f"traj is a {type(traj).__name__}, not a Trajectory; give one made by "
                          "zrm_pin.timing.time_optimal (or quintic)")
    return traj


def _gains(gains: object) -> Gains:
    """Return the gains (the default :class:`~zrm_pin.simulation.Gains` for None), else raise SimulationError."""
    gains = Gains() if gains is None else gains
    if not isinstance(gains, Gains):
        raise SimulationError(f"gains {shown(gains)} is not a Gains; give zrm_pin.simulation.Gains(Kp=..., Kd=...)")
    return gains


@dataclass(frozen=True)
class HeldTiming:
    """A time-optimal timing kept within the torque limits in closed loop (:func:`held_time_optimal`).

    Attributes:
        trajectory: The timing (``kind == "toppra-held"``).
        toppra: TOPPRA's timing of the same path under the same limits.
        tau_max: The motor torque limits [N m].
        dt: The control period it was made for [s].
        gains: The controller's gains of the check.
        toppra_duration: TOPPRA's duration [s].
        duration: The held timing's duration [s].
        duration_ratio: ``duration / toppra_duration`` [-] (>= 1).
        toppra_peak_ratio: Simulated closed-loop peak torque of TOPPRA's timing over the limits [-].
        peak_ratio: The same for the held timing [-] (at most ``1 + tolerance``).
        tolerance: Accepted excess over the limits [-].
        iterations: Timings made and simulated (1 when no back-off was needed).
        backoff: Fraction taken off the limits handed to TOPPRA for the accepted timing [-].
        run: The closed-loop run of the held timing.
        toppra_run: The closed-loop run of TOPPRA's timing.
    """

    trajectory: Trajectory
    toppra: Trajectory
    tau_max: tuple[float, float, float]
    dt: float
    gains: Gains
    toppra_duration: float
    duration: float
    duration_ratio: float
    toppra_peak_ratio: float
    peak_ratio: float
    tolerance: float
    iterations: int
    backoff: float
    run: SimulationResult
    toppra_run: SimulationResult

    def summary(self) -> dict[str, Any]:
        """Return the figures as a JSON-ready dictionary (SI units)."""
        return {"dt": self.dt, "gains": {"Kp": self.gains.Kp, "Kd": self.gains.Kd}, "tau_max": list(self.tau_max),
                "toppra_duration": self.toppra_duration, "duration": self.duration,
                "duration_ratio": self.duration_ratio, "toppra_peak_ratio": self.toppra_peak_ratio,
                "peak_ratio": self.peak_ratio, "tolerance": self.tolerance, "iterations": self.iterations,
                "backoff": self.backoff}


def held_time_optimal(robot: Robot | Arm, path: GeometricPath, tau_max: ArrayLike, dt: float = 1e-3,
                      gains: Gains | None = None, vel_max: ArrayLike | None = None,
                      tolerance: float = DEFAULT_TOLERANCE, max_iterations: int = MAX_ITERATIONS) -> HeldTiming:
    """Time a path near time-optimally so that the simulated closed-loop torques keep the limits.

    See the module docstring for the method.

    Args:
        robot: The robot, or an arm (its robot): TOPPRA's dynamics and the simulated mechanism.
        path: The geometric path (toppra protocol, s in [0, 1]).
        tau_max: Motor torque limits [N m] (three, or one for all).
        dt: The controller's period [s] (that of :func:`~zrm_pin.simulation.simulate`).
        gains: The controller's gains (default :class:`~zrm_pin.simulation.Gains`).
        vel_max: Optional joint rate limits [rad/s], handed to TOPPRA as they are.
        tolerance: Accepted excess of the simulated peak torque over a limit (fraction, > 0).
        max_iterations: Most timings made and simulated, from 1 to :data:`MAX_ITERATIONS_BOUND`.

    Raises:
        TimingError: Bad path, limits, tolerance or count; TOPPRA finds no timing; or no timing keeps the
            simulated peak torque within the tolerance after ``max_iterations``.
        SimulationError: Not a robot or an arm, bad ``dt`` or gains, a path that leaves the limits (see
            :func:`~zrm_pin.simulation.simulate`: an arm's joint limits, a robot's singularity margin), or
            a diverging run.
    """
    design = robot
    robot = robot_of(robot)
    lim = per_motor(tau_max, "tau_max", "N m", TimingError)
    tol = positive(tolerance, "tolerance", "fraction", TimingError)
    iterations = count(max_iterations, "max_iterations", 1, TimingError, maximum=MAX_ITERATIONS_BOUND, what="timings")
    gains = _gains(gains)
    toppra = time_optimal(path, lim, robot.inverse_dynamics, vel_max)
    toppra_run = simulate(design, toppra, dt=dt, gains=gains)  # checks dt and the limits
    toppra_ratio = peak_torque_ratio(toppra_run, lim)
    scale, base = 1.0, toppra
    for attempt in range(1, iterations + 1):
        held = on_control_clock(base, dt)
        run = simulate(design, held, dt=dt, gains=gains)
        ratio = peak_torque_ratio(run, lim)
        if ratio <= 1.0 + tol:
            return HeldTiming(trajectory=held, toppra=toppra, tau_max=(float(lim[0]), float(lim[1]), float(lim[2])),
                              dt=float(dt), gains=gains, toppra_duration=toppra.duration, duration=held.duration,
                              duration_ratio=held.duration / toppra.duration, toppra_peak_ratio=toppra_ratio,
                              peak_ratio=ratio, tolerance=tol, iterations=attempt, backoff=1.0 - scale,
                              run=run, toppra_run=toppra_run)
        scale /= ratio  # back the limits off by the measured overrun and time the path again
        base = time_optimal(path, lim * scale, robot.inverse_dynamics, vel_max)
    plural = "s" if iterations > 1 else ""
    raise TimingError(f"the held timing still exceeds the torque limits by {100 * (ratio - 1):.2f} % in closed loop "
                      f"after {iterations} timing{plural} (tolerance {100 * tol:.2g} %); raise max_iterations or the "
                      "tolerance, or lower the gains", excess=ratio - 1)


@dataclass(frozen=True)
class Overrun:
    """Where a timing's closed-loop torque overrun comes from (:func:`diagnose_overrun`).

    Attributes:
        dt: The control period [s].
        gains: The controller's gains.
        closed_loop_ratio: Simulated peak torque over the limits, computed torque with ``gains`` [-].
        feedforward_ratio: The same with zero gains: the sampled feedforward alone [-].
        feedforward_tracking_error: Largest tracking error of the zero-gain run [rad].
        half_period_ratio: The closed-loop ratio at the period ``dt / 2`` [-].
        switch_time: Time of the plan's torque jump that predicts the largest overrun [s].
        switch_lag: From it to the next control instant [s].
        torque_jump: That jump's largest ``|dtau_j| / tau_max_j`` [-].
        predicted_ratio: The peak ratio predicted from the jumps, ``|tau + (Kd lag + Kp lag^2 / 2) dtau| /
            tau_max`` after each jump (largest over jumps and motors) [-].
    """

    dt: float
    gains: Gains
    closed_loop_ratio: float
    feedforward_ratio: float
    feedforward_tracking_error: float
    half_period_ratio: float
    switch_time: float
    switch_lag: float
    torque_jump: float
    predicted_ratio: float

    def summary(self) -> dict[str, Any]:
        """Return the figures as a JSON-ready dictionary (SI units)."""
        return {"dt": self.dt, "gains": {"Kp": self.gains.Kp, "Kd": self.gains.Kd},
                "closed_loop_ratio": self.closed_loop_ratio, "feedforward_ratio": self.feedforward_ratio,
                "feedforward_tracking_error": self.feedforward_tracking_error,
                "half_period_ratio": self.half_period_ratio, "switch_time": self.switch_time,
                "switch_lag": self.switch_lag, "torque_jump": self.torque_jump,
                "predicted_ratio": self.predicted_ratio}


def diagnose_overrun(robot: Robot | Arm, traj: Trajectory, tau_max: ArrayLike, dt: float = 1e-3,
                     gains: Gains | None = None) -> Overrun:
    """Measure and predict the closed-loop torque overrun of a constant-acceleration timing (TOPPRA's).

    Args:
        robot: The robot, or an arm (its robot).
        traj: A timing whose scaling is a :class:`~zrm_pin.timing.ConstAccelScaling` (path acceleration
            constant between grid times, jumping at them).
        tau_max: Motor torque limits [N m].
        dt: The control period [s].
        gains: The controller's gains (default :class:`~zrm_pin.simulation.Gains`).

    Raises:
        TimingError: ``traj`` is not a timing with a constant-acceleration grid, or bad limits.
        SimulationError: Not a robot or an arm, bad ``dt`` (also ``dt / 2``) or gains, a timing that leaves
            the limits (as :func:`~zrm_pin.simulation.simulate`), or a diverging run.
    """
    design = robot
    robot = robot_of(robot)
    scaling = _trajectory(traj).scaling
    if not isinstance(scaling, ConstAccelScaling) or scaling.u.size < 2:
        raise TimingError("diagnose_overrun needs a timing with constant-acceleration intervals, as "
                          "zrm_pin.timing.time_optimal makes; give such a timing")
    lim = per_motor(tau_max, "tau_max", "N m", TimingError)
    gains = _gains(gains)
    closed = simulate(design, traj, dt=dt, gains=gains)
    free = simulate(design, traj, dt=dt, gains=Gains(0.0, 0.0))
    half = simulate(design, traj, dt=dt / 2, gains=gains)
    # the plan's torque just before and just after each interior grid time
    t_s = scaling.t_grid[1:-1]
    s, sd, _ = scaling.evaluate(t_s)
    dq, ddq = traj.path(s, 1), traj.path(s, 2)
    q, qd = traj.path(s, 0), dq * sd[:, None]
    before = torques_at(robot.inverse_dynamics, q, qd, ddq * (sd**2)[:, None] + dq * scaling.u[:-1, None])
    after = torques_at(robot.inverse_dynamics, q, qd, ddq * (sd**2)[:, None] + dq * scaling.u[1:, None])
    lag = np.ceil(t_s / dt - 1e-9) * dt - t_s
    gain = gains.Kd * lag + 0.5 * gains.Kp * lag**2
    predicted = np.max(np.abs(after + gain[:, None] * (after - before)) / lim, axis=1)
    k = int(np.argmax(predicted))
    return Overrun(dt=float(dt), gains=gains, closed_loop_ratio=peak_torque_ratio(closed, lim),
                   feedforward_ratio=peak_torque_ratio(free, lim),
                   feedforward_tracking_error=float(np.abs(free.q - free.q_ref).max()),
                   half_period_ratio=peak_torque_ratio(half, lim), switch_time=float(t_s[k]),
                   switch_lag=float(lag[k]), torque_jump=float(np.max(np.abs(after[k] - before[k]) / lim)),
                   predicted_ratio=float(predicted[k]))
