"""Tests of zrm_pin.crosscheck: MuJoCo replays zrm_pin's torques on the export and agrees with its model."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, simulate
from zrm_pin.cases import build_case
from zrm_pin.cli import main
from zrm_pin.crosscheck import (
    ANGLE_TOLERANCE,
    FIG5_CASES,
    MATRIX_TOLERANCE,
    MOMENT_ATOL,
    MOMENT_RTOL,
    crosscheck,
    replay,
)
from zrm_pin.model.design import solve_balance
from zrm_pin.model.hardware import Friction, Motors
from zrm_pin.model.parameter_file import save_params
from zrm_pin.simulation import MIN_CONTROL_STEPS

#: Geared rotors for the second design (the rotor bodies and their coupling in the replay).
MOTORS = Motors(rotor_inertia=(2e-5, 3e-5, 1e-5), gear_ratio=(50.0, 30.0, 80.0))


def _other_design() -> Arm:
    """A balanced design other than the paper's: Table I's masses changed by up to 25 %, Eq. (10) solved again."""
    rng = np.random.default_rng(1)
    p = dataclasses.replace(TABLE_I, m=tuple(np.array(TABLE_I.m) * rng.uniform(0.8, 1.25, 9)))
    return Arm(solve_balance(p, near=p.lc), name="perturbed").with_motors(MOTORS)


@pytest.fixture(scope="module")
def paper():
    return crosscheck(Arm.exact())


@pytest.fixture(scope="module")
def other():
    return crosscheck(_other_design(), b=None)


def _check(result):
    assert [r.case for r in result.replays] == list(FIG5_CASES)
    for r in result.replays:
        assert r.t[-1] == pytest.approx(1.5)
        assert r.angle_error <= ANGLE_TOLERANCE, (r.case, r.angle_error)
        assert r.max_closure_gap < 1e-6, (r.case, r.max_closure_gap)
    cartesian = result.replays[0]
    assert cartesian.peak_moment > 0.1  # a motion that loads the base: the relative figure means something
    assert cartesian.peak_moment_error <= MOMENT_RTOL
    assert result.mass_matrix_error <= MATRIX_TOLERANCE and result.gravity_error <= MATRIX_TOLERANCE
    assert result.momentum_error <= MATRIX_TOLERANCE
    assert result.agrees and not result.warnings


def test_mujoco_agrees_with_zrm_pin_on_the_papers_design(paper):
    """On the exact Table I, MuJoCo's open-loop replay keeps the motor angles within 1e-3 rad over 1.5 s, the
    Cartesian case's peak base moment within 1 %, and its reduced mass matrix and gravity within 1e-9."""
    _check(paper)


def test_mujoco_agrees_with_zrm_pin_on_another_balanced_design_with_geared_rotors(other):
    """The same holds on a design balanced from other masses, with rotor bodies geared 30 to 80 to their joints."""
    _check(other)
    assert other.held_drift < 1e-6


def test_the_reactionless_motion_stays_reactionless_in_mujoco(paper):
    """MuJoCo's base moment on the paper's reactionless line stays below 1e-6 N m, against 0.1 N m on the others."""
    by_case = {r.case: r for r in paper.replays}
    assert by_case["reactionless"].mujoco_peak_moment < 1e-6
    assert min(by_case["cartesian"].mujoco_peak_moment, by_case["joint"].mujoco_peak_moment) > 0.1


def test_a_wrong_model_is_caught():
    """Torques computed on the paper's arm, replayed on an export whose link 1 is 10 % heavier, miss by > 1e-3 rad."""
    arm = Arm.exact()
    case = build_case("cartesian", arm)
    result = simulate(arm, case.trajectory)
    heavier = Arm(dataclasses.replace(arm.params, m=(arm.params.m[0] * 1.1, *arm.params.m[1:])))
    assert replay(arm, "cartesian", result).angle_error <= ANGLE_TOLERANCE
    assert replay(heavier, "cartesian", result).angle_error > ANGLE_TOLERANCE
    assert not replay(heavier, "cartesian", result).agrees


def test_friction_is_left_out_and_said(paper):
    """An arm with friction is compared without it, and the result says so."""
    arm = Arm.exact().with_friction(Friction(0.01, 0.02))
    result = crosscheck(arm, cases=("reactionless",), configurations=3)
    assert result.friction_left_out and "friction is left out" in result.text()
    assert result.agrees


