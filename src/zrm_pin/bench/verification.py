"""The dynamics check of ``zrm bench``: the analytic H, V and G against Pinocchio's CRBA and RNEA.

:func:`verify_dynamics` compares the two on random states (``zrm reproduce`` reports it too);
:func:`_bench_verification` times it in states per second.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._measure import _stats, _timed


def verify_dynamics(arm: Any, n: int, seed: int = 0) -> dict[str, float]:
    """Compare H, V, G of the analytic equations with Pinocchio (CRBA, RNEA) on ``n`` random states.

    States: angles uniform in [-pi, pi), rates in [-5, 5] rad/s. Pinocchio is
    called per state on the tree (``S q``); the analytic side is vectorized.

    Returns:
        ``states``; the largest absolute differences ``max_dH`` [kg m^2], ``max_dV`` and
        ``max_dG`` [N m]; and, to read them against, the largest terms Pinocchio gives:
        ``max_offdiag_H`` [kg m^2], ``max_V`` and ``max_G`` [N m] (near zero on a balanced design,
        where the check says little about V and G).
    """
    import pinocchio as pin

    from ..model import analytic

    robot, params = arm.robot, arm.params
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, 3))
    qd = rng.uniform(-5.0, 5.0, (n, 3))
    model, data, S = robot.model, robot.model.createData(), robot.S
    St = np.ascontiguousarray(S.T)
    th, vv = q @ S.T, qd @ S.T
    zero = np.zeros(model.nv)
    Hp, Gp, Vp = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 3))
    for k in range(n):
        M = pin.crba(model, data, th[k])
        M = np.triu(M) + np.triu(M, 1).T
        Hp[k] = St @ M @ S
        g = pin.computeGeneralizedGravity(model, data, th[k])
        Gp[k] = St @ g
        Vp[k] = St @ (pin.rnea(model, data, th[k], vv[k], zero) - g)
    c12, c13, c23 = analytic.coupling_coefficients(params)
    h = analytic.mass_matrix_diagonal(params)
    Ha = np.empty((n, 3, 3))
    Ha[:, 0, 0], Ha[:, 1, 1], Ha[:, 2, 2] = h
    Ha[:, 0, 1] = Ha[:, 1, 0] = c12 * np.cos(q[:, 0] - q[:, 1])
    Ha[:, 0, 2] = Ha[:, 2, 0] = c13 * np.cos(q[:, 0] - q[:, 2])
    Ha[:, 1, 2] = Ha[:, 2, 1] = c23 * np.cos(q[:, 1] - q[:, 2])
    Ga = params.g * analytic.gravity_coefficients(params) * np.cos(q)
    zeros = np.zeros_like(q)
    Va = analytic.inverse_dynamics_batch(params, q, qd, zeros) - Ga
    off = np.abs(Hp[:, [0, 0, 1], [1, 2, 2]])
    return {"states": n, "max_dH": float(np.abs(Hp - Ha).max()), "max_dV": float(np.abs(Vp - Va).max()),
            "max_dG": float(np.abs(Gp - Ga).max()), "max_offdiag_H": float(off.max()),
            "max_V": float(np.abs(Vp).max()), "max_G": float(np.abs(Gp).max())}


def _bench_verification(arm: Any, reps: int, n: int) -> dict[str, Any]:
    times, res = _timed(lambda: verify_dynamics(arm, n), reps)
    return {"design": arm.name, "gravity_m_s2": arm.gravity, "states_per_s": _stats([n / t for t in times]), **res}
