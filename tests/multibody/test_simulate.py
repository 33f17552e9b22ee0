"""Closed-loop simulation of any arm from its URDF: the base's pose and momentum on a free base, the wrench on a
held one, tracking, the planar arm through the general layer, and a reference given as samples."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from zrm_pin.errors import ChoiceError, SimulationError
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.motion import JointMotion
from zrm_pin.multibody.simulate import GAINS, simulate_motion, simulate_reference

ROOT = Path(__file__).resolve().parents[2]

#: The Panda's seven arm joints (its fingers stay locked).
PANDA = tuple(f"panda_joint{k}" for k in range(1, 8))

#: A Panda motion away from its joint limits [rad].
Q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8])
Q1 = Q0 + np.array([0.8, 0.4, -0.5, 0.6, 0.7, -0.4, 0.5])

#: The 100 kg spacecraft of the examples: mass [kg] and diagonal inertia [kg m^2].
SPACECRAFT = {"base_mass": 100.0, "base_inertia": (10.0, 12.0, 8.0)}


def panda(base: str, gravity: bool) -> Multibody:
    return Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base=base, gravity=gravity, **SPACECRAFT)


@pytest.fixture(scope="module")
def floating_run():
    """The Panda on the 100 kg spacecraft, gravity off, moved from Q0 to Q1 in 1 s (quintic)."""
    return simulate_motion(panda("floating", False), Q0, Q1, duration=1.0)


@pytest.fixture(scope="module")
def fixed_run():
    """The Panda on a held base under gravity, moved from Q0 to Q1 in 1 s (quintic)."""
    return simulate_motion(panda("fixed", True), Q0, Q1, duration=1.0)


def _base_pose_from_momentum(run) -> np.ndarray:
    """The base pose integrated from the zero-momentum base velocity along the simulated joint states (trapezoid
    rule on the free-flyer's configuration space), a second computation of the base's path."""
    body = run.body
    x = run.q[0].copy()
    poses = [x[:7].copy()]
    for k in range(len(run.t) - 1):
        qk, qn = x.copy(), run.q[k + 1].copy()
        qn[:7] = x[:7]  # the base where it is now; the base velocity in its own frame does not depend on it
        vb = 0.5 * (body.base_velocity(qk, run.vm[k]) + body.base_velocity(qn, run.vm[k + 1]))
        step = np.zeros(body.model.nv)
        step[:6] = vb * run.dt
        x = pin.integrate(body.model, np.r_[x[:7], run.q[k + 1][7:]], step)
        poses.append(x[:7].copy())
    return np.array(poses)


def test_floating_attitude_agrees_with_the_momentum_integral(floating_run):
    """The simulated base rotation log R(T) and displacement agree to 1e-5 relative with those integrated from the
    zero-momentum base velocity along the simulated joint states."""
    poses = _base_pose_from_momentum(floating_run)
    rot = pin.log3(pin.Quaternion(poses[-1][3:7]).toRotationMatrix())
    s = floating_run.summary()
    final = np.array(s["base_rotation_final"])
    assert s["base_attitude_final"] > 1e-3  # the motion does turn the spacecraft
    assert np.linalg.norm(final - rot) <= 1e-5 * np.linalg.norm(rot)
    shift = poses[-1][:3] - poses[0][:3]
    assert np.linalg.norm(np.array(s["base_position_final"]) - shift) <= 1e-5 * np.linalg.norm(shift)


def test_momentum_stays_zero_on_a_floating_base(floating_run):
    """The total momentum stays at zero to 1e-9 of the momentum the joint motion alone carries, and the system
    CM moves less than a millionth of the base's own displacement."""
    s = floating_run.summary()
    assert s["momentum_drift"] <= 1e-9
    body = floating_run.body
    cms = np.array([pin.centerOfMass(body.model, body.data, q) for q in floating_run.q])
    moved = np.linalg.norm(floating_run.q[:, :3] - floating_run.q[0, :3], axis=1).max()
    assert moved > 1e-3
    assert np.linalg.norm(cms - cms[0], axis=1).max() <= 1e-6 * moved


def test_time_scaling_does_not_change_the_final_attitude():
    """The same UR5 joint path in 1 s and 2 s, quintic and linear, ends with the same base rotation (to the
    tracking error's effect), since the zero-momentum attitude depends on the path alone."""
    body = Multibody.from_urdf(robot_urdf("ur5"), base="floating", gravity=False, **SPACECRAFT)
    q0 = np.zeros(body.nm) + 0.2
    q1 = q0 + np.linspace(0.6, -0.4, body.nm)
    rots = [np.array(simulate_motion(body, q0, q1, duration=T, profile=p).summary()["base_rotation_final"])
            for T, p in ((1.0, "quintic"), (2.0, "quintic"), (2.0, "linear"))]
    for r in rots[1:]:
        assert np.linalg.norm(r - rots[0]) <= 1e-4 * np.linalg.norm(rots[0])


def test_fixed_base_wrench_is_the_rate_of_the_arm_momentum_and_its_weight(fixed_run):
    """On a held base the simulated wrench's momentum part is minus the rate of the arm's momentum about the base
    origin (Pinocchio's centroidal momentum rate at each simulated state, to 1e-9 of its peak; and central
    differences of the simulated momenta, to the 1e-2 the torque held over each period allows), and its gravity
    part the arm's weight and its moment."""
    run, body = fixed_run, fixed_run.body
    model, data = body.model, body.data
    dyn = run.wrench.momentum
    p, L, rates = [], [], []
    for q, v, a in zip(run.q, run.v, run.a, strict=True):
        h = body.momentum(q, v)
        c = pin.centerOfMass(model, data, q)
        p.append(h[:3])
        L.append(h[3:] + np.cross(c, h[:3]))
        dh = pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        rates.append(-np.r_[dh.linear, dh.angular + np.cross(c, dh.linear)])
    assert np.abs(dyn - np.array(rates)).max() <= 1e-9 * np.abs(dyn).max()
    p, L = np.array(p), np.array(L)
    rate = -np.c_[p[2:] - p[:-2], L[2:] - L[:-2]] / (2 * run.dt)
    assert np.abs(dyn[1:-1] - rate).max() <= 1e-2 * np.abs(dyn).max()
    g = model.gravity.linear
    m_base, c_base = body.base_inertia.mass, body.base_inertia.lever
    for q, w in zip(run.q[::100], run.wrench.gravity[::100], strict=True):
        c_all = pin.centerOfMass(model, data, q)
        m_all = data.mass[0]
        c_arm = (m_all * c_all - m_base * c_base) / (m_all - m_base)
        weight = (m_all - m_base) * g
        assert np.allclose(w[:3], weight, rtol=0, atol=1e-10 * np.linalg.norm(weight))
        assert np.allclose(w[3:], np.cross(c_arm, weight), rtol=0, atol=1e-10 * np.linalg.norm(weight))
    s = run.summary()
    assert s["peak_base_force"] == pytest.approx(np.linalg.norm(run.wrench.total[:, :3], axis=1).max())
    assert s["peak_base_moment"] == pytest.approx(np.linalg.norm(run.wrench.total[:, 3:], axis=1).max())


def test_tracking_error_is_small_and_shrinks_with_the_step():
    """Computed torque with the exact model tracks the path to under 1e-3 rad, and halving the control period
    (the torque held over a shorter time) lowers the largest error."""
    body = panda("fixed", True)
    errors = [simulate_motion(body, Q0, Q1, duration=1.0, dt=dt).summary()["max_tracking_error"]
              for dt in (2e-3, 1e-3)]
    assert errors[1] < 1e-3
    assert errors[1] < errors[0]


class _Quintic:
    """The quintic joint path from q0 to q1 in 1 s, written out here for the planar simulator (its trajectory)."""

    duration = 1.0

    def __init__(self, q0: np.ndarray, q1: np.ndarray) -> None:
        self.q0, self.dq = q0, (q1 - q0)[None]

    def sample(self, t):
        s = np.clip(t / self.duration, 0, 1)[:, None]
        return (self.q0 + self.dq * s ** 3 * (10 - 15 * s + 6 * s ** 2), self.dq * 30 * s ** 2 * (1 - s) ** 2,
                self.dq * 60 * s * (1 - s) * (1 - 2 * s))


@pytest.fixture(scope="module")
def planar_pair():
    """The planar arm's closed chain (urdf/zrm.urdf, j1, j2, j3) through the general layer and the planar
    simulator, on the same quintic motion and gains."""
    from zrm_pin.model.robot import load_robot
    from zrm_pin.simulation import simulate

    body = Multibody.from_urdf(ROOT / "urdf" / "zrm.urdf", joints=("j1", "j2", "j3"))
    q0 = body.moving_values(body.reference)
    q1 = q0 + np.array([0.3, 0.25, -0.2])
    run = simulate_motion(body, q0, q1, duration=1.0)

    planar = simulate(load_robot(ROOT / "urdf" / "zrm.urdf"), _Quintic(q0, q1))
    return run, planar


def test_closed_chain_closure_gap_stays_small(planar_pair):
    """The closed chain's closures stay shut to 1e-9 m along the run."""
    run, _ = planar_pair
    assert run.summary()["max_closure_gap"] <= 1e-9


def test_closed_chain_base_moment_equals_the_planar_simulator(planar_pair):
    """The base moment about the motor axis of the general layer's run equals the planar simulator's on the same
    motion to 1e-9 of its peak, and the motors' angles agree to 1e-12 rad."""
    run, planar = planar_pair
    n = run.wrench.total[:, 5]
    assert len(n) == len(planar.wrench)
    assert np.abs(n - planar.wrench[:, 5]).max() <= 1e-9 * np.abs(planar.wrench[:, 5]).max()
    assert np.abs(run.qm - planar.q).max() <= 1e-12


def test_bad_requests_are_refused_in_one_line():
    """Wrong value counts, a non-positive duration, an unknown profile, a joint outside its URDF limits and gravity
    on a floating base are refused with a message naming the problem."""
    body = panda("fixed", True)
    with pytest.raises(SimulationError, match=r"the start \(--from\) has 3 values; give one per moving joint"):
        simulate_motion(body, [0, 0, 0], Q1)
    with pytest.raises(SimulationError, match="duration = -1 must be finite and > 0"):
        simulate_motion(body, Q0, Q1, duration=-1)
    with pytest.raises(SimulationError, match="fewer than 10 control periods"):
        simulate_motion(body, Q0, Q1, duration=0.005)
    with pytest.raises(ChoiceError, match="profile 'cubic' is not valid"):
        simulate_motion(body, Q0, Q1, profile="cubic")
    outside = r"the end \(--to\): joint 'panda_joint4' = 0.5 is outside its URDF limits"
    with pytest.raises(SimulationError, match=outside):
        simulate_motion(body, Q0, np.r_[Q1[:3], 0.5, Q1[4:]])
    with pytest.raises(SimulationError, match="a floating base in gravity is in free fall"):
        simulate_motion(panda("floating", True), Q0, Q1)


def test_planar_floating_base_equals_the_free_flyer_restricted_to_the_plane():
    """The planar arm's closed chain on a free base through the general layer (a free flyer, base inertia Izz about
    the motor axis) turns and moves the base as the planar satellite simulator's planar root joint does, to 1e-9
    of the peak attitude, on the same motion from the same start."""
    from zrm_pin import Arm
    from zrm_pin.model.hardware import FloatingBase
    from zrm_pin.simulation import SINGULARITIES, simulate

    body = Multibody.from_urdf(ROOT / "urdf" / "zrm.urdf", joints=("j1", "j2", "j3"), base="floating",
                               base_mass=100.0, base_inertia=(10.0, 10.0, 10.0), gravity=False)
    q0 = body.moving_values(body.reference)
    q1 = q0 + np.array([0.3, 0.25, -0.2])
    run = simulate_motion(body, q0, q1, duration=1.0)

    # the file's design is Table I; its angles here are outside the planar limits' convention, so only the
    # singular bands are kept
    arm = Arm.table_i(gravity=False).with_limits(SINGULARITIES).with_base(FloatingBase(100.0, 10.0, (0.0, 0.0)))
    planar = simulate(arm, _Quintic(q0, q1))
    theta = planar.base_pose[:, 2]
    assert np.abs(theta).max() > 1e-3
    assert np.abs(run.base_rotation[:, 2] - theta).max() <= 1e-9 * np.abs(theta).max()
    assert np.abs(run.base_rotation[:, :2]).max() <= 1e-12
    assert np.abs(run.q[:, :2] - planar.base_pose[:, :2]).max() <= 1e-9 * np.abs(planar.base_pose[:, :2]).max()


def _arrays(run):
    """A run's samples, to compare two runs."""
    return {"qm": run.qm, "vm": run.vm, "tau": run.tau, "q": run.q, "v": run.v, "a": run.a,
            "wrench": run.wrench.total}


def test_a_sampled_joint_line_is_the_joint_line_run():
    """The joint line's samples on the control grid run as a sampled reference give the joint line's run: bit for
    bit from the line's own samples, and to 1e-12 from the quintic written out here."""
    body = panda("fixed", True)
    dt, T = 2e-3, _Quintic.duration
    line = simulate_motion(body, Q0, Q1, duration=T, dt=dt)
    t = np.arange(round(T / dt) + 1) * dt
    same = simulate_reference(body, *JointMotion(Q0, Q1, T).at(t), dt=dt)
    assert same.profile == "sampled" and same.duration == pytest.approx(T)
    for name, value in _arrays(line).items():
        assert np.array_equal(value, _arrays(same)[name]), name
    apart = simulate_reference(body, *_Quintic(Q0, Q1).sample(t), dt=dt)
    assert np.abs(apart.qm - line.qm).max() <= 1e-12
    assert np.abs(apart.tau - line.tau).max() <= 1e-10 * np.abs(line.tau).max()


def test_a_start_off_the_reference_decays_as_the_critically_damped_error():
    """Started off a reference at rest, the error follows e'' + Kd e' + Kp e = 0 from rest, e(t) = e0 (1 + w t)
    exp(-w t) with w = sqrt(Kp) = Kd / 2, to w dt / 2 of e0 (the torque held over each period of dt lags it by
    about half a period), on a closed chain."""
    body = Multibody.from_urdf(ROOT / "urdf" / "zrm.urdf", joints=("j1", "j2", "j3"))
    q0 = body.moving_values(body.reference)
    n, dt = 201, 1e-3
    still = np.tile(q0, (n, 1))
    e0 = np.array([0.02, -0.01, 0.015])
    run = simulate_reference(body, still, np.zeros_like(still), np.zeros_like(still), dt=dt, start=q0 + e0)
    w = np.sqrt(GAINS[0])
    assert GAINS[1] == pytest.approx(2 * w)
    expected = np.outer((1 + w * run.t) * np.exp(-w * run.t), e0)
    assert np.abs((run.qm - run.qm_ref) - expected).max() <= 0.5 * w * dt * np.abs(e0).max()
    assert run.summary()["max_closure_gap"] <= 1e-9


def test_a_command_law_chooses_the_acceleration_the_torque_is_computed_for():
    """A law given as ``command`` is asked once per sample, in order, with the plain command, and the plant then
    moves with the acceleration it returned (to 1e-8), on a free base too."""
    body = panda("floating", False)
    motion = JointMotion(Q0, Q1, 0.1)
    dt = 5e-3
    t = np.arange(21) * dt
    asked, given = [], []

    def half(k, q, v, w, reduced):
        asked.append(k)
        assert q.shape == (body.model.nq,) and v.shape == (body.model.nv,) and reduced.metric().shape == (7, 7)
        given.append(0.5 * w)
        return given[-1]

    run = simulate_reference(body, *motion.at(t), dt=dt, command=half)
    assert asked == list(range(len(t)))
    mv = np.array([body.model.joints[body.model.getJointId(n)].idx_v for n in body.joints])
    assert np.abs(run.a[:, mv] - np.array(given)).max() <= 1e-8 * np.abs(np.array(given)).max()


def test_bad_sampled_references_are_refused_in_one_line():
    """A reference of the wrong width, rows that do not match, too few samples, a sample outside the URDF limits,
    a non-finite value and a start of the wrong count are refused with a message naming the problem."""
    body = panda("fixed", True)
    motion = JointMotion(Q0, Q1, 0.1)
    t = np.arange(51) * 2e-3
    q, v, a = motion.at(t)
    with pytest.raises(SimulationError, match=r"the reference's qm .*give an N x 7 array"):
        simulate_reference(body, q[:, :3], v, a, dt=2e-3)
    with pytest.raises(SimulationError, match="the reference's am has 50 samples and its qm 51"):
        simulate_reference(body, q, v, a[:-1], dt=2e-3)
    with pytest.raises(SimulationError, match="fewer than 10 control periods"):
        simulate_reference(body, q[:5], v[:5], a[:5], dt=2e-3)
    outside = q.copy()
    outside[30, 3] = 0.5
    with pytest.raises(SimulationError, match=r"the reference at t = 0.06 s: joint 'panda_joint4' = 0.5 is outside"):
        simulate_reference(body, outside, v, a, dt=2e-3)
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(SimulationError, match=r"the reference's vm\[3, 1\] = nan is not finite"):
        simulate_reference(body, q, bad, a, dt=2e-3)
    with pytest.raises(SimulationError, match="the start has 2 values; give one per moving joint"):
        simulate_reference(body, q, v, a, dt=2e-3, start=[0.0, 0.1])
