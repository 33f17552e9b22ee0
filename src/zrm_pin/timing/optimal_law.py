"""Time a geometric joint path in (near) minimum time under torque and velocity limits: TOPPRA, checked densely.

Choices:

* :func:`time_optimal` is TOPPRA (toppra 0.6.10, through :mod:`zrm_pin.timing._toppra_backend`) with a
  symmetric ``JointTorqueConstraint`` (with the joints' friction when given: Coulomb in its constant term,
  viscous through a tangent bound, see :func:`time_optimal`) and an optional ``JointVelocityConstraint``, solver
  ``"seidel"``, the *interpolation* discretization and ``parametrizer="ParametrizeConstAccel"``. The default
  spline parametrizer overshoots torque limits between grid points by 10-26 % (``shared/notes/pitfalls.md``).
  With constant path acceleration per grid interval, ``sd^2`` is linear in ``s`` inside the interval, and
  the interpolation scheme enforces the interval's acceleration at both of its ends; so the torque can only
  leave the limits through the curvature of the dynamics between two grid points (gravity, Coriolis), which
  is small. The scaling is rebuilt here from the grid and toppra's path velocities with the same
  constant-acceleration formulas (:class:`~zrm_pin.timing.ConstAccelScaling`; ``toppra_trajectory`` keeps
  toppra's own object for comparison), so ``q(t)`` is exactly ``path(s(t))``.
* The result is checked under dense sampling (at least :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES` instants,
  ten per grid interval). On straight lines the measured excess was below 1e-7 for 11 to 801 grid points; on
  a curved path it was 28 % with 11 points, 4 % with 31 and 0.04 % with 201. If the excess is over
  :data:`TORQUE_TOLERANCE` (0.5 %) the grid is refined (``2 N - 1`` points) and the limits handed to toppra
  are backed off by a third of the measured excess, and the problem is solved again (at most
  :data:`MAX_ATTEMPTS` times); a trajectory that still violates the limits is never returned.
* Limits of any size: toppra's seidel solver failed ("not controllable") once the squared path speeds passed a
  few 1e6 (the paper's motion under 9e5 N m with gravity; 8e5 N m worked). Past :data:`TOPPRA_MAXX` the problem
  is solved in a slowed time and its speeds scaled back, which is exact (in space the duration then scales as
  ``1 / sqrt`` of the limits to 1e-6 from 1 to 1e12 times them).
* Failures are :class:`~zrm_pin.errors.TimingError` with the reason: a motor that cannot even hold the arm
  still at an end of the path (its gravity torque ``inverse_dynamics(q, 0, 0)`` is above its limit) is named
  with the needed torque and the limit, and so is one whose Coulomb friction and gravity take its whole limit.
* How the result was made is typed: the trajectory's ``report`` is a :class:`TimeOptimalReport`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_SAMPLES, count, per_motor
from ..errors import TimingError
from ._inputs import InverseDynamics, _check_path, _checked_inverse_dynamics
from ._toppra_backend import _solve, _toppra_path
from .torques import MotorFriction, torques_at
from .trajectory import (
    DENSE_CHECK_SAMPLES,
    ConstAccelScaling,
    GeometricPath,
    TimeOptimalAttempt,
    TimeOptimalReport,
    Trajectory,
)

#: Largest accepted excess of a TOPPRA result over a torque or velocity limit (fraction).
TORQUE_TOLERANCE = 0.005

#: Default number of grid points of :func:`time_optimal`.
DEFAULT_GRID_POINTS = 201

#: Most grid points :func:`time_optimal` takes (each refinement about doubles them, up to 16 times this).
MAX_GRID_POINTS = 10_001

#: Most TOPPRA solves :func:`time_optimal` tries before giving up.
MAX_ATTEMPTS = 5

#: A time-optimal result drives some motor to its (backed-off) limit; one that stays this fraction
#: below every limit was set by toppra's own path-speed cap instead, and is refused.
UNBOUND_MARGIN = 0.02

#: Largest squared path speed ``sd^2`` [1/s^2] toppra is handed (about): toppra's own constants bound ``x = sd^2``
#: by ``toppra.constants.MAXX`` = 1e4, and its seidel solver lost the instance ("not controllable") beyond a few
#: 1e6 with gravity on (measured: the paper's motion under limits of 9e5 N m, sd^2 about 4e6, failed and 8e5 N m
#: worked; a shorter line failed at 3e5 N m, sd^2 about 9e6). A path whose limits allow more is solved in a slower
#: time, where the limits and
#: the gravity torques are divided by ``kappa`` and the path speeds multiplied back by ``sqrt(kappa)`` after
#: (``a u + b x + c <= tau`` is ``a u' + b x' + c / kappa <= tau / kappa`` with ``x = kappa x'``): the same
#: timing, exactly, for any size of limits.
TOPPRA_MAXX = 1e4

#: TOPPRA solves that bound the viscous friction, each at the path speeds of the one before (see time_optimal).
VISCOUS_PASSES = 4


def time_optimal(
    path: GeometricPath,
    tau_max: ArrayLike,
    inverse_dynamics: InverseDynamics,
    vel_max: ArrayLike | None = None,
    grid_points: int = DEFAULT_GRID_POINTS,
    *,
    n_check: int | None = None,
    friction: MotorFriction | None = None,
) -> Trajectory:
    """Time a path in (near) minimum time under symmetric torque (and velocity) limits, rest to rest.

    Args:
        path: Geometric path (toppra protocol, s in [0, 1]).
        tau_max: Torque limits |tau_j| <= tau_max_j of the three motors [N m]
            (a scalar applies to all three).
        inverse_dynamics: Callable ``(q, qd, qdd) -> tau`` [rad, rad/s,
            rad/s^2 -> N m] for one state, e.g. ``arm.robot.inverse_dynamics`` or
            ``functools.partial(zrm_pin.model.analytic.inverse_dynamics, params)``.
        vel_max: Optional joint rate limits |qd_j| <= vel_max_j [rad/s].
        grid_points: TOPPRA grid points of the first attempt, from 10 to :data:`MAX_GRID_POINTS`.
        n_check: Dense samples for the final check, from 2 to :data:`zrm_pin._checks.MAX_SAMPLES` (default:
            the larger of :data:`~zrm_pin.timing.DENSE_CHECK_SAMPLES` and ten per grid interval).
        friction: The joints' friction as the motors feel it (:class:`~zrm_pin.timing.MotorFriction`), or None:
            the limits then hold the rigid-body torques plus the friction. Coulomb friction enters TOPPRA's
            constraint exactly (on a path run forward its sign is a function of s); viscous friction, ``V(s) sd``,
            is not of TOPPRA's form (linear in ``x = sd^2``) and enters through the tangent bound ``sd <= (x /
            sd_0 + sd_0) / 2``, refined over :data:`VISCOUS_PASSES` solves. The dense check measures the full
            friction.

    Returns:
        The trajectory (``kind == "toppra"``); its ``report`` is a :class:`TimeOptimalReport`.

    Raises:
        TimingError: Invalid limits or path; a motor cannot hold the arm
            still at an end of the path, or its friction and gravity take its whole
            limit; TOPPRA finds no timing; no limit binds (the timing set by toppra's
            own path-speed cap, which the slowed solve should prevent: kept as a
            guard); or no attempt keeps the limits within :data:`TORQUE_TOLERANCE`.
    """
    tau_lim, vel_lim, n_grid, n_fixed, inv_dyn = _checked_inputs(
        path, tau_max, inverse_dynamics, vel_max, grid_points, n_check, friction)
    adapter = _toppra_path(path)
    kappa = _speed_scale(path, inv_dyn, tau_lim)
    solve_dyn = inv_dyn if kappa == 1.0 else _slowed(inv_dyn, kappa)
    backoff = 0.0
    history: list[TimeOptimalAttempt] = []
    for attempt in range(1, MAX_ATTEMPTS + 1):
        lim = tau_lim * (1.0 - backoff)
        vl = None if vel_lim is None else vel_lim * (1.0 - backoff)
        solution, traj = _timed(adapter, path, solve_dyn, inv_dyn, tau_lim, lim, vl, n_grid, kappa, friction)
        n_dense = n_fixed or max(DENSE_CHECK_SAMPLES, 10 * (n_grid - 1) + 1)
        torque_ratio, velocity_ratio = _dense_ratios(traj, inv_dyn, tau_lim, vel_lim, friction, n_dense)
        torque_excess, velocity_excess = max(0.0, torque_ratio - 1.0), max(0.0, velocity_ratio - 1.0)
        history.append(TimeOptimalAttempt(n_grid, backoff, torque_excess, velocity_excess))
        worst = max(torque_excess, velocity_excess)
        _check_binding(traj, max(torque_ratio, velocity_ratio), backoff)
        if worst <= TORQUE_TOLERANCE:
            traj.report = TimeOptimalReport(
                grid_points=n_grid,
                attempts=attempt,
                backoff=backoff,
                torque_excess=torque_excess,
                velocity_excess=velocity_excess,
                n_check=n_dense,
                solve_ms=1e3 * solution.seconds,
                history=tuple(history),
            )
            return traj
        # Halving the grid step cuts the between-point excess about fourfold: refine the grid and
        # back the limits off by a third of the excess measured (plus 0.1 %) for what is left.
        backoff = min(0.2, 1.0 - (1.0 - backoff) / (1.0 + worst / 3.0) + 0.001)
        n_grid = 2 * n_grid - 1
    raise TimingError(
        f"TOPPRA results exceed the limits by {100 * worst:.2f} % under dense sampling after "
        f"{MAX_ATTEMPTS} attempts (last grid {history[-1].grid_points} points); use a smoother path or a finer grid",
        excess=worst
    )


def _checked_inputs(
    path: GeometricPath, tau_max: ArrayLike, inverse_dynamics: InverseDynamics, vel_max: ArrayLike | None,
    grid_points: int, n_check: int | None, friction: MotorFriction | None,
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, int, int | None, Callable[..., NDArray[np.float64]]]:
    """Check :func:`time_optimal`'s inputs in its documented order; return the torque limits [N m], the rate limits
    [rad/s] or None, the grid points, the fixed check samples or None, and the checked inverse dynamics.

    Raises:
        TimingError: An invalid input, a path that does not move, or a motor that cannot hold the arm still at an
            end of the path.
    """
    tau_lim = per_motor(tau_max, "tau_max", "N m", TimingError)
    vel_lim = None if vel_max is None else per_motor(vel_max, "vel_max", "rad/s", TimingError)
    if not callable(inverse_dynamics):
        raise TimingError("inverse_dynamics must be a callable (q, qd, qdd) -> tau; pass a function")
    n_grid = count(grid_points, "grid_points", 10, TimingError, maximum=MAX_GRID_POINTS, what="grid points")
    n_fixed = None if n_check is None else count(n_check, "n_check", 2, TimingError, maximum=MAX_SAMPLES,
                                                  what="check samples")
    if friction is not None and not isinstance(friction, MotorFriction):
        raise TimingError(f"friction is a {type(friction).__name__}, not a MotorFriction; give "
                          "zrm_pin.timing.MotorFriction(S, coulomb, viscous) or None")
    _check_path(path)
    inv_dyn = _checked_inverse_dynamics(inverse_dynamics)

    s_probe = np.linspace(0.0, 1.0, 101)
    if not np.any(np.abs(np.asarray(path(s_probe, 1), dtype=float)) > 0.0):
        raise TimingError("the path does not move (dq/ds = 0 everywhere); give distinct start and goal")
    for s_end, where in ((0.0, "start"), (1.0, "end")):
        _check_holding(path, inv_dyn, tau_lim, s_end, where)
    return tau_lim, vel_lim, n_grid, n_fixed, inv_dyn


def _timed(
    adapter: object, path: GeometricPath, solve_dyn: Callable[..., NDArray[np.float64]],
    inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64], lim: NDArray[np.float64],
    vl: NDArray[np.float64] | None, n_grid: int, kappa: float, friction: MotorFriction | None,
) -> tuple[Any, Trajectory]:
    """Solve TOPPRA on ``n_grid`` points under the (backed-off) limits ``lim`` [N m] and ``vl`` [rad/s]; return
    toppra's solution and the trajectory rebuilt from its path speeds, or raise why it found no timing."""
    gridpoints = np.linspace(0.0, 1.0, n_grid)
    solution, sd = _solve_scaled(adapter, path, solve_dyn, lim, vl, gridpoints, kappa, friction)
    if sd is None:
        raise _toppra_failure(path, inv_dyn, tau_lim, gridpoints, solution.return_code, friction)
    traj = Trajectory(path, ConstAccelScaling(gridpoints, sd), kind="toppra",
                      toppra_trajectory=solution.output if kappa == 1.0 else None)
    return solution, traj


