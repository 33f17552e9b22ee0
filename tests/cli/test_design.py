"""Tests of zrm_pin.cli.design: zrm design, zrm urdf and zrm export."""

from __future__ import annotations

import json

import numpy as np
import pytest

from zrm_pin import TABLE_I, save_params
from zrm_pin.cli import main
from zrm_pin.model.urdf import urdf_string

from ._shared import AB, assert_one_error_line, call, run, table_i_file

#: The paper's motion A to B [m].
AB_POINTS = ((0.5, 0.5), (0.55, 0.9))


def test_design_json_has_the_documented_keys():
    """`zrm design --json` prints the designs and the check with the keys the docs name."""
    out = run("design", "--json", "--configurations", "50")
    assert out.returncode == 0, out.stderr
    s = json.loads(out.stdout)
    assert set(s["table_i"]) >= {"lambda", "h_diagonal", "residual"}
    assert set(s["exact"]) >= {"lc", "residual", "max_change", "lambda"}
    assert s["check"]["configurations"] == 50
    assert s["check"]["max_off_diagonal"] < 1e-12 and s["check"]["max_cm_offset"] < 1e-12
    assert s["table_i"]["residual"] > 1e-5 > s["exact"]["residual"]
    assert s["table_i"]["lambda"][0] == 1.0


def test_design_text_prints_the_table(capsys):
    """`zrm design` prints Table I's layout with the exact design beside it."""
    assert main(["design", "--configurations", "20"]) == 0
    text = capsys.readouterr().out
    assert "lc exact" in text and "-0.2214" in text and "Pinocchio check" in text


def test_urdf_command_writes_the_generator_output(tmp_path):
    """`zrm urdf --out` writes the same file as the generator, and nothing else."""
    params = tmp_path / "p.toml"
    save_params(TABLE_I, params)
    out = tmp_path / "x.urdf"
    assert main(["urdf", "--params", str(params), "--out", str(out)]) == 0
    assert out.read_text() == urdf_string(TABLE_I)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.toml", "x.urdf"]


def test_urdf_command_is_the_urdf_export(tmp_path, capsys):
    """`zrm urdf` writes what `zrm export --format urdf` writes (the file's gear ratios too) and refuses the same."""
    geared = tmp_path / "geared.toml"
    table_i_file(geared, "[motors]\nrotor_inertia = 1e-5\ngear_ratio = [50, 40, 30]\n")
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    assert main(["urdf", "--params", str(geared), "--out", str(a)]) == 0
    assert main(["export", "--format", "urdf", "--params", str(geared), "--out", str(b)]) == 0
    assert a.read_text() == b.read_text()
    assert [f"<mechanicalReduction>{n}" in a.read_text() for n in ("50", "40", "30")] == [True] * 3
    capsys.readouterr()
    for table in ("[payload]\nmass = 0.3\n", "[friction]\ncoulomb = 0.1\n"):
        loaded = tmp_path / "loaded.toml"
        table_i_file(loaded, table)
        rc, _, err = call(["urdf", "--params", str(loaded), "--out", str(tmp_path / "c.urdf")], capsys)
        assert "not the payload" in err or "not the friction" in err, err
        assert "zrm export --format mjcf" in assert_one_error_line(rc, err)
        assert not (tmp_path / "c.urdf").exists()


def test_design_check_states_gravity_at_the_files_g(tmp_path, capsys):
    """`zrm design`'s gravity torques are those of the file's g (Pinocchio at that g agrees); g = 0 says why zero."""
    import dataclasses

    import numpy as np

    from zrm_pin.model.parameter_file import save_params
    from zrm_pin.model.robot import load_robot

    for g in (0.0, 3.7):
        path = tmp_path / f"g{g}.toml"
        save_params(dataclasses.replace(TABLE_I, g=g), path)
        rc, out, err = call(["design", "--params", str(path), "--configurations", "30", "--json"], capsys)
        assert rc == 0, err
        check = json.loads(out)["table_i"]["check"]
        robot = load_robot(dataclasses.replace(TABLE_I, g=g))
        qs = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(30, 3))  # check_balance's draws (seed 0)
        direct = max(float(np.abs(robot.gravity(q)).max()) for q in qs)
        assert check["g"] == g and check["max_gravity_torque_at_g"] == pytest.approx(direct, rel=1e-9, abs=1e-300)
        rc, out, err = call(["design", "--params", str(path), "--configurations", "30"], capsys)
        assert rc == 0, err
        lines = out.splitlines()
        given = lines[next(i for i, line in enumerate(lines) if "max |h_ij|" in line) + 1]
        assert given.startswith("given ") and float(given.split()[3]) == pytest.approx(direct, rel=1e-3, abs=1e-300)
        assert f"N m at g = {g:g} m/s^2" in out
        assert ("zero by construction" in out) == (g == 0)


