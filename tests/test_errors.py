"""Tests of zrm_pin.errors: every bad call of the Python API raises a ZrmError with one line naming the fix.

The calls cover every module a user calls into (planning, timing, simulation, parameters, design, the URDF
reader and the robot) with the hostile inputs of :mod:`tests.hostile`.
"""

from __future__ import annotations

import dataclasses
import math
import re
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm
from zrm_pin.errors import PlanningError, ZrmError
from zrm_pin.limits import DEFAULT_LIMITS, Limits
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameter_file import load_params
from zrm_pin.model.parameters import Params
from zrm_pin.model.robot import check_balance, load_robot
from zrm_pin.model.urdf import read_mechanism
from zrm_pin.motion import plan
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.paths import LinePath
from zrm_pin.planning.pieces import plane_pieces
from zrm_pin.planning.reach import reach
from zrm_pin.planning.workspace import workspace
from zrm_pin.simulation import simulate
from zrm_pin.timing import quintic, time_optimal

EXACT = Arm.exact()
A, B = (0.50, 0.50), (0.55, 0.90)


def _api_cases(d: Path) -> dict[str, tuple]:
    """Return id -> (thunk, a word of its message); each thunk must raise a ZrmError."""
    robot = EXACT.robot
    line = LinePath([1.75, 2.95, 3.90], [1.6, 3.3, 3.95])
    return {
        "ik-nan-point": (lambda: ik_on_plane(EXACT, (math.nan, 0.5), 2.4), "not finite"),
        "ik-inf-b": (lambda: ik_on_plane(EXACT, A, math.inf), "not finite"),
        "ik-plane-off": (lambda: ik_on_plane(EXACT, A, 1.0), "would work"),
        "ik-unreachable": (lambda: ik_on_plane(EXACT, (2.0, 0.0), 2.4), "unreachable"),
        "ik-bad-shape": (lambda: ik_on_plane(EXACT, (0.1, 0.2, 0.3), 2.4), "shape"),
        "reach-nan": (lambda: reach(EXACT, A, (0.5, math.nan)), "not finite"),
        "workspace-nan": (lambda: workspace(EXACT, math.nan), "not finite"),
        "workspace-resolution": (lambda: workspace(EXACT, 2.4, resolution=0.0), "resolution"),
        "limits-empty": (lambda: Limits(alpha1=(3.1, 3.14)), "no admissible"),
        "limits-margin": (lambda: Limits(margin=2.0), "margin"),
        "limits-not-pair": (lambda: Limits(alpha1=(1.0,)), "pair"),
        "plan-duration-nan": (lambda: plan(EXACT, A, B, duration=math.nan), "duration"),
        "plan-duration-huge": (lambda: plan(EXACT, A, B, duration=1e9), "duration"),
        "plan-timing": (lambda: plan(EXACT, A, B, timing="fast"), "timing"),
        "quintic-duration": (lambda: quintic(line, -1.0), "duration"),
        "toppra-negative-limit": (lambda: time_optimal(line, [-1, 1, 1], robot.inverse_dynamics), "tau_max"),
        "toppra-nan-limit": (lambda: time_optimal(line, [math.nan, 1, 1], robot.inverse_dynamics), "tau_max"),
        "toppra-infeasible": (lambda: time_optimal(line, [1e-5, 1, 1], load_robot(TABLE_I).inverse_dynamics),
                              "motor 1"),
        "toppra-friction": (lambda: time_optimal(line, [1, 1, 1], robot.inverse_dynamics, friction=0.1),
                            "not a MotorFriction"),
        "simulate-backend": (lambda: simulate(robot, quintic(line, 1.0), backend="gpu"), "backend"),
        "simulate-dt-nan": (lambda: simulate(robot, quintic(line, 1.0), dt=math.nan), "dt"),
        "simulate-cap": (lambda: simulate(robot, quintic(line, 1.0), tau_max=(1.0, 0.0, 1.0)), "tau_max"),
        "params-negative-mass": (lambda: dataclasses.replace(TABLE_I, m=(1, 1, -1, 1, 1, 1, 1, 1, 1)), "m3"),
        "params-shared-length": (lambda: dataclasses.replace(TABLE_I, l=(0.5, 0.18, 0.2, 0.5, 0.46, 0.6, 0.2,
                                                                          0.46, 0.3)), "l6"),
        "params-nan": (lambda: Params(TABLE_I.l, TABLE_I.m, TABLE_I.I, (math.nan,) * 9), "not finite"),
        "params-not-a-list": (lambda: Params(1.0, TABLE_I.m, TABLE_I.I, TABLE_I.lc), "list of nine"),
        "balance-weights": (lambda: solve_balance(TABLE_I, weights=[-1] * 9), "weights"),
        "check-balance-zero": (lambda: check_balance(robot, 0), "n = 0"),
        "load-params-fifo": (lambda: load_params(d / "fifo.toml"), "not a regular file"),
        "load-params-dir": (lambda: load_params(d / "folder.toml"), "directory"),
        "load-params-unknown": (lambda: load_params(d / "unknown.toml"), "unknown key"),
        "urdf-not-a-tree": (lambda: load_robot(d / "two_parents.urdf"), "tree"),
        "urdf-cycle": (lambda: load_robot(d / "cycle.urdf"), "cycle"),
        "urdf-external-entity": (lambda: load_robot(d / "xxe.urdf"), "entities"),
        "urdf-entity-bomb": (lambda: load_robot(d / "bomb.urdf"), "entities"),
        "urdf-entity-bomb-utf16": (lambda: load_robot(d / "bomb16.urdf"), ""),
        "urdf-external-entity-utf16": (lambda: load_robot(d / "xxe16.urdf"), ""),
        "urdf-empty": (lambda: load_robot(d / "empty.urdf"), "empty"),
        "urdf-not-xml": (lambda: load_robot(d / "not_xml.urdf"), "not well-formed"),
        "urdf-wrong-root": (lambda: load_robot(d / "wrong_root.urdf"), "<robot>"),
        "urdf-no-closures": (lambda: load_robot(d / "no_closures.urdf"), "closure"),
        "urdf-nan-mass": (lambda: load_robot(d / "nan_mass.urdf"), "mass"),
        "urdf-negative-mass": (lambda: load_robot(d / "neg_mass.urdf"), "mass"),
        "urdf-bad-origin": (lambda: load_robot(d / "bad_origin.urdf"), "origin"),
        "urdf-prismatic": (lambda: load_robot(d / "prismatic.urdf"), "revolute"),
        "urdf-base-in-link-set": (lambda: load_robot(d / "base_in_set.urdf"), "base link"),
        "urdf-open-loop": (lambda: load_robot(d / "open_loop.urdf"), "open by"),
        "urdf-too-large": (lambda: read_mechanism(d / "too_large.urdf"), "larger than"),
        "urdf-fifo": (lambda: load_robot(d / "fifo.urdf"), "not a regular file"),
        "urdf-directory": (lambda: load_robot(d / "folder.toml"), "directory"),
        "urdf-missing": (lambda: load_robot(d / "nowhere.urdf"), "does not exist"),
    }


#: The ids of :func:`_api_cases`, listed here so that collecting the tests builds nothing.
API_IDS = [
    "ik-nan-point", "ik-inf-b", "ik-plane-off", "ik-unreachable", "ik-bad-shape", "reach-nan", "workspace-nan",
    "workspace-resolution", "limits-empty", "limits-margin", "limits-not-pair", "plan-duration-nan",
    "plan-duration-huge", "plan-timing", "quintic-duration", "toppra-negative-limit", "toppra-nan-limit",
    "toppra-infeasible", "toppra-friction", "simulate-backend", "simulate-dt-nan", "simulate-cap",
    "params-negative-mass", "params-shared-length",
    "params-nan", "params-not-a-list", "balance-weights", "check-balance-zero", "load-params-fifo",
    "load-params-dir", "load-params-unknown", "urdf-not-a-tree", "urdf-cycle", "urdf-external-entity",
    "urdf-entity-bomb", "urdf-entity-bomb-utf16", "urdf-external-entity-utf16", "urdf-empty", "urdf-not-xml",
    "urdf-wrong-root", "urdf-no-closures", "urdf-nan-mass", "urdf-negative-mass", "urdf-bad-origin",
    "urdf-prismatic", "urdf-base-in-link-set", "urdf-open-loop", "urdf-too-large", "urdf-fifo", "urdf-directory",
    "urdf-missing",
]


@pytest.mark.parametrize("case", API_IDS)
def test_bad_api_input_raises_one_line_zrm_error(case, dirs, capfd):
    """Each bad API call raises a ZrmError whose message is one line naming the problem, with nothing printed."""
    data, _, _ = dirs
    cases = _api_cases(data)
    assert set(cases) == set(API_IDS)
    thunk, needle = cases[case]
    with pytest.raises(ZrmError) as info:
        thunk()
    message = str(info.value)
    assert "\n" not in message and needle in message, message
    out, err = capfd.readouterr()  # nothing from C++ parsers either (urdfdom prints its complaints)
    assert out == "" and err == "", err


