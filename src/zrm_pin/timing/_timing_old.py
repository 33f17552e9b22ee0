"""Time a geometric joint path: the paper's quintic and a torque-limited TOPPRA.

A *path* is anything with toppra's geometric-path protocol: ``path(s, order)``
for an array ``s`` in ``path.path_interval`` (``[0, 1]``) returns the joint
angles ``q(s)`` (order 0), ``dq/ds`` (1) or ``d2q/ds2`` (2) as an ``(N, 3)``
array [rad], and ``path.dof == 3``: every :class:`zrm_pin.planning.JointPath` is one, and
:class:`zrm_pin.planning.LinePath` is the paper's straight joint line.

A *timing* is a scalar time scaling ``s(t)`` on ``[0, T]``. A
:class:`Trajectory` keeps the path and the scaling and evaluates
``q(t) = path(s(t))``, ``qd = q' sd``, ``qdd = q'' sd^2 + q' sdd``. Because the
path itself is never re-interpolated, a path that lies on the reactionless
plane ``lam . q = b`` (Eq. 14) stays on it exactly, whatever the timing: for
a balanced design the base moment ``-(tau1 + tau2 + tau3)`` (Eq. 11) is zero
along any of these trajectories (up to rounding).

Choices:

* :func:`quintic` is the paper's timing (Section V):
  ``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / T``; rest to rest, zero
  acceleration at both ends.
* :func:`time_optimal` is TOPPRA (toppra 0.6.10) with a symmetric
  ``JointTorqueConstraint`` (no friction) and an optional
  ``JointVelocityConstraint``, solver ``"seidel"``, the *interpolation*
  discretization and ``parametrizer="ParametrizeConstAccel"``. The default
  spline parametrizer overshoots torque limits between grid points by
  10-26 % (``shared/notes/pitfalls.md``). With constant path acceleration per
  grid interval, ``sd^2`` is linear in ``s`` inside the interval, and the
  interpolation scheme enforces the interval's acceleration at both of its
  ends; so the torque can only leave the limits through the curvature of the
  dynamics between two grid points (gravity, Coriolis), which is small. The
  scaling is rebuilt here from the grid and toppra's path velocities with the
  same constant-acceleration formulas (``toppra_trajectory`` keeps toppra's
  own object for comparison), so ``q(t)`` is exactly ``path(s(t))``.
* The result is checked under dense sampling (at least
  :data:`DENSE_CHECK_SAMPLES` instants, ten per grid interval). On straight
  lines the measured excess was below 1e-7 for 11 to 801 grid points; on a
  curved path it was 28 % with 11 points, 4 % with 31 and 0.04 % with 201.
  If the excess is over :data:`TORQUE_TOLERANCE` (0.5 %) the grid is refined
  (``2 N - 1`` points) and the limits handed to toppra are backed off by a
  third of the measured excess, and the problem is solved again (at most
  :data:`MAX_ATTEMPTS` times); a trajectory that still violates the limits is
  never returned.
* Speed: an ``inverse_dynamics`` callable that also has a ``batch(q, qd, qdd)``
  method for (N, 3) arrays of states (as
  :class:`zrm_pin.analytic.InverseDynamicsFunction` has) is evaluated through
  it for TOPPRA's torque coefficients (one call for the whole grid, with
  toppra's own formulas), the dense checks and :func:`matched_quintic`; the
  results equal the per-state calls to rounding. Without it, every state is
  one call, as before.
* Failures are :class:`~zrm_pin.errors.TimingError` with the reason: a motor
  that cannot even hold the arm still at an end of the path (its gravity
  torque ``inverse_dynamics(q, 0, 0)`` is above its limit) is named with the
  needed torque and the limit.
* :func:`matched_quintic` finds the quintic duration with the same peak
  torque ratio as a given set of torques. For a rigid-body model the quintic
  torque is ``tau(t) = x D(t/T) + G(t/T)`` with ``x = 1 / T^2`` (both
  ``H qdd`` and the Coriolis term scale with ``1 / T^2``), so the shortest
  duration is found in closed form from one dense sampling; the answer is
  then checked, with a bracketing root search as a fall-back for models with
  other terms (friction).

For a double integrator the quintic's peak path acceleration is
``10 / sqrt(3) = 5.7735`` times ``range / T^2`` against ``4`` for bang-bang, so
at equal peak torque a time-optimal rest-to-rest motion takes at least
``sqrt(4 / 5.7735) = 0.83236`` of the quintic's time (:data:`QUINTIC_FLOOR`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import TimingError

#: Largest accepted excess of a TOPPRA result over a torque or velocity limit (fraction).
TORQUE_TOLERANCE = 0.005

#: Fewest instants at which :func:`time_optimal` checks its result.
DENSE_CHECK_SAMPLES = 2001

#: Default number of grid points of :func:`time_optimal`.
DEFAULT_GRID_POINTS = 201

#: Most TOPPRA solves :func:`time_optimal` tries before giving up.
MAX_ATTEMPTS = 5

#: A time-optimal result drives some motor to its (backed-off) limit; one that stays this fraction
#: below every limit was set by toppra's own path-speed cap instead, and is refused.
UNBOUND_MARGIN = 0.02

#: Ratio of the bang-bang to the quintic rest-to-rest duration at equal peak acceleration.
QUINTIC_FLOOR = math.sqrt(4.0 / (10.0 / math.sqrt(3.0)))

InverseDynamics = Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]], ArrayLike]


class GeometricPath(Protocol):
    """toppra's geometric-path protocol (see the module docstring)."""

    dof: int
    path_interval: NDArray[np.float64]

    def __call__(self, s: ArrayLike, order: int = 0) -> NDArray[np.float64]: ...


