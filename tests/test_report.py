"""Tests of zrm_pin.report: `zrm reproduce`, the main job."""

from __future__ import annotations

import json
import math
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from zrm_pin import TABLE_I, Arm, InputFileError, analytic
from zrm_pin.cases import CASES, build_case
from zrm_pin.model.hardware import FloatingBase
from zrm_pin.model.robot import load_robot
from zrm_pin.planning.kinematics import forward_kinematics
from zrm_pin.report import COMPARISON_PAGE, FIGURES, format_summary, report_files, reproduce, simulation_csv
from zrm_pin.simulation import simulate

#: A number as the report prints it: 0.484, 1.2e-05, 4.7e+12 (integers are counts, equation and figure numbers).
NUMBER = re.compile(r"(?<![\w.])-?(?:\d+\.\d+(?:e[-+]?\d+)?|\d+e[-+]?\d+)(?![\w.])")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """Run the main job once into a fresh folder."""
    out = tmp_path_factory.mktemp("report") / "zrm-report"
    return out, reproduce(out, progress=False)


def _numbers(value):
    """Yield every number in a JSON value: its numbers, and the numbers written in its strings."""
    if isinstance(value, bool):
        return
    if isinstance(value, (int, float)):
        yield float(value)
    elif isinstance(value, str):
        yield from (float(m) for m in NUMBER.findall(value))
    elif isinstance(value, dict):
        for v in value.values():
            yield from _numbers(v)
    elif isinstance(value, (list, tuple)):
        for v in value:
            yield from _numbers(v)


def _half_unit(token: str) -> float:
    """Return half a unit in the last printed digit of a number token."""
    mantissa, _, exponent = token.lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def test_reproduce_writes_every_file(report):
    """The report folder holds the figures, one page per case, summary.json and report.md, and nothing else."""
    out, _ = report
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([*FIGURES, "summary.json", "report.md", COMPARISON_PAGE]
                           + [f"motion_{c}.html" for c in CASES])
    for name in names:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_summary_has_the_documented_keys(report):
    """summary.json has design, reach, workspace, cases, cases_table_i and timing with their keys."""
    out, summary = report
    s = json.loads((out / "summary.json").read_text())
    assert set(s) >= {"design", "appendix", "reach", "workspace", "cases", "cases_table_i", "timing", "paper"}
    assert set(s["cases"]) == set(CASES) == set(s["cases_table_i"])
    assert set(s["timing"]) >= {"quintic_duration", "toppra_duration", "toppra_peak_torque_ratio",
                                "simulated_peak_torque_ratio", "torque_limit", "overrun", "held"}
    assert s["cases"]["reactionless"]["peak_base_moment"] == summary["cases"]["reactionless"]["peak_base_moment"]


def test_the_papers_claims_come_out(report):
    """Reactionless is noise-level and cases 1 and 2 are not; the 1.6-1.9 rad claim and b = 2.4 are reproduced."""
    _, s = report
    ex = s["cases"]
    for name in ("reactionless", "toppra", "toppra-held"):
        assert ex[name]["peak_base_moment"] < 1e-10
    assert ex["cartesian"]["peak_base_moment"] > 1e-2 and ex["joint"]["peak_base_moment"] > 1e-2
    assert all(c["peak_dynamic_base_force"] < 1e-9 for c in ex.values())  # the CM is fixed on every path
    assert s["cases_table_i"]["reactionless"]["peak_base_moment"] > 1e-4  # printed digits are not enough
    (lo, hi), = s["reach"]["q1_start"]
    paper_lo, paper_hi = s["paper"]["q1_start"]
    assert abs(lo - paper_lo) < 0.05 and abs(hi - paper_hi) < 0.05
    assert s["reach"]["b_paper_in_overlap"] and s["reach"]["b_paper_connected"]
    w = s["workspace"]
    assert w["piece"]["A"] is not None and w["piece"]["A"] == w["piece"]["B"]  # one piece: a motion joins them
    assert sum(p["area"] for p in w["pieces"]) >= w["area"] - w["area_error"]  # pieces may overlap, never undercount
    assert w["raster_area"] > w["area"]  # the raster counts boundary cells whole
    t = s["timing"]
    assert t["toppra_duration"] < t["quintic_duration"] and abs(t["toppra_peak_torque_ratio"] - 1) < 0.005
    for c in ex.values():
        assert c["start_point"] == pytest.approx(s["paper"]["start"], abs=1e-6)
        assert c["end_point"] == pytest.approx(s["paper"]["goal"], abs=1e-4)


