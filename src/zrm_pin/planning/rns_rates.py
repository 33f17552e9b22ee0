"""The ODE of a reaction null-space line: its rows ``[tip rows; row]`` and rates ``dq/ds``, ``d2q/ds2``.

:func:`task` gives the tip and the rows at a configuration from Pinocchio (on a floating base, the generalized
Jacobian and the attitude row); :class:`Rates` evaluates the ODE point by point from them, and
:class:`HarmonicRates` from the fixed base's momentum row as a first harmonic
(:mod:`zrm_pin.model.robot.momentum_harmonics`), in floats for the integrator and vectorised for the checks;
:func:`rates_of` chooses. :func:`sigmas` is the rank measure the line is checked with. The line itself, its
integration and its checks are :mod:`zrm_pin.planning.rns`. Units: m, rad.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._checks import MAX_INPUT, configurations
from ..model.chain import chain_tip
from ..model.robot.momentum_harmonics import harmonic_basis, harmonic_rate
from .kinematics import _forward_kinematics, _jacobian, _jacobian_drift

if TYPE_CHECKING:
    from ..arm import Arm

__all__ = ["HarmonicRates", "Rates", "flow_derivative", "line_rate", "rates_of", "sigma", "sigmas", "task"]


def task(arm: Arm, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the tip the path tracks [m] (without its constant shift) and ``[tip rows; row]`` (3, 3) at ``q``,
    from Pinocchio's row."""
    qa = configurations(q)
    if arm.base is None:
        return _forward_kinematics(arm, qa), np.vstack([_jacobian(arm, qa), arm.robot.momentum_row(q)])
    fl = arm.floating_robot
    return (_forward_kinematics(arm, qa) - fl.center_of_mass(q),
            np.vstack([fl.generalized_jacobian(q), fl.attitude_row(q)]))


def sigma(arm: Arm, A: NDArray[np.float64]) -> float:
    """:func:`sigmas` of one ``[tip rows; row]`` (3, 3)."""
    return float(sigmas(arm, A[None])[0])


