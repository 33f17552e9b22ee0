"""Tests of zrm_pin.sweep.evaluate: one design's row, checked against the commands and a second computation.

Table I made exact is design 0 of a sweep around it: its row must give the figures `zrm design`, `zrm workspace`
and `zrm plan --timing toppra` print for it. The area's independence of the plane is checked as the geometric
fact behind it (the workspace of b + db is that of b turned about O).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from shapely import affinity

from zrm_pin import Arm, load_params, workspace
from zrm_pin.cli import main
from zrm_pin.sweep import parse_space, sweep
from zrm_pin.sweep.evaluate import COLUMNS, Job, evaluate, job

SPACE = {"vary": {"l1": [0.40, 0.60], "l5": [0.36, 0.56], "l9": [0.25, 0.40], "m9": [0.15, 0.40]}}

#: Motor torque limits for the designs whose own motion is not the point [N m].
TORQUES = (0.6, 0.2, 0.4)


def _json(argv, capsys) -> dict:
    assert main(argv) == 0
    out, _ = capsys.readouterr()
    return json.loads(out)


@pytest.fixture(scope="module")
def table_i_row():
    """The sweep's design 0 around Table I: its result (one design, this process)."""
    return sweep(parse_space(SPACE), 1, workers=1)


def test_design_0_is_table_i_made_exact_as_zrm_design_writes_it(table_i_row, tmp_path, capsys):
    """Design 0's balanced parameter set is the file `zrm design --write-params` writes, bit for bit, and its
    residual and sum of h_ii are those `zrm design` prints (Pinocchio's CRBA against the penalty's Eq. (A1))."""
    out = tmp_path / "exact.toml"
    summary = _json(["design", "--json", "--configurations", "10", "--write-params", str(out)], capsys)
    assert table_i_row.params_of(0) == load_params(out)
    row = table_i_row.rows[0]
    assert row["residual"] == summary["exact"]["residual"]
    assert row["inertia_sum"] == pytest.approx(sum(summary["exact"]["h_diagonal"]), rel=1e-12)
    assert row["feasible"] and row["reason"] == ""


def test_design_0_has_the_area_zrm_workspace_prints_on_its_plane(table_i_row, capsys):
    """Design 0's area and its error are those of `zrm workspace --b B` on the row's plane, bit for bit."""
    row = table_i_row.rows[0]
    ws = _json(["workspace", "--b", repr(row["b"]), "--json"], capsys)
    assert row["area"] == ws["area"] and row["area_error"] == ws["area_error"]
    assert row["pieces"] == len(ws["pieces"])


def test_design_0_has_the_motion_time_and_torques_of_zrm_plan(table_i_row, capsys):
    """Design 0's TOPPRA duration, peak torques and plane are those of `zrm plan --timing toppra` from A to B
    (whose torque limits are the quintic's peaks, the sweep's motors)."""
    row = table_i_row.rows[0]
    m = _json(["plan", "--start", "0.50", "0.50", "--goal", "0.55", "0.90", "--timing", "toppra", "--json"], capsys)
    assert row["duration"] == m["duration"] and row["b"] == m["b"]
    assert [row[f"peak_torque_{k}"] for k in (1, 2, 3)] == m["peak_torque"]
    assert list(table_i_row.tau_max) == m["tau_max"]
    assert row["reactionless"] is m["reactionless"] is True


@pytest.mark.parametrize("db", [0.7, -1.9])
def test_the_area_is_the_same_on_every_plane_because_the_workspace_turns(db):
    """The workspace of b + db is the workspace of b turned about O by db / (1 + lambda2 + lambda3): the two
    regions match after the turn (their difference is rounding), so any plane gives the area."""
    arm = Arm.exact()
    a, b = workspace(arm, 2.4, n=10_000, mesh=0.08), workspace(arm, 2.4 + db, n=10_000, mesh=0.08)
    turn = db / float(np.sum(arm.lam))
    turned = affinity.rotate(a.region, turn, origin=(0.0, 0.0), use_radians=True)
    assert float(shapely.symmetric_difference(turned, b.region).area) < 1e-9 * b.area
    assert a.area == pytest.approx(b.area, rel=1e-12)


