"""Tests of zrm_pin.report.spatial: the report's section on the spatial two-module arm, its numbers against fresh
calls of the library and independent computations."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from PIL import Image

from zrm_pin.errors import ParamsError
from zrm_pin.files import json_text
from zrm_pin.report.spatial import ALTERNATIVES, LINE_DIRECTION, LINE_LENGTH, format_spatial_section, spatial_section
from zrm_pin.spatial.arm import paper_layer_moments, spatial_arm
from zrm_pin.spatial.design import DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE, design_spatial
from zrm_pin.spatial.layers import cm_coefficients, point_on_link9
from zrm_pin.spatial.plan import plan_spatial
from zrm_pin.spatial.replay import mujoco_replay
from zrm_pin.spatial.search import AXES, MOUNTS, SCALES, evaluate, rank


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    """The section computed once, Fig. 8 drawn into a fresh folder, as summary.json stores it."""
    out = tmp_path_factory.mktemp("spatial")
    return out, json.loads(json_text(spatial_section(out)))


@pytest.fixture(scope="module")
def arm():
    """The default spatial arm, designed and homed afresh."""
    return spatial_arm()


@pytest.fixture(scope="module")
def plans(arm, section):
    """The section's line planned afresh both ways (gravity off)."""
    _, sp = section
    return {m: plan_spatial(arm, sp["line"]["goal"], method=m, gravity=False) for m in ("rns", "min-norm")}


def _same_design(row, design):
    axis = np.asarray(design["axis"], dtype=float)
    return (np.allclose(row["axis"], axis / np.linalg.norm(axis), rtol=0, atol=1e-12)
            and (row["mount"], row["scale"]) == (design["mount"], design["scale"]))


def test_the_search_rows_are_fresh_evaluations_ranked(section):
    """The section evaluates the default design and its alternatives, each of the search's grid and differing from
    it in one respect; each row is what a fresh evaluate gives, the rows are in rank's order, the default first."""
    _, sp = section
    default = {"axis": list(DEFAULT_AXIS), "mount": DEFAULT_MOUNT, "scale": DEFAULT_SCALE}
    assert sp["designs"][0] == default and len(sp["designs"]) == 1 + len(ALTERNATIVES) == len(sp["rows"])
    for d in sp["designs"][1:]:
        assert sum(d[k] != default[k] for k in default) == 1
        assert tuple(d["axis"]) in AXES and d["mount"] in MOUNTS and d["scale"] in SCALES
    fresh = rank(evaluate(d["axis"], d["mount"], d["scale"]) for d in sp["designs"])
    assert [json.loads(json_text(c.as_dict())) for c in fresh] == sp["rows"]
    assert _same_design(sp["rows"][0], default) and sp["default_first"] and sp["rows"][0]["reaches"]


def test_the_penalty_is_a_fresh_designs(section):
    """The added and total mass are those of a fresh default design (the total summed over the 18 links), the fixed
    places' penalty that of the design with placement "fixed"; each mount's row likewise, or no balance at all."""
    _, sp = section
    d, pen = design_spatial(), sp["penalty"]
    assert pen["added_mass"] == pytest.approx(d.added_mass, rel=1e-12)
    assert pen["total_mass"] == pytest.approx(sum(d.module1.m) + sum(d.module2.m), rel=1e-12)
    assert pen["fixed_place_added_mass"] == pytest.approx(design_spatial(placement="fixed").added_mass, rel=1e-12)
    assert pen["fixed_place_added_mass"] > pen["added_mass"]
    assert [m["mount"] for m in sp["mounts"]] == list(MOUNTS)
    for row in sp["mounts"]:
        least = design_spatial(mount=row["mount"])
        assert row["added_mass"] == pytest.approx(least.added_mass, rel=1e-12)
        assert row["added_per_module2_mass"] == pytest.approx(least.added_mass / least.mass2, rel=1e-12)
        try:
            fixed = design_spatial(mount=row["mount"], placement="fixed").added_mass
        except ParamsError as exc:
            assert row["fixed_place_added_mass"] is None and row["fixed_place_refusal"] == str(exc)
        else:
            assert row["fixed_place_added_mass"] == pytest.approx(fixed, rel=1e-12) and fixed > row["added_mass"]


def test_the_layers_are_balanced_and_the_paper_arms_are_not(section):
    """The section's layer heights give G_k = sum m_i z_i c_ik = 0 for each module (recomputed from the heights,
    M2 at O2 with module 1); the paper's arm on the nominal stack has the G of a fresh call, not zero."""
    _, sp = section
    d, lay = design_spatial(), sp["layers"]
    c1 = np.vstack([cm_coefficients(d.module1), point_on_link9(d.module1, d.mount)])
    m1 = np.array([*d.module1.m, d.mass2])
    g1 = (m1 * np.array([*lay["heights1"], sp["design"]["mount_height"]])) @ c1
    g2 = (np.array(d.module2.m) * np.array(lay["heights2"])) @ cm_coefficients(d.module2)
    assert np.abs(g1).max() <= 1e-12 and np.abs(g2).max() <= 1e-12
    assert np.allclose(lay["G1"], g1, rtol=0, atol=1e-12) and np.allclose(lay["G2"], g2, rtol=0, atol=1e-12)
    paper = paper_layer_moments()
    assert np.allclose(lay["paper_arm_nominal_G"], paper, rtol=1e-12, atol=0) and np.abs(paper).max() > 1e-3