# --------------------------------------------------------------------------- one root, and errors that carry data

def test_every_exception_class_of_the_package_is_a_zrm_error_of_errors_py():
    """Each error class defined anywhere in zrm_pin (an Exception; warnings and the CLI's signal, a
    KeyboardInterrupt, are none) derives from ZrmError and is defined in zrm_pin.errors, whose sorted __all__ lists
    every one; the classes that lived elsewhere are the same objects where they are imported from."""
    import importlib
    import inspect
    import pkgutil

    import zrm_pin
    from zrm_pin import cluster, errors, sweep
    from zrm_pin.sweep import design_space, space

    found = {}
    for info in pkgutil.walk_packages(zrm_pin.__path__, "zrm_pin."):
        if info.name.endswith("__main__"):
            continue
        for obj in vars(importlib.import_module(info.name)).values():
            if (inspect.isclass(obj) and issubclass(obj, Exception) and not issubclass(obj, Warning)
                    and obj.__module__.startswith("zrm_pin")):
                found[obj.__qualname__] = obj
    public = {name for name in found if not name.startswith("_")}
    assert {"ClusterError", "SweepError", "PlanningError", "TimingError", "SimulationError"} <= public
    assert all(issubclass(cls, ZrmError) and cls.__module__ == "zrm_pin.errors" for cls in found.values()), found
    assert errors.__all__ == sorted(errors.__all__) and set(errors.__all__) == public
    assert cluster.ClusterError is errors.ClusterError
    assert sweep.SweepError is space.SweepError is design_space.SweepError is errors.SweepError


#: Real failures of each kind of error: id -> thunk (the data folder given).
_PICKLED = {
    "PlanningError": lambda d: ik_on_plane(EXACT, (2.0, 0.0), 2.4),
    "TimingError": lambda d: time_optimal(LinePath([1.75, 2.95, 3.90], [1.6, 3.3, 3.95]), [1e-5, 1, 1],
                                          load_robot(TABLE_I).inverse_dynamics),
    "SimulationError": lambda d: simulate(EXACT, quintic(LinePath([1.75, 2.95, 3.90], [1.6, 3.3, 3.95]), 1.0),
                                          dt=1.0),
    "ParamsError": lambda d: dataclasses.replace(TABLE_I, m=(1, 1, -1, 1, 1, 1, 1, 1, 1)),
    "InputFileError": lambda d: load_params(d / "folder.toml"),
    "UrdfError": lambda d: load_robot(d / "cycle.urdf"),
    "ChoiceError": lambda d: plan(EXACT, A, B, timing="fast"),
}


@pytest.mark.parametrize("kind", list(_PICKLED))
def test_errors_cross_processes_whole(kind, dirs):
    """A real error of each kind, pickled and unpickled (as worker processes send them back), is of its class
    with its message and every attribute it carries."""
    import pickle

    with pytest.raises(ZrmError) as info:
        _PICKLED[kind](dirs[0])
    error = info.value
    assert type(error).__name__ == kind
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is type(error) and str(again) == str(error) and vars(again) == vars(error)
    assert any(v is not None for v in vars(error).values())


def test_simulation_refusals_carry_the_bound_and_what_keeps_it():
    """A step out of range carries dt and its bounds; friction too stiff carries the dt (or the smoothing) and
    the one that would do, and a run with it goes through."""
    from zrm_pin.errors import SimulationError
    from zrm_pin.model.hardware import Friction
    from zrm_pin.simulation.simulator import MAX_DT, MIN_DT

    traj = plan(EXACT, A, B, b=2.4).trajectory
    with pytest.raises(SimulationError) as info:
        simulate(EXACT, traj, dt=0.5)
    e = info.value
    assert (e.limit, e.value, e.lower, e.upper) == ("dt", 0.5, MIN_DT, MAX_DT) and not e.lower <= e.value <= e.upper
    with pytest.raises(SimulationError, match="too stiff") as info:
        simulate(EXACT, traj, t_end=0.01, friction=Friction(viscous=100.0))
    e = info.value
    assert e.limit == "dt" and e.value == 1e-3 and e.upper < e.value and f"lower dt to {e.upper:g} s" in str(e)
    assert simulate(EXACT, traj, t_end=0.01, dt=e.upper, friction=Friction(viscous=100.0)).t[-1] > 0
    with pytest.raises(SimulationError, match="too stiff") as info:
        simulate(EXACT, traj, t_end=0.01, friction=Friction(coulomb=5.0), friction_smoothing=1e-3)
    e = info.value
    assert e.limit == "friction_smoothing" and e.value == 1e-3 and e.lower > e.value
    run = simulate(EXACT, traj, t_end=0.01, friction=Friction(coulomb=5.0), friction_smoothing=e.lower)
    assert run.friction_smoothing == e.lower


def test_a_diverging_run_carries_when():
    """A run that diverges carries the instant t of its first non-finite acceleration: a control instant within
    the reference, the one the message gives, and the same from the compiled loop and the Python loop."""
    from zrm_pin.errors import SimulationError
    from zrm_pin.simulation import Gains

    table = Arm.table_i()
    traj = quintic(LinePath([1.75, 2.95, 3.90], [1.55, 3.30, 4.20]), 0.5)
    gains, dt = Gains(Kp=1e9, Kd=1e5), 1e-3
    instants = []
    for backend in ("compiled", "python"):
        with pytest.raises(SimulationError, match="diverged") as info:
            simulate(table.robot, traj, gains=gains, dt=dt, backend=backend)
        t = info.value.t
        assert 0 < t <= traj.duration and f"diverged at t = {t:.4g} s" in str(info.value)
        assert t / dt == pytest.approx(round(t / dt), abs=1e-9)
        instants.append(t)
    assert instants[0] == instants[1]


def test_an_initial_offset_that_cannot_start_carries_the_point_and_the_limit():
    """An initial offset outside the workspace carries the start tip it asks for; one whose start leaves the joint
    limits carries that tip, the start configuration (which reaches it) and the limit it breaks."""
    from zrm_pin.cases import build_case
    from zrm_pin.errors import SimulationError
    from zrm_pin.planning.kinematics import forward_kinematics

    space = Arm.exact().without_gravity()
    ref = build_case("reactionless", space).trajectory
    tip = forward_kinematics(space, ref.sample(np.array([0.0]))[0][0])
    for offset in ((5.0, 0.0), (-0.2, 0.0)):
        with pytest.raises(SimulationError, match="initial offset") as info:
            simulate(space, ref, t_end=0.01, initial_offset=offset)
        e = info.value
        np.testing.assert_allclose(e.point, tip + offset, atol=1e-15)
    assert e.joint == "O-P-U-T" and not e.lower <= e.value <= e.upper
    q = np.array(e.q)
    np.testing.assert_allclose(forward_kinematics(space, q), e.point, atol=1e-12)
    assert space.limits.breach(q) == (e.joint, e.value, e.lower, e.upper)


def test_a_held_timing_that_overruns_carries_the_excess():
    """The held timing that still overruns carries the excess of the simulated peak torque over the limits: that of
    simulating its timing again, TOPPRA's on the control clock."""
    from zrm_pin.cases import POINT_B, build_case, cartesian_min_norm_path
    from zrm_pin.simulation import held_time_optimal
    from zrm_pin.simulation.held_timing import on_control_clock, peak_torque_ratio
    from zrm_pin.timing import peak_torques

    arm = Arm.table_i()
    path = cartesian_min_norm_path(arm, build_case("reactionless", arm).q_start, POINT_B)
    limit = peak_torques(quintic(path, 1.5), arm.robot.inverse_dynamics)
    dt = 0.02
    with pytest.raises(ZrmError, match="exceeds the torque limits") as info:
        held_time_optimal(arm, path, limit, dt=dt, max_iterations=1)
    held = on_control_clock(time_optimal(path, limit, arm.robot.inverse_dynamics), dt)
    excess = peak_torque_ratio(simulate(arm, held, dt=dt), limit) - 1
    assert info.value.excess == excess > 0.01
    assert f"by {100 * excess:.2f} %" in str(info.value)


# --------------------------------------------------------------------------- wrong shapes, types and NaN

NAN, INF = math.nan, math.inf

