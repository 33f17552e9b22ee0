"""TOPPRA for a path of any number of joints, under the velocity and effort limits of its URDF.

The path is known on a grid of its parameter ``s`` in [0, 1] only through its coefficients, computed by the
caller from its own dynamics (:mod:`zrm_pin.multibody.rns`): each limited torque is ``tau(s) = a(s) u + b(s) x +
c(s)`` with ``x = sd^2`` and ``u = sdd`` (toppra's canonical form: ``c = ID(q, 0, 0)``, ``a = ID(q, 0, q') - c``,
``b = ID(q, q', q'') - c``), and each limited joint rate is ``r(s) sd``. So one solver serves a fixed base (the
held base's inverse dynamics) and a floating one (the free system's), open chains and closed ones (passive joints'
rates through the closures).

Choices (as :func:`zrm_pin.timing.time_optimal` makes them for the planar arm, whose 3-joint paths that module
takes): toppra 0.6.10 with the ``"seidel"`` solver and the *interpolation* discretization of the torque rows,
rest to rest, and the time scaling rebuilt with constant path acceleration between grid points
(:class:`zrm_pin.timing.ConstAccelScaling`). The result is checked at the caller's check points (between the grid
points too): if a limit is exceeded there, the limits handed to toppra are backed off by one and a half times the
excess and the problem is solved again, at most :data:`MAX_ATTEMPTS` times; a result that still breaks a limit is
never returned. Limits so wide that the path speed would pass toppra's own cap on ``sd^2``
(``toppra.constants.MAXX``) are solved in a slowed time and the speeds scaled back (``a u + b x + c <= tau`` is
``a u' + b x' + c / k <= tau / k`` with ``x = k x'``), which is exact.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import TimingError

__all__ = ["MAX_ATTEMPTS", "GridLimits", "TimedGrid", "limit_use", "path_motion", "shares",
           "time_optimal_grid"]

#: Most TOPPRA solves (each after backing the limits off by what the check measured).
MAX_ATTEMPTS = 6

#: Largest ``sd^2`` [1/s^2] toppra is handed before the problem is solved in a slowed time (toppra caps ``x`` at
#: ``toppra.constants.MAXX`` = 1e4).
_X_CAP = 1e3


@dataclass(frozen=True)
class GridLimits:
    """A path's limited quantities at some values of ``s``.

    Attributes:
        s: The path parameters [-], (n,), increasing, in [0, 1].
        a, b, c: Torque coefficients (n, k) [N m s^2, N m s^2, N m] of the ``k`` joints with an effort limit.
        rates: ``dq/ds`` (n, m) [rad] of the ``m`` joints with a velocity limit.
    """

    s: NDArray[np.float64]
    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c: NDArray[np.float64]
    rates: NDArray[np.float64]


@dataclass(frozen=True)
class TimedGrid:
    """A TOPPRA result: the path velocities at the grid points, and how it was made.

    Attributes:
        sd: ``ds/dt`` at the grid points [1/s].
        attempts: TOPPRA solves made.
        backoff: Fraction taken off the limits for the accepted solve [-].
        effort_use: Largest ``|tau| / effort limit`` at the check points [-] (None without effort limits).
        velocity_use: Largest ``|qd| / velocity limit`` at the check points [-] (None without velocity limits).
    """

    sd: NDArray[np.float64]
    attempts: int
    backoff: float
    effort_use: float | None
    velocity_use: float | None


def path_motion(grid: NDArray[np.float64], sd: NDArray[np.float64],
                s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The constant-acceleration scaling at path parameters ``s``: ``(x = sd^2 [1/s^2], u = sdd [1/s^2], t [s])``."""
    x_grid = sd**2
    ds = np.diff(grid)
    u_grid = (x_grid[1:] - x_grid[:-1]) / (2.0 * ds)
    vsum = sd[:-1] + sd[1:]
    t_grid = np.concatenate([[0.0], np.cumsum(2.0 * ds / vsum)])
    i = np.clip(np.searchsorted(grid, s, side="right") - 1, 0, len(ds) - 1)
    h = s - grid[i]
    x = np.maximum(x_grid[i] + 2.0 * u_grid[i] * h, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = t_grid[i] + np.where(h > 0, 2.0 * h / (sd[i] + np.sqrt(x)), 0.0)
    return x, u_grid[i], t


def shares(limits: GridLimits, x: NDArray[np.float64], u: NDArray[np.float64], effort: NDArray[np.float64] | None,
           velocity: NDArray[np.float64] | None) -> tuple[float | None, float | None]:
    """The largest ``|tau| / effort`` and ``|qd| / velocity`` at the points of ``limits`` moved at ``x = sd^2`` and
    ``u = sdd`` [1/s^2] there (None for a limit not given)."""
    e = v = None
    if effort is not None:
        tau = limits.a * u[:, None] + limits.b * x[:, None] + limits.c
        e = float(np.max(np.abs(tau) / effort))
    if velocity is not None:
        v = float(np.max(np.abs(limits.rates) * np.sqrt(x)[:, None] / velocity))
    return e, v


def limit_use(limits: GridLimits, grid: NDArray[np.float64], sd: NDArray[np.float64],
              effort: NDArray[np.float64] | None,
              velocity: NDArray[np.float64] | None) -> tuple[float | None, float | None]:
    """The largest ``|tau| / effort`` and ``|qd| / velocity`` at the points of ``limits`` for the timing ``sd``."""
    x, u, _ = path_motion(grid, sd, limits.s)
    return shares(limits, x, u, effort, velocity)


@contextlib.contextmanager
def _quiet_toppra() -> Iterator[None]:
    """toppra logs its failures as warnings; the caller turns them into one clear error."""
    log = logging.getLogger("toppra")
    old = log.level
    log.setLevel(logging.ERROR)
    try:
        yield
    finally:
        log.setLevel(old)


def _toppra(grid: NDArray[np.float64], torque: GridLimits | None, effort: NDArray[np.float64] | None,
            rates: NDArray[np.float64] | None,
            velocity: NDArray[np.float64] | None) -> tuple[NDArray[np.float64] | None, object]:
    import toppra.algorithm as talgo  # imported here: toppra pulls in matplotlib
    import toppra.constraint as tconstraint
    from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate
    from toppra.interpolator import AbstractGeometricPath

    class _Given(tconstraint.LinearConstraint):
        def __init__(self, params: tuple[Any, ...], dof: int, identical: bool) -> None:
            super().__init__()
            self._params, self.dof, self.identical = params, dof, identical

        def compute_constraint_params(self, path: Any, gridpoints: Any, *args: Any, **kwargs: Any) -> Any:
            return self._params

    class _Span(AbstractGeometricPath):
        def __call__(self, s: Any, order: int = 0) -> Any:  # the coefficients are given: never evaluated
            raise NotImplementedError

        @property
        def dof(self) -> int:
            return 1

        @property
        def path_interval(self) -> NDArray[np.float64]:
            return np.array([grid[0], grid[-1]])

    constraints: list[Any] = []
    if torque is not None and effort is not None:
        k = effort.size
        F = np.vstack([np.eye(k), -np.eye(k)])
        g = np.concatenate([effort, effort])
        params = canlinear_colloc_to_interpolate(torque.a, torque.b, torque.c, F, g, None, None, grid,
                                                 identical=True)
        constraints.append(_Given(tuple(params), 1, True))
    if rates is not None and velocity is not None:
        with np.errstate(divide="ignore"):
            x_max = np.min((velocity / np.abs(rates)) ** 2, axis=1)
        xbound = np.column_stack([np.zeros(grid.size), np.minimum(x_max, 1e16)])
        constraints.append(_Given((None, None, None, None, None, None, xbound), 1, False))
    with _quiet_toppra():
        instance = talgo.TOPPRA(constraints, _Span(), gridpoints=grid, solver_wrapper="seidel",
                                parametrizer="ParametrizeConstAccel")
        instance.compute_parameterization(0.0, 0.0)
    data = instance.problem_data
    ok = data.sd_vec is not None and "Ok" in str(data.return_code)
    return (np.asarray(data.sd_vec, dtype=float) if ok else None), data.return_code


def _solve_scaled(grid: NDArray[np.float64], coefficients: GridLimits, effort: NDArray[np.float64] | None,
                  velocity: NDArray[np.float64] | None) -> tuple[NDArray[np.float64] | None, object]:
    """One rest-to-rest solve, in a slowed time when the limits allow path speeds beyond toppra's cap."""
    kappa = 1.0
    code: object = None
    for _ in range(8):
        c = coefficients
        sd, code = _toppra(grid, GridLimits(c.s, c.a, c.b, c.c / kappa, c.rates),
                           None if effort is None else effort / kappa, c.rates,
                           None if velocity is None else velocity / np.sqrt(kappa))
        if sd is None:
            return None, code
        top = float(np.max(sd**2))
        if top < _X_CAP:
            return sd * np.sqrt(kappa), code
        kappa *= top / (0.1 * _X_CAP)
    return None, code


def time_optimal_grid(grid: NDArray[np.float64], coefficients: GridLimits, check: GridLimits,
                      effort: NDArray[np.float64] | None, velocity: NDArray[np.float64] | None,
                      names: Sequence[str] | None = None) -> TimedGrid:
    """The time-optimal rest-to-rest timing of a path on ``grid`` under effort and velocity limits, checked.

    Args:
        grid: The grid in ``s`` [-], increasing from 0 to 1.
        coefficients: The limited quantities at the grid points (``coefficients.s == grid``).
        check: The same at the check points (the grid points and points between them).
        effort: The effort limits [N m or N] of the torque columns, or None.
        velocity: The velocity limits [rad/s or m/s] of the rate columns, or None.
        names: The torque columns' joints, for the messages (default: numbered).

    Raises:
        TimingError: No limit to time against, an effort limit below what holds the arm still at a grid point,
            toppra's failure (its reason), or a result that still breaks a limit after :data:`MAX_ATTEMPTS`.
    """
    if effort is None and velocity is None:
        raise TimingError("the URDF gives no velocity or effort limit for the joints; TOPPRA has nothing to time "
                          "against: give a duration (a quintic)")
    if effort is not None:
        hold = np.abs(coefficients.c) / effort
        if float(hold.max()) >= 1.0:
            i, j = np.unravel_index(int(np.argmax(hold)), hold.shape)
            joint = f"joint {names[int(j)]}" if names is not None else f"torque column {j + 1}"
            raise TimingError(f"{joint} needs {abs(coefficients.c[i, j]):.4g} (N m or N) to hold the arm still at "
                              f"s = {grid[i]:.4f}, beyond its effort limit {effort[j]:.4g}; the arm cannot move "
                              "along this line within the URDF's effort limits")
    backoff = 0.0
    for attempt in range(1, MAX_ATTEMPTS + 1):
        keep = 1.0 - backoff
        sd, code = _solve_scaled(grid, coefficients, None if effort is None else effort * keep,
                                 None if velocity is None else velocity * keep)
        if sd is None:
            raise TimingError(f"TOPPRA found no timing of the line under the URDF's limits ({code}); give a "
                              "duration (a quintic) or loosen the limits")
        e, v = limit_use(check, grid, sd, effort, velocity)
        excess = max(0.0, (e or 0.0) - 1.0, (v or 0.0) - 1.0)
        if excess <= 0.0:
            return TimedGrid(sd, attempt, backoff, e, v)
        backoff = min(0.5, backoff + 1.5 * excess + 1e-9)
    raise TimingError(f"TOPPRA's timing still exceeds a limit by {100 * excess:.3g} % between its grid points after "
                      f"{MAX_ATTEMPTS} solves; give more grid points or a duration (a quintic)")