# --------------------------------------------------------------------------- paths


# --------------------------------------------------------------------------- scalings


class QuinticScaling:
    """``s = 10 tau^3 - 15 tau^4 + 6 tau^5``, ``tau = t / T``: rest to rest in ``T`` [s]."""

    def __init__(self, duration: float) -> None:
        self.duration = _positive("duration", duration, "s")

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
        ss = np.asarray(gridpoints, dtype=float)
        v = np.asarray(sd, dtype=float)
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


# --------------------------------------------------------------------------- trajectory


@dataclass
class Trajectory:
    """A path with a time scaling: ``q(t) = path(s(t))``.

    Attributes:
        path: The geometric path (toppra protocol).
        scaling: The time scaling, an object with ``duration`` [s] and
            ``evaluate(t) -> (s, sd, sdd)``.
        kind: ``"quintic"``, ``"toppra"`` or another label.
        info: Details of how it was made (TOPPRA: grid, attempts, back-off,
            measured excess, solve time).
        toppra_trajectory: toppra's own output object, if any (for comparison).
    """

    path: Any
    scaling: Any
    kind: str = "custom"
    info: dict[str, Any] = field(default_factory=dict)
    toppra_trajectory: Any = None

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
        s, sd, sdd = self.scaling.evaluate(t)
        q = np.asarray(self.path(s, 0), dtype=float).reshape(-1, 3)
        dq = np.asarray(self.path(s, 1), dtype=float).reshape(-1, 3)
        ddq = np.asarray(self.path(s, 2), dtype=float).reshape(-1, 3)
        qd = dq * sd[:, None]
        qdd = ddq * (sd**2)[:, None] + dq * sdd[:, None]
        return q, qd, qdd

    def dense_times(self, n: int | None = None, *, per_second: float | None = None) -> NDArray[np.float64]:
        """Return evenly spaced times over [0, T] [s], both ends included.

        Args:
            n: Number of samples (>= 2); default :data:`DENSE_CHECK_SAMPLES`.
            per_second: Samples per second instead of ``n`` (at least 2 samples).
        """
        if n is not None and per_second is not None:
            raise TimingError("give n or per_second to dense_times, not both")
        if per_second is not None:
            rate = _positive("per_second", per_second, "1/s")
            count = max(2, int(math.ceil(rate * self.duration)) + 1)
        else:
            count = DENSE_CHECK_SAMPLES if n is None else _count("n", n, 2)
        return np.linspace(0.0, self.duration, count)