def _dense_ratios(
    traj: Trajectory, inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64],
    vel_lim: NDArray[np.float64] | None, friction: MotorFriction | None, n_dense: int,
) -> tuple[float, float]:
    """Return the largest ratios of torque (with the friction) to ``tau_lim`` and of joint rate to ``vel_lim`` (0
    without rate limits) over ``n_dense`` instants of ``traj``: max_limit_excess's torques and the velocities from
    one sampling of the states."""
    q, qd, qdd = traj.sample(np.linspace(0.0, traj.duration, n_dense))  # refined grids: past MAX_SAMPLES
    tau = torques_at(inv_dyn, q, qd, qdd)
    if friction is not None:
        tau = tau + friction.torques(qd)
    torque_ratio = float(np.max(np.max(np.abs(tau), axis=0) / tau_lim))
    velocity_ratio = 0.0 if vel_lim is None else float(np.max(np.max(np.abs(qd), axis=0) / vel_lim))
    return torque_ratio, velocity_ratio


def _check_binding(traj: Trajectory, binding: float, backoff: float) -> None:
    """Raise if no limit binds: the motors stay :data:`UNBOUND_MARGIN` below every (backed-off) limit, so the
    timing was set by toppra's own path-speed cap."""
    if binding < (1.0 - backoff) * (1.0 - UNBOUND_MARGIN):
        raise TimingError(
            f"no limit binds: TOPPRA stopped at its own path-speed cap ({traj.duration:.3g} s) with the "
            f"motors at most {100 * binding:.3g} % of their limits; give realistic limits (tau_max in N m, "
            "vel_max in rad/s)")


