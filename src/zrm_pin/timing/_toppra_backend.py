"""The one place that knows toppra's internals: one TOPPRA solve, as :func:`~zrm_pin.timing.time_optimal` needs it.

Mirrors **toppra 0.6.10** (``pip show toppra``); check these against a new toppra before raising its pin:

* :func:`_toppra_path` subclasses ``toppra.interpolator.AbstractGeometricPath``, whose ``eval``,
  ``evald`` and ``evaldd`` toppra's constraints call;
* :func:`_batch_torque_constraint` subclasses ``toppra.constraint.JointTorqueConstraint``: its
  ``__init__`` less the eager description string (numpy array printing), and its
  ``compute_constraint_params`` with toppra's own formulas (``c = ID(q, 0, 0)``, ``a = ID(q, 0, q') - c``,
  ``b = ID(q, q', q'') - c``, friction ``fs_coef sign(q')``, then
  ``toppra.constraint.linear_constraint.canlinear_colloc_to_interpolate``), evaluated through
  ``inv_dyn.batch`` on the whole grid at once instead of three Python calls per grid point;
* :func:`_seidel_toppra` subclasses ``toppra.algorithm.TOPPRA``: ``ReachabilityAlgorithm.__init__`` for
  ``solver_wrapper="seidel"`` and linear constraints, without the search of the file system for every
  optional solver (qpOASES, cvxpy, ecos) that toppra's constructor makes at every instance;
* :func:`_solve` reads ``instance.problem_data``: ``return_code`` on failure (toppra returns None),
  ``sd_vec`` (the path velocities at the grid points) on success.

The settings are those of :func:`~zrm_pin.timing.time_optimal`: a symmetric ``JointTorqueConstraint``
(the joints' friction, when there is any, through :func:`_solve`'s ``coulomb`` and ``viscous`` terms of the
batched constraint) and an optional ``JointVelocityConstraint``, the *interpolation* discretization, solver
``"seidel"`` and ``parametrizer="ParametrizeConstAccel"``. ``tests/timing/test_toppra_backend.py``
checks the subclasses against stock toppra bit for bit.

toppra is imported inside the functions: it pulls in matplotlib.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    from .trajectory import GeometricPath


class _Solution(NamedTuple):
    """One TOPPRA solve: toppra's output (None on failure), its path velocities and return code, its time."""

    output: Any
    sd: NDArray[np.float64] | None
    return_code: object
    seconds: float


