"""Tests of zrm_pin.errors: every bad call of the Python API raises a ZrmError with one line naming the fix.

The calls cover every module a user calls into (planning, timing, simulation, parameters, design, the URDF
reader and the robot) with the hostile inputs of :mod:`tests.hostile`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from zrm_pin import TABLE_I, Arm
from zrm_pin.errors import ZrmError
from zrm_pin.limits import Limits
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameters import Params, load_params
from zrm_pin.model.robot import check_balance, load_robot
from zrm_pin.model.urdf import read_mechanism
from zrm_pin.motion import plan
from zrm_pin.planning.ik import ik_on_plane
from zrm_pin.planning.paths import LinePath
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
        "toppra-limits-never-bind": (lambda: time_optimal(line, [1e9, 1e9, 1e9], robot.inverse_dynamics),
                                     "no limit binds"),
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
    "toppra-infeasible", "toppra-limits-never-bind", "simulate-backend", "simulate-dt-nan", "simulate-cap",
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
