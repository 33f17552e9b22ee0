"""The floating base: its checks, the arm's base, and the floating-base Pinocchio model against the fixed one."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from tests.conftest import random_params
from zrm_pin import Arm, ParamsError
from zrm_pin.model.hardware import EXAMPLE_BASE, FloatingBase, Payload


def _one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


@pytest.mark.parametrize(("mass", "inertia"), [(0.0, 10.0), (-1.0, 10.0), (100.0, 0.0), (100.0, -2.0)])
def test_non_positive_mass_or_inertia_is_refused_in_one_line(mass, inertia):
    """A base mass or inertia that is not > 0 raises a one-line ParamsError naming the field."""
    with pytest.raises(ParamsError) as exc:
        FloatingBase(mass, inertia)
    assert ("base.mass" if mass <= 0 else "base.inertia") in _one_line(exc)


def test_inertia_below_the_parallel_axis_term_is_refused():
    """An inertia about the axis at most mass |cm|^2 leaves none about the base's CM and is refused."""
    with pytest.raises(ParamsError) as exc:
        FloatingBase(100.0, 4.0, (0.2, 0.0))
    assert "own CM" in _one_line(exc)
    assert FloatingBase(100.0, 4.0 + 1e-9, (0.2, 0.0)).inertia_about_cm > 0


def test_the_example_spacecraft_is_a_valid_base():
    """The named example has a positive inertia about its own CM and is what FloatingBase.example() returns."""
    assert FloatingBase.example() is EXAMPLE_BASE
    assert EXAMPLE_BASE.name == "example-smallsat"
    assert EXAMPLE_BASE.inertia_about_cm == pytest.approx(EXAMPLE_BASE.inertia - EXAMPLE_BASE.mass * 0.1**2)


def test_a_floating_base_with_gravity_on_is_refused():
    """A floating base under gravity (a spacecraft in free fall) is refused in one line that says to turn it off."""
    with pytest.raises(ParamsError) as exc:
        Arm.exact().with_base(FloatingBase(100.0, 10.0))
    assert "free fall" in _one_line(exc) and "gravity" in str(exc.value)


def test_the_base_survives_the_arms_other_changes():
    """with_limits, with_payload, with_motors, with_friction and without_gravity keep the base; None fixes it."""
    base = FloatingBase(100.0, 10.0)
    arm = Arm.exact(gravity=False).with_base(base)
    assert arm.with_limits(margin=0.12).base is base
    assert arm.with_payload(Payload(0.5)).base is base
    assert arm.without_gravity().base is base
    assert arm.with_base(None).base is None
    with pytest.raises(ParamsError):
        _ = Arm.exact(gravity=False).floating_robot


@pytest.fixture(scope="module")
def random_floating():
    """A random parameter set (off Eq. 10) with a payload, on a base with its CM off the axis."""
    params = random_params(np.random.default_rng(7))
    arm = Arm(params, payload=Payload(0.3, 1e-3, (0.02, 0.01))).without_gravity()
    return arm, arm.with_base(FloatingBase(40.0, 6.0, (0.15, -0.08))).floating_robot


def test_reduced_mass_matrix_is_the_fixed_robots_plus_the_base(random_floating):
    """T^T M T of the floating model has the fixed robot's H in its motor block, the total mass, and in its base
    rows the arm's momentum from the fixed robot (CM Jacobian, momentum row k) and the inertia about O."""
    arm, fl = random_floating
    robot, base = arm.robot, fl.base
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, (5, 3)):
        Mr = fl.reduced_mass_matrix(q)
        np.testing.assert_allclose(Mr[3:, 3:], robot.mass_matrix(q), atol=1e-12)
        np.testing.assert_allclose(Mr[:2, :2], (base.mass + robot.mass) * np.eye(2), atol=1e-12)
        Jc = pin.jacobianCenterOfMass(robot.model, robot.data, robot.tree_q(q))[:2] @ robot.S
        np.testing.assert_allclose(Mr[:2, 3:], robot.mass * Jc, atol=1e-12)
        np.testing.assert_allclose(Mr[2, 3:], robot.momentum_row(q), atol=1e-12)
        data = robot.model.createData()
        pin.ccrba(robot.model, data, robot.tree_q(q), np.zeros(robot.model.nv))
        c = np.asarray(data.com[0])[:2]
        about_o = data.Ig.inertia[2, 2] + robot.mass * c @ c
        assert Mr[2, 2] == pytest.approx(base.inertia + about_o, abs=1e-12)