def test_a_design_that_cannot_be_balanced_is_a_row_with_its_reason():
    """Counter-masses on link 9 alone cannot meet Eq. (10): the row is kept, infeasible, the reason names the
    balance step and the unmet conditions, and the later figures are NaN."""
    space = parse_space(SPACE | {"balance": {"objective": "least-mass", "counter_mass_links": [9]}})
    row = evaluate(Job(space, TORQUES), 3, space.designs(4)[3])
    assert row["index"] == 3 and not row["feasible"]
    assert row["reason"].startswith("balance: ") and "Eq. (10)" in row["reason"]
    assert all(math.isnan(row[k]) for k in ("area", "duration", "added_mass"))
    assert set(COLUMNS) <= set(row)


def test_a_design_whose_goal_is_out_of_reach_keeps_its_area_and_says_why():
    """A goal beyond the arm's reach: the balance and the area are computed, the motion's figures are NaN, and the
    reason names the motion step."""
    space = parse_space(SPACE | {"motion": {"goal": [1.2, 0.9]}})
    row = evaluate(Job(space, TORQUES), 0, space.base_values())
    assert not row["feasible"] and row["reason"].startswith("motion: ") and "unreachable" in row["reason"]
    assert row["area"] > 0 and math.isnan(row["duration"]) and row["residual"] < 1e-12


def test_the_robustness_p95_is_the_robustness_analysis_of_the_design():
    """With a [robustness] table, the row's p95 is zrm_pin.robustness's on the design's own motion (the sigmas the
    table leaves out at zrm robustness's usual tolerances)."""
    from zrm_pin import plan
    from zrm_pin.robustness import DEFAULT_TOLERANCES, robustness

    space = parse_space(SPACE | {"robustness": {"n": 4, "sigma_lc": 1e-3, "seed": 2}})
    the_job = job(space)
    row = evaluate(the_job, 0, space.base_values())
    arm = Arm.exact()
    m = plan(arm, (0.5, 0.5), (0.55, 0.9), timing="toppra", tau_max=the_job.tau_max)
    usual = DEFAULT_TOLERANCES
    expected = robustness(arm, m.trajectory, sigma_lc=1e-3, sigma_m=usual.m, sigma_I=usual.I, sigma_l=usual.l, n=4,
                          seed=2, workers=1, linear=False)
    assert row["robustness_p95"] == expected.percentiles["p95"] > 0


def test_a_base_design_that_cannot_size_the_motors_asks_for_them():
    """When the base design's own reference motion cannot be planned (its goal out of reach), the sweep cannot
    size the motors from it: one line says so and asks for [motion] tau_max; given, the sweep runs."""
    from zrm_pin.sweep import SweepError

    with pytest.raises(SweepError) as info:
        job(parse_space(SPACE | {"motion": {"goal": [1.2, 0.9]}}))
    assert "tau_max" in str(info.value) and "\n" not in str(info.value)
    assert job(parse_space(SPACE | {"motion": {"goal": [1.2, 0.9], "tau_max": [0.6, 0.2, 0.4]}})).tau_max == TORQUES


