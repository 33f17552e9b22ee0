"""A geometric joint path with a time scaling: ``q(t) = path(s(t))``.

A *path* is anything with toppra's geometric-path protocol (:class:`GeometricPath`): ``path(s, order)``
for an array ``s`` in ``path.path_interval`` (``[0, 1]``) returns the joint angles ``q(s)`` (order 0),
``dq/ds`` (1) or ``d2q/ds2`` (2) as an ``(N, 3)`` array [rad], and ``path.dof == 3``: every
:class:`zrm_pin.planning.JointPath` is one, and :class:`zrm_pin.planning.LinePath` is the paper's straight
joint line.

A *timing* is a scalar time scaling ``s(t)`` on ``[0, T]``: :class:`QuinticScaling` (the paper's) or
:class:`ConstAccelScaling` (TOPPRA's grid). A :class:`Trajectory` keeps the path and the scaling and
evaluates ``q(t) = path(s(t))``, ``qd = q' sd``, ``qdd = q'' sd^2 + q' sdd``. Because the path itself is
never re-interpolated, a path that lies on the reactionless plane ``lam . q = b`` (Eq. 14) stays on it
exactly, whatever the timing: for a balanced design the base moment ``-(tau1 + tau2 + tau3)`` (Eq. 11) is
zero along any of these trajectories (up to rounding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_SAMPLES, count, positive, reals, shown
from ..errors import TimingError
from ._inputs import _check_path, _times

#: Fewest instants at which :func:`~zrm_pin.timing.time_optimal` checks its result, and the default
#: number of samples of :meth:`Trajectory.dense_times` and the torque measures.
DENSE_CHECK_SAMPLES = 2001


class TimeOptimalAttempt(NamedTuple):
    """One TOPPRA solve of :func:`~zrm_pin.timing.time_optimal` and its dense check.

    Attributes:
        grid_points: Grid points of the solve.
        backoff: Fraction taken off the limits handed to toppra [-].
        torque_excess: Measured excess over the torque limits [-] (>= 0).
        velocity_excess: Measured excess over the velocity limits [-] (>= 0; 0 without them).
    """

    grid_points: int
    backoff: float
    torque_excess: float
    velocity_excess: float


@dataclass(frozen=True)
class TimeOptimalReport:
    """How :func:`~zrm_pin.timing.time_optimal` made its trajectory (the accepted attempt, and every attempt).

    Attributes:
        grid_points: Grid points of the accepted solve.
        attempts: TOPPRA solves made (1 to :data:`~zrm_pin.timing.optimal_law.MAX_ATTEMPTS`).
        backoff: Fraction taken off the limits for the accepted solve [-].
        torque_excess: Measured excess of the result over the torque limits [-] (>= 0, at most
            :data:`~zrm_pin.timing.optimal_law.TORQUE_TOLERANCE`).
        velocity_excess: Measured excess over the velocity limits [-] (>= 0; 0 without them).
        n_check: Dense samples of the check.
        solve_ms: Time of the accepted TOPPRA solve [ms] (varies from run to run).
        history: Every attempt, in order; the last is the accepted one.
    """

    grid_points: int
    attempts: int
    backoff: float
    torque_excess: float
    velocity_excess: float
    n_check: int
    solve_ms: float
    history: tuple[TimeOptimalAttempt, ...]


@dataclass(frozen=True)
class MatchedQuinticReport:
    """How :func:`~zrm_pin.timing.matched_quintic` chose its duration.

    Attributes:
        peak_ratio: The achieved ``max_j peak_j / target_j`` [-] (1 within 1e-6 for rigid-body models).
        target: The per-motor torques matched [N m].
        n: Dense samples per evaluation.
    """

    peak_ratio: float
    target: tuple[float, float, float]
    n: int


class GeometricPath(Protocol):
    """toppra's geometric-path protocol (see the module docstring)."""

    dof: int
    path_interval: NDArray[np.float64]

    def __call__(self, s: ArrayLike, order: int = 0) -> NDArray[np.float64]: ...