def test_simulated_torque_ratios_are_the_runs(report):
    """The closed-loop torque ratios are the simulated peak torques over the limits, and only toppra-held keeps them."""
    _, s = report
    t, ex = s["timing"], s["cases"]
    limit = np.asarray(t["torque_limit"])
    for name, key in (("toppra", "simulated_peak_torque_ratio"), ("toppra-held", "held_simulated_peak_torque_ratio")):
        assert t[key] == pytest.approx(np.max(np.asarray(ex[name]["peak_torque"]) / limit), rel=1e-12)
    assert t["simulated_peak_torque_ratio"] > 1 + t["held"]["tolerance"] >= t["held_simulated_peak_torque_ratio"]
    assert ex["toppra-held"]["duration"] >= ex["toppra"]["duration"]


def test_the_simulated_ratio_is_printed_wherever_the_limit_is(report):
    """report.md and the console table state the closed-loop torque ratio of TOPPRA and of the held timing."""
    out, s = report
    text, console = (out / "report.md").read_text(), format_summary(s)
    t = s["timing"]
    for ratio in (t["simulated_peak_torque_ratio"], t["held_simulated_peak_torque_ratio"]):
        assert f"{ratio:.4f}" in text and f"{ratio:.4f}" in console


def test_report_puts_results_beside_the_paper(report):
    """report.md names the paper's statements and the places where the results differ, and says what each case is."""
    out, _ = report
    text = (out / "report.md").read_text()
    for phrase in ("1.6 to 1.9 rad", "Erratum", "unlike the paper", "Table I as printed", "TOPPRA",
                   "Where the overrun comes from"):
        assert phrase in text
    for name in CASES:
        assert f"- **{name}**: " in text


def test_report_embeds_every_figure_and_explains_the_pages(report):
    """report.md embeds each PNG of the folder as an image and tells how to open each motion page."""
    out, _ = report
    text = (out / "report.md").read_text()
    embedded = re.findall(r"!\[[^\]]+\]\(([^)]+)\)", text)
    assert sorted(embedded) == sorted(p.name for p in out.glob("*.png"))
    assert "browser" in text and "no server" in text and "#t=" in text
    for page in out.glob("*.html"):
        assert f"`{page.name}`" in text


def test_every_number_in_the_report_is_in_the_summary(report):
    """Each decimal number report.md prints is a number of summary.json at its printed precision (or in ms or %)."""
    out, _ = report
    text = (out / "report.md").read_text()
    known = np.array(sorted(set(_numbers(json.loads((out / "summary.json").read_text())))))
    missing = []
    for token in NUMBER.findall(text):
        x, tol = float(token), _half_unit(token) * (1 + 1e-9)
        if not any(np.any(np.abs(known * scale - x) <= tol) for scale in (1.0, 1e3, 1e2)):
            missing.append(token)
    assert not missing, f"numbers in report.md that summary.json does not hold: {missing}"