#: Hostile values by kind of argument and class of fault; each is refused by every argument of that kind.
BAD = {
    "configuration": {  # one configuration [q1, q2, q3] [rad]
        "length-2": [1.7, 3.0], "length-9": [0.1] * 9, "scalar": 1.7, "complex": [1.7 + 1j, 3.0, 4.0],
        "complex-array": np.array([1.7, 3.0, 4.0], dtype=complex), "text": "1.7 3.0 4.0",
        "text-numbers": ["1.7", "3.0", "4.0"], "booleans": [True, False, True], "none": None,
        "none-inside": [1.7, None, 4.0], "nan": [1.7, NAN, 4.0], "inf": [INF, 3.0, 4.0], "huge": [1e300, 3.0, 4.0],
        "ragged": [[1.7, 3.0], 4.0], "dict": {"q1": 1.7}, "two-rows": [[1.7, 3.0, 4.0]] * 2,
    },
    "configurations": {  # configurations of shape (..., 3) [rad]
        "length-2": [1.7, 3.0], "length-9": [0.1] * 9, "scalar": 1.7, "complex": np.full((4, 3), 1 + 1j),
        "text": "q", "booleans": np.ones((2, 3), dtype=bool), "none": None, "nan-in-batch": np.where(
            np.arange(15).reshape(5, 3) == 10, NAN, 1.0), "inf": [[INF, 3.0, 4.0]], "rows-of-2": np.ones((4, 2)),
        "ragged": [[1.7, 3.0, 4.0], [1.7]], "huge": [[1e300, 0.0, 0.0]],
    },
    "point": {  # one end-effector point (x, y) [m]
        "length-3": (0.1, 0.2, 0.3), "scalar": 0.5, "complex": (0.5 + 1j, 0.5), "text": "0.5, 0.5",
        "text-numbers": ("0.5", "0.5"), "nan": (NAN, 0.5), "inf": (0.5, -INF), "huge": (1e300, 0.0), "none": None,
        "dict": {"x": 0.5, "y": 0.5}, "booleans": (True, False),
    },
    "points": {  # end-effector points (..., 2) [m]
        "length-3": [0.1, 0.2, 0.3], "text": "A", "complex": [[0.5 + 1j, 0.5]], "nan": [[0.5, 0.5], [NAN, 0.5]],
        "none": None, "ragged": [[0.5, 0.5], [0.5]],
    },
    "number": {  # one real number
        "text": "2.4", "nan": NAN, "inf": INF, "complex": 2.4 + 0j, "array": [2.4], "none": None, "boolean": True,
        "huge-int": 10**400,
    },
    "angles": {  # an array of angles [rad], any shape
        "text": "1.0", "complex": [1.0 + 1j], "nan": [1.0, NAN], "none": None, "ragged": [[1.0, 2.0], [1.0]],
        "booleans": [True], "inf": INF,
    },
    "count": {  # a whole number of samples, steps or knots
        "huge": 10**12, "float": 2001.0, "negative": -1, "text": "2001", "boolean": True, "none": None,
    },
    "label": {"number": 3, "none": None, "list": ["exact"], "bytes": b"exact"},
    "flag": {"text": "9.81", "number": 1.62, "int": 1, "none": None, "word": "yes"},
    "limits": {"dict": {"alpha1": (0.2, 2.9)}, "tuple": (0.2, 2.9), "text": "default", "number": 0.1},
    "arm": {"params": TABLE_I, "none": None, "text": "exact", "number": 1.0},
    "params": {"none": None, "text": "table-i", "dict": {"g": 9.81}, "list": [0.5] * 9},
    "pair": {  # a pair (lo, hi) of angles [rad]
        "text": "0.2 2.9", "text-numbers": ("0.2", "2.9"), "complex": (0.2, 2.9j), "nan": (0.2, NAN),
        "length-3": (0.2, 1.0, 2.9), "scalar": 0.2, "none": None, "dict": {"lo": 0.2}, "booleans": (False, True),
        "reversed": (2.0, 1.0), "outside": (-0.5, 1.0),
    },
    "per-motor": {  # three positive limits, one per motor
        "length-2": [1.0, 1.0], "complex": [1.0, 1j, 1.0], "text": "1 1 1", "nan": [1.0, NAN, 1.0],
        "negative": [-1.0, 1.0, 1.0], "none-inside": [1.0, None, 1.0],
    },
    "choice": {"unknown": "fast", "number": 3, "none": None, "list": ["quintic"]},
    "intervals": {"text": "1 2", "nan": [(NAN, 1.0)], "reversed": [(2.0, 1.0)], "triple": [(1.0, 2.0, 3.0)],
                  "complex": [(1j, 2.0)], "none": None, "number": 3.0},
    "index": {"huge": 99, "negative": -1, "float": 0.0, "text": "0", "none": None, "boolean": True},
}

#: Extra values for some arguments (bounds a size or a range must keep).
EXTRA = {
    "resolution": {"tiny": 1e-9, "zero": 0.0, "negative": -0.005, "huge": 10.0},
    "mesh": {"tiny": 1e-6, "huge": 2.0},
    "positive": {"zero": 0.0, "negative": -1.0},
    "duration": {"zero": 0.0, "hours": 1e9},
    "n-raster": {"too-few": 3, "too-many": 10**8},
    "s": {"outside": 1.5, "below": -0.5},
    "order": {"four": 4, "negative": -1},
}


@cache
def _world():
    """The objects the hardening calls need (built on first use, not at collection)."""
    from zrm_pin.planning.selfmotion import self_motion

    arm = Arm.exact()
    line = LinePath([1.75, 2.95, 3.90], [1.6, 3.3, 3.95])
    return {"arm": arm, "piece": self_motion(arm, A)[0], "ws": workspace(arm, 2.4, n=10_000), "line": line,
            "pieces": plane_pieces(arm), "traj": quintic(line, 1.0)}