def test_negative_mass_file_exit_2(tmp_path):
    """A parameter file with a negative mass gives one line naming m3."""
    p = tmp_path / "bad.toml"
    p.write_text("m = [1, 1, -1, 1, 1, 1, 1, 1, 1]\n")
    out = run("design", "--params", str(p))
    assert out.returncode == 2 and "m3" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_design_designs_the_lc_a_file_leaves_out(tmp_path, capsys):
    """`zrm design --params F --write-params OUT` on a file without lc warns that it designs lc by Eq. (10) and
    writes a design that meets it, with the file's l, m, I and g; other commands refuse that file naming lc and
    the command."""
    from zrm_pin import load_params
    from zrm_pin.model.design import unmet_conditions

    given = tmp_path / "no_lc.toml"
    given.write_text("".join(f"{k} = {list(getattr(TABLE_I, k))}\n" for k in ("l", "m", "I")) + "g = 1.62\n")
    out_file = tmp_path / "designed.toml"
    assert main(["design", "--params", str(given), "--configurations", "5", "--write-params", str(out_file)]) == 0
    err = capsys.readouterr().err
    assert "gives no lc: designed from its m and l by Eq. (10)" in err and err.count("\n") == 1, err
    p = load_params(out_file)
    assert (p.l, p.m, p.I, p.g) == (TABLE_I.l, TABLE_I.m, TABLE_I.I, 1.62) and unmet_conditions(p) == []
    assert main(["urdf", "--params", str(given), "--out", str(tmp_path / "x.urdf")]) == 2
    err = capsys.readouterr().err
    assert "has no lc" in err and f"zrm design --params {given} --write-params OUT" in err, err
    assert not (tmp_path / "x.urdf").exists()


def test_design_write_params_writes_the_exact_design(tmp_path):
    """`zrm design --write-params` writes a parameter file that meets Eq. (10) and that the other commands take."""
    from zrm_pin import load_params
    from zrm_pin.model.design import balance_residual

    out_file = tmp_path / "exact.toml"
    out = run("design", "--configurations", "20", "--write-params", str(out_file))
    assert out.returncode == 0, out.stderr
    params = load_params(out_file)
    assert abs(balance_residual(params)).max() < 1e-12
    assert abs(balance_residual(TABLE_I)).max() > 1e-5
    plan = run("plan", *AB, "--params", str(out_file), "--json")
    assert plan.returncode == 0, plan.stderr
    assert json.loads(plan.stdout)["reactionless"] is True


def test_design_payload_places_counter_masses_freely_and_writes_them(tmp_path, capsys):
    """`zrm design --payload 0.5 --objective least-mass --write-params F --json` gives the added mass (the sum of the
    counter-masses, less than the fixed places'), writes the exact design's own links with [[counter_mass]] entries,
    and the file plans a reactionless motion (at most 1e-9 N m)."""
    from zrm_pin import Arm, load_design
    from zrm_pin.motion import plan

    out = tmp_path / "rb.toml"
    rc, text, err = call(["design", "--payload", "0.5", "--objective", "least-mass", "--configurations", "10",
                          "--write-params", str(out), "--json"], capsys)
    assert rc == 0, err
    s = json.loads(text)
    assert s["added_mass"] == pytest.approx(sum(c["mass"] for c in s["counter_masses"]), rel=1e-12)
    assert s["added_mass"] < s["fixed_places"]["added_mass"] / 3
    assert {"link", "mass", "position"} <= set(s["counter_masses"][0])
    d = load_design(out)
    exact = Arm.exact().params
    assert d.links == exact and [c.mass for c in d.counter_masses] == [c["mass"] for c in s["counter_masses"]]
    assert plan(Arm(d.params, payload=d.payload), AB_POINTS[0], AB_POINTS[1]).summary()["peak_base_moment"] <= 1e-9
    rc, text, err = call(["design", "--payload", "0.5", "--configurations", "10"], capsys)
    assert rc == 0 and "what to build" in text and "placed freely (least-mass)" in text, err
    assert f"added mass {s['fixed_places']['added_mass']:.4f} kg" in text


def test_design_payload_least_inertia_keeps_its_budget(capsys):
    """`--objective least-inertia --mass-budget 5` adds at most 5 kg and less sum h_ii than least-mass."""
    runs = {}
    for objective in ("least-inertia", "least-mass"):
        budget = ["--mass-budget", "5"] if objective == "least-inertia" else []
        rc, text, err = call(["design", "--payload", "0.5", "--objective", objective, *budget,
                              "--configurations", "5", "--json"], capsys)
        assert rc == 0, err
        runs[objective] = json.loads(text)
    li, lm = runs["least-inertia"], runs["least-mass"]
    assert li["added_mass"] <= 5 * (1 + 1e-9) and li["mass_budget"] == 5
    assert li["penalty"]["h_sum_after"] < lm["penalty"]["h_sum_after"]


def test_design_payload_keeps_the_bounds_given(capsys):
    """`--counter-mass-links 9 5 1 --counter-mass-reach 9:-0.2:-0.2 1:-0.3:0` puts link 9's counter-mass at W and
    link 1's within its bounds (the links in any order), at no less mass than the free placement."""
    runs = []
    for extra in ([], ["--counter-mass-reach", "9:-0.2:-0.2", "1:-0.3:0"]):
        rc, text, err = call(["design", "--payload", "0.5", "--counter-mass-links", "9", "5", "1", *extra,
                              "--configurations", "5", "--json"], capsys)
        assert rc == 0, err
        runs.append(json.loads(text))
    at = {c["link"]: c["position"] for c in runs[1]["counter_masses"]}
    assert at[9] == -0.2 and -0.3 <= at[1] <= 0.0
    assert runs[1]["added_mass"] >= runs[0]["added_mass"] - 1e-9
    assert "within the bounds given" in runs[1]["statement"]