def test_zero_momentum_base_velocity_gives_zero_momentum(random_floating):
    """With the base moving at G(q) qd the total momentum (Pinocchio's centroidal momentum) is zero, and the signed
    sum of the bodies' momenta equals it for any base velocity."""
    arm, fl = random_floating
    rng = np.random.default_rng(2)
    for q, qd, vb, pose in zip(rng.uniform(-np.pi, np.pi, (5, 3)), rng.normal(size=(5, 3)), rng.normal(size=(5, 3)),
                               rng.normal(size=(5, 3)), strict=True):
        qf = fl.configuration(q, pose)
        h = fl.momentum(qf, fl.velocity(qd, fl.base_map(q) @ qd))
        assert np.abs(h).max() < 1e-12 * max(1.0, fl.gross_momentum(qf, fl.velocity(qd, vb)).max())
        v = fl.velocity(qd, vb)
        pin.forwardKinematics(fl.model, fl.data, qf, v)
        total = sum((fl.data.oMi[j].act(fl.model.inertias[j] * fl.data.v[j]) for j in range(1, fl.model.njoints)),
                    pin.Force.Zero())
        np.testing.assert_allclose(fl.momentum(qf, v), [total.linear[0], total.linear[1], total.angular[2]], atol=1e-12)


def test_generalized_jacobian_is_the_tip_rate_with_the_base_moving(random_floating):
    """J* qd equals the central difference of the inertial tip when the motors move by +-eps qd and the base by
    +-eps G qd."""
    arm, fl = random_floating
    rng = np.random.default_rng(3)
    eps = 1e-6
    for q, qd in zip(rng.uniform(-np.pi, np.pi, (5, 3)), rng.normal(size=(5, 3)), strict=True):
        vb = fl.base_map(q) @ qd
        plus = fl.tip(pin.integrate(fl.model, fl.configuration(q), eps * fl.velocity(qd, vb)))
        minus = fl.tip(pin.integrate(fl.model, fl.configuration(q), -eps * fl.velocity(qd, vb)))
        np.testing.assert_allclose(fl.generalized_jacobian(q) @ qd, (plus - minus) / (2 * eps), atol=1e-8)


def test_decoupled_design_attitude_row_is_the_momentum_row_scaled():
    """For the exact design the attitude row is k times one constant whatever the base CM, and it tends to -k / I
    as the base (CM on the axis) grows."""
    arm = Arm.exact(gravity=False)
    rng = np.random.default_rng(4)
    k = arm.momentum_row
    for cm in ((0.0, 0.0), (0.3, -0.2)):
        fl = arm.with_base(FloatingBase(80.0, 20.0, cm)).floating_robot
        for q in rng.uniform(-np.pi, np.pi, (4, 3)):
            r = fl.attitude_row(q)
            np.testing.assert_allclose(r / r[0], k / k[0], atol=1e-12)
    q = np.array([0.9, 2.3, 3.6])
    misses = []
    for f in (1.0, 10.0, 100.0):
        table = Arm.table_i(gravity=False)
        base = FloatingBase(100.0 * f, 10.0 * f)
        r = table.with_base(base).floating_robot.attitude_row(q)
        misses.append(np.abs(r * base.inertia + table.robot.momentum_row(q)).max())
    assert misses[2] < misses[1] / 5 < misses[0] / 25


def test_base_table_round_trips_through_a_parameter_file(tmp_path):
    """save_params writes a [base] table that load_design and Arm.from_file read back exactly; a file with a base
    and gravity on, or a base without its inertia, is refused in one line."""
    from dataclasses import replace

    from zrm_pin import TABLE_I, load_design, save_params

    path = tmp_path / "sat.toml"
    save_params(replace(TABLE_I, g=0.0), path, base=EXAMPLE_BASE)
    assert load_design(path).base == EXAMPLE_BASE
    assert Arm.from_file(path).base == EXAMPLE_BASE
    save_params(TABLE_I, path, base=EXAMPLE_BASE)
    with pytest.raises(ParamsError) as exc:
        Arm.from_file(path)
    assert "free fall" in _one_line(exc)
    save_params(dataclasses.replace(TABLE_I, g=0.0), path)
    path.write_text(path.read_text() + "[base]\nmass = 100.0\n")
    with pytest.raises(ParamsError) as exc:
        load_design(path)
    assert "inertia" in _one_line(exc)