def _slots():
    """Return (slot id, kinds, call taking the bad value, word the message must hold) for every public argument."""
    from zrm_pin import cases, limits
    from zrm_pin.arm import a_robot, an_arm, motor_friction, tree_coefficients
    from zrm_pin.model.hardware import Friction
    from zrm_pin.motion import sample
    from zrm_pin.planning import intervals, kinematics, paths, pieces, selfmotion
    from zrm_pin.planning.ik import newton_on_plane
    from zrm_pin.planning.reach import choose_plane, endpoints

    w = _world
    q0, qs = [1.75, 2.95, 3.90], [[1.75, 2.95, 3.90], [1.6, 3.3, 3.95]]
    return [
        ("Arm.params", ("params",), lambda v: Arm(v), "params"),
        ("an_arm.value", ("arm",), lambda v: an_arm(v, "plan"), "Arm"),
        ("a_robot.value", ("arm",), lambda v: a_robot(v, PlanningError), "Robot"),
        ("a_limits.value", ("limits",), lambda v: limits.a_limits(v), "limits"),
        ("motor_friction.arm", ("arm",), lambda v: motor_friction(v), "Arm"),
        ("tree_coefficients.robot", ("arm",), lambda v: tree_coefficients(v, Friction(0.01, 0.001)), "Robot"),
        ("Arm.limits", ("limits",), lambda v: Arm(TABLE_I, v), "limits"),
        ("Arm.name", ("label",), lambda v: Arm(TABLE_I, name=v), "name"),
        ("Arm.exact.gravity", ("flag",), lambda v: Arm.exact(v), "gravity"),
        ("Arm.table_i.gravity", ("flag",), lambda v: Arm.table_i(gravity=v), "gravity"),
        ("Arm.design.name", ("choice",), lambda v: Arm.design(v), "design"),
        ("Arm.design.gravity", ("flag",), lambda v: Arm.design("exact", v), "gravity"),
        ("Arm.with_limits.limits", ("limits",), lambda v: w()["arm"].with_limits(v), "limits"),
        ("Arm.with_limits.alpha1", ("pair",), lambda v: w()["arm"].with_limits(alpha1=_given(v)), "alpha1"),
        ("Arm.with_limits.margin", ("number",), lambda v: w()["arm"].with_limits(margin=_given(v)), "margin"),
        ("Arm.alpha1_terms.a1", ("angles",), lambda v: w()["arm"].alpha1_terms(v), "a1"),
        ("Arm.alpha1_terms.with_limits", ("flag",), lambda v: w()["arm"].alpha1_terms([1.0], v), "with_limits"),
        ("Arm.alpha1_grid.n", ("count",), lambda v: w()["arm"].alpha1_grid(v), "n"),
        ("relative_angles.q", ("configurations",), lambda v: limits.relative_angles(v), "q"),
        ("relative_angles.wrap", ("flag",), lambda v: limits.relative_angles(q0, v), "wrap"),
        ("angles_from_relative.q1", ("angles",), lambda v: limits.angles_from_relative(v, 1.0, 2.0), "q1"),
        ("angles_from_relative.alpha2", ("angles",), lambda v: limits.angles_from_relative(0.0, 1.0, v), "alpha2"),
        ("distance_to_multiple.t", ("angles",), lambda v: limits.distance_to_multiple(v, math.pi), "t"),
        ("distance_to_multiple.period", ("number", "positive"), lambda v: limits.distance_to_multiple(1.0, v),
         "period"),
        ("Limits.alpha1", ("pair",), lambda v: Limits(alpha1=v), "Limits.alpha1"),
        ("Limits.alpha2", ("pair",), lambda v: Limits(alpha2=v), "Limits.alpha2"),
        ("Limits.margin", ("number",), lambda v: Limits(margin=v), "Limits.margin"),
        ("Limits.slack_relative.alpha1", ("angles",), lambda v: DEFAULT_LIMITS.slack_relative(v, 1.0), "alpha1"),
        ("Limits.admits_relative.alpha2", ("angles",), lambda v: DEFAULT_LIMITS.admits_relative(1.0, v), "alpha2"),
        ("Limits.admits.q", ("configurations",), lambda v: DEFAULT_LIMITS.admits(v), "q"),
        ("Limits.violation.q", ("configuration",), lambda v: DEFAULT_LIMITS.violation(v), "q"),
        ("Limits.breach.q", ("configuration",), lambda v: DEFAULT_LIMITS.breach(v), "q"),
        *[(f"{f.__name__}.q", ("configurations",), lambda v, f=f: f(w()["arm"], v), "q")
          for f in (kinematics.pose_constant, kinematics.forward_kinematics, kinematics.jacobian,
                    kinematics.augmented_jacobian)],
        *[(f"{f.__name__}.arm", ("arm",), lambda v, f=f: f(v, q0), "Arm")
          for f in (kinematics.pose_constant, kinematics.forward_kinematics, kinematics.jacobian,
                    kinematics.augmented_jacobian)],
        ("jacobian_drift.q", ("configurations",), lambda v: kinematics.jacobian_drift(w()["arm"], v, q0), "q"),
        ("jacobian_drift.qd", ("configurations",), lambda v: kinematics.jacobian_drift(w()["arm"], q0, v), "qd"),
        ("jacobian_drift.arm", ("arm",), lambda v: kinematics.jacobian_drift(v, q0, q0), "Arm"),
        ("self_motion.arm", ("arm",), lambda v: selfmotion.self_motion(v, A), "Arm"),
        ("self_motion.point", ("point",), lambda v: selfmotion.self_motion(w()["arm"], v), "point"),
        ("self_motion.n", ("count",), lambda v: selfmotion.self_motion(w()["arm"], A, v), "n"),
        ("pose_constant_range.point", ("point",), lambda v: selfmotion.pose_constant_range(w()["arm"], v), "point"),
        ("SelfMotionPiece.at.alpha1", ("angles",), lambda v: w()["piece"].at(v), "alpha1"),
        ("SelfMotionPiece.at_scalar.alpha1", ("number",), lambda v: w()["piece"].at_scalar(v), "alpha1"),
        ("SelfMotionPiece.alpha1_at.k", ("count",), lambda v: w()["piece"].alpha1_at(v, 2.4), "k"),
        ("SelfMotionPiece.alpha1_at.b", ("number",), lambda v: w()["piece"].alpha1_at(0, v), "b"),
        ("ik_on_plane.arm", ("arm",), lambda v: ik_on_plane(v, A, 2.4), "Arm"),
        ("ik_on_plane.point", ("point",), lambda v: ik_on_plane(w()["arm"], v, 2.4), "point"),
        ("ik_on_plane.b", ("number",), lambda v: ik_on_plane(w()["arm"], A, v), "b"),
        ("ik_on_plane.n", ("count",), lambda v: ik_on_plane(w()["arm"], A, 2.4, v), "n"),
        ("newton_on_plane.q0", ("configuration",), lambda v: newton_on_plane(w()["arm"], v, A, 2.4), "q0"),
        ("newton_on_plane.point", ("point",), lambda v: newton_on_plane(w()["arm"], q0, v, 2.4), "point"),
        ("newton_on_plane.b", ("number",), lambda v: newton_on_plane(w()["arm"], q0, A, v), "b"),
        ("newton_on_plane.max_iter", ("count",), lambda v: newton_on_plane(w()["arm"], q0, A, 2.4, v), "max_iter"),
        ("merge_intervals.intervals", ("intervals",), lambda v: intervals.merge_intervals(v), "intervals"),
        ("merge_intervals.tol", ("number",), lambda v: intervals.merge_intervals([(1.0, 2.0)], v), "tol"),
        ("format_intervals.digits", ("count",), lambda v: intervals.format_intervals([(1.0, 2.0)], v), "digits"),
        ("intersect_intervals.a", ("intervals",), lambda v: intervals.intersect_intervals(v, [(1.0, 2.0)]), "a"),
        ("plane_q1.b", ("angles",), lambda v: pieces.plane_q1(w()["arm"], v, 1.0, 2.0), "b"),
        ("plane_q1.alpha1", ("angles",), lambda v: pieces.plane_q1(w()["arm"], 2.4, v, 2.0), "alpha1"),
        ("turn_period.arm", ("arm",), lambda v: pieces.turn_period(v), "Arm"),
        ("plane_pieces.arm", ("arm",), lambda v: pieces.plane_pieces(v), "Arm"),
        ("PlanePieces.from_limits", ("limits",), lambda v: pieces.PlanePieces.from_limits(v), "limits"),
        ("PlanePieces.piece_of.alpha1", ("angles",), lambda v: w()["pieces"].piece_of(v, 2.0), "alpha1"),
        ("PlanePieces.of_configurations.q", ("configurations",), lambda v: w()["pieces"].of_configurations(v), "q"),
        ("PlanePieces.separation.i", ("index",), lambda v: w()["pieces"].separation(v, 0), "piece i"),
        ("reach.arm", ("arm",), lambda v: reach(v, A, B), "Arm"),
        ("reach.start", ("point",), lambda v: reach(w()["arm"], v, B), "start"),
        ("reach.goal", ("point",), lambda v: reach(w()["arm"], A, v), "goal"),
        ("reach.n", ("count",), lambda v: reach(w()["arm"], A, B, v), "n"),
        ("choose_plane.goal", ("point",), lambda v: choose_plane(w()["arm"], A, v), "goal"),
        ("endpoints.start", ("point",), lambda v: endpoints(w()["arm"], v, B, 2.4), "start"),
        ("endpoints.b", ("number",), lambda v: endpoints(w()["arm"], A, B, v), "b"),
        ("workspace.arm", ("arm",), lambda v: workspace(v, 2.4), "Arm"),
        ("workspace.b", ("number",), lambda v: workspace(w()["arm"], v), "b"),
        ("workspace.n", ("count", "n-raster"), lambda v: workspace(w()["arm"], 2.4, n=v), "n"),
        ("workspace.resolution", ("number", "resolution"), lambda v: workspace(w()["arm"], 2.4, resolution=v),
         "resolution"),
        ("workspace.mesh", ("number", "mesh"), lambda v: workspace(w()["arm"], 2.4, mesh=v), "mesh"),
        *[(f"Workspace.{m}.points", ("points",), lambda v, m=m: getattr(w()["ws"], m)(v), "points")
          for m in ("contains", "piece_of", "pieces_of")],
        ("LinePath.q_start", ("configuration",), lambda v: LinePath(v, q0), "q_start"),
        ("LinePath.q_goal", ("configuration",), lambda v: LinePath(q0, v), "q_goal"),
        ("JointPath.q.s", ("angles", "s"), lambda v: w()["line"].q(v), "path parameter s"),
        ("JointPath.deriv.order", ("count", "order"), lambda v: w()["line"].deriv(0.5, v), "derivative order"),
        ("JointPath.check_limits.limits", ("limits",), lambda v: w()["line"].check_limits(v), "limits"),
        ("JointPath.check_limits.n", ("count",), lambda v: w()["line"].check_limits(DEFAULT_LIMITS, v), "n"),
        ("via_spline.qs", ("configurations",), lambda v: paths.via_spline(w()["arm"], v), "via points"),
        ("via_spline.bc_type", ("choice",), lambda v: paths.via_spline(w()["arm"], qs, v), "bc_type"),
        ("via_spline.tol", ("number",), lambda v: paths.via_spline(w()["arm"], qs, tol=v), "tol"),
        ("cartesian_line.start_q", ("configuration",), lambda v: paths.cartesian_line(w()["arm"], v, B), "start_q"),
        ("cartesian_line.goal_point", ("point",), lambda v: paths.cartesian_line(w()["arm"], q0, v), "goal_point"),
        ("cartesian_line.n", ("count",), lambda v: paths.cartesian_line(w()["arm"], q0, B, v), "n"),
        ("plan.arm", ("arm",), lambda v: plan(v, A, B), "Arm"),
        ("plan.start", ("point",), lambda v: plan(w()["arm"], v, B), "start"),
        ("plan.goal", ("point",), lambda v: plan(w()["arm"], A, v, b=2.4), "goal"),
        ("plan.b", ("number",), lambda v: plan(w()["arm"], A, B, b=_given(v)), "b"),
        ("plan.timing", ("choice",), lambda v: plan(w()["arm"], A, B, timing=v), "timing"),
        ("plan.duration", ("number", "duration"), lambda v: plan(w()["arm"], A, B, duration=v), "duration"),
        ("plan.tau_max", ("per-motor",), lambda v: plan(w()["arm"], A, B, timing="toppra", tau_max=v), "tau_max"),
        ("plan.vel_max", ("per-motor",), lambda v: plan(w()["arm"], A, B, timing="toppra", vel_max=v), "vel_max"),
        ("sample.robot", ("arm",), lambda v: sample(v, w()["traj"]), "Robot"),
        ("sample.traj", ("arm",), lambda v: sample(w()["arm"].robot, v), "Trajectory"),
        ("build_case.name", ("choice",), lambda v: cases.build_case(v, w()["arm"]), "case"),
        ("build_case.arm", ("arm",), lambda v: cases.build_case("joint", v), "Arm"),
        ("build_case.start", ("point",), lambda v: cases.build_case("joint", w()["arm"], start=v), "start"),
        ("build_case.b", ("number",), lambda v: cases.build_case("joint", w()["arm"], b=_given(v)), "b"),
        ("build_case.duration", ("number", "positive"), lambda v: cases.build_case("joint", w()["arm"], duration=v),
         "duration"),
        ("build_case.dt", ("number", "positive"), lambda v: cases.build_case("joint", w()["arm"], dt=v), "dt"),
        ("case_plane.arm", ("arm",), lambda v: cases.case_plane(v), "Arm"),
        ("case_plane.start", ("point",), lambda v: cases.case_plane(w()["arm"], v), "start"),
        ("case_plane.goal", ("point",), lambda v: cases.case_plane(w()["arm"], A, v), "goal"),
        ("case_plane.b", ("number",), lambda v: cases.case_plane(w()["arm"], b=_given(v)), "b"),
        ("cartesian_min_norm_path.q_start", ("configuration",),
         lambda v: cases.cartesian_min_norm_path(w()["arm"], v, B), "q_start"),
        ("cartesian_min_norm_path.goal", ("point",), lambda v: cases.cartesian_min_norm_path(w()["arm"], q0, v),
         "goal"),
        ("cartesian_min_norm_path.n", ("count",), lambda v: cases.cartesian_min_norm_path(w()["arm"], q0, B, v), "n"),
        ("nearest_configuration.q_near", ("configuration",),
         lambda v: cases.nearest_configuration(w()["arm"], B, v, q0), "q_near"),
        ("nearest_configuration.point", ("point",), lambda v: cases.nearest_configuration(w()["arm"], v, q0, q0),
         "point"),
        ("SampledPath.s", ("angles", "s"), lambda v: cases.SampledPath(v, np.ones((2, 3))), "s"),
        ("SampledPath.q", ("configurations",), lambda v: cases.SampledPath([0.0, 1.0], v), "q"),
    ]