def _speed_scale(path: GeometricPath, inv_dyn: Callable[..., NDArray[np.float64]],
                 tau_lim: NDArray[np.float64]) -> float:
    """Return ``kappa`` >= 1 that brings the squared path speeds TOPPRA would reach to :data:`TOPPRA_MAXX` or below.

    The estimate: the path speed at which the dynamic torque terms ``H q'`` (per unit path acceleration) and
    ``H q'' + C(q, q') q'`` (per unit ``sd^2``) alone reach the limits, ``min_j tau_j / max_s max(|a_j|, |b_j|)``
    (friction only lowers the speeds).
    """
    s = np.linspace(0.0, 1.0, 101)
    q, dq, ddq = (np.asarray(path(s, k), dtype=float) for k in (0, 1, 2))
    zero = np.zeros_like(q)
    g = torques_at(inv_dyn, q, zero, zero)
    a = np.abs(torques_at(inv_dyn, q, zero, dq) - g).max(axis=0)
    b = np.abs(torques_at(inv_dyn, q, dq, ddq) - g).max(axis=0)
    coef = np.maximum(a, b)
    moving = coef > 0
    if not np.any(moving):
        return 1.0
    x = float(np.min(tau_lim[moving] / coef[moving]))
    return 1.0 if not np.isfinite(x) or x <= TOPPRA_MAXX else x / TOPPRA_MAXX


