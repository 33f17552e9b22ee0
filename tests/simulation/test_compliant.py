"""The arm on a compliant base: the linear oscillator, the energy balance, the reactionless motion's still base."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError, simulate
from zrm_pin.cases import build_case
from zrm_pin.model.compliant import EXAMPLE_COMPLIANT, CompliantBase
from zrm_pin.model.hardware import FloatingBase, Friction
from zrm_pin.simulation.compliant import simulate_compliant

#: A stiff, heavy base: 200 kg m^2 about the motor axis (a hundred times the arm's) on 8000 N m/rad (about 1 Hz,
#: well below the servo's 20 rad/s, so the servo holds the joints), lightly damped.
STIFF = CompliantBase(FloatingBase(400.0, 200.0), 8000.0, 10.0)


def _oscillator(t, moment, inertia, k, c):
    """Integrate ``inertia theta'' + c theta' + k theta = moment(t)`` from rest by RK4 on the samples' grid, the
    moment interpolated linearly between samples."""
    dt = t[1] - t[0]

    def f(y, m):
        return np.array([y[1], (m - c * y[1] - k * y[0]) / inertia])

    y, out = np.zeros(2), np.zeros(len(t))
    for i in range(len(t) - 1):
        m0, m1 = moment[i], moment[i + 1]
        mh = 0.5 * (m0 + m1)
        k1 = f(y, m0)
        k2 = f(y + 0.5 * dt * k1, mh)
        k3 = f(y + 0.5 * dt * k2, mh)
        k4 = f(y + dt * k3, m1)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[i + 1] = y[0]
    return out


def _linear_residual(arm, case, base):
    """The residual base rotation the fixed-base moment of ``case`` predicts, its history, and the coupled run.

    The springs are preloaded at the start, so the oscillator is driven by the moment's change from its start; the
    residual is measured from the static deflection of the final moment, ``(M_end - M_0) / K``.
    """
    traj = build_case(case, arm).trajectory
    run = simulate_compliant(arm, traj, base)
    fixed = simulate(arm, traj, t_end=float(run.t[-1]))
    moment = fixed.wrench[:, 5] - fixed.wrench[0, 5]
    theta = _oscillator(fixed.t, moment, run.modes.inertia, base.stiffness, base.damping)
    after = fixed.t >= traj.duration
    return float(np.abs(theta[after] - moment[-1] / base.stiffness).max()), run, theta


@pytest.fixture(scope="module")
def exact():
    """The exact design, gravity on."""
    return Arm.exact()


def test_stiff_heavy_base_is_the_linear_oscillator_driven_by_the_fixed_base_moment(exact):
    """On a stiff, heavy base the coupled run's residual rotation is the oscillator's driven by the fixed-base
    moment (I_base + sum H) theta'' + C theta' + K theta = M_fixed, to 3 %, and so is its history."""
    predicted, run, theta = _linear_residual(exact, "cartesian", STIFF)
    assert run.residual_attitude == pytest.approx(predicted, rel=0.03)
    assert np.abs(run.pose[:, 2] - theta).max() <= 0.05 * np.abs(theta).max()
    assert run.modes.inertia == pytest.approx(STIFF.body.inertia + exact.h_diagonal.sum(), rel=1e-9)


def test_energy_balance_closes(exact):
    """Kinetic, gravity and spring energy change by the motors' work less the dampers' loss, to 1e-6 of the flow,
    on the example base and on one with translational springs."""
    traj = build_case("cartesian", exact).trajectory
    sprung = CompliantBase(FloatingBase(60.0, 6.0, (0.05, -0.02)), 800.0, 2.0, (4e4, 6e4), (30.0, 50.0))
    for base in (EXAMPLE_COMPLIANT, sprung):
        run = simulate_compliant(exact, traj, base)
        assert run.energy_scale > 0.1
        assert run.energy_balance_error <= 1e-6 * run.energy_scale