def _given(value):
    """For an argument where None means "the default": put a hostile NaN in its place."""
    return NAN if value is None else value


def _hardening_cases():
    """Return id -> (call, bad value, needle) over every slot and every hostile value of its kinds."""
    out = {}
    for slot, kinds, call, needle in _slots():
        for kind in kinds:
            for label, value in {**BAD.get(kind, {}), **EXTRA.get(kind, {})}.items():
                out[f"{slot}[{kind}:{label}]"] = (call, value, needle)
    return out


HARDENING_IDS = list(_hardening_cases())
#: Classes of fault: the labels of the hostile values (length-2, complex, nan, text, huge...).
HARDENING_CLASSES = sorted({i.split(":")[1].rstrip("]") for i in HARDENING_IDS})

#: What a message must not show: Python reprs and type names of numpy, tracebacks.
_REPRS = re.compile(r"np\.|float64|array\(|dtype|<[A-Za-z_.]+ object|Traceback|None\b")


@pytest.mark.parametrize("case", HARDENING_IDS)
def test_public_functions_refuse_hostile_arguments(case, capfd):
    """A hostile argument raises a ZrmError of one line that names the argument and the fix, shows no Python repr,
    prints nothing and returns no NaN."""
    call, value, needle = _hardening_cases()[case]
    with pytest.raises(ZrmError) as info:
        call(value)
    text = str(info.value)
    assert "\n" not in text and needle in text, text
    assert not _REPRS.search(text), text
    assert any(word in text for word in ("give", "choose", "use")), text
    out, err = capfd.readouterr()
    assert out == "" and err == "", err


def test_the_hardening_covers_every_public_function_of_the_planning_modules():
    """Every public function and method of arm, limits, planning, motion and cases taking an argument is probed."""
    import inspect

    from zrm_pin import cases, limits, motion, planning
    from zrm_pin.arm import arm, friction

    probed = {slot.split(".")[0] for slot in (s[0] for s in _slots())}
    probed |= {".".join(slot.split(".")[:2]) for slot in (s[0] for s in _slots())}
    missing = []
    for mod in (arm, friction, limits, motion, cases, *(getattr(planning, m) for m in (
            "kinematics", "selfmotion", "ik", "intervals", "pieces", "reach", "workspace", "paths"))):
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != mod.__name__:
                continue
            if inspect.isfunction(obj) and len(inspect.signature(obj).parameters) > 0 and name not in probed:
                missing.append(f"{mod.__name__}.{name}")
    assert not missing, missing
    assert len(HARDENING_IDS) > 400 and len(HARDENING_CLASSES) > 40


# --------------------------------------------------------------------------- the dynamics API: model and verdict

def _bad_vectors(n: int) -> dict[str, object]:
    """Return hostile values for an argument of ``n`` finite real numbers."""
    good = [0.5] * n
    return {"short": good[:-1], "long": [*good, 0.5], "scalar": 0.5, "two-rows": [good, good],
            "nan": [0.5, NAN, *good[2:]], "inf": [*good[:-1], -INF], "overflow": [1e300, *good[1:]],
            "complex": [0.5 + 1j, *good[1:]], "complex-array": np.array(good, dtype=complex),
            "imaginary-zero": [0.5 + 0j, *good[1:]], "dict": {"q1": 0.5}, "text": " ".join(["0.5"] * n),
            "text-numbers": ["0.5"] * n, "booleans": [True] * n, "none": None, "none-inside": [None, *good[1:]],
            "ragged": [good[:2], 0.5], "object": object()}


def _bad_rows(width: int) -> dict[str, object]:
    """Return hostile values for an argument of N rows of ``width`` finite real numbers."""
    good = np.full((4, width), 0.5)
    nan, big, cplx = good.copy(), good.copy(), good.astype(complex)
    nan[2, 1], big[1, 0], cplx[3, 0] = NAN, 1e300, 0.5 + 1j
    return {"narrow": np.ones((4, width - 1)), "wide": np.ones((4, width + 1)), "three-d": np.ones((2, 2, width)),
            "nan": nan, "overflow": big, "complex": cplx, "dict": {"rows": 4}, "text": "rows", "none": None,
            "ragged": [[0.5] * width, [0.5]], "scalar": 0.5, "empty": np.zeros((0, width))}


#: Hostile values by kind of argument of the dynamics API.
DYN_BAD = {
    **{f"vector{n}": _bad_vectors(n) for n in (3, 9, 12, 13)},
    **{f"rows{n}": _bad_rows(n) for n in (3, 6, 9)},
    "batch3": {k: v for k, v in _bad_rows(3).items() if k not in ("three-d", "empty")},
    "object": {"dict": {"g": 9.81}, "text": "table-i", "number": 1.0, "list": [0.5] * 9, "none": None},
    "optional-object": {"dict": {"mass": 1.0}, "text": "payload", "number": 0.5, "list": [0.5, 0.0]},
    "number": {"nan": NAN, "inf": INF, "overflow": 1e300, "complex": 1.0 + 1j, "dict": {"g": 1.0}, "text": "1.0",
               "list": [1.0], "boolean": True, "huge-int": 10**400},
    "count": {"float": 20.0, "negative": -1, "text": "20", "boolean": True, "none": None, "dict": {"n": 1},
              "complex": 2 + 0j},
    "big-count": {"huge": 10**12},
    "indices": {"dict": {"rows": 1}, "text": "g1", "number": 1, "out-of-range": [99], "negative": [-1],
                "float": [1.5], "nan": [NAN], "complex": [1j], "none": None},
    "choice": {"unknown": "fastest", "number": 3, "none": None, "list": ["or"]},
    "flag": {"text": "yes", "number": 1.0, "none": None},
    "hw-number": {"nan": NAN, "inf": INF, "overflow": 1e300, "complex": 1j, "dict": {"kg": 1.0}, "text": "1",
                  "negative": -1.0, "boolean": True, "none": None},
    "hw-list": {"nan": [NAN], "complex": [1j], "dict": {"a": 1.0}, "text": "1 1", "none": None, "long": [0.1] * 20,
                "overflow": [1e300]},
    "label": {"escape": "sat\x1b[2J", "newline": "sat\nfake line", "bell": "sat\a", "number": 3, "none": None},
    "intervals": {"text": "1 2", "nan": [(NAN, 0.1)], "reversed": [(0.2, 0.1)], "triple": [(0.0, 0.1, 0.2)],
                  "complex": [(1j, 0.1)], "number": 3.0, "outside": [(-1.0, 0.0)], "two": [(0.0, 0.1)] * 2},
}