def _solve(
    path: Any, inv_dyn: Callable[..., NDArray[np.float64]], tau_lim: NDArray[np.float64],
    vel_lim: NDArray[np.float64] | None, gridpoints: NDArray[np.float64], *,
    coulomb: NDArray[np.float64] | None = None,
    viscous: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
) -> _Solution:
    """Solve TOPPRA once, rest to rest, under |tau_j| <= tau_lim_j [N m] and |qd_j| <= vel_lim_j [rad/s].

    Args:
        path: The path wrapped by :func:`_toppra_path`.
        inv_dyn: Checked inverse dynamics ``(q, qd, qdd) -> tau``; with a ``batch`` method (or with
            ``coulomb`` or ``viscous``), the torque coefficients come from :func:`_batch_torque_constraint`.
        tau_lim: Torque limits [N m], shape (3,).
        vel_lim: Joint rate limits [rad/s], shape (3,), or None.
        gridpoints: The grid in s [-].
        coulomb: Coulomb friction the motors feel moving forward along the path at each grid point [N m],
            (N, 3): added to the constraint's constant term ``c`` (it depends on s alone when ``sd > 0``).
        viscous: ``(beta, gamma)``, each (N, 3) [N m s^2, N m]: a bound of the viscous friction ``|V(s)| sd``
            linear in ``x = sd^2``, ``beta x + gamma`` (the tangent of ``sqrt``): the upper limit is held by ``a u
            + b x + c + beta x + gamma`` and the lower by ``a u + b x + c - beta x - gamma`` (six rows).

    Returns:
        toppra's trajectory, the path velocities ds/dt at the grid points [1/s] (None on failure),
        toppra's return code and the solve time [s] (of ``compute_trajectory`` alone).
    """
    import toppra.constraint as tconstraint  # imported here: toppra pulls in matplotlib

    batch = getattr(inv_dyn, "batch", None)
    extras = coulomb is not None or viscous is not None
    if batch is None and extras:  # the extra terms live in the batched constraint: batch the per-state calls
        inv_dyn = _looped(inv_dyn)
        batch = inv_dyn.batch  # type: ignore[attr-defined]
    torque_constraint = tconstraint.JointTorqueConstraint if batch is None else _batch_torque_constraint()
    torque = torque_constraint(
        inv_dyn,
        np.column_stack([-tau_lim, tau_lim]),
        np.zeros(3),
        discretization_scheme=tconstraint.DiscretizationType.Interpolation,
    )
    if extras:
        torque.coulomb, torque.viscous = coulomb, viscous
    constraints: list[Any] = [torque]
    if vel_lim is not None:
        constraints.append(tconstraint.JointVelocityConstraint(np.column_stack([-vel_lim, vel_lim])))
    instance = _seidel_toppra()(constraints, path, gridpoints=gridpoints, parametrizer="ParametrizeConstAccel")
    t0 = time.perf_counter()
    out = instance.compute_trajectory(0.0, 0.0)
    seconds = time.perf_counter() - t0
    if out is None:
        return _Solution(None, None, instance.problem_data.return_code, seconds)
    sd = np.asarray(instance.problem_data.sd_vec, dtype=float)
    return _Solution(out, sd, instance.problem_data.return_code, seconds)


def _looped(inv_dyn: Callable[..., NDArray[np.float64]]) -> Callable[..., NDArray[np.float64]]:
    """Return ``inv_dyn`` with a ``batch`` that calls it once per state."""
    def one(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        return inv_dyn(q, qd, qdd)

    def batch(q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        return np.array([inv_dyn(a, b, c) for a, b, c in zip(np.asarray(q), np.asarray(qd), np.asarray(qdd),
                                                             strict=True)], dtype=float)

    one.batch = batch  # type: ignore[attr-defined]
    return one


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
                # toppra's __init__ less its eager description string (numpy array printing)
                tconstraint.LinearConstraint.__init__(self)
                self.inv_dyn = inv_dyn
                self.tau_lim = np.array(tau_lim, dtype=float)
                self.fs_coef = np.array(fs_coef)
                self.dof = self.tau_lim.shape[0]
                self.set_discretization_type(discretization_scheme)
                assert self.tau_lim.shape[1] == 2, "Wrong input shape."
                self.identical = True
                self.coulomb: Any = None  # zrm_pin's friction terms (see _solve); None: toppra's own constraint
                self.viscous: Any = None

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
                if self.coulomb is not None:
                    c = c + self.coulomb
                if self.viscous is not None:  # rows 1-3: the upper limits, 4-6: the lower, each with its bound
                    beta, gamma = self.viscous
                    a, b, c = np.hstack([a, -a]), np.hstack([b + beta, beta - b]), np.hstack([c + gamma, gamma - c])
                    F = np.eye(2 * dof)
                if self.discretization_type == tconstraint.DiscretizationType.Collocation:
                    return a, b, c, F, g, None, None
                return canlinear_colloc_to_interpolate(a, b, c, F, g, None, None, gridpoints, identical=True)

        _BATCH_CONSTRAINT = BatchTorqueConstraint
    return _BATCH_CONSTRAINT


_SEIDEL_TOPPRA: Any = None


def _seidel_toppra() -> Any:
    """Return toppra's ``TOPPRA`` class with its solver fixed to ``"seidel"`` (built once per process).

    toppra's own constructor searches the file system for every optional solver (qpOASES, cvxpy,
    ecos) at every instance before it takes the seidel solver asked for; this subclass builds the
    same seidel wrapper directly. The passes are toppra's own, unchanged.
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