def test_translational_springs_move_the_base_only_when_a_force_reaches_it(exact):
    """On translational springs the exact design's Cartesian motion (its CM fixed at O: no force on the base)
    leaves the base's translation at rounding (below 1e-12 m); with the base's CM 0.2 m off the axis its rocking
    pulls it along by more than 1e-8 m."""
    traj = build_case("cartesian", exact).trajectory
    centred = CompliantBase(FloatingBase(60.0, 6.0), 800.0, 2.0, (4e4, 4e4), (30.0, 30.0))
    offset = CompliantBase(FloatingBase(60.0, 6.0, (0.2, 0.0)), 800.0, 2.0, (4e4, 4e4), (30.0, 30.0))
    assert simulate_compliant(exact, traj, centred).residual_translation < 1e-12
    assert simulate_compliant(exact, traj, offset).residual_translation > 1e-8


def test_reactionless_motion_leaves_the_exact_design_base_at_rest(exact):
    """On the exact design the reactionless case leaves the base at rest to rounding (below 1e-12 rad), the
    Cartesian case sets it ringing a billion times more."""
    rl = simulate_compliant(exact, build_case("reactionless", exact).trajectory, EXAMPLE_COMPLIANT)
    ca = simulate_compliant(exact, build_case("cartesian", exact).trajectory, EXAMPLE_COMPLIANT)
    assert np.abs(rl.pose[:, 2]).max() < 1e-12
    assert ca.residual_attitude > 1e9 * max(rl.residual_attitude, 1e-20)


def test_table_i_residual_follows_from_its_misfit():
    """Table I as printed is not exactly balanced: its reactionless case leaves a residual rotation (above 1e-9
    rad) that the oscillator driven by its fixed-base moment predicts to 3 %, where the exact design leaves none."""
    arm = Arm.table_i()
    predicted, run, _ = _linear_residual(arm, "reactionless", STIFF)
    assert run.residual_attitude > 1e-9
    assert run.residual_attitude == pytest.approx(predicted, rel=0.03)


def test_default_settle_is_three_periods_of_the_slowest_mode(exact):
    """Without ``settle`` the run goes on three natural periods of the base's slowest mode after the motion."""
    traj = build_case("reactionless", exact).trajectory
    run = simulate_compliant(exact, traj, EXAMPLE_COMPLIANT)
    assert run.settle == pytest.approx(3 * 2 * np.pi / run.modes.frequencies[0])
    assert run.t[-1] == pytest.approx(traj.duration + run.settle, abs=1e-3)


def test_csv_has_the_base_pose(exact):
    """The CSV has a header with the base pose columns and one row per sample, its theta the run's."""
    run = simulate_compliant(exact, build_case("cartesian", exact).trajectory, EXAMPLE_COMPLIANT, settle=0.1)
    lines = run.csv().splitlines()
    assert lines[0].split(",")[1:4] == ["base_x [m]", "base_y [m]", "base_theta [rad]"]
    assert len(lines) == len(run.t) + 1
    assert float(lines[-1].split(",")[3]) == pytest.approx(run.pose[-1, 2], rel=1e-8, abs=1e-15)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"settle": 0.0}, "settle time = 0 must be finite and > 0"),
    ({"settle": -1.0}, "settle time = -1 must be finite and > 0"),
    ({"dt": 0.1}, r"dt = 0.1 s must be in \[1e-05, 0.05\] s"),
    ({"settle": 1e6}, "is more than 4e\\+06 steps"),
])
def test_bad_input_is_refused(exact, kwargs, message):
    """A settle time that is not > 0 or too long for the step, or a step above 0.05 s, raises a SimulationError
    naming it."""
    traj = build_case("reactionless", exact).trajectory
    with pytest.raises(SimulationError, match=message):
        simulate_compliant(exact, traj, EXAMPLE_COMPLIANT, **kwargs)


def test_friction_and_floating_base_are_refused(exact):
    """An arm with joint friction or on a floating base is refused with the fix."""
    traj = build_case("reactionless", exact).trajectory
    with pytest.raises(SimulationError, match="without joint friction"):
        simulate_compliant(exact.with_friction(Friction(viscous=0.01)), traj, EXAMPLE_COMPLIANT)
    with pytest.raises(SimulationError, match="fixed base"):
        simulate_compliant(exact.without_gravity().with_base(FloatingBase(10.0, 1.0)), traj, EXAMPLE_COMPLIANT)
