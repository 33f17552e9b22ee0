"""Timing's own input checks: sample times, the path protocol and the dynamics callable.

The number, count and per-motor checks shared with the rest of zrm_pin are in :mod:`zrm_pin._checks`;
these three are about the timing's inputs only. Each raises :class:`~zrm_pin.errors.TimingError` with one
line naming the problem and the fix.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import shown
from ..errors import TimingError

#: An inverse dynamics ``(q, qd, qdd) -> tau`` for one state [rad, rad/s, rad/s^2 -> N m].
InverseDynamics = Callable[[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]], ArrayLike]


def _times(t: ArrayLike) -> NDArray[np.float64]:
    """Return the sample times ``t`` [s] as a finite 1-D float array."""
    arr = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
    if not np.all(np.isfinite(arr)):
        raise TimingError("sample times must be finite [s]; check t")
    return arr


def _check_path(path: object) -> None:
    """Check that ``path`` follows toppra's geometric-path protocol with 3 DOF over s in [0, 1]."""
    if not callable(path):
        raise TimingError("path must be callable as path(s, order); give a zrm_pin.planning.JointPath or a toppra path")
    dof = getattr(path, "dof", None)
    if dof != 3:
        raise TimingError(f"path.dof is {shown(dof)}; the manipulator has 3 joints, give a 3-DOF path")
    interval = np.asarray(getattr(path, "path_interval", None), dtype=float)
    # np.allclose(interval, [0, 1], rtol=0, atol=1e-12), without its overhead
    if interval.shape != (2,) or not (abs(interval[0]) <= 1e-12 and abs(interval[1] - 1.0) <= 1e-12):
        raise TimingError(f"path.path_interval is {shown(interval.tolist())}; give a path over s in [0, 1]")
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
    """Return ``inverse_dynamics`` checked on one state, as a callable returning float arrays [N m].

    The result carries the checked ``batch`` of :func:`_batch_of` when ``inverse_dynamics`` has one.
    """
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
    :class:`zrm_pin.model.analytic.InverseDynamicsFunction`); it must equal the per-state call.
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