def _slowed(inv_dyn: Callable[..., NDArray[np.float64]], kappa: float) -> Callable[..., NDArray[np.float64]]:
    """Return the dynamics of the slowed problem: ``ID(q, qd, qdd) - (1 - 1/kappa) ID(q, 0, 0)`` [N m], batched.

    With limits ``tau / kappa`` TOPPRA's constraint is then the original one with ``x = kappa x'``, ``u = kappa u'``.
    """
    shrink = 1.0 - 1.0 / kappa

    def batch(q: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64]) -> NDArray[np.float64]:
        q = np.asarray(q, dtype=float)
        zero = np.zeros_like(q)
        return torques_at(inv_dyn, q, np.asarray(qd), np.asarray(qdd)) - shrink * torques_at(inv_dyn, q, zero, zero)

    def one(q: NDArray[np.float64], qd: NDArray[np.float64], qdd: NDArray[np.float64]) -> NDArray[np.float64]:
        return batch(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))[0]

    one.batch = batch  # type: ignore[attr-defined]
    return one


def _solve_scaled(adapter: object, path: GeometricPath, solve_dyn: Callable[..., NDArray[np.float64]],
                  lim: NDArray[np.float64], vl: NDArray[np.float64] | None, gridpoints: NDArray[np.float64],
                  kappa: float, friction: MotorFriction | None) -> tuple[Any, NDArray[np.float64] | None]:
    """Solve TOPPRA on the problem slowed by ``kappa``, with the friction; return toppra's solution and the path
    speeds of the real problem at the grid points [1/s] (None when it found none).

    Viscous friction ``|V(s)| sd`` is bounded by the tangent of ``sqrt`` at a speed ``sd_0(s)``,
    ``sd <= (x / sd_0 + sd_0) / 2``, which holds for every ``x = sd^2`` and is exact at ``sd = sd_0``: each solve
    keeps the limits whatever ``sd_0``, and :data:`VISCOUS_PASSES` solves, each at the last one's speeds (the
    first at the speeds without viscous friction, or slower where viscous friction would take the limit's whole
    margin over gravity and Coulomb friction; a pass that finds no timing is tried again at half its speeds), bring
    it to the time-optimal timing (the paper's line under 1 N m: the durations of passes 2 and 4 agree to 1e-5).
    """
    root = np.sqrt(kappa)
    vls = None if vl is None else vl / root
    coulomb = None
    dq = np.asarray(path(gridpoints, 1), dtype=float)
    if friction is not None:
        coulomb = friction.coulomb_along(dq) / kappa
        if not np.any(coulomb):
            coulomb = None
    solution = _solve(adapter, solve_dyn, lim / kappa, vls, gridpoints, coulomb=coulomb)
    if friction is not None and np.any(friction.viscous):
        solution = _viscous_refined(adapter, path, solve_dyn, lim, vls, gridpoints, kappa, friction.viscous_gain(dq),
                                    coulomb, solution)
    return solution, None if solution.sd is None else root * solution.sd