def test_the_rns_line_pushes_nothing_and_min_norm_does(arm, section, plans):
    """The line is 0.1 m from home mostly along z; the section's peak base moments and forces are those of fresh
    plans on it: rns at most 1e-9 N m and N, min-norm's moment orders of magnitude larger, its force still none."""
    _, sp = section
    line = sp["line"]
    u = np.asarray(LINE_DIRECTION) / np.linalg.norm(LINE_DIRECTION)
    assert np.allclose(line["goal"], arm.home.tip + LINE_LENGTH * u, rtol=0, atol=1e-15) and abs(u[2]) > 0.9
    for method, plan in plans.items():
        s = plan.summary()
        for key in ("peak_base_moment", "peak_base_force", "tip_line_error"):
            assert line[method][key] == pytest.approx(s[key], rel=1e-6, abs=1e-15)
    rns, mn = line["rns"], line["min-norm"]
    assert rns["peak_base_moment"] <= 1e-9 and rns["peak_base_force"] <= 1e-9 and rns["reactionless"]
    assert mn["peak_base_moment"] > 1e-3 and mn["peak_base_moment"] > 1e6 * rns["peak_base_moment"]
    assert mn["peak_base_force"] <= 1e-9 and not mn["reactionless"]


def test_the_replay_is_that_of_the_fresh_plans(section, arm, plans):
    """The section's MuJoCo replay of each line is the replay of the line planned afresh: the rns line's closures
    closed, CM at O and momentum zero to the replay's accuracy, far below the min-norm line's."""
    _, sp = section
    for method, plan in plans.items():
        fresh = mujoco_replay(arm, plan)
        for key, value in fresh.items():
            assert sp["replay"][method][key] == pytest.approx(value, rel=1e-6, abs=1e-15)
    rns, mn = sp["replay"]["rns"], sp["replay"]["min-norm"]
    assert rns["max_closure_gap"] <= 1e-12 and rns["max_cm_offset"] <= 1e-12 and rns["peak_linear_momentum"] <= 1e-12
    assert mn["peak_angular_momentum"] > 1e-3 and rns["peak_angular_momentum"] <= 1e-8 * mn["peak_angular_momentum"]


def test_the_text_states_the_computed_figures(section):
    """The text prints each row, the penalty, both lines' moments and the replay as computed and embeds Fig. 8,
    which is a PNG at least 1600 px wide."""
    out, sp = section
    text = "\n".join(format_spatial_section(sp))
    for r in sp["rows"]:
        assert f"| {r['added_mass']:.3f} | {r['admissible_lines']}/{r['lines']} | {r['min_sigma_square']:.3g} |" in text
    pen = sp["penalty"]
    assert f"{pen['added_mass']:.3f} kg of counter-mass" in text and f"{pen['total_mass']:.3f} kg in all" in text
    assert f"{pen['fixed_place_added_mass']:.3f}" in text
    for m in sp["mounts"]:
        fixed = m["fixed_place_added_mass"]
        assert (f"| {m['mount']:g} | {m['added_mass']:.3f} | {m['added_per_module2_mass']:.3f} | "
                + ("cannot balance it |" if fixed is None else f"{fixed:.3f} |")) in text
    for method in ("rns", "min-norm"):
        assert f"| {method} | {sp['line'][method]['peak_base_moment']:.3g} |" in text
    assert f"{sp['replay']['min-norm']['peak_angular_momentum']:.3g}" in text
    assert "ranks first here too" in text and "no moment into the base" in text
    assert "(fig8_spatial.png)" in text
    with Image.open(out / sp["figure"]) as img:
        assert img.format == "PNG" and img.width >= 1600


def test_the_text_says_when_an_answer_does_not_hold(section):
    """Were the default design not first, or the rns line not reactionless, the text would say so."""
    _, sp = section
    worse = copy.deepcopy(sp)
    worse["default_first"] = False
    worse["line"]["rns"]["reactionless"] = False
    text = "\n".join(format_spatial_section(worse))
    assert "does NOT rank first" in text and "NOT reactionless" in text and "ranks first here too" not in text


def test_the_report_holds_the_section(report):
    """zrm reproduce puts the section into summary.json and report.md, with Fig. 8 in the folder."""
    out, s = report
    assert s["spatial"]["default_first"] and (out / "fig8_spatial.png").is_file()
    text = (out / "report.md").read_text()
    assert "## Beyond the paper: the spatial arm, two modules in series" in text
    assert text.index("compliant base") < text.index("the spatial arm, two modules")
