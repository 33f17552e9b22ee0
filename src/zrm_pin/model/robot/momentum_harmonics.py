"""The fixed-base momentum row as a first harmonic of the angle differences, fitted to Pinocchio's.

The angular momentum about the base axis of rigid links in their absolute angles (a payload turning with link 9, a
rotor adding a constant) is ``L = k(q) . qd`` with ``k = C^T [1, cos(q1 - q2), sin(q1 - q2), cos(q1 - q3),
sin(q1 - q3), cos(q2 - q3), sin(q2 - q3)]``. :func:`fit_momentum_harmonics` fits ``C`` to
:meth:`~zrm_pin.model.robot.Robot.momentum_row` on a grid of configurations and checks it at others; a reaction
null-space path (:mod:`zrm_pin.planning.rns`) then evaluates ``k`` and its rate without a Pinocchio call per point.
Units: rad, kg m^2.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

__all__ = ["HARMONIC_TOLERANCE", "fit_momentum_harmonics", "harmonic_basis", "harmonic_rate"]

#: Largest gap between the fitted momentum row and Pinocchio's at the check configurations, relative to the row's size
#: [-]: above it the path evaluates Pinocchio's row at every point.
HARMONIC_TOLERANCE = 1e-12

#: Steps per relative angle of the grid the momentum row's harmonics are fitted on (4: seven harmonics, 16 points).
_FIT_STEPS = 4

#: Configurations [rad] where the fit is checked against Pinocchio (off the fit's grid, q1 not zero).
_FIT_CHECKS = ((0.3, 1.9, -0.7), (-1.2, 0.4, 2.6), (2.5, -2.9, 0.8), (0.05, 3.0, 1.45), (-2.2, -0.6, -1.7))


def harmonic_basis(q: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``[1, cos(q1 - q2), sin(q1 - q2), cos(q1 - q3), sin(q1 - q3), cos(q2 - q3), sin(q2 - q3)]`` at
    configurations ``q`` (..., 3) [rad], shape (..., 7)."""
    c, s = np.cos(q), np.sin(q)
    cols = [np.ones(q.shape[:-1])]
    for i, j in ((0, 1), (0, 2), (1, 2)):
        cols += [c[..., i] * c[..., j] + s[..., i] * s[..., j], s[..., i] * c[..., j] - c[..., i] * s[..., j]]
    return np.stack(cols, axis=-1)


def harmonic_rate(q: NDArray[np.float64], f: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the rate of :func:`harmonic_basis` along ``dq = f`` (..., 3), shape (..., 7)."""
    c, s = np.cos(q), np.sin(q)
    cols = [np.zeros(q.shape[:-1])]
    for i, j in ((0, 1), (0, 2), (1, 2)):
        cos_ij = c[..., i] * c[..., j] + s[..., i] * s[..., j]
        sin_ij = s[..., i] * c[..., j] - c[..., i] * s[..., j]
        w = f[..., i] - f[..., j]
        cols += [-sin_ij * w, cos_ij * w]
    return np.stack(cols, axis=-1)


def fit_momentum_harmonics(momentum_row: Callable[[NDArray[np.float64]], NDArray[np.float64]]
                           ) -> NDArray[np.float64] | None:
    """Return ``C`` (7, 3) [kg m^2] with Pinocchio's momentum row ``k(q) = C^T basis(q)`` (:func:`harmonic_basis`),
    or None where the fit misses the row by more than :data:`HARMONIC_TOLERANCE` at :data:`_FIT_CHECKS`.

    Fitted by least squares on the ``4 x 4`` grid of the relative angles (``q1 = 0``), on which the seven harmonics
    are independent. :meth:`Robot.momentum_harmonics <zrm_pin.model.robot.Robot.momentum_harmonics>` keeps the
    result for the robot's lifetime.
    """
    angles = 2.0 * np.pi * np.arange(_FIT_STEPS) / _FIT_STEPS
    grid = np.array([(0.0, a, b) for a in angles for b in angles])
    rows = np.array([momentum_row(q) for q in grid])
    C = np.linalg.lstsq(harmonic_basis(grid), rows, rcond=None)[0]
    checks = np.array(_FIT_CHECKS)
    truth = np.array([momentum_row(q) for q in checks])
    size = max(float(np.abs(rows).max()), float(np.abs(truth).max()))
    gap = max(float(np.abs(harmonic_basis(grid) @ C - rows).max()),
              float(np.abs(harmonic_basis(checks) @ C - truth).max()))
    return C if gap <= HARMONIC_TOLERANCE * size else None