def _viscous_refined(adapter: object, path: GeometricPath, solve_dyn: Callable[..., NDArray[np.float64]],
                     lim: NDArray[np.float64], vls: NDArray[np.float64] | None, gridpoints: NDArray[np.float64],
                     kappa: float, viscous_gain: NDArray[np.float64], coulomb: NDArray[np.float64] | None,
                     solution: Any) -> Any:
    """Return toppra's solution of the slowed problem with the viscous friction's tangent bound (``viscous_gain``
    is ``V(s)`` at the grid points [N m s]), refined over :data:`VISCOUS_PASSES` solves from ``solution`` (the
    solve without it), as :func:`_solve_scaled` tells."""
    gain = np.abs(viscous_gain) / np.sqrt(kappa)  # the slowed problem's |V| per unit of its sd'
    q = np.asarray(path(gridpoints, 0), dtype=float)
    zero = np.zeros_like(q)
    still = np.abs(torques_at(solve_dyn, q, zero, zero) + (0.0 if coulomb is None else coulomb))
    with np.errstate(divide="ignore", invalid="ignore"):  # the speed at which viscous friction takes the margin
        cap = np.where(gain > 0, np.maximum(lim / kappa - still, 0.0) / gain, np.inf).min(axis=1)
    at = np.minimum(cap, np.inf if solution.sd is None else solution.sd)
    best = None
    for _ in range(VISCOUS_PASSES):
        top = float(np.max(at[np.isfinite(at)], initial=0.0))
        speed = np.maximum(np.where(np.isfinite(at), at, top), 1e-3 * max(top, 1e-300))
        trial = _solve(adapter, solve_dyn, lim / kappa, vls, gridpoints, coulomb=coulomb,
                       viscous=(gain / (2.0 * speed[:, None]), gain * speed[:, None] / 2.0))
        if trial.sd is None:  # tangent taken too fast for the limits somewhere: slower
            at = 0.5 * speed
            continue
        best, at = trial, trial.sd
    return best if best is not None else trial