def sigmas(arm: Arm, A: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the smallest singular value of each scaled ``[J / l; k^T / |k|]`` of ``A`` (n, 3, 3) [-], (n,)."""
    scale = float(arm.l1 + arm.l5 + arm.l9)
    with np.errstate(all="ignore"):
        B = np.concatenate([A[:, :2] / scale, A[:, 2:] / np.linalg.norm(A[:, 2:], axis=-1, keepdims=True)], axis=1)
    good = np.all(np.isfinite(B), axis=(1, 2))
    out = np.full(len(A), np.nan)
    if np.any(good):
        out[good] = np.linalg.svd(B[good], compute_uv=False)[:, -1]
    return out


class Rates:
    """The ODE's rates on one line: ``dq/ds`` and ``[tip rows; row]`` at configurations and ``s``, and ``d2q/ds2``.

    :meth:`rate` is the integrator's (one configuration); :meth:`rates`, :meth:`matrices` and :meth:`flow` take
    many at once. This one evaluates Pinocchio point by point (a floating base, or a row the harmonics miss).
    """

    def __init__(self, arm: Arm, p0: NDArray[np.float64], d: NDArray[np.float64], gain: float,
                 shift: NDArray[np.float64]) -> None:
        self.arm, self.p0, self.d, self.gain, self.shift = arm, p0, d, gain, shift

    def rate(self, s: float, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``dq/ds`` at ``(s, q)`` [rad]; NaN at a stage that has run away (not finite, beyond 1e6 rad)."""
        if not np.all(np.abs(q) <= MAX_INPUT):
            return np.full(3, np.nan)
        return line_rate(self.arm, q, s, self.p0, self.d, self.gain, self.shift)[0]

    def matrices(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``[tip rows; row]`` at configurations ``q`` (n, 3), shape (n, 3, 3)."""
        return np.array([task(self.arm, qi)[1] for qi in q]).reshape(len(q), 3, 3)

    def rates(self, q: NDArray[np.float64], s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``dq/ds`` (n, 3) [rad] and ``[tip rows; row]`` (n, 3, 3) at configurations ``q`` (n, 3) and ``s``."""
        pairs = [line_rate(self.arm, qi, si, self.p0, self.d, self.gain, self.shift)
                 for qi, si in zip(q, s.tolist(), strict=True)]
        return (np.array([f for f, _ in pairs]).reshape(len(q), 3),
                np.array([A for _, A in pairs]).reshape(len(q), 3, 3))

    def flow(self, q: NDArray[np.float64], f: NDArray[np.float64], A: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``d2q/ds2`` (n, 3) [rad] at configurations ``q`` with rates ``f`` and matrices ``A``."""
        return np.array([flow_derivative(self.arm, qi, fi, Ai, self.d, self.gain)
                         for qi, fi, Ai in zip(q, f, A, strict=True)]).reshape(len(q), 3)


class HarmonicRates(Rates):
    """:class:`Rates` of a fixed base from the momentum row's harmonics ``C``
    (:meth:`~zrm_pin.model.robot.Robot.momentum_harmonics`).

    :meth:`rate` in floats (the integrator calls it about 200 times a line), the others vectorised.
    """

    def __init__(self, arm: Arm, p0: NDArray[np.float64], d: NDArray[np.float64], gain: float,
                 C: NDArray[np.float64]) -> None:
        super().__init__(arm, p0, d, gain, np.zeros(2))
        self.C = C
        self._c = [tuple(float(v) for v in row) for row in C]

    def rate(self, s: float, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``dq/ds`` at ``(s, q)`` [rad], in floats: ``[J; k^T]^-1 [dx/ds + gain (x(s) - FK(q)); 0]`` with the
        inverse's columns as cross products of the rows; NaN where the rows are singular or the stage has run
        away."""
        q1, q2, q3 = q.tolist()
        if not abs(q1) <= MAX_INPUT or not abs(q2) <= MAX_INPUT or not abs(q3) <= MAX_INPUT:
            return np.full(3, np.nan)
        l1, l5, l9 = self.arm.scalars[:3]
        c1, c2, c3 = math.cos(q1), math.cos(q2), math.cos(q3)
        s1, s2, s3 = math.sin(q1), math.sin(q2), math.sin(q3)
        x, y = chain_tip((l1, l5, l9), (c1, c2, c3), (s1, s2, s3))
        dx, dy = float(self.d[0]), float(self.d[1])
        r1 = dx + self.gain * (float(self.p0[0]) + s * dx - x)
        r2 = dy + self.gain * (float(self.p0[1]) + s * dy - y)
        a1, a2, a3 = -l1 * s1, l5 * s2, l9 * s3  # the tip Jacobian's rows (kinematics.jacobian)
        b1, b2, b3 = l1 * c1, -l5 * c2, -l9 * c3
        basis = (1.0, c1 * c2 + s1 * s2, s1 * c2 - c1 * s2, c1 * c3 + s1 * s3, s1 * c3 - c1 * s3,
                 c2 * c3 + s2 * s3, s2 * c3 - c2 * s3)
        k1 = k2 = k3 = 0.0
        for w, (u1, u2, u3) in zip(basis, self._c, strict=True):
            k1 += w * u1
            k2 += w * u2
            k3 += w * u3
        # the inverse's first two columns: (b x k, k x a) / det, det = a . (b x k)
        bk1, bk2, bk3 = b2 * k3 - b3 * k2, b3 * k1 - b1 * k3, b1 * k2 - b2 * k1
        ka1, ka2, ka3 = k2 * a3 - k3 * a2, k3 * a1 - k1 * a3, k1 * a2 - k2 * a1
        det = a1 * bk1 + a2 * bk2 + a3 * bk3
        if det == 0.0:
            return np.full(3, np.nan)
        return np.array(((r1 * bk1 + r2 * ka1) / det, (r1 * bk2 + r2 * ka2) / det, (r1 * bk3 + r2 * ka3) / det))

    def matrices(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``[J; k^T]`` at configurations ``q`` (n, 3), shape (n, 3, 3)."""
        k = harmonic_basis(q) @ self.C
        return np.concatenate([_jacobian(self.arm, q), k[:, None, :]], axis=1)

    def rates(self, q: NDArray[np.float64], s: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``dq/ds`` (n, 3) [rad] and ``[J; k^T]`` (n, 3, 3) at configurations ``q`` (n, 3) and ``s`` (n,)."""
        A = self.matrices(q)
        err = self.p0 + s[:, None] * self.d - _forward_kinematics(self.arm, q)
        rhs = np.concatenate([self.d + self.gain * err, np.zeros((len(q), 1))], axis=1)
        return np.linalg.solve(A, rhs[..., None])[..., 0], A

    def flow(self, q: NDArray[np.float64], f: NDArray[np.float64], A: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return ``d2q/ds2`` (n, 3) [rad]: as :func:`flow_derivative`, with the row's rate ``(dk/ds) . f`` from the
        harmonics (Pinocchio's :meth:`~zrm_pin.model.robot.Robot.momentum_row_drift`)."""
        drift = _jacobian_drift(self.arm, q, f)
        k_drift = np.einsum("ni,ni->n", harmonic_rate(q, f) @ self.C, f)
        tip = self.gain * (self.d - np.einsum("nij,nj->ni", A[:, :2], f)) - drift
        rhs = np.concatenate([tip, -k_drift[:, None]], axis=1)
        return np.asarray(np.linalg.solve(A, rhs[..., None])[..., 0], dtype=np.float64)


def rates_of(arm: Arm, p0: NDArray[np.float64], d: NDArray[np.float64], gain: float,
              shift: NDArray[np.float64]) -> Rates:
    """Return the rates of a line: from the harmonics on a fixed base whose row they reproduce, else Pinocchio's."""
    if arm.base is None:
        C = arm.robot.momentum_harmonics()
        if C is not None:
            return HarmonicRates(arm, p0, d, gain, C)
    return Rates(arm, p0, d, gain, shift)


def line_rate(arm: Arm, q: NDArray[np.float64], s: float, p0: NDArray[np.float64], d: NDArray[np.float64],
          gain: float, shift: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the ODE's ``dq/ds`` [rad] and ``[J; k^T]`` (floating: ``[J*; r^T]``) at ``(q, s)``."""
    tip, A = task(arm, q)
    err = p0 + s * d - (tip + shift)
    with np.errstate(all="ignore"):
        f = np.linalg.lstsq(A, np.concatenate([d + gain * err, [0.0]]), rcond=None)[0]
    return f, A


def flow_derivative(arm: Arm, q: NDArray[np.float64], f: NDArray[np.float64], A: NDArray[np.float64],
                     d: NDArray[np.float64], gain: float) -> NDArray[np.float64]:
    """Return ``d2q/ds2`` along the ODE's flow at ``q`` with rate ``f`` [rad].

    Differentiates ``A(q) f = r(q, s)``: ``A f' = dr/ds - (dA/ds) f``, with the tip rows' ``(dJ/ds) f``
    (:func:`~zrm_pin.planning.kinematics.jacobian_drift`) and the momentum row's ``(dk/ds) . f``, the convective
    rate of the angular momentum, from Pinocchio (:meth:`~zrm_pin.model.robot.Robot.momentum_row_drift`).
    """
    if arm.base is not None:
        tip_conv, att_conv = arm.floating_robot.convective(q, f)
        rhs = np.concatenate([gain * (d - A[:2] @ f) - tip_conv, [-att_conv]])
        return np.asarray(np.linalg.lstsq(A, rhs, rcond=None)[0], dtype=np.float64)
    drift = _jacobian_drift(arm, configurations(q), configurations(f, "qd"))
    rhs = np.concatenate([gain * (d - A[:2] @ f) - drift, [-arm.robot.momentum_row_drift(q, f)]])
    return np.asarray(np.linalg.lstsq(A, rhs, rcond=None)[0], dtype=np.float64)
