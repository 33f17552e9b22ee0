"""Tests of zrm_pin.spatial.replay: a planned line's CSV replayed in MuJoCo on the export, against MuJoCo summed
body by body."""

from __future__ import annotations

import io

import mujoco
import numpy as np
import pytest

from zrm_pin.spatial.mjcf import qpos_order
from zrm_pin.spatial.plan import plan_spatial
from zrm_pin.spatial.replay import mujoco_replay
from zrm_pin.spatial.urdf import module_closures

#: The line replayed: 0.08 m from home, mostly along z [m].
STEP = np.array([0.02, -0.03, 0.07])


@pytest.fixture(scope="module")
def plans(arm):
    """The line planned both ways (gravity off, 101 samples)."""
    goal = arm.home.tip + STEP
    return {m: plan_spatial(arm, goal, method=m, samples=101) for m in ("rns", "min-norm")}


def _independent_replay(arm, plan):
    """The CSV replayed in MuJoCo, each body summed apart: the largest closure gap [m], CM offset (sum m x_cm / M)
    [m] and angular momentum about O (sum m r x v + R I R^T w, mj_objectVelocity at each body's CM) [kg m^2/s]."""
    text = plan.csv()
    names = text.splitlines()[0].split(",")
    table = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1)
    model = mujoco.MjModel.from_xml_string(arm.mjcf(gravity=False))
    data = mujoco.MjData(model)
    t = table[:, 0]
    qpos = table[:, [names.index(j) for j in qpos_order(arm.design)]]
    qvel = np.gradient(qpos, t, axis=0, edge_order=2)
    site = {model.site(i).name: i for i in range(model.nsite)}
    res = np.zeros(6)
    gap = cm = ang = 0.0
    for qp, qv in zip(qpos, qvel, strict=True):
        data.qpos[:], data.qvel[:] = qp, qv
        mujoco.mj_forward(model, data)
        gap = max(gap, *(float(np.linalg.norm(data.site_xpos[site[f"{c}_{a}"]] - data.site_xpos[site[f"{c}_{b}"]]))
                         for c, a, _, b, _ in module_closures(arm.design)))
        masses = model.body_mass[1:]
        cm = max(cm, float(np.linalg.norm(masses @ data.xipos[1:] / masses.sum())))
        L = np.zeros(3)
        for b in range(1, model.nbody):
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, b, res, 0)
            R = data.ximat[b].reshape(3, 3)
            L += model.body_mass[b] * np.cross(data.xipos[b], res[3:]) + R @ (model.body_inertia[b] * (R.T @ res[:3]))
        ang = max(ang, float(np.linalg.norm(L)))
    return gap, cm, ang


def test_the_replay_is_what_mujoco_gives_body_by_body(arm, plans):
    """The replay's closure gap, CM offset and angular momentum agree with MuJoCo summed body by body on the plans'
    CSV: the rns line's closures closed, CM at O and angular momentum zero to the replay's accuracy, far below the
    min-norm line's."""
    replay = {}
    for method, plan in plans.items():
        gap, cm, ang = _independent_replay(arm, plan)
        r = replay[method] = mujoco_replay(arm, plan)
        assert r["max_closure_gap"] == pytest.approx(gap, rel=1e-6, abs=1e-15)
        assert r["max_cm_offset"] == pytest.approx(cm, abs=1e-15)
        assert r["peak_angular_momentum"] == pytest.approx(ang, rel=1e-6, abs=1e-13)
    rns, mn = replay["rns"], replay["min-norm"]
    assert rns["max_closure_gap"] <= 1e-12 and rns["max_cm_offset"] <= 1e-12 and rns["peak_linear_momentum"] <= 1e-12
    assert mn["peak_angular_momentum"] > 1e-3 and rns["peak_angular_momentum"] <= 1e-8 * mn["peak_angular_momentum"]
