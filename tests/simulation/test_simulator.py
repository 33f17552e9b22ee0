"""Tests of zrm_pin.simulation.simulator: simulate() on the paper's motions, its checks and its backends."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import TABLE_I, ChoiceError, SimulationError
from zrm_pin.cases import build_case
from zrm_pin.limits import angles_from_relative
from zrm_pin.model.hardware import FloatingBase, Friction
from zrm_pin.motion import plan
from zrm_pin.planning import LinePath
from zrm_pin.planning.kinematics import forward_kinematics, pose_constant
from zrm_pin.simulation import Gains, LimitsWarning, base_wrench, simulate
from zrm_pin.simulation.result import GOAL_JOINT_TOLERANCE, GOAL_TIP_TOLERANCE
from zrm_pin.timing import quintic

from ..timing.support import assert_clean_error
from .support import Q_A, Q_GOAL, other_fold


def on_plane(arm, q_start, q_goal):
    """Move q_goal's first angle so that it lies on q_start's reactionless plane."""
    q = np.array(q_goal, dtype=float)
    q[0] = arm.lam @ q_start - arm.lam[1:] @ q[1:]
    return q


def on_plane_relative(arm, b, a1, a2):
    """The configuration with relative angles (a1, a2) on the plane b (q1 solved from Eq. 18)."""
    lam = arm.lam
    q1 = (b - lam[1] * a1 - lam[2] * (a1 + a2 - math.pi)) / lam.sum()
    return angles_from_relative(q1, a1, a2)


def test_reactionless_line_puts_no_moment_on_the_base(exact):
    """On the exact design a joint line on the plane gives base moment at noise level, off it a large one."""
    on = simulate(exact.robot, quintic(LinePath(Q_A, on_plane(exact, Q_A, Q_GOAL)), 1.5)).summary()
    off = simulate(exact.robot, quintic(LinePath(Q_A, Q_GOAL), 1.5)).summary()
    assert on["peak_base_moment"] < 1e-10
    assert off["peak_base_moment"] > 1e-2
    for s in (on, off):  # the CM is fixed by design: no dynamic force whatever the path
        assert s["peak_dynamic_base_force"] < 1e-9
        assert s["max_constraint_violation"] < 1e-12
        assert s["static_base_force"] == pytest.approx(sum(TABLE_I.m) * 9.81)


def test_tracking_starts_and_ends_on_the_reference(exact):
    """The simulated arm follows the quintic from its first to its last point within 1e-5 rad."""
    res = simulate(exact.robot, quintic(LinePath(Q_A, Q_GOAL), 1.5))
    np.testing.assert_allclose(res.q[0], Q_A, atol=1e-12)
    np.testing.assert_allclose(res.q[-1], Q_GOAL, atol=1e-5)
    assert res.summary()["max_tracking_error"] < 1e-5
    assert res.t[-1] == pytest.approx(1.5)


def test_an_arm_is_simulated_as_its_robot(table):
    """simulate(arm, ...) is simulate(arm.robot, ...), bit for bit."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.3)
    a, b = simulate(other_fold(table), traj), simulate(table.robot, traj)
    for field in ("t", "q", "qd", "qdd", "tau", "wrench", "closure_violation", "end_effector"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


def test_sixty_second_controlled_run_holds_and_stays_closed(exact):
    """A 60 s computed-torque run (the paper's motion, then holding) keeps closures < 1e-9 m and ends on the goal."""
    # on Q_A's side of the stretched arm (alpha2 > pi): the line keeps every parallelogram clear of flat
    traj = quintic(LinePath(Q_A, on_plane_relative(exact, float(pose_constant(exact, Q_A)), 1.25, 3.6)), 1.5)
    res = simulate(exact.robot, traj, t_end=60.0, dt=2e-3)
    s = res.summary()
    print(f"\n60 s controlled run: worst closure violation {s['max_constraint_violation']:.3e} m, "
          f"tracking error {s['max_tracking_error']:.3e} rad, peak base moment {s['peak_base_moment']:.3e} N m")
    assert s["duration"] == pytest.approx(60.0)
    assert s["max_constraint_violation"] < 1e-9
    assert s["max_tracking_error"] < 1e-4
    assert s["peak_base_moment"] < 1e-9
    np.testing.assert_allclose(res.q[-1], traj.sample(np.array([traj.duration]))[0][0], atol=1e-9)


def test_a_diverging_run_is_refused_by_both_loops(table):
    """Gains far too high for the step make the run diverge: both loops raise SimulationError saying when."""
    traj = quintic(LinePath(Q_A, Q_GOAL), 0.5)
    for backend in ("compiled", "python"):
        with pytest.raises(SimulationError, match=r"diverged at t = [0-9.]+ s"):
            simulate(table.robot, traj, gains=Gains(Kp=1e9, Kd=1e5), backend=backend)


@pytest.fixture(scope="module")
def paper_plan(exact):
    """The exact design's reactionless quintic from A to B on b = 2.4 rad and its peak torques [N m]."""
    m = plan(exact, (0.50, 0.50), (0.55, 0.90), b=2.4)
    return m.trajectory, np.abs(m.tau).max(axis=0)


def test_a_capped_run_says_it_missed_the_goal_and_by_how_much(exact, paper_plan):
    """Motors capped at 30 % of the needed torque miss the goal; the errors are those of Eq. (16)'s FK of the end."""
    traj, need = paper_plan
    res = simulate(exact, traj, tau_max=tuple(0.3 * need))
    s = res.summary()
    q_goal = traj.sample(np.array([traj.duration]))[0][0]
    tip = np.linalg.norm(forward_kinematics(exact, res.q[-1]) - forward_kinematics(exact, q_goal))
    assert s["goal_reached"] is False and s["torque_saturated"] is True
    assert s["goal_tip_error"] == pytest.approx(tip, rel=1e-9) and tip > 10 * GOAL_TIP_TOLERANCE
    assert s["goal_joint_error"] == pytest.approx(np.abs(res.q[-1] - q_goal).max(), rel=1e-12)
    np.testing.assert_allclose(s["goal_point"], forward_kinematics(exact, q_goal), atol=1e-12)
    assert s["goal_tip_tolerance"] == GOAL_TIP_TOLERANCE and s["goal_joint_tolerance"] == GOAL_JOINT_TOLERANCE
    line = res.goal_text
    assert line.startswith("missed the goal by") and f"{tip:.3g} m" in line and "\n" not in line
    assert line in res.warnings


def test_an_uncapped_run_reaches_the_goal(exact, paper_plan):
    """Without a cap the run ends within the goal tolerances and warns of nothing."""
    traj, _ = paper_plan
    res = simulate(exact, traj)
    assert res.goal_reached and res.summary()["goal_reached"] is True
    assert res.goal_text.startswith("reached the goal") and res.warnings == ()
    assert res.summary()["reactionless"] is True


def test_proportional_caps_slow_the_line_without_leaving_the_plane(exact, paper_plan):
    """Caps in the ratio of the needed torques clip all motors alike: the run lags but stays reactionless."""
    traj, need = paper_plan
    v = simulate(exact, traj, tau_max=tuple(0.3 * need)).reaction
    assert v.reactionless and v.saturated and v.tracking_error > 1e-2


def test_one_capped_motor_leaves_the_plane_through_feedback(exact, paper_plan):
    """Capping one motor only pushes the run off its plane: the verdict names feedback, not the plan or design."""
    traj, need = paper_plan
    res = simulate(exact, traj, tau_max=tuple(need * [0.3, 10.0, 10.0]))
    v = res.reaction
    b = pose_constant(exact, res.q)
    assert not v.reactionless and [r.cause for r in v.reasons] == ["feedback"]
    assert v.run_off_plane == pytest.approx(np.abs(b - b[0]).max(), rel=1e-9)
    assert v.off_plane < 1e-12 and v.saturated
    assert v.text in res.warnings


# --------------------------------------------------------------------------- hardening: what enters simulate


class _Reference:
    """A reference whose samples a test breaks: ``change(q, qd, qdd) -> what sample returns``."""

    def __init__(self, change, duration=0.3):
        self.inner = quintic(LinePath(Q_A, Q_GOAL), 0.3)
        self.change, self.duration = change, duration

    def sample(self, t):
        return self.change(*self.inner.sample(t))


def _nan_in(k):
    """Return a change that puts NaN in the k-th sampled array (0: q, 1: qd, 2: qdd), mid-run."""
    def change(*arrays):
        arrays = [a.copy() for a in arrays]
        arrays[k][len(arrays[k]) // 2, 1] = np.nan
        return tuple(arrays)
    return change


#: Bad requests to simulate: (class, what, the arguments changed, the error, words the message must hold).
BAD_SIMULATIONS = [
    ("wrong object", "robot 42", {"robot": 42}, SimulationError, ["robot", "Arm"]),
    ("wrong object", "robot as text", {"robot": "exact"}, SimulationError, ["robot"]),
    ("wrong object", "reference 42", {"reference": 42}, SimulationError, ["reference"]),
    ("wrong object", "reference an array", {"reference": np.zeros((10, 3))}, SimulationError, ["reference"]),
    ("wrong object", "gains as a tuple", {"gains": (400.0, 40.0)}, SimulationError, ["Gains"]),
    ("wrong object", "sample gives two arrays", {"reference": _Reference(lambda q, qd, qdd: (q, qd))},
     SimulationError, ["sample(t)"]),
    ("wrong shape", "reference of (N, 2)", {"reference": _Reference(lambda q, qd, qdd: (q[:, :2], qd, qdd))},
     SimulationError, ["reference's q", "N x 3"]),
    ("wrong shape", "reference of (N, 9)", {"reference": _Reference(lambda q, qd, qdd: (q, np.tile(qd, 3), qdd))},
     SimulationError, ["reference's qd", "N x 3"]),
    ("wrong shape", "reference rows missing", {"reference": _Reference(lambda q, qd, qdd: (q, qd, qdd[1:]))},
     SimulationError, ["reference's qdd", "rows"]),
    ("wrong shape", "two caps", {"tau_max": (1.0, 1.0)}, SimulationError, ["tau_max", "three"]),
    ("wrong shape", "caps as rows", {"tau_max": np.ones((2, 3))}, SimulationError, ["tau_max"]),
    ("wrong shape", "one Baumgarte gain", {"baumgarte": (2500.0,)}, SimulationError, ["baumgarte"]),
    ("complex", "complex dt", {"dt": 1e-3 + 1e-4j}, SimulationError, ["dt"]),
    ("complex", "complex caps", {"tau_max": np.array([1.0 + 1j, 1.0, 1.0])}, SimulationError, ["tau_max", "complex"]),
    ("complex", "complex t_end", {"t_end": 1.0 + 0j}, SimulationError, ["t_end"]),
    ("complex", "complex tolerance", {"tolerance": 1e-6j}, SimulationError, ["tolerance"]),
    ("complex", "complex reference", {"reference": _Reference(lambda q, qd, qdd: (q + 1e-9j, qd, qdd))},
     SimulationError, ["reference's q", "complex"]),
    ("NaN or infinite", "NaN in q", {"reference": _Reference(_nan_in(0))}, SimulationError, ["reference's q", "nan"]),
    ("NaN or infinite", "NaN in qd", {"reference": _Reference(_nan_in(1))}, SimulationError, ["reference's qd", "nan"]),
    ("NaN or infinite", "NaN in qdd", {"reference": _Reference(_nan_in(2))}, SimulationError,
     ["reference's qdd", "nan"]),
    ("NaN or infinite", "NaN duration", {"reference": _Reference(lambda *a: a, duration=np.nan)}, SimulationError,
     ["duration"]),
    ("NaN or infinite", "NaN dt", {"dt": np.nan}, SimulationError, ["dt"]),
    ("NaN or infinite", "infinite t_end", {"t_end": np.inf}, SimulationError, ["t_end"]),
    ("NaN or infinite", "NaN cap", {"tau_max": (1.0, np.nan, 1.0)}, SimulationError, ["tau_max[1]"]),
    ("NaN or infinite", "NaN tolerance", {"tolerance": np.nan}, SimulationError, ["tolerance"]),
    ("NaN or infinite", "NaN Baumgarte gain", {"baumgarte": (np.nan, 100.0)}, SimulationError, ["baumgarte Kp"]),
    ("text or flag", "dt as text", {"dt": "fast"}, SimulationError, ["dt"]),
    ("text or flag", "caps as text", {"tau_max": "high"}, SimulationError, ["tau_max"]),
    ("text or flag", "control as text", {"control": "no"}, SimulationError, ["control"]),
    ("text or flag", "control as a number", {"control": 1}, SimulationError, ["control"]),
    ("text or flag", "float sub-steps", {"substeps": 2.0}, SimulationError, ["substeps"]),
    ("text or flag", "boolean sub-steps", {"substeps": True}, SimulationError, ["substeps"]),
    ("text or flag", "Baumgarte gains as text", {"baumgarte": "25"}, SimulationError, ["baumgarte"]),
    ("out of range", "zero dt", {"dt": 0.0}, SimulationError, ["dt"]),
    ("out of range", "zero cap", {"tau_max": (1.0, 0.0, 1.0)}, SimulationError, ["tau_max[1]"]),
    ("out of range", "negative t_end", {"t_end": -1.0}, SimulationError, ["t_end"]),
    ("out of range", "zero duration", {"reference": _Reference(lambda *a: a, duration=0.0)}, SimulationError,
     ["duration"]),
    ("out of range", "too many steps", {"t_end": 3600.0, "dt": 1e-5}, SimulationError, ["steps"]),
    ("out of range", "no sub-steps", {"substeps": 0}, SimulationError, ["substeps"]),
    ("out of range", "negative Baumgarte gain", {"baumgarte": (-1.0, 100.0)}, SimulationError, ["baumgarte"]),
    ("out of range", "sub-steps in C++", {"substeps": 2, "backend": "compiled"}, SimulationError, ["substeps"]),
    ("unknown choice", "backend", {"backend": "fortran"}, ChoiceError, ["backend", "python"]),
    ("unknown choice", "on_limits", {"on_limits": "ignore"}, ChoiceError, ["on_limits", "warn"]),
    ("out of range", "negative cap", {"tau_max": (1.0, -1.0, 1.0)}, SimulationError, ["tau_max[1]"]),
]


@pytest.mark.parametrize(("kind", "what", "change", "error", "words"), BAD_SIMULATIONS,
                         ids=[f"{k}: {w}" for k, w, *_ in BAD_SIMULATIONS])
def test_bad_simulation_inputs_are_refused_in_one_line(table, kind, what, change, error, words):
    """Every bad argument of simulate raises the project's error, one line naming it and the fix, never NaN."""
    args = {"robot": table.robot, "reference": quintic(LinePath(Q_A, Q_GOAL), 0.3)} | change
    with pytest.raises(error) as err:
        simulate(args.pop("robot"), args.pop("reference"), **args)
    assert_clean_error(err.value, *words)


# --------------------------------------------------------------------------- the reference against the limits


def independent_slack(limits, q):
    """The least distance [rad] of configurations (N, 3) to a limit or a flat parallelogram, written out here."""
    a1 = np.mod(q[:, 1] - q[:, 0], 2 * math.pi)
    a2 = np.mod(q[:, 2] - q[:, 1] + math.pi, 2 * math.pi)

    def from_flat(x):  # distance to the nearest multiple of pi
        r = np.mod(x, math.pi)
        return np.minimum(r, math.pi - r)

    return np.min([a1 - limits.alpha1[0], limits.alpha1[1] - a1, a2 - limits.alpha2[0], limits.alpha2[1] - a2,
                   from_flat(a1) - limits.margin, from_flat(a2 - math.pi) - limits.margin,
                   from_flat(a1 + a2 - math.pi) - limits.margin], axis=0)


def test_a_reference_leaving_the_joint_limits_is_refused_with_where(exact):
    """A line leaving the arm's alpha2 limit is refused; the message names when and where, as computed here."""
    lim = exact.limits
    q0 = angles_from_relative(1.7, 1.2, 2.3)
    q1 = angles_from_relative(1.7, 1.4, 3.0)  # alpha2 = 3.0 rad, past the 2.94 rad limit
    traj = quintic(LinePath(q0, q1), 1.0)
    with pytest.raises(SimulationError) as err:
        simulate(exact, traj, t_end=1e-3)
    assert_clean_error(err.value, "joint limits", "alpha2", "on_limits='warn'")
    t = np.linspace(0.0, 1.0, 200_001)
    slack = independent_slack(lim, traj.sample(t)[0])
    first = t[np.argmax(slack < 0)]
    reported = float(str(err.value).split("between t = ")[1].split(" s")[0])
    assert reported == pytest.approx(first, abs=1e-3)  # the first of 2001 dense instants past the limit
    assert slack[-1] < 0 and "1 s" in str(err.value)  # and it stays out to the end


def test_warn_simulates_the_same_run_and_says_why(exact):
    """With on_limits='warn' the run is the one the wider limits allow, with a LimitsWarning and the same line."""
    traj = quintic(LinePath(angles_from_relative(1.7, 1.2, 2.3), angles_from_relative(1.7, 1.4, 3.0)), 0.2)
    with pytest.warns(LimitsWarning, match="leaves the arm's joint limits") as caught:
        warned = simulate(exact, traj, on_limits="warn")
    allowed = simulate(exact.with_limits(alpha2=(0.2, 3.05)), traj)
    np.testing.assert_array_equal(warned.q, allowed.q)
    np.testing.assert_array_equal(warned.tau, allowed.tau)
    assert warned.limits_warning == str(caught[0].message)
    assert allowed.limits_warning is None and warned.warnings == (warned.limits_warning, *allowed.warnings)


class Blip:
    """At rest at q0, with a 10 ms excursion of alpha2 past its limit around t = 0.525 s (between 50 ms instants)."""

    duration = 1.0

    def __init__(self, q0, height):
        self.q0, self.height = np.asarray(q0), height

    def sample(self, t):
        t = np.atleast_1d(t)
        bump = self.height * np.clip(1.0 - np.abs(t - 0.525) / 0.005, 0.0, None)
        q = self.q0 + bump[:, None] * np.array([0.0, 0.0, 1.0])  # q3 only: alpha2 moves
        return q, np.zeros_like(q), np.zeros_like(q)


def test_the_check_is_dense_between_control_instants(exact):
    """A brief excursion past a limit that falls between control instants is still refused."""
    q0 = angles_from_relative(1.7, 1.2, 2.6)
    blip = Blip(q0, 0.6)  # alpha2 up to 3.2 rad: past the limit, and within 0.1 rad of flat
    t = np.arange(21) * 0.05
    assert np.all(independent_slack(exact.limits, blip.sample(t)[0]) > 0)  # every control instant is inside
    with pytest.raises(SimulationError, match="between t = 0.52"):
        simulate(exact, blip, dt=0.05, t_end=0.05)
    simulate(exact, Blip(q0, 0.1), dt=0.05, t_end=0.05)  # a blip that stays inside passes


def test_a_robot_is_checked_against_the_singularities_only(exact):
    """A robot carries no limits: a line outside the arm's limits passes, one through a flat parallelogram does not."""
    folded = quintic(LinePath(Q_A, Q_GOAL), 0.5)  # alpha2 > pi: outside the arm's limits, clear of flat
    with pytest.raises(SimulationError, match="joint limits"):
        simulate(exact, folded, t_end=1e-3)
    simulate(exact.robot, folded, t_end=1e-3)
    through = quintic(LinePath(Q_A, angles_from_relative(Q_A[0], 1.25, 2.6)), 0.5)  # alpha2 crosses pi
    with pytest.raises(SimulationError) as err:
        simulate(exact.robot, through, t_end=1e-3)
    assert_clean_error(err.value, "singularity margin", "P-U-W-S", "Arm")


def test_a_passive_run_checks_only_its_start(exact):
    """A passive run follows no reference: a start inside the limits passes whatever the reference does later."""
    inside, outside = angles_from_relative(1.7, 1.2, 2.3), angles_from_relative(1.7, 1.2, 3.0)
    leaving = quintic(LinePath(inside, outside), 0.5)
    simulate(exact, leaving, control=False, t_end=1e-3)
    with pytest.raises(SimulationError, match="the reference leaves"):
        simulate(exact, leaving, t_end=1e-3)
    with pytest.raises(SimulationError, match="the start of the passive run leaves"):
        simulate(exact, quintic(LinePath(outside, inside), 0.5), control=False, t_end=1e-3)


def test_simulate_refuses_exactly_the_lines_that_leave_the_limits(exact):
    """On 40 random joint lines simulate refuses those that leave the limits by the check written here, only those."""
    rng = np.random.default_rng(21)
    lim, refused, kept = exact.limits, 0, 0
    while refused + kept < 40:
        q0 = angles_from_relative(rng.uniform(-3, 3), rng.uniform(0.3, 2.8), rng.uniform(0.3, 2.8))
        q1 = q0 + rng.uniform(-0.8, 0.8, 3)
        traj = quintic(LinePath(q0, q1), 0.5)
        slack = independent_slack(lim, traj.sample(np.linspace(0.0, 0.5, 20_001))[0])
        if abs(slack.min()) < 1e-3 or slack[0] < 0:
            continue  # grazing a limit (the sampling would decide) or starting outside
        leaves = bool(np.any(slack < 0))
        try:
            simulate(exact, traj, t_end=1e-3)
            kept += 1
            assert not leaves
        except SimulationError as err:
            refused += 1
            assert leaves and "leaves the arm's joint limits" in str(err)
    assert refused >= 5 and kept >= 5  # both kinds were drawn


# --------------------------------------------------------------------------- the gains reach the control loop


class Step:
    """At rest at q0 at t = 0, then at rest at q0 + e0: the closed loop starts with the error e0."""

    duration = 0.6

    def __init__(self, q0, e0):
        self.q0, self.e0 = np.asarray(q0), np.asarray(e0)

    def sample(self, t):
        t = np.atleast_1d(t)
        q = self.q0 + (t > 0)[:, None] * self.e0
        return q, np.zeros_like(q), np.zeros_like(q)


def sampled_pd(Kp, Kd, e0, n, dt):
    """The error of a double integrator under the PD law held over each period: e'' = -Kp e - Kd e' (ZOH)."""
    e, v, out = np.array(e0, dtype=float), np.zeros(3), []
    for _ in range(n):
        out.append(e.copy())
        a = -Kp * e - Kd * v
        e, v = e + dt * v + 0.5 * dt * dt * a, v + dt * a
    return np.array(out)


def second_order(Kp, Kd, e0, t):
    """The continuous response of e'' + Kd e' + Kp e = 0 from (e0, 0), written out per damping regime."""
    w = math.sqrt(Kp)
    z = Kd / (2 * w)
    if math.isclose(z, 1.0):
        shape = (1 + w * t) * np.exp(-w * t)
    elif z < 1:
        wd = w * math.sqrt(1 - z * z)
        shape = np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
    else:
        r1, r2 = -z * w + w * math.sqrt(z * z - 1), -z * w - w * math.sqrt(z * z - 1)
        shape = (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1)
    return shape[:, None] * np.asarray(e0)


@pytest.mark.parametrize("backend", ["compiled", "python"])
@pytest.mark.parametrize(("gains", "Kp", "Kd"), [(None, 400.0, 40.0), (Gains(100.0, 5.0), 100.0, 5.0),
                                                  (Gains(900.0, 90.0), 900.0, 90.0)],
                         ids=["default gains", "underdamped", "overdamped"])
def test_the_given_gains_reach_the_control_loop(exact, backend, gains, Kp, Kd):
    """An initial error decays as the PD law of the gains given (default: Kp = 400, Kd = 40) says, in both loops."""
    e0 = np.array([0.02, -0.015, 0.01])
    res = simulate(exact, Step(angles_from_relative(1.7, 1.2, 2.3), e0), gains=gains, backend=backend)
    error = (res.q_ref - res.q)[1:]  # from t = dt, the first instant with the new reference
    np.testing.assert_allclose(error, sampled_pd(Kp, Kd, e0, len(error), 1e-3), rtol=0, atol=1e-9 * 0.02)
    t = res.t[1:] - res.t[1]
    np.testing.assert_allclose(error, second_order(Kp, Kd, e0, t), rtol=0, atol=0.01 * 0.02)  # ZOH: ~ omega dt


@pytest.mark.parametrize("dt", [1e-3, 4e-3])
def test_a_reference_shorter_than_the_fewest_control_periods_is_refused(exact, dt):
    """A reference shorter than MIN_CONTROL_STEPS periods is refused on the fixed and the floating base, the bound
    in seconds and the fix in the line; one exactly that long runs, and so does a short t_end of a long reference;
    a t_end below one period is refused."""
    from zrm_pin.model.hardware import FloatingBase
    from zrm_pin.simulation import MIN_CONTROL_STEPS

    q0 = angles_from_relative(1.7, 1.2, 2.3)  # inside the arm's limits
    line = LinePath(q0, q0 + 1e-3)  # a small move, so that the shortest timing stays gentle
    bound = MIN_CONTROL_STEPS * dt
    floating = exact.without_gravity().with_base(FloatingBase(100.0, 10.0))
    for arm in (exact, floating):
        with pytest.raises(SimulationError) as err:
            simulate(arm, quintic(line, 0.99 * bound), dt=dt)
        assert_clean_error(err.value, f"less than {MIN_CONTROL_STEPS} control periods", f"at least {bound:.4g} s")
    run = simulate(exact, quintic(line, bound), dt=dt)
    assert len(run.t) == MIN_CONTROL_STEPS + 1
    assert len(simulate(exact, quintic(line, 1.0), dt=dt, t_end=dt).t) == 2
    with pytest.raises(SimulationError) as err:
        simulate(exact, quintic(line, 1.0), dt=dt, t_end=0.5 * dt)
    assert_clean_error(err.value, "shorter than one control period", "t_end")


def test_base_wrench_is_the_wrench_of_simulate_bit_for_bit(exact, table):
    """base_wrench gives simulate's instants and base wrench, bit for bit: a perturbed plant with friction
    under a nominal controller compensating it, a robot, and an arm on a floating base."""
    reference = build_case("reactionless", exact).trajectory
    rough = Friction(coulomb=0.005, viscous=0.01)
    plant, nominal = table.with_friction(rough), exact.with_friction(Friction(coulomb=0.004, viscous=0.012))
    cases = [(plant, {"controller": nominal, "compensation": nominal.friction}), (exact.robot, {}),
             (exact.without_gravity().with_base(FloatingBase(50.0, 8.0, (0.2, -0.1))), {})]
    for robot, options in cases:
        t, wrench = base_wrench(robot, reference, **options)
        run = simulate(robot, reference, **options)
        np.testing.assert_array_equal(t, run.t)
        np.testing.assert_array_equal(wrench, run.wrench)
        assert np.abs(wrench[:, 5]).max() > 0


def test_base_wrench_refuses_what_simulate_refuses_in_one_line(exact):
    """base_wrench runs simulate's checks: a reference that leaves the joint limits is refused with its line."""
    reference = quintic(LinePath(Q_A, Q_A + np.array([0.0, 3.0, 0.0])), 1.0)
    with pytest.raises(SimulationError) as slow:
        simulate(exact, reference)
    with pytest.raises(SimulationError) as fast:
        base_wrench(exact, reference)
    assert str(fast.value) == str(slow.value) and "\n" not in str(fast.value)

