"""The figures the layer's summaries share, and the frames they are stated in.

* :func:`wrench_peaks`: the largest norms of a held base's wrench, total and its momentum and gravity parts.
* :func:`pose_figures`: a free base's final rotation vector, its attitude (the rotation vector's norm, final and
  peak) and its final position.
* :func:`momentum_drift`: how well a free base's motion kept the total momentum, which starts at zero: the largest
  change of the total momentum from its start over the peak of the bodies' momenta added in magnitude
  (:func:`gross_momentum`, a scale that vanishes only when no body moves), linear and angular each, the larger of
  the two [-]. The planar satellite simulation (:mod:`zrm_pin.simulation`) measures its drift the same way.
* :func:`frames`: what the figures are, in which frames and units, keyed by what they describe (the summaries'
  ``frames``; :func:`frames_text` as one line).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .body import Multibody

__all__ = ["frames", "frames_text", "gross_momentum", "momentum_drift", "pose_figures", "wrench_peaks"]


def wrench_peaks(total: NDArray[np.float64], momentum: NDArray[np.float64],
                 gravity: NDArray[np.float64]) -> dict[str, float]:
    """``peak_{base,momentum,gravity}_{force,moment}``: the largest norms [N, N m] of the force and moment rows of
    a base wrench over time (N, 6), its total (``base``) and its two parts."""
    out = {}
    for name, w in (("base", total), ("momentum", momentum), ("gravity", gravity)):
        out[f"peak_{name}_force"] = float(np.linalg.norm(w[:, :3], axis=1).max())
        out[f"peak_{name}_moment"] = float(np.linalg.norm(w[:, 3:], axis=1).max())
    return out


def pose_figures(rotation: NDArray[np.float64], position: NDArray[np.float64]) -> dict[str, object]:
    """``base_rotation_final`` (``log R(T)``) [rad], ``base_attitude_final`` and ``base_attitude_peak`` (its norm)
    [rad] and ``base_position_final`` [m] of a free base's rotation vectors and positions over time (N, 3) in the
    inertial frame."""
    attitude = np.linalg.norm(rotation, axis=1)
    return {"base_rotation_final": rotation[-1].tolist(), "base_attitude_final": float(attitude[-1]),
            "base_attitude_peak": float(attitude.max()), "base_position_final": position[-1].tolist()}


def gross_momentum(body: Multibody, q: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[float, float]:
    """The bodies' momenta added in magnitude at the state ``(q, v)``: ``sum |p_i|`` [kg m/s] and ``sum |L_i|``
    [kg m^2/s], each body's angular momentum about the system CM."""
    model, data = body.model, body.data
    c = pin.centerOfMass(model, data, q)
    pin.forwardKinematics(model, data, q, v)
    at_c = pin.SE3(np.eye(3), np.asarray(c, dtype=np.float64)).inverse()
    lin = ang = 0.0
    for j in range(1, model.njoints):
        f = (at_c * data.oMi[j]).act(model.inertias[j] * data.v[j])  # the body's momentum at c, inertial axes
        lin += math.sqrt(float(f.linear @ f.linear))
        ang += math.sqrt(float(f.angular @ f.angular))
    return lin, ang


def momentum_drift(momentum: NDArray[np.float64], gross: NDArray[np.float64]) -> tuple[float, float, float]:
    """The drift of the total momentum (N, 6) over time (see the module), and its linear [kg m/s] and angular
    [kg m^2/s] parts: the largest norms of its change from the start. ``gross`` (N, 2) is :func:`gross_momentum`
    at the samples; a drift of 0 over a scale of 0 is 0."""
    change = momentum - momentum[0]
    parts = [float(np.linalg.norm(change[:, :3], axis=1).max()), float(np.linalg.norm(change[:, 3:], axis=1).max())]
    drifts = []
    for d, scale in zip(parts, (float(gross[:, 0].max()), float(gross[:, 1].max())), strict=True):
        drifts.append(d / scale if scale > 0 else (0.0 if d == 0 else math.inf))
    return max(drifts), parts[0], parts[1]


#: The held base: the inertial frame is its own.
_FIXED = {
    "base frame": "the URDF root link's frame, held at rest at the identity: the inertial frame",
    "base_wrench": ("what the arm puts on its held base, at the base frame's origin, in the base frame: force [N] "
                    "then moment [N m], the total = the momentum part (the rate of the arm's momentum) + the gravity "
                    "part (its weight), peaks the largest norms over the samples"),
}

#: The free base, from the identity.
_FLOATING = {
    "inertial frame": ("the base frame (the URDF root link's frame) at t = 0: the base starts at the identity, at "
                       "rest, with zero total momentum, and moves with no external wrench, gravity off"),
    "base_rotation_final": ("the rotation vector log R(t) [rad] of the base's orientation R(t), in the initial base "
                            "frame (the inertial frame), the attitude its norm (the angle turned)"),
    "base_position_final": "the base frame origin's displacement [m], in the initial base frame",
    "momentum": ("the total momentum at the system CM, inertial frame: momentum_drift is its largest change over "
                 "the peak of the bodies' momenta added in magnitude, linear and angular, the larger [-]"),
}

#: Both.
_JOINTS = {"joints": "the moving joints' values [rad, or m for a prismatic joint] in the order of joints"}


def frames(base: str) -> dict[str, str]:
    """What a summary's figures are and their frames, for a ``"fixed"`` or ``"floating"`` base."""
    return {**(_FIXED if base == "fixed" else _FLOATING), **_JOINTS}


def frames_text(base: str, extra: dict[str, str] | None = None) -> str:
    """:func:`frames` (and ``extra`` entries) as one line, ``name: what; name: what``."""
    return "; ".join(f"{k}: {v}" for k, v in {**frames(base), **(extra or {})}.items())