@cache
def _dyn_world():
    """The objects the dynamics calls need (built on first use)."""
    from zrm_pin.model.design import balance
    from zrm_pin.model.floating import load_floating
    from zrm_pin.model.hardware import EXAMPLE_BASE, Motors, Payload

    robot = EXACT.robot
    fl = load_floating(load_robot(dataclasses.replace(EXACT.params, g=0.0)), EXAMPLE_BASE)
    q0 = np.array([1.75, 2.95, 3.90])
    return {"robot": robot, "fl": fl, "q0": q0, "theta0": robot.tree_q(q0), "qf0": fl.configuration(q0),
            "payload": Payload(0.5, 1e-3, (0.01, 0.0)), "motors": Motors(1e-4, 50.0), "balanced": balance(TABLE_I),
            "qs": np.tile(q0, (3, 1))}


def _dyn_slots():
    """Return (slot "module.callable.argument", kinds, call taking the bad value) for every argument of the dynamics
    API: the robot, the closed-form dynamics, the design functions, the hardware, the floating model, the verdict."""
    from zrm_pin import reaction
    from zrm_pin.model import analytic as an
    from zrm_pin.model import design as de
    from zrm_pin.model import hardware as hw
    from zrm_pin.model import robot as ro
    from zrm_pin.model.floating import FloatingRobot, load_floating

    w = _dyn_world
    z3, p = np.zeros(3), TABLE_I

    def r():
        return w()["robot"]

    def f():
        return w()["fl"]

    q0 = [1.75, 2.95, 3.90]
    slots = [
        ("robot.Robot.tree_q.q", ("vector3",), lambda v: r().tree_q(v)),
        *[(f"robot.Robot.{m}.q", ("vector3",), lambda v, m=m: getattr(r(), m)(v))
          for m in ("mass_matrix", "gravity", "center_of_mass", "momentum_row", "end_effector")],
        ("robot.Robot.inverse_dynamics.q", ("vector3",), lambda v: r().inverse_dynamics(v, z3, z3)),
        ("robot.Robot.inverse_dynamics.qd", ("vector3",), lambda v: r().inverse_dynamics(q0, v, z3)),
        ("robot.Robot.inverse_dynamics.qdd", ("vector3",), lambda v: r().inverse_dynamics(q0, z3, v)),
        ("robot.Robot.base_wrench.q", ("rows3",), lambda v: r().base_wrench(v, np.zeros((4, 3)), np.zeros((4, 3)))),
        *[(f"robot.Robot.{m}.q", ("rows3",), lambda v, m=m: getattr(r(), m)(v))
          for m in ("mass_matrices", "centers_of_mass")],
        ("robot.Robot.inverse_dynamics_rows.q", ("rows3",), lambda v: r().inverse_dynamics_rows(
            v, np.zeros((4, 3)), np.zeros((4, 3)))),
        ("robot.Robot.inverse_dynamics_rows.qd", ("rows3",), lambda v: r().inverse_dynamics_rows(
            np.zeros((4, 3)), v, np.zeros((4, 3)))),
        ("robot.Robot.inverse_dynamics_rows.qdd", ("rows3",), lambda v: r().inverse_dynamics_rows(
            np.zeros((4, 3)), np.zeros((4, 3)), v)),
        ("robot.Robot.base_wrench.qd", ("vector3",), lambda v: r().base_wrench(q0, v, z3)),
        ("robot.Robot.base_wrench.qdd", ("vector3",), lambda v: r().base_wrench(q0, z3, v)),
        ("robot.Robot.tree_wrenches.thetas", ("rows9",), lambda v: r().tree_wrenches(v, np.zeros((4, 9)),
                                                                                     np.zeros((4, 9)))),
        ("robot.Robot.tree_wrenches.vs", ("rows9",), lambda v: r().tree_wrenches(np.zeros((4, 9)), v,
                                                                                 np.zeros((4, 9)))),
        ("robot.Robot.tree_wrenches.accs", ("rows9",), lambda v: r().tree_wrenches(np.zeros((4, 9)),
                                                                                   np.zeros((4, 9)), v)),
        ("robot.Robot.wrenches_from_momentum.dp", ("rows3",), lambda v: r().wrenches_from_momentum(
            v, np.zeros((4, 3)), np.zeros((4, 3)))),
        ("robot.Robot.wrenches_from_momentum.dh", ("rows3",), lambda v: r().wrenches_from_momentum(
            np.zeros((4, 3)), v, np.zeros((4, 3)))),
        ("robot.Robot.wrenches_from_momentum.com", ("rows3",), lambda v: r().wrenches_from_momentum(
            np.zeros((4, 3)), np.zeros((4, 3)), v)),
        ("robot.Robot.momentum_row_drift.q", ("vector3",), lambda v: r().momentum_row_drift(v, z3)),
        ("robot.Robot.momentum_row_drift.qd", ("vector3",), lambda v: r().momentum_row_drift(q0, v)),
        ("robot.Robot.momentum_rows.steps", ("count", "big-count"), lambda v: r().momentum_rows(v)),
        ("robot.Robot.tree_end_effector.theta", ("vector9",), lambda v: r().tree_end_effector(v)),
        ("robot.Robot.closure_gaps.theta", ("vector9",), lambda v: r().closure_gaps(v)),
        ("robot.load_robot.source", ("optional-object",), lambda v: ro.load_robot(v)),
        ("robot.load_robot.gravity", ("number",), lambda v: ro.load_robot(p, v)),
        ("robot.load_robot.payload", ("optional-object",), lambda v: ro.load_robot(p, payload=v)),
        ("robot.load_robot.motors", ("optional-object",), lambda v: ro.load_robot(p, motors=v)),
        ("robot.check_balance.robot", ("object",), lambda v: ro.check_balance(v, 5)),
        ("robot.check_balance.n", ("count", "big-count"), lambda v: ro.check_balance(r(), v)),
        ("robot.check_balance.seed", ("count",), lambda v: ro.check_balance(r(), 5, v)),
        *[(f"analytic.{fn.__name__}.p", ("object",), lambda v, fn=fn: fn(v))
          for fn in (an.coupling_coefficients, an.mass_matrix_diagonal, an.gravity_coefficients,
                     an.InverseDynamicsFunction)],
        *[(f"analytic.{fn.__name__}.p", ("object",), lambda v, fn=fn: fn(v, q0))
          for fn in (an.mass_matrix, an.links_center_of_mass, an.momentum_row, an.gravity)],
        *[(f"analytic.{fn.__name__}.q", ("vector3",), lambda v, fn=fn: fn(p, v))
          for fn in (an.mass_matrix, an.links_center_of_mass, an.momentum_row, an.gravity)],
        *[(f"analytic.{fn.__name__}.{arg}", ("optional-object",), lambda v, fn=fn, arg=arg: fn(p, q0, **{arg: v}))
          for fn in (an.mass_matrix, an.momentum_row) for arg in ("payload", "motors")],
        ("analytic.payload_point.p", ("object",), lambda v: an.payload_point(v, w()["payload"], q0)),
        ("analytic.payload_point.payload", ("object",), lambda v: an.payload_point(p, v, q0)),
        ("analytic.payload_point.q", ("vector3",), lambda v: an.payload_point(p, w()["payload"], v)),
        ("analytic.payload_torques.p", ("object",), lambda v: an.payload_torques(v, w()["payload"], q0, z3, z3)),
        ("analytic.payload_torques.payload", ("object",), lambda v: an.payload_torques(p, v, q0, z3, z3)),
        *[(f"analytic.payload_torques.{arg}", ("vector3",), lambda v, i=i: an.payload_torques(
            p, w()["payload"], *[v if j == i else (q0 if j == 0 else z3) for j in range(3)]))
          for i, arg in enumerate(("q", "qd", "qdd"))],
        *[(f"analytic.{fn.__name__}.p", ("object",), lambda v, fn=fn: fn(v, q0, z3))
          for fn in (an.coriolis, an.coriolis_as_printed)],
        *[(f"analytic.{fn.__name__}.{arg}", ("vector3",), lambda v, fn=fn, i=i: fn(p, *[v if j == i else
                                                                                          (q0, z3)[j] for j in (0, 1)]))
          for fn in (an.coriolis, an.coriolis_as_printed) for i, arg in enumerate(("q", "qd"))],
        ("analytic.inverse_dynamics.p", ("object",), lambda v: an.inverse_dynamics(v, q0, z3, z3)),
        *[(f"analytic.{name}.{arg}", ("vector3",), lambda v, fn=fn, i=i: fn(
            *[v if j == i else (q0 if j == 0 else z3) for j in range(3)]))
          for name, fn in (("inverse_dynamics", lambda *a: an.inverse_dynamics(p, *a)),
                           ("forward_dynamics", lambda *a: an.forward_dynamics(p, *a)),
                           ("InverseDynamicsFunction.__call__", lambda *a: an.InverseDynamicsFunction(p)(*a)))
          for i, arg in enumerate(("q", "qd", "qdd" if name != "forward_dynamics" else "tau"))],
        *[(f"analytic.inverse_dynamics.{arg}", ("optional-object",), lambda v, arg=arg: an.inverse_dynamics(
            p, q0, z3, z3, **{arg: v})) for arg in ("payload", "motors")],
        ("analytic.forward_dynamics.p", ("object",), lambda v: an.forward_dynamics(v, q0, z3, z3)),
        ("analytic.inverse_dynamics_batch.p", ("object",), lambda v: an.inverse_dynamics_batch(v, q0, z3, z3)),
        *[(f"analytic.{name}.{arg}", ("batch3",), lambda v, fn=fn, i=i: fn(
            *[v if j == i else np.tile(q0 if j == 0 else z3, (4, 1)) for j in range(3)]))
          for name, fn in (("inverse_dynamics_batch", lambda *a: an.inverse_dynamics_batch(p, *a)),
                           ("InverseDynamicsFunction.batch", lambda *a: an.InverseDynamicsFunction(p).batch(*a)))
          for i, arg in enumerate(("q", "qd", "qdd"))],
        *[(f"design.{fn.__name__}.p", ("object",), lambda v, fn=fn: fn(v))
          for fn in (de.balance_system, de.balance_residual, de.unmet_conditions, de.solve_balance, de.uniform_links,
                     de.counter_mass_reach, de.balance)],
        ("design.condition_text.rows", ("indices",), lambda v: de.condition_text(v)),
        ("design.links_text.links", ("indices",), lambda v: de.links_text(v)),
        ("design.links_text.joint", ("choice",), lambda v: de.links_text([1, 2], v)),
        ("design.solve_balance.weights", ("vector9",), lambda v: de.solve_balance(p, weights=v)),
        ("design.solve_balance.near", ("vector9",), lambda v: de.solve_balance(p, near=v)),
        ("design.solve_balance.movable", ("indices",), lambda v: de.solve_balance(p, movable=v)),
        ("design.balancing_penalty.balanced", ("object",), lambda v: de.balancing_penalty(v, p)),
        ("design.balancing_penalty.p", ("object",), lambda v: de.balancing_penalty(p, v)),
        ("design.balance.objective", ("choice",), lambda v: de.balance(p, v)),
        ("design.balance.counter_mass_links", ("indices",), lambda v: de.balance(p, "least-mass", v)),
        ("design.balance.mass_budget", ("number",), lambda v: de.balance(p, "least-inertia", (1, 2, 3, 5, 9), v)),
        ("design.balance.links", ("choice",), lambda v: de.balance(p, "least-mass", (1, 2, 3, 5, 9), links=v)),
        ("design.place_counter_masses.base", ("object",), lambda v: de.place_counter_masses(v, "least-mass", (1, 9))),
        ("design.place_counter_masses.objective", ("choice",), lambda v: de.place_counter_masses(p, v, (1, 9))),
        ("design.place_counter_masses.counter_mass_links", ("indices",),
         lambda v: de.place_counter_masses(p, "least-mass", v)),
        ("design.place_counter_masses.mass_budget", ("number",),
         lambda v: de.place_counter_masses(p, "least-inertia", (1, 2, 3, 5, 9), v)),
        ("design.place_counter_masses.reach", ("intervals",),
         lambda v: de.place_counter_masses(p, "least-mass", (9,), reach=v)),
        ("design.within_reach.p", ("object",), lambda v: de.within_reach(v, 9, 0.0, 0.1)),
        ("design.within_reach.link", ("count",), lambda v: de.within_reach(p, v, 0.0, 0.1)),
        ("design.within_reach.lo", ("number",), lambda v: de.within_reach(p, 9, v, 0.1)),
        ("design.within_reach.hi", ("number",), lambda v: de.within_reach(p, 9, 0.0, v)),
        ("design.Balanced.check.n", ("count", "big-count"), lambda v: w()["balanced"].check(v)),
        ("design.Balanced.check.seed", ("count",), lambda v: w()["balanced"].check(5, v)),
        ("hardware.Payload.mass", ("hw-number",), lambda v: hw.Payload(v)),
        ("hardware.Payload.inertia", ("hw-number",), lambda v: hw.Payload(0.5, v)),
        ("hardware.Payload.offset", ("vector3", "hw-list"), lambda v: hw.Payload(0.5, 0.0, v)),
        ("hardware.Motors.rotor_inertia", ("vector9", "hw-number"), lambda v: hw.Motors(v)),
        ("hardware.Motors.gear_ratio", ("vector9", "hw-number"), lambda v: hw.Motors(1e-4, v)),
        ("hardware.Friction.coulomb", ("vector3", "hw-number"), lambda v: hw.Friction(v)),
        ("hardware.Friction.viscous", ("vector3", "hw-number"), lambda v: hw.Friction(0.0, v)),
        ("hardware.CounterMassBody.link", ("count",), lambda v: hw.CounterMassBody(v, 1.0, -0.2)),
        ("hardware.CounterMassBody.mass", ("hw-number",), lambda v: hw.CounterMassBody(1, v, -0.2)),
        ("hardware.CounterMassBody.position", ("hw-number",), lambda v: hw.CounterMassBody(1, 1.0, v)),
        ("hardware.CounterMassBody.inertia", ("hw-number",), lambda v: hw.CounterMassBody(1, 1.0, -0.2, v)),
        ("hardware.FloatingBase.mass", ("hw-number",), lambda v: hw.FloatingBase(v, 10.0)),
        ("hardware.FloatingBase.inertia", ("hw-number",), lambda v: hw.FloatingBase(100.0, v)),
        ("hardware.FloatingBase.cm", ("vector3", "hw-list"), lambda v: hw.FloatingBase(100.0, 10.0, v)),
        ("hardware.FloatingBase.name", ("label",), lambda v: hw.FloatingBase(100.0, 10.0, (0.0, 0.0), v)),
        ("hardware.FloatingBase.scaled.factor", ("hw-number",), lambda v: hw.EXAMPLE_BASE.scaled(v)),
        ("hardware.hardware_of.payload", ("optional-object",), lambda v: hw.hardware_of(v, None)),
        ("hardware.hardware_of.motors", ("optional-object",), lambda v: hw.hardware_of(None, v)),
        ("floating.load_floating.robot", ("object",), lambda v: load_floating(v, hw.EXAMPLE_BASE)),
        ("floating.load_floating.base", ("object",), lambda v: load_floating(r(), v)),
        *[(f"floating.FloatingRobot.{m}.q", ("vector3",), lambda v, m=m: getattr(f(), m)(v))
          for m in ("configuration", "reduced_mass_matrix", "base_map", "attitude_row", "center_of_mass",
                    "generalized_jacobian")],
        ("floating.FloatingRobot.configuration.pose", ("vector3",), lambda v: f().configuration(q0, v)),
        ("floating.FloatingRobot.velocity.qd", ("vector3",), lambda v: f().velocity(v)),
        ("floating.FloatingRobot.velocity.v_base", ("vector3",), lambda v: f().velocity(z3, v)),
        *[(f"floating.FloatingRobot.{m}.qf", ("vector13",), lambda v, m=m: getattr(f(), m)(v))
          for m in ("pose", "motors_of", "tip")],
        ("floating.FloatingRobot.pose.qf", ("vector13",), lambda v: FloatingRobot.pose(v)),
        *[(f"floating.FloatingRobot.{m}.qf", ("vector13",), lambda v, m=m: getattr(f(), m)(v, np.zeros(12)))
          for m in ("momentum", "gross_momentum")],
        *[(f"floating.FloatingRobot.{m}.v", ("vector12",), lambda v, m=m: getattr(f(), m)(w()["qf0"], v))
          for m in ("momentum", "gross_momentum")],
        ("floating.FloatingRobot.convective.q", ("vector3",), lambda v: f().convective(v, z3)),
        ("floating.FloatingRobot.convective.qd", ("vector3",), lambda v: f().convective(q0, v)),
        ("reaction.check_tolerance.value", ("number",), lambda v: reaction.check_tolerance(v, PlanningError)),
    ]
    verdict_args = {"q": lambda: w()["qs"], "qdd": lambda: np.zeros((3, 3)), "wrench": lambda: np.zeros((3, 6)),
                    "static_wrench": lambda: np.zeros((3, 6))}

    def verdict(arg, v, **kw):
        args = {k: (v if k == arg else make()) for k, make in verdict_args.items()}
        return reaction.reaction_verdict(EXACT, **args, **kw)

    slots += [(f"reaction.reaction_verdict.{arg}", (f"rows{6 if 'wrench' in arg else 3}",),
               lambda v, arg=arg: verdict(arg, v)) for arg in verdict_args]
    slots += [
        ("reaction.reaction_verdict.design", ("object",), lambda v: reaction.reaction_verdict(
            v, w()["qs"], np.zeros((3, 3)), np.zeros((3, 6)), np.zeros((3, 6)))),
        ("reaction.reaction_verdict.tolerance", ("number",), lambda v: verdict("", None, tolerance=v)),
        ("reaction.reaction_verdict.q_ref", ("rows3",), lambda v: verdict("", None, q_ref=v, qdd_ref=np.zeros((3, 3)))),
        ("reaction.reaction_verdict.qdd_ref", ("rows3",), lambda v: verdict("", None, q_ref=w()["qs"], qdd_ref=v)),
        ("reaction.reaction_verdict.saturated", ("flag",), lambda v: verdict("", None, saturated=v)),
        ("reaction.reaction_verdict.friction_mismatch", ("number",), lambda v: verdict("", None, friction_mismatch=v)),
        ("reaction.reaction_verdict.joint_friction", ("number",), lambda v: verdict("", None, joint_friction=v)),
    ]
    return slots


