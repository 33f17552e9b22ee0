"""The spatial arm's tip, its Jacobian, the reaction-free rows and how well conditioned the square system is.

Coordinates: ``q = (q1, q2, q3, p1, p2, p3)`` [rad], module 1's absolute link-set angles about z in the base
frame, then module 2's about ``u`` in its base frame, from ``x2`` (:mod:`zrm_pin.spatial.design`). Vectorized
over leading axes (``(..., 6)``).

The tip is module 2's end effector E2: ``S + R9 (o + R2 (e2, 0))`` with S = ``l1 e(q1) - l5 e(q2)`` (the chain
O-P-S of Eq. 16, :func:`~zrm_pin.model.chain.chain_tip`), ``R9`` link 9's rotation by ``q3`` about z,
``o = (-mount, 0, mount_height)`` O2 in link 9's frame, ``R2`` the mount rotation and ``e2`` module 2's own Eq. (16)
(:func:`~zrm_pin.planning.kinematics.forward_kinematics`).

**Reaction-free rows.** The angular momentum about O of the balanced two-module arm is (``docs/spatial.md``)
``L = (h1 . qd1) z + I2(p) qd3 z + (h2 . pd) u``: module 1 with M2 at O2 (decoupled, ``h1`` its momentum row),
module 2's inertia tensor about O2 carried round z by link 9, module 2's own spin. Its component along
``z x u`` is ``I2_vz(p) qd3`` alone, and ``I2_vz`` changes sign in the admissible range, where the three rows of
L lose rank although the reaction-free set does not change. :func:`reaction_rows` writes the set by its
structure instead: ``qd3 = 0``, ``h1 . qd1 = 0``, ``h2 . pd = 0`` (unit rows), full rank everywhere; with the
tip's three rows it makes the square system ``[J; C] qd = [xd; 0]`` of a reaction-free tip line.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..limits import DEFAULT_LIMITS, Limits, distance_to_multiple, relative_angles
from ..model.chain import chain_tip
from ..planning.kinematics import forward_kinematics, jacobian

if TYPE_CHECKING:
    from .design import SpatialDesign

__all__ = ["DIFF_STEP", "conditioning", "flat_margin", "limit_slack", "reaction_free_basis", "reaction_rows", "tip",
           "tip_jacobian", "tip_jacobian_rate"]

#: Step of the central differences of :func:`tip_jacobian_rate` (and of the planned paths' second derivatives)
#: [-].
DIFF_STEP = 1e-5


def _rz(t: NDArray[np.float64]) -> NDArray[np.float64]:
    c, s = np.cos(t), np.sin(t)
    z, o = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _parts(d: SpatialDesign, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                                NDArray[np.float64]]:
    """Return ``S`` (..., 3), ``R9`` (..., 3, 3) and the tip from S in link 9's frame ``w`` (..., 3) [m]."""
    l1, l5 = d.module1.l[0], d.module1.l[4]
    c, s = np.cos(q[..., :3]), np.sin(q[..., :3])
    sx, sy = chain_tip((l1, l5, 0.0), (c[..., 0], c[..., 1], c[..., 2]), (s[..., 0], s[..., 1], s[..., 2]))
    S = np.stack([sx, sy, np.zeros_like(sx)], -1)
    e2 = forward_kinematics(d.arm2, q[..., 3:])
    w = np.array([-d.mount, 0.0, d.mount_height]) + e2 @ d.rotation[:, :2].T
    return S, _rz(q[..., 2]), w


def tip(d: SpatialDesign, q: ArrayLike) -> NDArray[np.float64]:
    """Return the tip E2 in the base frame (..., 3) [m] at configurations ``q`` (..., 6) [rad]."""
    qa = np.asarray(q, dtype=float)
    S, R9, w = _parts(d, qa)
    return S + np.einsum("...ij,...j->...i", R9, w)