class QuinticScaling:
    """``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / T``: rest to rest in ``T`` [s]."""

    def __init__(self, duration: float) -> None:
        self.duration = positive(duration, "duration", "s", TimingError)

    def evaluate(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return s [-], sd [1/s], sdd [1/s^2] at the times ``t`` [s] (held at rest outside [0, T])."""
        T = self.duration
        tau = np.clip(_times(t), 0.0, T) / T
        s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
        sd = 30.0 * tau**2 * (1.0 - tau) ** 2 / T
        sdd = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / T**2
        return s, sd, sdd


class ConstAccelScaling:
    """Piecewise constant path acceleration through grid points (toppra's ``ParametrizeConstAccel``).

    Args:
        gridpoints: Path parameters s_0 < ... < s_N [-].
        sd: Path velocities ds/dt at the grid points [1/s], non-negative.

    Attributes:
        gridpoints: The grid [-].
        sd_grid: The path velocities at the grid points [1/s].
        t_grid: The times of the grid points [s].
        u: The path acceleration on each of the N intervals [1/s^2].
        duration: ``t_grid[-1]`` [s].
    """

    def __init__(self, gridpoints: ArrayLike, sd: ArrayLike) -> None:
        ss = reals(gridpoints, "gridpoints", TimingError, "-", bound=None, fix="give finite path parameters s")
        v = reals(sd, "sd", TimingError, "1/s", bound=None, fix="give finite path velocities [1/s]")
        if ss.ndim != 1 or ss.shape != v.shape or ss.size < 2:
            raise TimingError("a scaling needs matching 1-D arrays of grid points and velocities; check them")
        if not (np.all(np.isfinite(ss)) and np.all(np.isfinite(v)) and np.all(np.diff(ss) > 0)):
            raise TimingError("grid points must be finite and increasing and velocities finite; check them")
        if np.any(v < 0):
            raise TimingError("path velocities must be >= 0; check the scaling")
        ds = np.diff(ss)
        vsum = v[:-1] + v[1:]
        if np.any(vsum <= 0):
            raise TimingError("the path velocity is zero on a whole grid interval; the timing never ends")
        self.gridpoints = ss
        self.sd_grid = v
        self.u = 0.5 * (v[1:] ** 2 - v[:-1] ** 2) / ds
        self.t_grid = np.concatenate([[0.0], np.cumsum(2.0 * ds / vsum)])
        self.duration = float(self.t_grid[-1])

    def evaluate(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return s [-], sd [1/s], sdd [1/s^2] at the times ``t`` [s] (held at the ends outside [0, T])."""
        t_arr = _times(t)
        tc = np.minimum(np.maximum(t_arr, 0.0), self.duration)  # np.clip (t is finite), without its overhead
        idx = np.minimum(np.maximum(np.searchsorted(self.t_grid, tc, side="right") - 1, 0), self.u.size - 1)
        dt = tc - self.t_grid[idx]
        u = self.u[idx]
        v0 = self.sd_grid[idx]
        s = np.minimum(np.maximum(self.gridpoints[idx] + dt * (v0 + 0.5 * dt * u), self.gridpoints[0]),
                       self.gridpoints[-1])
        sd = np.maximum(v0 + dt * u, 0.0)
        sdd = u.copy()
        before, after = t_arr < 0.0, t_arr >= self.duration
        s[after] = self.gridpoints[-1]
        sd[before], sdd[before] = self.sd_grid[0], 0.0
        sd[after], sdd[after] = self.sd_grid[-1], 0.0
        return s, sd, sdd


@dataclass
class Trajectory:
    """A path with a time scaling: ``q(t) = path(s(t))``.

    Attributes:
        path: The geometric path (toppra protocol).
        scaling: The time scaling, an object with ``duration`` [s] and
            ``evaluate(t) -> (s, sd, sdd)``.
        kind: ``"quintic"``, ``"toppra"`` or another label.
        report: How it was made: a :class:`~zrm_pin.timing.TimeOptimalReport` from
            :func:`~zrm_pin.timing.time_optimal`, a :class:`~zrm_pin.timing.MatchedQuinticReport` from
            :func:`~zrm_pin.timing.matched_quintic`, else None.
        toppra_trajectory: toppra's own output object, if any (for comparison).

    Raises:
        TimingError: The path does not follow the protocol, the scaling has no finite positive
            ``duration`` or no ``evaluate``, or ``kind`` is not text.
    """

    path: Any
    scaling: Any
    kind: str = "custom"
    report: TimeOptimalReport | MatchedQuinticReport | None = None
    toppra_trajectory: Any = None

    def __post_init__(self) -> None:
        _check_path(self.path)
        if not callable(getattr(self.scaling, "evaluate", None)):
            raise TimingError(f"scaling is a {type(self.scaling).__name__} without evaluate(t); give a "
                              "QuinticScaling, a ConstAccelScaling or an object with duration and evaluate(t)")
        positive(getattr(self.scaling, "duration", None), "scaling.duration", "s", TimingError)
        if not isinstance(self.kind, str):
            raise TimingError(f"kind = {shown(self.kind)} is not text; give a label such as 'custom'")

    @property
    def duration(self) -> float:
        """Duration T [s]."""
        return float(self.scaling.duration)

    def s(self, t: ArrayLike) -> NDArray[np.float64]:
        """Return the path parameter s(t) [-] at times ``t`` [s]."""
        return self.scaling.evaluate(t)[0]

    def sd(self, t: ArrayLike) -> NDArray[np.float64]:
        """Return the path velocity ds/dt [1/s] at times ``t`` [s]."""
        return self.scaling.evaluate(t)[1]

    def sdd(self, t: ArrayLike) -> NDArray[np.float64]:
        """Return the path acceleration d2s/dt2 [1/s^2] at times ``t`` [s]."""
        return self.scaling.evaluate(t)[2]

    def sample(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return q [rad], qd [rad/s], qdd [rad/s^2] at times ``t`` [s], each of shape (N, 3).

        Times outside [0, T] give the end states at rest.
        """
        s, sd, sdd = self.scaling.evaluate(_times(t))
        q = np.asarray(self.path(s, 0), dtype=float).reshape(-1, 3)
        dq = np.asarray(self.path(s, 1), dtype=float).reshape(-1, 3)
        ddq = np.asarray(self.path(s, 2), dtype=float).reshape(-1, 3)
        qd = dq * sd[:, None]
        qdd = ddq * (sd**2)[:, None] + dq * sdd[:, None]
        return q, qd, qdd

    def dense_times(self, n: int | None = None, *, per_second: float | None = None) -> NDArray[np.float64]:
        """Return evenly spaced times over [0, T] [s], both ends included.

        Args:
            n: Number of samples, from 2 to :data:`zrm_pin._checks.MAX_SAMPLES`; default :data:`DENSE_CHECK_SAMPLES`.
            per_second: Samples per second instead of ``n`` [1/s] (at least 2 samples, at most
                :data:`zrm_pin._checks.MAX_SAMPLES`).

        Raises:
            TimingError: Both ``n`` and ``per_second`` are given, or either is invalid.
        """
        if n is not None and per_second is not None:
            raise TimingError("give n or per_second to dense_times, not both")
        if per_second is not None:
            rate = positive(per_second, "per_second", "1/s", TimingError)
            wanted = rate * self.duration
            if wanted > MAX_SAMPLES - 1:
                raise TimingError(f"per_second = {shown(rate)} over {self.duration:.4g} s is more than {MAX_SAMPLES} "
                                  "samples; give a lower rate")
            samples = max(2, int(math.ceil(wanted)) + 1)
        else:
            samples = DENSE_CHECK_SAMPLES if n is None else count(n, "n", 2, TimingError, maximum=MAX_SAMPLES,
                                                                  what="samples")
        return np.linspace(0.0, self.duration, samples)
