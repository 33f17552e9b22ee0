"""Tests of zrm_pin.spatial.simulate: the spatial arm's tip line in closed loop on the 18-link URDF, on a held base
and on a floating spacecraft, under the reaction-free law and plain computed torque.

Runs are short to keep the file quick: 1 s lines at dt = 2e-3 s (501 samples, about 2 s each), 0.5 s for the
plant-error runs.
"""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.errors import ChoiceError, SimulationError
from zrm_pin.spatial.kinematics import reaction_free_basis, reaction_rows
from zrm_pin.spatial.simulate import (
    DEFAULT_BASE_INERTIA,
    DEFAULT_BASE_MASS,
    ReactionFree,
    SpatialSimulation,
    simulate_spatial,
)

#: A goal offset from home [m]: a line moving the tip in x, y and z (the plan's tests' line).
OFFSET = np.array([0.03, -0.04, 0.05])

#: The runs' duration and control period [s].
T, DT = 1.0, 2e-3

#: A start 0.01 rad off the reaction-free flat (link 9's angle, the row qd3 = 0) [rad]: a plant error.
OFF_FLAT = np.array([0.0, 0.0, 0.01, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def runs(arm) -> dict[str, SpatialSimulation]:
    """The same line by both methods, on the held base (gravity off) and on the default spacecraft."""
    goal = arm.home.tip + OFFSET
    return {f"{m} {b}": simulate_spatial(arm, goal, method=m, base=b, duration=T, dt=DT)
            for m in ("rns", "min-norm") for b in ("fixed", "floating")}


@pytest.fixture(scope="module")
def off_flat(arm) -> dict[str, SpatialSimulation]:
    """The rns line started off the flat (:data:`OFF_FLAT`) under each law, held base, 0.5 s: the reaction-free law
    with the reference carried onto the run's flat (the default) and without ("projected"), plain computed torque,
    and the same line started on the flat ("on the flat")."""
    goal = arm.home.tip + OFFSET
    runs = {c: simulate_spatial(arm, goal, duration=0.5, dt=DT, controller=c, initial_offset=OFF_FLAT)
            for c in ("reaction-free", "computed-torque")}
    runs["projected"] = simulate_spatial(arm, goal, duration=0.5, dt=DT, initial_offset=OFF_FLAT, retarget=False)
    runs["on the flat"] = simulate_spatial(arm, goal, duration=0.5, dt=DT)
    return runs


def test_closed_loop_rns_line_pushes_nothing_into_the_held_base(runs):
    """The rns line in closed loop (reaction-free law, gravity off): base force and moment <= 1e-8, the tip within
    1e-6 m of the line and 1e-5 m of the goal, the closures shut and the CM at O."""
    s = runs["rns fixed"].summary()
    assert s["controller"] == "reaction-free" and s["base"] == "fixed" and s["samples"] == round(T / DT) + 1
    assert s["peak_base_force"] <= 1e-8 and s["peak_base_moment"] <= 1e-8 and s["reactionless"]
    assert s["tip_line_error"] <= 1e-6 and s["goal_tip_error"] <= 1e-5
    assert s["max_closure_gap"] <= 1e-12 and s["max_cm_offset"] <= 1e-12
    assert s["peak_commanded_moment"] <= 1e-10


def test_closed_loop_min_norm_moment_is_orders_larger(runs):
    """min-norm on the same line in closed loop (computed torque, its default) puts a moment orders of magnitude
    above rns's on the base, and still no force (the CM stays at O)."""
    rns, mn = runs["rns fixed"].summary(), runs["min-norm fixed"].summary()
    assert mn["controller"] == "computed-torque" and not mn["reactionless"]
    assert mn["peak_base_moment"] > 1e-2 and mn["peak_base_moment"] > 1e8 * rns["peak_base_moment"]
    assert mn["peak_base_force"] <= 1e-8 and mn["tip_line_error"] <= 1e-5


def test_closed_loop_wrench_agrees_with_the_plan_along_the_reference(runs):
    """The held base's wrench of the closed loop (constraint dynamics at the simulated states) agrees with the
    plan's along the reference (the closures solved at each planned sample) to 2 % of its peak on the min-norm line
    at dt = 2e-3 (the feedback that makes up for the torque held over a period; the gap halves with dt), and with
    the plan's measurement at the simulated states and commanded accelerations to 1e-9 of it."""
    r = runs["min-norm fixed"]
    w, planned = r.run.wrench.momentum, r.plan.momentum_wrench
    peak = np.abs(planned).max()
    assert np.abs(w - planned).max() <= 2e-2 * peak
    body = r.run.body
    mv = np.array([body.model.joints[body.model.getJointId(n)].idx_v for n in body.joints])
    for k in range(0, len(r.run.t), 50):
        q, v, a = body.state(r.run.qm[k], r.run.vm[k], r.run.a[k, mv])
        assert np.abs(body.base_wrench(q, v, a).momentum - w[k]).max() <= 1e-9 * peak


def test_floating_rns_line_keeps_the_attitude_while_the_tip_moves_in_3d(runs):
    """On the free spacecraft the rns line keeps the base's attitude below 1e-8 rad and its position still while
    the tip moves several centimetres in x, y and z, on the line (1e-6 m, inertial frame); the total momentum
    stays zero; min-norm on the same line turns the base by more than 1e-3 rad and leaves the line."""
    r = runs["rns floating"]
    s = r.summary()
    assert s["base_mass"] == DEFAULT_BASE_MASS and s["base_inertia"] == list(DEFAULT_BASE_INERTIA)
    assert s["base_attitude_peak"] <= 1e-8 and s["reactionless"] and s["peak_base_moment"] is None
    assert np.abs(s["base_position_final"]).max() <= 1e-12
    assert np.abs(r.tip[-1] - r.tip[0]).min() >= 0.02
    assert s["tip_line_error"] <= 1e-6 and s["momentum_drift"] <= 1e-9
    mn = runs["min-norm floating"].summary()
    assert mn["base_attitude_peak"] > 1e-3 and not mn["reactionless"] and mn["tip_line_error"] > 1e-4


def test_reaction_free_law_keeps_the_base_unloaded_under_a_plant_error(off_flat):
    """Started off the flat, plain computed torque corrects the error and puts a moment on the base; the
    reaction-free law projecting the plain command puts none (<= 1e-8 N m), having removed exactly what the plain
    law put (the same moment at the same start, 1e-9 relative), and keeps the off-flat part of the error
    C (q - q_ref) as it started (1e-12)."""
    rf, ct = off_flat["projected"], off_flat["computed-torque"]
    C = reaction_rows(rf.design)
    s_rf, s_ct = rf.summary(), ct.summary()
    assert s_ct["peak_base_moment"] > 0.1 and not s_ct["reactionless"]
    assert s_rf["peak_base_moment"] <= 1e-8 and s_rf["reactionless"]
    assert s_rf["peak_removed_moment"] == pytest.approx(s_ct["peak_base_moment"], rel=1e-9)
    kept = (rf.run.qm - rf.run.qm_ref) @ C.T
    assert np.abs(kept - C @ OFF_FLAT).max() <= 1e-12
    corrected = (ct.run.qm[-1] - ct.run.qm_ref[-1]) @ C.T
    assert np.abs(corrected).max() <= 1e-2 * np.abs(C @ OFF_FLAT).max()


def test_the_reference_carried_onto_the_runs_flat_brings_the_tip_to_the_goal(off_flat):
    """Started off the flat, the reaction-free law with the reference carried onto the run's flat keeps the base
    unloaded (<= 1e-8 N m), keeps and reports the off-flat part C (q_ref - q) as it started (1e-12), and brings the
    tip where the run started on the flat brings it (1e-6 m), where the projected plain command leaves it off by
    what the uncorrected part moves it (a hundred times farther at least)."""
    rt, pr, on = off_flat["reaction-free"], off_flat["projected"], off_flat["on the flat"]
    s_rt, s_pr, s_on = rt.summary(), pr.summary(), on.summary()
    C = reaction_rows(rt.design)
    assert s_rt["peak_base_moment"] <= 1e-8 and s_rt["reactionless"]
    assert np.abs(rt.flat_offset + C @ OFF_FLAT).max() <= 1e-12
    assert s_rt["peak_flat_offset"] == pytest.approx(np.linalg.norm(C @ OFF_FLAT), rel=1e-9)
    assert np.abs((rt.run.qm - rt.run.qm_ref) @ C.T - C @ OFF_FLAT).max() <= 1e-12
    carried, projected = (float(np.linalg.norm(r.tip[-1] - on.tip[-1])) for r in (rt, pr))
    assert carried <= 1e-6 and projected >= 100 * carried
    assert s_on["peak_flat_offset"] <= 1e-12 and s_pr["peak_flat_offset"] is None


def test_reaction_free_projection_is_the_nearest_in_the_metric(arm):
    """At states near home the law's acceleration keeps C a = 0, differs from the command by H^-1 C^T l (the
    nearest in the metric H: orthogonal in H to every reaction-free direction, 1e-10), and on a reaction-free
    velocity puts no moment on the base (1e-10 of the plain command's), whatever K's rank."""
    from zrm_pin.multibody.plant import Plant
    from zrm_pin.multibody.simulate import BAUMGARTE

    body = arm.multibody(False)
    plant = Plant(body, BAUMGARTE)
    C, N = reaction_rows(arm.design), reaction_free_basis(arm.design)
    law = ReactionFree(body, C)
    rng = np.random.default_rng(3)
    for _ in range(5):
        qm = arm.home.q + rng.uniform(-0.2, 0.2, 6)
        q = body.configuration(qm)
        v = np.zeros(body.model.nv)
        v[6:] = body.velocity_map(q) @ (N @ rng.normal(size=3))
        reduced = plant.reduced(q[7:], v[6:])
        H = reduced.metric()
        w = rng.normal(size=6)
        a = law(0, q, v, w, reduced)
        assert np.abs(C @ a).max() <= 1e-12 * np.abs(w).max()
        assert np.abs(N.T @ H @ (a - w)).max() <= 1e-10 * np.abs(H @ w).max()
        assert np.linalg.norm(law.commanded[-1]) <= 1e-10 * np.linalg.norm(law.removed[-1])


def test_csv_has_the_run_the_tip_and_what_the_law_removed(runs):
    """The CSV has one row per sample: t, the six motors' angles, references and torques, the base wrench, the
    closure gap, the tip and the removed moment, the tip columns equal to the run's."""
    r = runs["rns fixed"]
    text = r.csv()
    header = text.splitlines()[0].split(",")
    assert header[0] == "t [s]" and header[-6:-3] == ["tip_x [m]", "tip_y [m]", "tip_z [m]"]
    assert header[-3:] == ["removed_nx [N m]", "removed_ny [N m]", "removed_nz [N m]"]
    assert "q_m2_j3 [rad]" in header and "nz [N m]" in header and "closure_gap [m]" in header
    table = np.loadtxt(text.splitlines(), delimiter=",", skiprows=1)
    assert table.shape == (len(r.run.t), len(header))
    assert np.abs(table[:, -6:-3] - r.tip).max() <= 1e-11


def test_bad_requests_are_refused_in_one_line(arm):
    """The reaction-free law on the min-norm line, a duration off the control grid, a control period out of range,
    spacecraft options on a held base, gravity on a floating one, an offset of the wrong count, an unknown base or
    law: one line each."""
    goal = arm.home.tip + OFFSET
    cases = [
        ({"method": "min-norm", "controller": "reaction-free"}, SimulationError, "would remove its motion"),
        ({"duration": 0.5, "dt": 3e-3}, SimulationError, "not a whole number of control periods"),
        ({"duration": 1.0, "dt": 0.1}, SimulationError, r"dt = 0.1 s must be in"),
        ({"base_mass": 100.0}, SimulationError, "the floating spacecraft's"),
        ({"base": "floating", "gravity": True}, SimulationError, "free fall"),
        ({"initial_offset": [0.1, 0.2]}, SimulationError, "initial_offset has 2 values"),
        ({"base": "compliant"}, ChoiceError, "base 'compliant' is not valid"),
        ({"controller": "pid"}, ChoiceError, "controller 'pid' is not valid"),
    ]
    for kwargs, error, words in cases:
        with pytest.raises(error, match=words) as info:
            simulate_spatial(arm, goal, **kwargs)
        assert "\n" not in str(info.value)


def test_a_control_period_out_of_range_is_refused_before_the_line_is_planned(arm):
    """A dt out of range is named even when the line itself could not be planned (it is checked first)."""
    with pytest.raises(SimulationError, match=r"dt = 0.1 s must be in"):
        simulate_spatial(arm, arm.home.tip + np.array([5.0, 0.0, 0.0]), duration=1.0, dt=0.1)


#: A direction in module 2's angles from home along which I2_vz changes sign within the limits (about 0.47 rad).
ACROSS = np.array([0.0, 0.0, 0.0, -0.8967022761251738, -0.4416644114201207, 0.029284393059288184])


def _momentum_rows(body, qm, guess=None):
    """The full configuration at the motor angles ``qm``, the three momentum rows K (3 x 6) in motor coordinates
    (Pinocchio's centroidal map through the closures) and I2_vz, K's qd3 column along z x u (u module 2's axis)."""
    import pinocchio as pin

    q = body.configuration(qm, guess)
    K = (pin.computeCentroidalMap(body.model, body.data, q)[:, 6:] @ body.velocity_map(q))[3:]
    pin.framesForwardKinematics(body.model, body.data, q)
    u = body.data.oMf[body.frame_id("m2_base_link")].rotation[:, 2]
    n = np.cross([0.0, 0.0, 1.0], u)
    return q, K, float(n @ K[:, 2] / np.linalg.norm(n))


def test_the_law_keeps_its_rank_where_the_momentum_rows_lose_theirs(arm):
    """Where I2_vz = 0 (bisection along :data:`ACROSS`) K has rank 2 and a projection on K's rows would divide by
    a singular pivot K H^-1 K^T (condition >= 1e12), while the law's C H^-1 C^T stays well conditioned (<= 1e3) and
    an rns line started there runs in closed loop with no base force or moment above 1e-8."""
    from zrm_pin.multibody.plant import Plant
    from zrm_pin.multibody.simulate import BAUMGARTE
    from zrm_pin.spatial.kinematics import limit_slack, tip

    body = arm.multibody(False)
    lo, hi = 0.4, 0.55
    assert _momentum_rows(body, arm.home.q + lo * ACROSS)[2] > 0 > _momentum_rows(body, arm.home.q + hi * ACROSS)[2]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _momentum_rows(body, arm.home.q + mid * ACROSS)[2] > 0 else (lo, mid)
    qm = arm.home.q + lo * ACROSS
    assert limit_slack(qm) > 0.1
    q, K, _ = _momentum_rows(body, qm)
    sv = np.linalg.svd(K, compute_uv=False)
    assert sv[-1] <= 1e-12 * sv[0]
    H = Plant(body, BAUMGARTE).reduced(q[7:], np.zeros(body.model.nv - 6)).metric()
    C = reaction_rows(arm.design)
    assert np.linalg.cond(K @ np.linalg.solve(H, K.T)) >= 1e12
    assert np.linalg.cond(C @ np.linalg.solve(H, C.T)) <= 1e3
    r = simulate_spatial(arm, tip(arm.design, qm) + np.array([0.01, 0.01, 0.01]), q_from=qm, duration=0.5, dt=DT)
    s = r.summary()
    assert s["peak_base_moment"] <= 1e-8 and s["peak_base_force"] <= 1e-8 and s["tip_line_error"] <= 1e-6