def tip_jacobian(d: SpatialDesign, q: ArrayLike) -> NDArray[np.float64]:
    """Return ``d tip / d q`` (..., 3, 6) [m/rad]."""
    qa = np.asarray(q, dtype=float)
    l1, l5 = d.module1.l[0], d.module1.l[4]
    _, R9, w = _parts(d, qa)
    J = np.zeros((*qa.shape[:-1], 3, 6))
    J[..., 0, 0], J[..., 1, 0] = -l1 * np.sin(qa[..., 0]), l1 * np.cos(qa[..., 0])
    J[..., 0, 1], J[..., 1, 1] = l5 * np.sin(qa[..., 1]), -l5 * np.cos(qa[..., 1])
    rw = np.einsum("...ij,...j->...i", R9, w)
    J[..., 0, 2], J[..., 1, 2] = -rw[..., 1], rw[..., 0]
    J2 = jacobian(d.arm2, qa[..., 3:])  # (..., 2, 3)
    J[..., :, 3:] = np.einsum("...ij,jk,...kl->...il", R9, d.rotation[:, :2], J2)
    return J


def tip_jacobian_rate(d: SpatialDesign, q: ArrayLike, v: ArrayLike) -> NDArray[np.float64]:
    """Return ``Jdot v`` (..., 3) [m/s^2]: the tip's acceleration at ``q`` (..., 6) [rad] moving at ``v``
    (..., 6) [rad/s] with no joint acceleration, by central differences of :func:`tip_jacobian` along ``v``
    (step :data:`DIFF_STEP`)."""
    qa, va = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    h = DIFF_STEP
    dJ = (tip_jacobian(d, qa + h * va) - tip_jacobian(d, qa - h * va)) / (2 * h)
    return np.asarray(np.einsum("...ij,...j->...i", dJ, va), dtype=np.float64)


def reaction_rows(d: SpatialDesign) -> NDArray[np.float64]:
    """Return ``C`` (3 x 6): the reaction-free set ``C qd = 0`` by its structure (unit rows, see the module)."""
    C = np.zeros((3, 6))
    C[0, 2] = 1.0
    C[1, :3] = d.h1 / np.linalg.norm(d.h1)
    C[2, 3:] = d.h2 / np.linalg.norm(d.h2)
    return C


def reaction_free_basis(d: SpatialDesign) -> NDArray[np.float64]:
    """Return an orthonormal basis (6 x 3) of the reaction-free joint rates (the null space of :func:`reaction_rows`):
    link 9 held (``qd3 = 0``), module 1 on its plane, module 2 on its own. Constant: the set is a flat in q."""
    _, _, vt = np.linalg.svd(reaction_rows(d))
    return np.asarray(vt[3:].T, dtype=float)


def conditioning(d: SpatialDesign, q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the smallest singular values at ``q`` (..., 6): of the square system ``[J; C]`` (6 x 6, J in m/rad,
    C unit rows) and of ``J N`` (3 x 3) [m/rad], the tip's least speed per unit reaction-free joint rate."""
    J = tip_jacobian(d, q)
    C = np.broadcast_to(reaction_rows(d), (*J.shape[:-2], 3, 6))
    square = np.linalg.svd(np.concatenate([J, C], axis=-2), compute_uv=False)[..., -1]
    reduced = np.linalg.svd(J @ reaction_free_basis(d), compute_uv=False)[..., -1]
    return np.asarray(square, dtype=float), np.asarray(reduced, dtype=float)


def limit_slack(q: ArrayLike, limits: Limits = DEFAULT_LIMITS) -> NDArray[np.float64]:
    """Return the least slack of both modules' joint limits (Eq. 20 and the parallelograms' margin) [rad]
    at ``q`` (..., 6); >= 0 is admissible."""
    qa = np.asarray(q, dtype=float)
    out = []
    for part in (qa[..., :3], qa[..., 3:]):
        a1, a2 = relative_angles(part)
        out.append(limits.slack_relative(a1, a2))
    return np.minimum(*out)


def flat_margin(q: ArrayLike) -> NDArray[np.float64]:
    """Return the least distance of any of the six parallelograms from flat [rad] at ``q`` (..., 6)."""
    qa = np.asarray(q, dtype=float)
    out = []
    for part in (qa[..., :3], qa[..., 3:]):
        a1, a2 = relative_angles(part)
        out += [distance_to_multiple(v, np.pi) for v in (a1, a2, a1 + a2)]
    return np.asarray(np.min(np.stack(out), axis=0), dtype=float)