# --------------------------------------------------------------------------- timings


def quintic(path: GeometricPath, duration: float) -> Trajectory:
    """Time a path with the paper's quintic rest-to-rest scaling.

    Args:
        path: Geometric path (toppra protocol, s in [0, 1]).
        duration: Travel time T [s], finite and > 0.

    Returns:
        The trajectory; zero velocity and acceleration at t = 0 and t = T.

    Raises:
        TimingError: ``duration`` is not a finite positive number or the path is invalid.
    """
    _check_path(path)
    return Trajectory(path, QuinticScaling(duration), kind="quintic", info={"duration": float(duration)})


def time_optimal(
    path: GeometricPath,
    tau_max: ArrayLike,
    inverse_dynamics: InverseDynamics,
    vel_max: ArrayLike | None = None,
    grid_points: int = DEFAULT_GRID_POINTS,
    *,
    n_check: int | None = None,
) -> Trajectory:
    """Time a path in (near) minimum time under symmetric torque (and velocity) limits, rest to rest.

    Args:
        path: Geometric path (toppra protocol, s in [0, 1]).
        tau_max: Torque limits |tau_j| <= tau_max_j of the three motors [N m]
            (a scalar applies to all three).
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau`` [rad, rad/s,
            rad/s^2 -> N m] for one state, e.g.
            ``functools.partial(zrm_pin.analytic.inverse_dynamics, params)``.
        vel_max: Optional joint rate limits |qd_j| <= vel_max_j [rad/s].
        grid_points: TOPPRA grid points (>= 10) of the first attempt.
        n_check: Dense samples for the final check (default: the larger of
            :data:`DENSE_CHECK_SAMPLES` and ten per grid interval).

    Returns:
        The trajectory; its ``info`` holds ``grid_points``, ``attempts``,
        ``backoff`` (fraction taken off the limits), ``torque_excess`` and
        ``velocity_excess`` (measured, fractions >= 0), ``solve_ms``.

    Raises:
        TimingError: Invalid limits or path; a motor cannot hold the arm
            still at an end of the path; TOPPRA finds no timing; no limit
            binds (limits so large that toppra's own path-speed cap sets the
            duration, which is then not time-optimal under them); or no
            attempt keeps the limits within :data:`TORQUE_TOLERANCE`.
    """
    import toppra.constraint as tconstraint  # imported here: toppra pulls in matplotlib

    tau_lim = _limits("tau_max", tau_max, "N m")
    vel_lim = None if vel_max is None else _limits("vel_max", vel_max, "rad/s")
    if not callable(inverse_dynamics):
        raise TimingError("inverse_dynamics must be a callable (q, qd, qdd) -> tau; pass a function")
    n_grid = _count("grid_points", grid_points, 10)
    n_fixed = None if n_check is None else _count("n_check", n_check, 2)
    _check_path(path)
    inv_dyn = _checked_inverse_dynamics(inverse_dynamics)
    batch = getattr(inv_dyn, "batch", None)

    s_probe = np.linspace(0.0, 1.0, 101)
    if not np.any(np.abs(np.asarray(path(s_probe, 1), dtype=float)) > 0.0):
        raise TimingError("the path does not move (dq/ds = 0 everywhere); give distinct start and goal")
    for s_end, where in ((0.0, "start"), (1.0, "end")):
        _check_holding(path, inv_dyn, tau_lim, s_end, where)

    adapter = _toppra_path(path)
    backoff = 0.0
    history: list[tuple[int, float, float, float]] = []
    t_solve = 0.0
    for attempt in range(1, MAX_ATTEMPTS + 1):
        lim = tau_lim * (1.0 - backoff)
        torque_constraint = tconstraint.JointTorqueConstraint if batch is None else _batch_torque_constraint()
        constraints: list[Any] = [
            torque_constraint(
                inv_dyn,
                np.column_stack([-lim, lim]),
                np.zeros(3),
                discretization_scheme=tconstraint.DiscretizationType.Interpolation,
            )
        ]
        if vel_lim is not None:
            vl = vel_lim * (1.0 - backoff)
            constraints.append(tconstraint.JointVelocityConstraint(np.column_stack([-vl, vl])))
        gridpoints = np.linspace(0.0, 1.0, n_grid)
        instance = _seidel_toppra()(constraints, adapter, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
        t0 = time.perf_counter()
        out = instance.compute_trajectory(0.0, 0.0)
        t_solve = time.perf_counter() - t0
        if out is None:
            raise _toppra_failure(path, inv_dyn, tau_lim, gridpoints, instance.problem_data.return_code)
        sd_vec = np.asarray(instance.problem_data.sd_vec, dtype=float)
        traj = Trajectory(path, ConstAccelScaling(gridpoints, sd_vec), kind="toppra", toppra_trajectory=out)
        n_dense = n_fixed or max(DENSE_CHECK_SAMPLES, 10 * (n_grid - 1) + 1)
        # the dense check: max_limit_excess's torques and the velocities from one sampling of the states
        q, qd, qdd = traj.sample(traj.dense_times(n_dense))
        tau = batch(q, qd, qdd) if batch is not None else np.array(
            [inv_dyn(a, b, c).reshape(3) for a, b, c in zip(q, qd, qdd, strict=True)])
        torque_ratio = float(np.max(np.max(np.abs(tau), axis=0) / tau_lim))
        velocity_ratio = 0.0 if vel_lim is None else float(np.max(np.max(np.abs(qd), axis=0) / vel_lim))
        torque_excess, velocity_excess = max(0.0, torque_ratio - 1.0), max(0.0, velocity_ratio - 1.0)
        history.append((n_grid, backoff, torque_excess, velocity_excess))
        worst = max(torque_excess, velocity_excess)
        binding = max(torque_ratio, velocity_ratio)
        if binding < (1.0 - backoff) * (1.0 - UNBOUND_MARGIN):
            raise TimingError(
                f"no limit binds: TOPPRA stopped at its own path-speed cap ({traj.duration:.3g} s) with the "
                f"motors at most {100 * binding:.3g} % of their limits; give realistic limits (tau_max in N m, "
                "vel_max in rad/s)")
        if worst <= TORQUE_TOLERANCE:
            traj.info = {
                "grid_points": n_grid,
                "attempts": attempt,
                "backoff": backoff,
                "torque_excess": torque_excess,
                "velocity_excess": velocity_excess,
                "n_check": n_dense,
                "solve_ms": 1e3 * t_solve,
                "history": history,
            }
            return traj
        # Halving the grid step cuts the between-point excess about fourfold: refine the grid and
        # back the limits off by a third of the excess measured (plus 0.1 %) for what is left.
        backoff = min(0.2, 1.0 - (1.0 - backoff) / (1.0 + worst / 3.0) + 0.001)
        n_grid = 2 * n_grid - 1
    raise TimingError(
        f"TOPPRA results exceed the limits by {100 * worst:.2f} % under dense sampling after "
        f"{MAX_ATTEMPTS} attempts (last grid {history[-1][0]} points); use a smoother path or a finer grid"
    )


# --------------------------------------------------------------------------- torque measures


def sampled_torques(
    traj: Trajectory,
    inverse_dynamics: InverseDynamics,
    n: int | None = None,
    *,
    times: ArrayLike | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the sample times [s] and the motor torques there [N m], shape (N, 3).

    Args:
        traj: The trajectory.
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        n: Number of evenly spaced samples (default :data:`DENSE_CHECK_SAMPLES`).
        times: Explicit sample times [s] instead of ``n``.
    """
    t = traj.dense_times(n) if times is None else _times(times)
    q, qd, qdd = traj.sample(t)
    batch = _batch_of(inverse_dynamics)
    if batch is not None:
        return t, batch(q, qd, qdd)
    tau = np.array([np.asarray(inverse_dynamics(a, b, c), dtype=float).reshape(3)
                    for a, b, c in zip(q, qd, qdd, strict=True)])
    return t, tau


def peak_torques(
    traj: Trajectory,
    inverse_dynamics: InverseDynamics,
    n: int | None = None,
    *,
    times: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """Return the largest |tau_j| of each motor over dense samples [N m], shape (3,).

    Args:
        traj: The trajectory.
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        n: Number of evenly spaced samples (default :data:`DENSE_CHECK_SAMPLES`).
        times: Explicit sample times [s] instead of ``n``.
    """
    _, tau = sampled_torques(traj, inverse_dynamics, n, times=times)
    return np.max(np.abs(tau), axis=0)


def max_limit_excess(
    traj: Trajectory,
    inverse_dynamics: InverseDynamics,
    tau_max: ArrayLike,
    n: int | None = None,
    *,
    times: ArrayLike | None = None,
) -> float:
    """Return max over motors of (peak |tau_j| / tau_max_j - 1), clipped at 0 (a fraction).

    Args:
        traj: The trajectory.
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        tau_max: Torque limits [N m] (scalar or three values).
        n: Number of evenly spaced samples (default :data:`DENSE_CHECK_SAMPLES`).
        times: Explicit sample times [s] instead of ``n``.
    """
    lim = _limits("tau_max", tau_max, "N m")
    peaks = peak_torques(traj, inverse_dynamics, n, times=times)
    return max(0.0, float(np.max(peaks / lim)) - 1.0)


def matched_quintic(
    path: GeometricPath,
    peak_torques_target: ArrayLike,
    inverse_dynamics: InverseDynamics,
    n: int | None = None,
) -> Trajectory:
    """Return the shortest quintic timing whose peak torques stay within a torque set.

    The duration makes ``max_j peak_j / target_j = 1``: the quintic uses the
    same peak torque ratio as, e.g., a TOPPRA trajectory (pass its
    :func:`peak_torques`) or a limit set.

    Args:
        path: Geometric path (toppra protocol, s in [0, 1]).
        peak_torques_target: Per-motor torques to match [N m] (scalar or three, > 0).
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau``.
        n: Dense samples per evaluation (default :data:`DENSE_CHECK_SAMPLES`).

    Returns:
        The quintic trajectory; ``info["peak_ratio"]`` is the achieved
        ``max_j peak_j / target_j`` (1 within 1e-6 for rigid-body models).

    Raises:
        TimingError: Invalid target, a motor cannot hold the arm still on
            the path within its target, or the path does not move.
    """
    target = _limits("peak_torques_target", peak_torques_target, "N m")
    _check_path(path)
    inv_dyn = _checked_inverse_dynamics(inverse_dynamics)
    count = DENSE_CHECK_SAMPLES if n is None else _count("n", n, 2)
    unit = quintic(path, 1.0)
    t_unit = unit.dense_times(count)
    q, qd, qdd = unit.sample(t_unit)
    zeros = np.zeros(3)
    batch = getattr(inv_dyn, "batch", None)
    if batch is not None:
        G = batch(q, np.zeros_like(q), np.zeros_like(q))
        D = batch(q, qd, qdd) - G
    else:
        G = np.array([np.asarray(inv_dyn(a, zeros, zeros), dtype=float) for a in q])
        D = np.array([np.asarray(inv_dyn(a, b, c), dtype=float) for a, b, c in zip(q, qd, qdd, strict=True)]) - G
    over = np.abs(G) / target
    if np.max(over) >= 1.0:
        k, j = np.unravel_index(int(np.argmax(over)), over.shape)
        raise TimingError(
            f"motor {j + 1} needs {abs(G[k, j]):.4g} N m to hold still at s = {unit.s(t_unit[k])[0]:.3f}, "
            f"above its target {target[j]:.4g} N m; raise that target or choose another path"
        )
    absD = np.abs(D)
    if not np.any(absD > 1e-12 * np.max(target)):
        raise TimingError("the path does not move (no dynamic torque); give distinct start and goal")
    with np.errstate(divide="ignore"):
        x_bound = np.where(absD > 0, (target - np.sign(D) * G) / absD, np.inf)
    x_star = float(np.min(x_bound))
    duration = 1.0 / math.sqrt(x_star)

    def ratio(T: float) -> float:
        return float(np.max(peak_torques(quintic(path, T), inv_dyn, count) / target))

    r = ratio(duration)
    if abs(r - 1.0) > 1e-6:  # not a rigid-body model (friction...): bracket and solve
        from scipy.optimize import brentq

        lo, hi = duration, duration
        while ratio(lo) < 1.0:
            lo /= 1.5
        while ratio(hi) > 1.0:
            hi *= 1.5
            if hi > 1e6 * duration:
                raise TimingError("no quintic duration reaches the target torques; check inverse_dynamics")
        duration = float(brentq(lambda T: ratio(T) - 1.0, lo, hi, xtol=1e-9 * hi, rtol=1e-10))
        r = ratio(duration)
    traj = quintic(path, duration)
    traj.info.update({"peak_ratio": r, "target": target, "n": count})
    return traj


# --------------------------------------------------------------------------- helpers


def _toppra_path(path: GeometricPath) -> Any:
    """Wrap ``path`` in a subclass of toppra's ``AbstractGeometricPath`` (its constraints call ``eval``)."""
    from toppra.interpolator import AbstractGeometricPath

    class _Adapter(AbstractGeometricPath):
        def __call__(self, s: ArrayLike, order: int = 0) -> NDArray[np.float64]:
            return np.asarray(path(s, order), dtype=float)

        @property
        def dof(self) -> int:
            return 3

        @property
        def path_interval(self) -> NDArray[np.float64]:
            return np.array([0.0, 1.0])

    return _Adapter()


def _check_path(path: object) -> None:
    if not callable(path):
        raise TimingError("path must be callable as path(s, order); give a zrm_pin.planning.JointPath or a toppra path")
    dof = getattr(path, "dof", None)
    if dof != 3:
        raise TimingError(f"path.dof is {dof!r}; the manipulator has 3 joints, give a 3-DOF path")
    interval = np.asarray(getattr(path, "path_interval", None), dtype=float)
    # np.allclose(interval, [0, 1], rtol=0, atol=1e-12), without its overhead
    if interval.shape != (2,) or not (abs(interval[0]) <= 1e-12 and abs(interval[1] - 1.0) <= 1e-12):
        raise TimingError(f"path.path_interval is {interval.tolist()!r}; give a path over s in [0, 1]")
    s = np.linspace(0.0, 1.0, 11)
    for order in (0, 1, 2):
        out = np.asarray(path(s, order), dtype=float)
        if out.shape != (11, 3):
            raise TimingError(
                f"path(s, {order}) has shape {out.shape} for 11 values of s; it must be (11, 3)"
            )
        if not np.all(np.isfinite(out)):
            raise TimingError(f"path(s, {order}) is not finite; check the path")


def _checked_inverse_dynamics(inverse_dynamics: InverseDynamics) -> Callable[..., NDArray[np.float64]]:
    if not callable(inverse_dynamics):
        raise TimingError("inverse_dynamics must be a callable (q, qd, qdd) -> tau; pass a function")
    z = np.zeros(3)
    try:
        out = np.asarray(inverse_dynamics(z, z, z), dtype=float)
    except TimingError:
        raise
    except Exception as exc:  # user code: report any failure as a timing error
        raise TimingError(
            f"inverse_dynamics(q, qd, qdd) failed ({exc}); it must take three 3-vectors"
        ) from exc
    if out.shape != (3,):
        raise TimingError(f"inverse_dynamics returned shape {out.shape}; it must return three torques")

    def inv_dyn(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        return np.asarray(inverse_dynamics(np.asarray(q), np.asarray(qd), np.asarray(qdd)), dtype=float)

    batch = _batch_of(inverse_dynamics)
    if batch is not None:
        inv_dyn.batch = batch  # type: ignore[attr-defined]
    return inv_dyn


def _batch_of(inverse_dynamics: object) -> Callable[..., NDArray[np.float64]] | None:
    """Return the checked vectorized form ``inverse_dynamics.batch`` ((N, 3) arrays -> (N, 3)), or None.

    A callable may carry ``batch(q, qd, qdd)`` evaluating many states at once (e.g.
    :class:`zrm_pin.analytic.InverseDynamicsFunction`); it must equal the per-state call.
    """
    raw = getattr(inverse_dynamics, "batch", None)
    if not callable(raw):
        return None

    def batch(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        qa = np.asarray(q, dtype=float)
        out = np.asarray(raw(qa, np.asarray(qd, dtype=float), np.asarray(qdd, dtype=float)), dtype=float)
        if out.shape != qa.shape:
            raise TimingError(f"inverse_dynamics.batch returned shape {out.shape} for states of shape {qa.shape}; "
                              "it must return one row of three torques per state")
        return out

    return batch


_BATCH_CONSTRAINT: Any = None


def _batch_torque_constraint() -> Any:
    """Return toppra's ``JointTorqueConstraint`` with its coefficients from one batched evaluation.

    The coefficients are toppra's own (``a = ID(q, 0, q') - c``, ``b = ID(q, q', q'') - c``,
    ``c = ID(q, 0, 0)``, then the interpolation discretization), from ``inv_dyn.batch`` on the
    whole grid at once instead of three Python calls per grid point.
    """
    global _BATCH_CONSTRAINT
    if _BATCH_CONSTRAINT is None:
        import toppra.constraint as tconstraint
        from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

        class BatchTorqueConstraint(tconstraint.JointTorqueConstraint):
            def __init__(self, inv_dyn: Any, tau_lim: Any, fs_coef: Any,
                         discretization_scheme: Any = tconstraint.DiscretizationType.Collocation) -> None:
                # toppra's __init__ less its eager description string (numpy printing: 0.4 ms)
                tconstraint.LinearConstraint.__init__(self)
                self.inv_dyn = inv_dyn
                self.tau_lim = np.array(tau_lim, dtype=float)
                self.fs_coef = np.array(fs_coef)
                self.dof = self.tau_lim.shape[0]
                self.set_discretization_type(discretization_scheme)
                assert self.tau_lim.shape[1] == 2, "Wrong input shape."
                self.identical = True

            @property
            def _format_string(self) -> str:
                return "    Torque limit: \n" + "".join(
                    f"      J{i + 1:d}: {lim}" + "\n" for i, lim in enumerate(self.tau_lim))

            def compute_constraint_params(self, path: Any, gridpoints: NDArray[np.float64]) -> Any:
                if path.dof != self.get_dof():
                    raise ValueError(f"Wrong dimension: constraint dof ({self.get_dof()}) not equal to path dof "
                                     f"({path.dof})")
                batch = self.inv_dyn.batch
                p, ps, pss = path.eval(gridpoints), path.evald(gridpoints), path.evaldd(gridpoints)
                dof = path.dof
                F = np.vstack([np.eye(dof), -np.eye(dof)])
                g = np.concatenate([self.tau_lim[:, 1], -self.tau_lim[:, 0]])
                # one evaluation for the three: ID(q, 0, 0), ID(q, 0, q'), ID(q, q', q'')
                zero = np.zeros_like(p)
                n = len(p)
                tau = batch(np.concatenate([p, p, p]), np.concatenate([zero, zero, ps]),
                            np.concatenate([zero, ps, pss]))
                c = tau[:n]
                a = tau[n:2 * n] - c
                b = tau[2 * n:] - c
                c = c + self.fs_coef * np.sign(ps)
                if self.discretization_type == tconstraint.DiscretizationType.Collocation:
                    return a, b, c, F, g, None, None
                return canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, gridpoints, identical=True)

        _BATCH_CONSTRAINT = BatchTorqueConstraint
    return _BATCH_CONSTRAINT


_SEIDEL_TOPPRA: Any = None


def _seidel_toppra() -> Any:
    """Return toppra's ``TOPPRA`` class with its solver fixed to ``"seidel"`` (built once per process).

    toppra's own constructor searches the file system for every optional solver (qpOASES, cvxpy,
    ecos) at every instance, about 0.35 ms, before it takes the seidel solver asked for; this
    subclass builds the same seidel wrapper directly. The passes are toppra's own, unchanged.
    """
    global _SEIDEL_TOPPRA
    if _SEIDEL_TOPPRA is None:
        import toppra.algorithm as talgo
        from toppra.algorithm.algorithm import ParameterizationAlgorithm
        from toppra.solverwrapper.cy_seidel_solverwrapper import seidelWrapper

        class SeidelTOPPRA(talgo.TOPPRA):
            def __init__(self, constraint_list: Any, path: Any, gridpoints: Any = None,
                         parametrizer: Any = None) -> None:
                # ReachabilityAlgorithm.__init__ for solver_wrapper="seidel" and linear constraints
                ParameterizationAlgorithm.__init__(self, constraint_list, path, gridpoints=gridpoints,
                                                   parametrizer=parametrizer)
                self.solver_wrapper = seidelWrapper(self.constraints, self.path, self.gridpoints, solve_lp1d=True)

        _SEIDEL_TOPPRA = SeidelTOPPRA
    return _SEIDEL_TOPPRA


def _check_holding(
    path: GeometricPath, inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64],
    s_value: float, where: str,
) -> None:
    q = np.asarray(path(np.array([s_value]), 0), dtype=float).reshape(3)
    z = np.zeros(3)
    g = inv_dyn(q, z, z)
    j = int(np.argmax(np.abs(g) / tau_lim))
    if abs(g[j]) > tau_lim[j]:
        raise TimingError(
            f"motor {j + 1} needs {abs(g[j]):.4g} N m to hold still at the path {where} "
            f"(q = {np.round(q, 4).tolist()} rad) but tau_max[{j}] = {tau_lim[j]:.4g} N m; "
            f"raise that limit or balance the arm"
        )


def _toppra_failure(
    path: GeometricPath, inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64],
    gridpoints: NDArray[np.float64], code: object,
) -> TimingError:
    qs = np.asarray(path(gridpoints, 0), dtype=float)
    z = np.zeros(3)
    g = np.array([inv_dyn(q, z, z) for q in qs])
    over = np.abs(g) / tau_lim
    if np.max(over) > 1.0:
        k, j = np.unravel_index(int(np.argmax(over)), over.shape)
        return TimingError(
            f"no timing: motor {j + 1} needs {abs(g[k, j]):.4g} N m to hold still at s = {gridpoints[k]:.3f} "
            f"(q = {np.round(qs[k], 4).tolist()} rad) but tau_max[{j}] = {tau_lim[j]:.4g} N m; "
            f"raise that limit or choose another path"
        )
    return TimingError(
        f"TOPPRA found no timing ({getattr(code, 'value', code)}); the torque limits "
        f"{tau_lim.tolist()} N m may be too low for this path: raise them or use more grid points"
    )


def _times(t: ArrayLike) -> NDArray[np.float64]:
    arr = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
    if not np.all(np.isfinite(arr)):
        raise TimingError("sample times must be finite [s]; check t")
    return arr


def _positive(name: str, value: object, unit: str) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise TimingError(f"{name} = {value!r} is not a number; give a positive value [{unit}]") from None
    if isinstance(value, bool) or not math.isfinite(v) or v <= 0:
        raise TimingError(f"{name} = {value!r} must be finite and > 0 [{unit}]; give a positive value")
    return v


def _count(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise TimingError(f"{name} = {value!r} must be an integer >= {minimum}; give a larger count")
    return int(value)


def _limits(name: str, value: object, unit: str) -> NDArray[np.float64]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TimingError(f"{name} = {value!r} is not numeric; give three positive limits [{unit}]") from None
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise TimingError(f"{name} has shape {arr.shape}; give three limits [{unit}], one per motor")
    bad = ~(np.isfinite(arr) & (arr > 0))
    if np.any(bad):
        j = int(np.argmax(bad))
        raise TimingError(f"{name}[{j}] = {arr[j]!r} must be finite and > 0 [{unit}]; give a positive limit")
    return arr