#: What each slot's message starts with when it is not the argument's name (a field of a table, a label).
_DYN_NEEDLES = {"hardware.FloatingBase.scaled.factor": "base.scale factor",
                "reaction.check_tolerance.value": "tolerance"}


def _dyn_needle(slot: str) -> str:
    """Return the name a slot's message must start with: the argument, or the table's field (payload.mass)."""
    if slot in _DYN_NEEDLES:
        return _DYN_NEEDLES[slot]
    parts = slot.split(".")
    owner = {"Payload": "payload", "Motors": "motors", "Friction": "friction", "FloatingBase": "base",
             "CounterMassBody": "counter_mass"}.get(parts[1])
    if parts[0] == "hardware" and owner:
        return f"{owner}.{parts[-1]}"
    return parts[-1]


#: Values that a slot takes: a value that means "the default" (None), one value for all, a path, a weight or a
#: tolerance that no result overflows with, and states of any size, NaN included, in the tree-level wrench functions
#: (the simulator's: a run that diverges reaches them before the simulator reports it).
_DYN_VALID = {("hardware.Motors.rotor_inertia", "vector9:short"), ("hardware.Motors.gear_ratio", "vector9:short"),
              ("hardware.Friction.coulomb", "vector3:long"), ("hardware.Friction.viscous", "vector3:long"),
              ("hardware.Payload.offset", "vector3:short"), ("hardware.FloatingBase.cm", "vector3:short"),
              ("design.solve_balance.movable", "indices:number"), ("robot.load_robot.source", "optional-object:text"),
              ("design.solve_balance.weights", "vector9:overflow"), ("hardware.Motors.rotor_inertia", "vector9:scalar"),
              ("hardware.Motors.gear_ratio", "vector9:scalar"), ("hardware.Friction.coulomb", "vector3:scalar"),
              ("hardware.Friction.viscous", "vector3:scalar"),
              ("hardware.CounterMassBody.position", "hw-number:negative"),  # behind the link's joint
              *[(f"robot.Robot.{slot}", f"rows{9 if 'tree' in slot else 3}:{fault}")  # the simulator's
                for slot in ("tree_wrenches.thetas", "tree_wrenches.vs", "tree_wrenches.accs",
                             "wrenches_from_momentum.dp", "wrenches_from_momentum.dh", "wrenches_from_momentum.com")
                for fault in ("nan", "overflow")],
              *[("robot.Robot.momentum_row_drift.qd", f"vector3:{fault}")  # a diverged run's rates, as above
                for fault in ("nan", "inf", "overflow")],
              *[(slot, "number:overflow") for slot in ("reaction.check_tolerance.value",
                                                       "reaction.reaction_verdict.tolerance",
                                                       "reaction.reaction_verdict.friction_mismatch",
                                                       "reaction.reaction_verdict.joint_friction")],
              *[(slot, f"{kind}:none") for slot, kind in (
                  ("design.solve_balance.weights", "vector9"), ("design.solve_balance.near", "vector9"),
                  ("design.solve_balance.movable", "indices"), ("design.balance.counter_mass_links", "indices"),
                  ("floating.FloatingRobot.velocity.v_base", "vector3"), ("reaction.reaction_verdict.q_ref", "rows3"),
                  ("reaction.reaction_verdict.qdd_ref", "rows3"))]}


