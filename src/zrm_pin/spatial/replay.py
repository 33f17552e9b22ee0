"""A planned line's joint angles replayed in MuJoCo on the spatial arm's export, as another engine would read them.

:func:`mujoco_replay` reads a :class:`~zrm_pin.spatial.plan.SpatialPlan`'s CSV (``t`` and the URDF's 18 joint
angles, named as in the MJCF), sets each row as MuJoCo's ``qpos`` on :meth:`~zrm_pin.spatial.arm.SpatialArm.mjcf`
(gravity off), takes ``qvel`` as the angles' central differences in time, and measures with MuJoCo alone what a
reaction-free line must keep: the closures closed, the CM at O, the momentum zero. Units: SI.
"""

from __future__ import annotations

import io
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .arm import SpatialArm
    from .plan import SpatialPlan

__all__ = ["mujoco_replay"]


def mujoco_replay(arm: SpatialArm, plan: SpatialPlan) -> dict[str, float]:
    """Replay a plan's CSV kinematically in MuJoCo on the arm's exported model (gravity off).

    Each row's 18 joint angles are MuJoCo's ``qpos`` (in :func:`~zrm_pin.spatial.mjcf.qpos_order`), ``qvel`` their
    central differences in time (second order at the ends), then ``mj_forward`` and ``mj_subtreeVel``.

    Returns:
        ``max_closure_gap`` (the largest distance between the two sites of a closure [m]), ``max_cm_offset`` (the
        arm's CM from O [m]), ``peak_angular_momentum`` [kg m^2/s] and ``peak_linear_momentum`` [kg m/s] (the
        whole arm's, about its CM), over the samples.
    """
    import mujoco

    from .mjcf import qpos_order
    from .urdf import module_closures

    text = plan.csv()
    names = text.splitlines()[0].split(",")
    table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    column = {n: i for i, n in enumerate(names)}
    model = mujoco.MjModel.from_xml_string(arm.mjcf(gravity=False))
    data = mujoco.MjData(model)
    t, qpos = table[:, column["t"]], table[:, [column[j] for j in qpos_order(arm.design)]]
    qvel = np.gradient(qpos, t, axis=0, edge_order=2)

    def site(name: str) -> int:
        return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name))

    pairs = [(site(f"{c}_{a}"), site(f"{c}_{b}")) for c, a, _, b, _ in module_closures(arm.design)]
    mass = float(model.body_subtreemass[1])
    gap = cm = angular = linear = 0.0
    for qp, qv in zip(qpos, qvel, strict=True):
        data.qpos[:], data.qvel[:] = qp, qv
        mujoco.mj_forward(model, data)
        mujoco.mj_subtreeVel(model, data)
        gap = max(gap, max(float(np.linalg.norm(data.site_xpos[i] - data.site_xpos[j])) for i, j in pairs))
        cm = max(cm, float(np.linalg.norm(data.subtree_com[1])))
        angular = max(angular, float(np.linalg.norm(data.subtree_angmom[1])))
        linear = max(linear, mass * float(np.linalg.norm(data.subtree_linvel[1])))
    return {"max_closure_gap": gap, "max_cm_offset": cm, "peak_angular_momentum": angular,
            "peak_linear_momentum": linear}