def test_added_inertia_is_the_balanced_sum_of_h_ii_over_uniform_bars_and_negative_for_table_i(table_i_row):
    """Design 0's inertia_sum and baseline_inertia_sum are the traces of Pinocchio's mass matrix (CRBA) of the
    balanced design and of the same links as uniform bars; added_inertia is their difference, negative for Table I
    made exact (its CMs lie nearer the joints than mid-link)."""
    from zrm_pin import TABLE_I
    from zrm_pin.model.design import uniform_links

    row = table_i_row.rows[0]
    q = np.array([0.3, 1.9, 2.6])
    balanced = float(np.trace(Arm(table_i_row.params_of(0)).robot.mass_matrix(q)))
    uniform = float(np.trace(Arm(uniform_links(TABLE_I)).robot.mass_matrix(q)))
    assert row["inertia_sum"] == pytest.approx(balanced, rel=1e-12)
    assert row["baseline_inertia_sum"] == pytest.approx(uniform, rel=1e-12)
    assert row["added_inertia"] == row["inertia_sum"] - row["baseline_inertia_sum"] < 0
    assert row["inertia_ratio"] == pytest.approx(balanced / uniform, rel=1e-12) and row["inertia_ratio"] < 1
    assert row["added_mass"] == 0.0


def test_counter_masses_on_uniform_bars_only_add_inertia():
    """Balanced by counter-masses (least mass, on every link) instead of moved CMs, a design adds mass and its
    added inertia is positive: the counter-masses sit on the uniform bars of the baseline."""
    space = parse_space(SPACE | {"balance": {"objective": "least-mass", "counter_mass_links": list(range(1, 10))}})
    for i, values in enumerate(space.designs(3, seed=1)):
        row = evaluate(Job(space, TORQUES), i, values)
        assert row["added_mass"] > 0 and row["added_inertia"] > 0, row["reason"]
        assert row["added_inertia"] == row["inertia_sum"] - row["baseline_inertia_sum"]


def test_the_readme_defines_every_column_with_its_unit():
    """The README's table of the sweep's columns has one row per column of COLUMNS, in order, with its unit
    ('-' for flags and text)."""
    from ..test_examples import readme_section

    rows = []
    for line in readme_section("The sweep's table").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `") and len(cells) == 3:
            rows.append((cells[0].strip("`"), cells[1]))
    assert rows == [(name, unit or "-") for name, unit in COLUMNS.items()]


def test_the_raster_bounds_hold_the_converged_area_and_depend_on_the_masses_through_the_plane():
    """On designs of the space and on limits of other widths, the raster's bounds hold the converged area; and two
    designs that differ in a mass alone differ in area by more than its error (the plane's normal moves), which is
    why no area is shared between designs."""
    from zrm_pin.sweep.evaluate import _arm, _balanced, area_bounds

    space = parse_space(SPACE)
    values = space.designs(7, 5)
    cases = [(space, v) for v in values[1:]]
    wide = parse_space(SPACE | {"limits": {"alpha1": [0.1, 3.0], "alpha2": [0.3, 2.5], "margin": 0.05}})
    cases.append((wide, values[0]))
    for sp, v in cases:
        arm = _arm(sp, _balanced(sp, v)[1])
        low, high = area_bounds(arm, 2.4)
        area = workspace(arm, 2.4, n=10_000, mesh=sp.mesh).area
        assert 0 < low <= area <= high
    light, heavy = values[0].copy(), values[0].copy()
    light[3], heavy[3] = 0.15, 0.40  # m9 [kg]
    ws = [workspace(_arm(space, _balanced(space, v)[1]), 2.4, n=10_000) for v in (light, heavy)]
    assert abs(ws[0].area - ws[1].area) > 10 * max(w.area_error for w in ws)


def test_a_row_with_bounds_is_the_converged_row_but_for_the_area():
    """evaluate() with the raster's bounds gives the converged row's every figure but the area's, its area the
    middle of the bounds and area_mesh empty; converged, area_mesh is the mesh step used."""
    space = parse_space(SPACE)
    the_job, v = job(space), space.designs(3, 0)[2]
    full, bounded = evaluate(the_job, 2, v), evaluate(the_job, 2, v, "bounds")
    assert {k: x for k, x in full.items() if not k.startswith("area")} == \
           {k: x for k, x in bounded.items() if not k.startswith("area")}
    assert full["area_mesh"] == space.mesh and math.isnan(bounded["area_mesh"])
    assert bounded["area"] - bounded["area_error"] <= full["area"] <= bounded["area"] + bounded["area_error"]
