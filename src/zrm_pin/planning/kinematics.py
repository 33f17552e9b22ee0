"""Forward kinematics of the 9-link manipulator and its reactionless planes (paper Section IV, Eqs. 14, 16).

Conventions (all angles [rad], lengths [m]):

* ``q = [q1, q2, q3]`` are the absolute angles of the link sets 1-4-6, 2-5-8 and 3-7-9, measured
  counter-clockwise from the base x axis; the relative angles and the joint limits are in
  :mod:`zrm_pin.limits`.
* Forward kinematics (Eq. 16), with the arm's ``l1``, ``l5``, ``l9``::

      x = l1 cos q1 - l5 cos q2 - l9 cos q3
      y = l1 sin q1 - l5 sin q2 - l9 sin q3

* Plane normal ``lambda = [1, h22/h11, h33/h11]`` (``arm.lam``) from the constant diagonal of the mass
  matrix; the pose constant is ``b = lambda . q`` (Eq. 14). A reactionless motion keeps ``b`` constant.
* Angle representation. ``b`` depends on how the angles are represented: adding ``2 pi`` to one ``q_i``
  shifts ``b`` by ``2 pi lambda_i``, and a full turn of the whole arm shifts it by
  ``2 pi (1 + lambda2 + lambda3)`` (about 7.82 rad for Table I). zrm_pin uses the representation that makes
  the paper's example work (A = (0.50, 0.50) and B = (0.55, 0.90) both on ``b = 2.4`` rad): ``q1`` in
  ``(-pi, pi]``, ``q2 = q1 + alpha1``, ``q3 = q2 + alpha2 - pi``, with ``alpha1``, ``alpha2`` inside their
  limit intervals (subsets of ``(0, 2 pi)``). Physically, the planes ``b`` and
  ``b + 2 pi k (1 + lambda2 + lambda3)`` hold the same arm poses.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import configurations, has_shape
from ..arm import an_arm
from ..errors import PlanningError
from ..model.chain import chain_tip

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["augmented_jacobian", "forward_kinematics", "jacobian", "jacobian_drift", "pose_constant"]


def pose_constant(arm: Arm, q: ArrayLike) -> NDArray[np.float64] | float:
    """Return ``b = lambda . q`` (Eq. 14) [rad], vectorized over leading axes of ``q`` (..., 3).

    Raises:
        PlanningError: ``arm`` is not an Arm, or ``q`` is not finite real angles of shape (..., 3).
    """
    qa = configurations(q)
    return _pose_constant(an_arm(arm, "pose_constant"), qa)


def _pose_constant(arm: Arm, q: NDArray[np.float64]) -> NDArray[np.float64] | float:
    """:func:`pose_constant` of an Arm at checked configurations ``q`` (..., 3) [rad]."""
    b = q @ arm.lam
    return float(b) if b.ndim == 0 else b


def forward_kinematics(arm: Arm, q: ArrayLike) -> NDArray[np.float64]:
    """Return the end-effector position (Eq. 16), shape (..., 2) [m], for ``q`` of shape (..., 3) [rad]."""
    qa = configurations(q)
    return _forward_kinematics(an_arm(arm, "forward_kinematics"), qa)


def _forward_kinematics(arm: Arm, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`forward_kinematics` of an Arm at checked configurations ``q`` (..., 3) [rad]."""
    lengths = arm.scalars[:3]
    c, s = np.cos(q), np.sin(q)
    x, y = chain_tip(lengths, (c[..., 0], c[..., 1], c[..., 2]), (s[..., 0], s[..., 1], s[..., 2]))
    return np.stack([x, y], axis=-1)


def jacobian(arm: Arm, q: ArrayLike) -> NDArray[np.float64]:
    """Return ``d(x, y)/dq``, shape (..., 2, 3) [m/rad]."""
    qa = configurations(q)
    return _jacobian(an_arm(arm, "jacobian"), qa)


def _jacobian(arm: Arm, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`jacobian` of an Arm at checked configurations ``q`` (..., 3) [rad]."""
    l1, l5, l9 = arm.scalars[:3]
    c, s = np.cos(q), np.sin(q)
    k = np.array([l1, -l5, -l9])
    return np.stack([-k * s, k * c], axis=-2)


def augmented_jacobian(arm: Arm, q: ArrayLike) -> NDArray[np.float64]:
    """Return the 3 x 3 Jacobian of ``(x, y, b)`` with respect to ``q``, shape (..., 3, 3).

    It is singular exactly on the boundary (folds) of the reactionless workspace of the plane through ``q``.
    """
    an_arm(arm, "augmented_jacobian")
    return _augmented_jacobian(arm, configurations(q))


def _augmented_jacobian(arm: Arm, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`augmented_jacobian` of an Arm at checked configurations ``q`` (..., 3) [rad]."""
    J = _jacobian(arm, q)
    lam = np.broadcast_to(arm.lam, J.shape[:-2] + (1, 3))
    return np.concatenate([J, lam], axis=-2)


def jacobian_drift(arm: Arm, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """Return ``Jdot qd``, the tip acceleration at ``qdd = 0`` (Eq. 16 differentiated twice), shape (..., 2).

    ``d2x/dt2 = J qdd + Jdot qd`` with ``Jdot qd = -(sum_i k_i qd_i^2 cos q_i, sum_i k_i qd_i^2 sin q_i)``,
    ``k = (l1, -l5, -l9)``. For joint rates [rad/s] it is [m/s^2]; for a path's ``dq/ds`` [rad] it is the tip's
    ``d2x/ds2`` at ``d2q/ds2 = 0`` [m].

    Raises:
        PlanningError: ``arm`` is not an Arm, ``q`` or ``qd`` is not finite reals of shape (..., 3), or their
            shapes differ.
    """
    qa, qda = configurations(q), configurations(qd, "qd")
    if qa.shape != qda.shape:
        raise PlanningError(f"q {has_shape(qa.shape)} and qd {has_shape(qda.shape)}; give one rate per angle, "
                            "qd of the shape of q (..., 3) [rad/s]")
    return _jacobian_drift(an_arm(arm, "jacobian_drift"), qa, qda)


def _jacobian_drift(arm: Arm, q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`jacobian_drift` of an Arm at checked configurations and rates of one shape (..., 3) [rad, rad/s]."""
    l1, l5, l9 = arm.scalars[:3]
    k = np.array([l1, -l5, -l9])
    w2 = qd**2
    c, s = np.cos(q), np.sin(q)
    return np.stack([-(k * c * w2).sum(-1), -(k * s * w2).sum(-1)], axis=-1)
