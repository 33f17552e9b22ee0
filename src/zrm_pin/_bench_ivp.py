"""The baseline of ``zrm bench``: the closed loop on the analytic reduced equations, by ``solve_ivp``.

The same controller as :func:`zrm_pin.simulation.simulate` (computed torque with the default
:class:`~zrm_pin.simulation.Gains`, the torque held over each control period) acting on the paper's
reduced equations ``H(q) qdd + V(q, qd) + G(q) = tau`` (Appendix A, corrected; H, V and G in full,
so an unbalanced design such as Table I as printed is simulated with its couplings and its weight),
integrated by :func:`scipy.integrate.solve_ivp` over each period. The right-hand side is written with
:mod:`math` on Python floats and a 3 x 3 Cramer solve, the leanest form of the appendix, so that the
baseline is not slowed by numpy's per-call overhead on 3-vectors; tests/test_bench.py holds it to
:mod:`zrm_pin.model.analytic` and to Pinocchio's constraint dynamics.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: ``(q, qd) -> (H, V + G)`` on Python lists [rad, rad/s -> kg m^2, N m].
ReducedModel = Callable[[list[float], list[float]], tuple[list[list[float]], list[float]]]


def reduced_model(params: Any) -> ReducedModel:
    """Return ``(q, qd) -> (H, V + G)`` of the analytic equations, written with :mod:`math` (a lean baseline).

    Args:
        params: The parameter set (:class:`~zrm_pin.model.parameters.Params`); its ``g`` is used.
    """
    from .model import analytic

    c12, c13, c23 = analytic.coupling_coefficients(params)
    h11, h22, h33 = (float(x) for x in analytic.mass_matrix_diagonal(params))
    g1, g2, g3 = (float(x) for x in params.g * analytic.gravity_coefficients(params))

    def hvg(q: list[float], qd: list[float]) -> tuple[list[list[float]], list[float]]:
        q1, q2, q3 = q
        w1, w2, w3 = qd[0] ** 2, qd[1] ** 2, qd[2] ** 2
        d12, d13, d23 = q1 - q2, q1 - q3, q2 - q3
        h12, h13, h23 = c12 * math.cos(d12), c13 * math.cos(d13), c23 * math.cos(d23)
        s12, s13, s23 = c12 * math.sin(d12), c13 * math.sin(d13), c23 * math.sin(d23)
        vg = [s12 * w2 + s13 * w3 + g1 * math.cos(q1), -s12 * w1 + s23 * w3 + g2 * math.cos(q2),
              -s13 * w1 - s23 * w2 + g3 * math.cos(q3)]
        return [[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]], vg

    return hvg


def solve3(H: list[list[float]], r: list[float]) -> list[float]:
    """Solve the symmetric 3 x 3 system ``H x = r`` by Cramer's rule (faster than numpy for one system)."""
    (a, b, c), (_, d, e), (_, _, f) = H
    A11, A12, A13 = d * f - e * e, c * e - b * f, b * e - c * d
    det = a * A11 + b * A12 + c * A13
    A22, A23, A33 = a * f - c * c, b * c - a * e, a * d - b * b
    x, y, z = r
    return [(A11 * x + A12 * y + A13 * z) / det, (A12 * x + A22 * y + A23 * z) / det,
            (A13 * x + A23 * y + A33 * z) / det]


def forward_dynamics(params: Any) -> Callable[[list[float], list[float], list[float]], list[float]]:
    """Return ``(q, qd, tau) -> qdd = H^-1 (tau - V - G)`` [rad/s^2], the baseline's right-hand side.

    Args:
        params: The parameter set; its ``g`` is used.
    """
    hvg = reduced_model(params)

    def qdd(q: list[float], qd: list[float], tau: list[float]) -> list[float]:
        H, vg = hvg(q, qd)
        return solve3(H, [tau[0] - vg[0], tau[1] - vg[1], tau[2] - vg[2]])

    return qdd


@dataclass(frozen=True)
class IvpRun:
    """A baseline run.

    Attributes:
        q: Motor angles at the control instants [rad], (N + 1, 3).
        steps: Accepted solve_ivp steps over the run (at least one per control period).
    """

    q: NDArray[np.float64]
    steps: int


def ivp_run(params: Any, samples: tuple[NDArray[np.float64], ...], dt: float, method: str,
            rtol: float) -> IvpRun:
    """Run the closed loop on the analytic model, computed torque held per period, by ``solve_ivp``.

    Args:
        params: The parameter set; its ``g`` is used.
        samples: The reference ``(q, qd, qdd)`` at the control instants ``k dt``, each (N + 1, 3).
        dt: Control period [s].
        method: The ``solve_ivp`` method (``"RK45"``, or ``"DOP853"`` for a fine reference).
        rtol: Relative tolerance; the absolute tolerance is ``rtol / 100`` [rad, rad/s].
    """
    from scipy.integrate import solve_ivp

    from .simulation import Gains

    gains = Gains()
    hvg = reduced_model(params)
    qdd = forward_dynamics(params)
    q_ref, qd_ref, qdd_ref = samples
    n = len(q_ref) - 1

    def rhs(_t: float, x: NDArray[np.float64], tau: list[float]) -> NDArray[np.float64]:
        xs = x.tolist()
        return np.array(xs[3:] + qdd(xs[:3], xs[3:], tau))

    x = np.concatenate([q_ref[0], qd_ref[0]])
    out = np.zeros((n + 1, 3))
    steps = 0
    for k in range(n + 1):
        out[k] = x[:3]
        if k == n:
            break
        q, qd = x[:3], x[3:]
        a_cmd = gains.command(q_ref[k], qd_ref[k], qdd_ref[k], q, qd)
        H, vg = hvg(q.tolist(), qd.tolist())
        tau = [sum(H[i][j] * a_cmd[j] for j in range(3)) + vg[i] for i in range(3)]
        sol = solve_ivp(rhs, (k * dt, (k + 1) * dt), x, method=method, rtol=rtol, atol=rtol / 100, args=(tau,))
        steps += len(sol.t) - 1
        x = sol.y[:, -1]
    return IvpRun(out, steps)