def _check_holding(
    path: GeometricPath, inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64],
    s_value: float, where: str,
) -> None:
    """Raise if a motor cannot hold the arm still at ``path(s_value)`` within ``tau_lim`` [N m]."""
    q = np.asarray(path(np.array([s_value]), 0), dtype=float).reshape(3)
    z = np.zeros(3)
    g = inv_dyn(q, z, z)
    j = int(np.argmax(np.abs(g) / tau_lim))
    if abs(g[j]) > tau_lim[j]:
        raise TimingError(
            f"motor {j + 1} needs {abs(g[j]):.4g} N m to hold still at the path {where} "
            f"(q = {np.round(q, 4).tolist()} rad) but tau_max[{j}] = {tau_lim[j]:.4g} N m; "
            f"raise that limit or balance the arm", motor=j, value=abs(g[j]), upper=tau_lim[j], s=s_value, q=q
        )


def _toppra_failure(
    path: GeometricPath, inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64],
    gridpoints: NDArray[np.float64], code: object, friction: MotorFriction | None = None,
) -> TimingError:
    """Return the error for a TOPPRA solve that found no timing: a motor that cannot hold still, one whose Coulomb
    friction and gravity leave it nothing to move with, or ``code``."""
    qs = np.asarray(path(gridpoints, 0), dtype=float)
    zero = np.zeros_like(qs)
    g = torques_at(inv_dyn, qs, zero, zero)
    over = np.abs(g) / tau_lim
    if np.max(over) > 1.0:
        k, j = np.unravel_index(int(np.argmax(over)), over.shape)
        return TimingError(
            f"no timing: motor {j + 1} needs {abs(g[k, j]):.4g} N m to hold still at s = {gridpoints[k]:.3f} "
            f"(q = {np.round(qs[k], 4).tolist()} rad) but tau_max[{j}] = {tau_lim[j]:.4g} N m; "
            f"raise that limit or choose another path", motor=j, value=abs(g[k, j]), upper=tau_lim[j],
            s=gridpoints[k], q=qs[k]
        )
    if friction is not None:
        creep = np.abs(g + friction.coulomb_along(np.asarray(path(gridpoints, 1), dtype=float))) / tau_lim
        if np.max(creep) >= 1.0 - 1e-9:
            k, j = np.unravel_index(int(np.argmax(creep)), creep.shape)
            return TimingError(
                f"no timing: at s = {gridpoints[k]:.3f} motor {j + 1} needs {creep[k, j] * tau_lim[j]:.4g} N m for the "
                f"joints' Coulomb friction and gravity alone, moving at any speed along the path, and tau_max[{j}] = "
                f"{tau_lim[j]:.4g} N m leaves nothing to accelerate with; raise that limit or lower the friction",
                motor=j, value=creep[k, j] * tau_lim[j], upper=tau_lim[j], s=gridpoints[k], q=qs[k]
            )
    return TimingError(
        f"TOPPRA found no timing ({getattr(code, 'value', code)}); the torque limits "
        f"{tau_lim.tolist()} N m may be too low for this path: raise them or use more grid points"
    )