def _dyn_cases():
    """Return id -> (call, bad value, needle) over every slot of the dynamics API and every hostile value of its
    kinds."""
    out = {}
    for slot, kinds, call in _dyn_slots():
        for kind in kinds:
            for label, value in DYN_BAD[kind].items():
                if (slot, f"{kind}:{label}") in _DYN_VALID:
                    continue
                if slot.startswith("hardware.Friction") and kind == "vector3":  # nine values, one per joint
                    value = _bad_vectors(9)[label]
                if slot.startswith("hardware.Motors") and kind == "vector9":  # three values, one per motor
                    value = _bad_vectors(3)[label]
                if slot.startswith(("hardware.Payload.offset", "hardware.FloatingBase.cm")) and kind == "vector3":
                    value = _bad_vectors(2)[label]
                out[f"{slot}[{kind}:{label}]"] = (call, value, _dyn_needle(slot))
    return out


DYN_IDS = list(_dyn_cases())
_PLAIN = re.compile(r"np\.|float64|array\(|dtype|<[A-Za-z_.]+ object|Traceback|\x1b|\x07")


@pytest.mark.parametrize("case", DYN_IDS)
def test_the_dynamics_api_refuses_hostile_arguments_naming_them(case, capfd):
    """A bad shape, NaN, infinity, complex number, table, text or overflowing value given to any argument of the
    dynamics API raises a ZrmError of one line that starts with the argument's name, says what to give, shows no
    Python repr or control character and prints nothing."""
    call, value, needle = _dyn_cases()[case]
    with np.errstate(all="raise"), pytest.raises(ZrmError) as info:
        call(value)
    text = str(info.value)
    assert "\n" not in text and re.match(rf"{re.escape(needle)}(?![A-Za-z0-9_])", text), text
    assert not _PLAIN.search(text), text
    assert any(word in text for word in ("give", "choose")), text
    out, err = capfd.readouterr()
    assert out == "" and err == "", err


def test_the_walk_covers_every_argument_of_the_dynamics_api():
    """Every argument of every public function, method and constructor of the robot, the closed-form dynamics, the
    design functions, the hardware, the floating model and the verdict is probed, with every kind of fault."""
    import inspect

    from zrm_pin import reaction
    from zrm_pin.model import analytic, design, floating, hardware, robot

    #: Records built by the library from checked inputs (results, or models built by load_robot / load_floating),
    #: the error class a caller of check_tolerance raises with, and the text of check_balance's own record (not a
    #: user's value).
    exempt = {"robot.Robot", "floating.FloatingRobot", "design.Balanced", "design.Penalty",
              "reaction.ReactionVerdict", "reaction.Reason", "reaction.check_tolerance.error",
              "robot.gravity_check_text.check"}
    probed = {s[0] for s in _dyn_slots()}
    missing = []
    for mod in (robot, analytic, design, floating, hardware, reaction):
        short = mod.__name__.rsplit(".", 1)[1]
        for name, obj in vars(mod).items():
            home = str(getattr(obj, "__module__", ""))  # a package's names live in its modules
            if name.startswith("_") or (home != mod.__name__ and not home.startswith(f"{mod.__name__}.")):
                continue
            calls = []
            if inspect.isfunction(obj):
                calls.append((f"{short}.{name}", obj))
            elif inspect.isclass(obj):
                calls.append((f"{short}.{name}", obj))
                for mname, member in vars(obj).items():
                    func = member.__func__ if isinstance(member, (staticmethod, classmethod)) else member
                    if inspect.isfunction(func) and (not mname.startswith("_") or mname == "__call__"):
                        calls.append((f"{short}.{name}.{mname}", func))
            for key, func in calls:
                if key in exempt:
                    continue
                try:
                    params = [q for q in inspect.signature(func).parameters if q not in ("self", "cls")]
                except (TypeError, ValueError):
                    continue
                missing += [f"{key}.{a}" for a in params if f"{key}.{a}" not in probed and f"{key}.{a}" not in exempt]
    assert not missing, missing
    kinds = {label for case in DYN_IDS for label in [case.rsplit(":", 1)[1].rstrip("]")]}
    assert {"nan", "complex", "dict", "overflow", "short", "long", "inf", "text"} <= kinds
    assert len(DYN_IDS) > 1500