@pytest.mark.parametrize(("argv", "words"), [
    (["--counter-mass-links", "10"], "more than 9"),
    (["--counter-mass-reach", "9:-0.5:0"], "beyond its reach |s| <= l9 = 0.3 m"),
    (["--counter-mass-at", "9:-0.5"], "beyond its reach |s| <= l9 = 0.3 m"),
    (["--counter-mass-reach", "4:-0.1:0.1"], "bounds link 4, which may not carry a counter-mass"),
    (["--counter-mass-reach", "9:-0.1"], "not LINK:LO:HI"),
    (["--objective", "least-inertia", "--mass-budget", "1"], "takes at least 3.5 kg"),
    (["--counter-mass-at", "9:-0.2", "--objective", "least-mass"], "give one or the other"),
    (["--counter-mass-links", "9"], "also allow counter-masses on"),
    (["--links", "given"], "leave --links out"),
])
def test_design_payload_bad_input_exits_2_writing_nothing(tmp_path, capsys, argv, words):
    """Unknown links, places beyond |s| <= l, a budget below the least mass, clashing options: one line, status 2,
    no file written."""
    out = tmp_path / "rb.toml"
    rc, _, err = call(["design", "--payload", "0.5", *argv, "--write-params", str(out)], capsys)
    assert words in assert_one_error_line(rc, err)
    assert not out.exists()


def test_design_payload_file_without_lc_is_designed_from_scratch(tmp_path, capsys):
    """A file with a payload and no lc is designed by the objective (moved CMs, nothing added), and says so in a
    warning and in the JSON; the file written keeps the file's l, m, I and plans a reactionless motion."""
    from zrm_pin import Arm, load_design
    from zrm_pin.motion import plan

    given = tmp_path / "no_lc.toml"
    given.write_text("".join(f"{k} = {list(getattr(TABLE_I, k))}\n" for k in ("l", "m", "I"))
                     + "[payload]\nmass = 0.5\n")
    out = tmp_path / "designed.toml"
    rc, text, err = call(["design", "--params", str(given), "--configurations", "5", "--json",
                          "--write-params", str(out)], capsys)
    assert rc == 0, err
    s = json.loads(text)
    assert "lc solved with no mass added" in s["lc_solved"] and "gives no lc" in err and s["added_mass"] == 0
    d = load_design(out)
    assert (d.params.l, d.params.m, d.params.I) == (TABLE_I.l, TABLE_I.m, TABLE_I.I) and d.payload is not None
    assert plan(Arm(d.params, payload=d.payload), AB_POINTS[0], AB_POINTS[1]).summary()["peak_base_moment"] <= 1e-9


def test_design_objective_writes_counter_masses_apart_from_the_links(tmp_path, capsys):
    """Without a payload, `--objective least-mass --counter-mass-links ...` writes the uniform links with
    [[counter_mass]] entries; the file loads to the balanced design it printed."""
    from zrm_pin import load_design
    from zrm_pin.model.design import balance, uniform_links

    links = ["1", "2", "3", "5", "6", "7", "8", "9"]
    out = tmp_path / "lm.toml"
    rc, _, err = call(["design", "--objective", "least-mass", "--counter-mass-links", *links, "--configurations", "5",
                       "--write-params", str(out)], capsys)
    assert rc == 0, err
    d = load_design(out)
    b = balance(TABLE_I, "least-mass", [int(j) for j in links])
    assert d.links == uniform_links(TABLE_I) and len(d.counter_masses) == len(b.counter_masses)
    assert np.allclose(d.params.lc, b.params.lc, rtol=1e-12, atol=1e-15)
    assert np.allclose(d.params.m, b.params.m, rtol=1e-12) and np.allclose(d.params.I, b.params.I, rtol=1e-12)


def test_a_rebalanced_file_needs_no_more_counter_masses(tmp_path, capsys):
    """A file `zrm design --payload` wrote, given to `zrm design` again, adds no mass (the fixed places none either)
    and writes the same design back: the same links, payload and [[counter_mass]] entries."""
    from zrm_pin import load_design

    first, second = tmp_path / "rb.toml", tmp_path / "again.toml"
    rc, _, err = call(["design", "--payload", "0.5", "--configurations", "5", "--write-params", str(first)], capsys)
    assert rc == 0, err
    rc, text, err = call(["design", "--params", str(first), "--configurations", "5", "--json",
                          "--write-params", str(second)], capsys)
    assert rc == 0, err
    s = json.loads(text)
    assert s["added_mass"] == 0 and s["counter_masses"] == [] and s["fixed_places"]["added_mass"] == 0
    assert load_design(second) == load_design(first)