def test_computed_claims_match_independent_computations(report):
    """B's largest q1 is the brute-force largest q1 at B; the Appendix agreement is the brute-force one."""
    _, s = report
    arm = Arm.exact()
    # brute force: sweep q1; the tip l1 e(q1) - l5 e(q2) - l9 e(q3) then leaves a two-link problem in closed form
    l1, l5, l9 = arm.params.l[0], arm.params.l[4], arm.params.l[8]
    goal = np.asarray(s["paper"]["goal"])
    q1 = np.linspace(-np.pi, np.pi, 200_001)
    w = l1 * np.column_stack([np.cos(q1), np.sin(q1)]) - goal  # = l5 e(q2) + l9 e(q3)
    r = np.hypot(w[:, 0], w[:, 1])
    cos_in = (r**2 + l5**2 - l9**2) / (2 * r * l5)
    ok = np.abs(cos_in) <= 1
    best = -math.inf
    for sign in (1, -1):
        q2 = np.arctan2(w[:, 1], w[:, 0]) + sign * np.arccos(np.clip(cos_in, -1, 1))
        rest = (w - l5 * np.column_stack([np.cos(q2), np.sin(q2)])) / l9
        q = np.column_stack([q1, q2, np.arctan2(rest[:, 1], rest[:, 0])])
        good = ok & np.asarray(arm.limits.admits(q))
        np.testing.assert_allclose(forward_kinematics(arm, q[good]), np.broadcast_to(goal, (good.sum(), 2)),
                                   atol=1e-12)
        best = max([best, *q1[good]])
    assert s["reach"]["goal_q1_max"] == pytest.approx(best, abs=2 * np.pi / 200_000)  # the sweep's step
    # the Appendix check, redone here on other states
    robot, rng = load_robot(TABLE_I), np.random.default_rng(7)
    worst = 0.0
    for q in rng.uniform(-np.pi, np.pi, (50, 3)):
        worst = max(worst, float(np.abs(robot.mass_matrix(q) - analytic.mass_matrix(TABLE_I, q)).max()))
    assert worst < 1e3 * max(s["appendix"]["max_dH"], np.finfo(float).eps)


def test_joint_and_cartesian_cases_share_their_end_configurations(report):
    """In the summary case 2 starts and ends on the pose constants of case 1 (only the path differs)."""
    _, s = report
    for key in ("cases", "cases_table_i"):
        c1, c2 = s[key]["cartesian"], s[key]["joint"]
        assert (c2["b_start"], c2["b_goal"]) == pytest.approx((c1["b_start"], c1["b_goal"]), abs=1e-12)


def test_missing_parent_folder_is_refused(tmp_path):
    """A report folder whose parent does not exist is an input-file error, and nothing is created."""
    with pytest.raises(InputFileError, match="does not exist"):
        reproduce(tmp_path / "a" / "b", progress=False)
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------- hardening: the report folder