def test_the_command_prints_the_comparison_for_a_users_design(tmp_path, capsys):
    """`zrm crosscheck --params F --json` prints the replays and model figures of that design; the text too."""
    arm = _other_design()
    path = tmp_path / "design.toml"
    save_params(arm.params, path, motors=arm.motors)
    assert main(["crosscheck", "--params", str(path), "--json", "--configurations", "5"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["agrees"] is True and set(out["replays"]) == set(FIG5_CASES)
    assert out["replays"]["cartesian"]["max_angle_difference"] <= ANGLE_TOLERANCE
    assert out["max_mass_matrix_difference"] <= MATRIX_TOLERANCE and out["configurations"] == 5
    assert main(["crosscheck", "--configurations", "2"]) == 0
    text = capsys.readouterr().out
    assert "design exact: agree" in text and "peak base moment" in text and "closure gap" in text


def test_a_motion_that_cannot_be_planned_is_an_error_not_a_pass():
    """A goal out of reach: no motion is compared, and the cross-check says so in one error instead of agreeing
    (on a given plane, that no motion can be planned; with the plane left to choose, that no plane holds the goal)."""
    from zrm_pin import PlanningError
    from zrm_pin.cases import PAPER_B

    with pytest.raises(PlanningError, match="none of the motions"):
        crosscheck(Arm.exact(), cases=("reactionless",), goal=(5.0, 5.0), b=PAPER_B, configurations=1)
    with pytest.raises(PlanningError, match=r"point \(5, 5\) m is unreachable"):
        crosscheck(Arm.exact(), cases=("reactionless",), goal=(5.0, 5.0), b=None, configurations=1)


def test_a_motion_at_rest_agrees_through_the_absolute_floor():
    """Start == goal: both peaks are rounding (their ratio off by over 1 %); moments within MOMENT_ATOL agree."""
    result = crosscheck(Arm.exact(), cases=("reactionless",), goal=(0.5, 0.5), start=(0.5, 0.5), b=None,
                        configurations=1)
    r = result.replays[0]
    assert max(r.peak_moment, r.mujoco_peak_moment) < 1e-12 < MOMENT_ATOL and r.peak_moment_error > MOMENT_RTOL
    assert r.moment_error <= MOMENT_ATOL == r.moment_floor
    assert r.agrees and result.agrees and not result.warnings
    assert r.summary()["moment_floor"] == MOMENT_ATOL and "compared within 1e-06 N m" in result.text()


@pytest.mark.parametrize("duration", [1e-6, 5e-4, 0.0099])
def test_a_duration_below_ten_control_periods_is_one_line(duration, capsys):
    """Durations under MIN_CONTROL_STEPS control periods are refused with the bound, from the API and the command."""
    from zrm_pin import SimulationError
    from zrm_pin.cases import CONTROL_PERIOD

    bound = f"at least {MIN_CONTROL_STEPS * CONTROL_PERIOD:g} s"
    with pytest.raises(SimulationError, match=bound):
        crosscheck(Arm.exact(), duration=duration, configurations=1)
    assert main(["crosscheck", "--duration", str(duration), "--configurations", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("zrm: error:") and bound in err and "Traceback" not in err


def test_a_run_of_one_instant_is_refused_by_replay():
    """A run with a single control instant cannot be replayed: one SimulationError, not an IndexError."""
    from zrm_pin import SimulationError

    arm = Arm.exact()
    result = simulate(arm, build_case("reactionless", arm).trajectory)
    one = dataclasses.replace(result, t=result.t[:1], q=result.q[:1], qd=result.qd[:1], tau=result.tau[:1],
                              wrench=result.wrench[:1])
    with pytest.raises(SimulationError, match="1 control instant"):
        replay(arm, "reactionless", one)


def test_a_payload_that_moves_the_plane_is_crosschecked_on_the_plane_it_chooses(capsys):
    """With a payload A and B are off the paper's plane: the command compares every Fig. 5 motion on the plane
    case_plane chooses (as zrm simulate does), and MuJoCo agrees there."""
    from zrm_pin import Payload
    from zrm_pin.cases import PAPER_B, case_plane

    loaded = Arm.exact().with_payload(Payload(0.5))
    b, reason = case_plane(loaded)
    assert b != PAPER_B and "does not join A and B" in reason
    assert main(["crosscheck", "--payload", "0.5", "--configurations", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["agrees"] is True and list(out["replays"]) == list(FIG5_CASES) and not out["notes"]
    assert f"b = {b:.5f} rad" in out["replays"]["reactionless"]["description"]


def test_the_readme_states_the_shortest_duration_the_code_refuses_below():
    """The README's crosscheck row gives the bound the command enforces (MIN_CONTROL_STEPS periods, in seconds)."""
    from pathlib import Path

    from zrm_pin.cases import CONTROL_PERIOD

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    row = next(line for line in readme.splitlines() if line.startswith("| `zrm crosscheck "))
    assert f"`T` at least {MIN_CONTROL_STEPS} control periods, {MIN_CONTROL_STEPS * CONTROL_PERIOD:g} s" in row