def _tree(folder: Path) -> dict[str, bytes]:
    """Every file of a folder, by name, with its bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_two_runs_give_byte_identical_files(report, tmp_path):
    """A second run, into another folder that holds a stale report, replaces it whole with the same bytes."""
    out, _ = report
    second = tmp_path / "elsewhere" / "report-2"
    shutil.copytree(out, second)
    (second / "summary.json").write_text("{}")  # stale: must not survive
    (second / "fig3_reach.png").unlink()
    reproduce(second, progress=False)
    first, again = _tree(out), _tree(second)
    assert sorted(again) == sorted(first)
    differ = [name for name in first if first[name] != again[name]]
    assert not differ, f"files that differ between two runs: {differ}"
    assert sorted(p.name for p in second.parent.iterdir()) == ["report-2"]


@pytest.mark.parametrize(("signame", "after"), [("SIGTERM", "fig3_reach.png"), ("SIGHUP", "fig4_workspace.png"),
                                                ("SIGINT", "fig3_reach.png")])
def test_an_interrupted_run_leaves_the_old_report_intact(report, tmp_path, signame, after):
    """A signal after some new figures exist: one line, 128 + signum, the old report byte-for-byte, no leftovers."""
    out, _ = report
    target = tmp_path / "zrm-report"
    shutil.copytree(out, target)
    before = _tree(target)
    proc = subprocess.Popen([sys.executable, "-m", "zrm_pin", "reproduce", "--out", str(target)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        while not list(tmp_path.glob(f".zrm-report.*.part/{after}")):  # the new build has written that figure
            assert proc.poll() is None, "the run ended before it wrote " + after
            time.sleep(0.02)
        proc.send_signal(getattr(signal, signame))
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 128 + getattr(signal, signame) and err == f"zrm: interrupted ({signame})\n", err
    assert _tree(target) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["zrm-report"]


def test_a_folder_with_other_files_is_refused_before_any_work(tmp_path, monkeypatch):
    """A report folder that holds a file the report does not write is refused at once, and left as it was."""
    import zrm_pin.report.design as report_module

    def no_work(*args, **kwargs):
        raise AssertionError("reproduce started working on a folder it must refuse")
    monkeypatch.setattr(report_module, "design_summary", no_work)
    target = tmp_path / "zrm-report"
    target.mkdir()
    (target / "summary.json").write_text("old")
    (target / "my notes.txt").write_text("mine")
    with pytest.raises(InputFileError, match="my notes.txt"):
        reproduce(target, progress=False)
    assert _tree(target) == {"my notes.txt": b"mine", "summary.json": b"old"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["zrm-report"]


def test_report_files_are_what_a_run_writes(report):
    """report_files() names exactly the files of a report folder (the names an old report may hold)."""
    out, _ = report
    assert report_files() == {p.name for p in out.iterdir()}


def test_the_real_arm_section_holds_what_issue_13_requires(report):
    """The report's real arm: the payload breaks the motion and re-balancing restores it; the motor-aware plane is
    reactionless where the naive plane is not; exact friction compensation cuts the moment."""
    out, s = report
    ra = s["real_arm"]
    p, mo, f = ra["payload"], ra["motors"], ra["friction"]
    assert not p["reactionless"] and p["peak_base_moment"] > 1e-3
    assert p["rebalanced_reactionless"] and p["rebalanced_peak_base_moment"] <= 1e-9
    assert mo["aware_peak_base_moment"] <= 1e-9 < 1e-3 < mo["naive_peak_base_moment"]
    assert f["cases"]["compensated"]["peak_base_moment"] < f["cases"]["uncompensated"]["peak_base_moment"] / 10
    assert "## Beyond the paper: the real arm" in (out / "report.md").read_text()


def test_the_reaction_null_space_section_holds_what_issue_14_requires(report):
    """Arms that are not decoupled: the RNS plans are reaction-free (quintic and TOPPRA) where the plane's are not;
    reaction-free feedback reaches the goal without loading the base, on the nominal and the heavier plant."""
    _, s = report
    nd = s["not_decoupled"]
    for p in nd["plans"].values():
        assert p["rns"] <= 1e-9 and p["rns_toppra"] <= 1e-9 < 1e-6 < p["plane"]
    for c in (nd["controllers"], nd["controllers_mass_error"]):
        assert c["reaction_free"]["peak_base_moment"] <= 1e-8 < 1e-3 < c["computed_torque"]["peak_base_moment"]
    assert nd["controllers"]["reaction_free"]["goal_tip_error"] <= 1e-5


def test_simulation_csv_headers_state_their_units_and_the_columns_are_the_run():
    """Every header of simulation_csv is ``name [unit]`` with its quantity's SI unit (a floating base's pose and the
    inertial tip too), and each column read back by its name is the run's samples."""
    arm = Arm.exact(gravity=False).with_base(FloatingBase(100.0, 10.0))
    res = simulate(arm, build_case("cartesian", arm, duration=0.3).trajectory)
    lines = simulation_csv(res).splitlines()
    parsed = [re.fullmatch(r"([a-z_0-9]+) \[([^\]]+)\]", h) for h in lines[0].split(",")]
    assert all(parsed), lines[0]
    units = {p.group(1): p.group(2) for p in parsed}
    expected = {"t": "s", "q": "rad", "q_ref": "rad", "qd": "rad/s", "qdd": "rad/s^2", "tau": "N m", "f": "N",
                "n": "N m", "closure_gap": "m", "base_": "m", "base_theta": "rad", "tip_": "m"}
    for name, unit in units.items():
        key = name if name in expected else name.rstrip("123xyz")
        assert unit == expected[key], (name, unit)
    data = np.loadtxt(lines[1:], delimiter=",")
    column = {p.group(1): data[:, i] for i, p in enumerate(parsed)}
    np.testing.assert_allclose(column["q_ref1"], res.q_ref[:, 0], rtol=1e-11)
    np.testing.assert_allclose(column["nz"], res.wrench[:, 5], rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(column["base_theta"], res.base_pose[:, 2], rtol=1e-11, atol=1e-20)
    np.testing.assert_allclose(column["tip_y"], res.inertial_tip[:, 1], rtol=1e-11)
