"""Tests of zrm_pin.cli.compliant: zrm simulate and zrm view on --base compliant."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import zrm_pin

from ._shared import assert_one_error_line, call


def test_simulate_compliant_json_has_the_residuals_and_modes(tmp_path, capsys):
    """`zrm simulate --base compliant --json` gives the residuals and the base's modes; the CSV has the base pose and
    the PNG is written."""
    csv, png = tmp_path / "c.csv", tmp_path / "c.png"
    rc, out, err = call(["simulate", "--base", "compliant", "--case", "cartesian", "--json", "--csv", str(csv),
                         "--png", str(png)], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert set(s) >= {"base_residual_attitude", "base_residual_translation", "base_residual_energy", "tip_residual",
                      "base_mode_frequencies_hz", "base_mode_damping_ratios", "settle"}
    assert s["base_residual_attitude"] > 1e-5 and s["base_pinned"]
    assert s["base_residual_translation"] < 1e-12
    assert csv.read_text().splitlines()[0].startswith("t [s],base_x [m],base_y [m],base_theta [rad]")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_shaper_compares_with_the_unshaped_motion(capsys):
    """`--shaper zv` runs the shaped motion and the unshaped one: the cut is at least 95 %, the move longer by the
    shaper's length, the unshaped residual beside it."""
    rc, out, err = call(["simulate", "--base", "compliant", "--case", "cartesian", "--shaper", "zv", "--json"], capsys)
    assert rc == 0, err
    s = json.loads(out)
    assert s["residual_cut"] >= 0.95
    assert s["duration"] == pytest.approx(s["unshaped"]["duration"] + s["shaper_length"])
    assert s["base_residual_attitude"] <= 0.05 * s["unshaped"]["base_residual_attitude"]
    assert s["shaper_frequency_hz"] == pytest.approx(s["base_mode_frequencies_hz"][0])


def test_three_stiffnesses_put_the_base_on_translational_springs(capsys):
    """`--base-stiffness K KX KY` unpins the base: three modes, and the console says the springs."""
    rc, out, err = call(["simulate", "--base", "compliant", "--case", "reactionless", "--base-stiffness", "1000",
                         "4e4", "4e4", "--base-damping", "3", "20", "20", "--settle", "0.2"], capsys)
    assert rc == 0, err
    assert "KX, KY = 4e+04, 4e+04 N/m" in out
    assert out.count("Hz") >= 1 and "pinned" not in out


def test_overdamped_base_is_run_and_said(capsys):
    """A damping past critical runs, with one warning line saying the base is overdamped."""
    rc, out, err = call(["simulate", "--base", "compliant", "--case", "reactionless", "--base-damping", "500",
                         "--settle", "0.2"], capsys)
    assert rc == 0, err
    assert err.count("zrm: warning:") == 1 and "overdamped" in err


@pytest.mark.parametrize(("argv", "message"), [
    (["--base", "compliant", "--base-stiffness", "0"], "base stiffness K = 0 must be finite and > 0"),
    (["--base", "compliant", "--base-stiffness", "-10"], "base stiffness K = -10 must be finite and > 0"),
    (["--base", "compliant", "--base-inertia", "0"], "base.inertia = 0 must be > 0"),
    (["--base", "compliant", "--settle", "0"], "settle time = 0 must be finite and > 0"),
    (["--shaper", "zv"], "--shaper describes a compliant base; add --base compliant"),
    (["--base", "floating", "--base-stiffness", "100"], "--base-stiffness describes a compliant base"),
    (["--base", "compliant", "--base-stiffness", "1", "2"], "takes 1 value (rotational) or 3"),
    (["--base", "compliant", "--base-damping", "1", "2", "3"], "damp translational springs"),
    (["--base", "compliant", "--floating-control", "fixed"], "--floating-control is for a fixed or a floating base"),
    (["--base", "compliant", "--base-damping", "500", "--shaper", "zv"], "overdamped"),
])
def test_bad_input_is_one_error_line(argv, message, capsys):
    """Bad compliant-base input: one `zrm: error:` line naming it, status 2, no traceback."""
    rc, _, err = call(["simulate", "--case", "cartesian", *argv], capsys)
    assert message in assert_one_error_line(rc, err)


def test_view_html_draws_the_base_swaying_magnified(tmp_path, capsys):
    """`zrm view --base compliant --html` writes the page, its title giving the peak rotation and the magnification."""
    page = tmp_path / "v.html"
    rc, out, err = call(["view", "--base", "compliant", "--case", "cartesian", "--html", str(page), "--settle",
                         "0.5"], capsys)
    assert rc == 0, err
    text = page.read_text()
    assert "compliant base, peak attitude" in text and "drawn x" in text


def test_urdf_arm_has_no_compliant_base(capsys):
    """`--base compliant` is the planar arm's: with --urdf it is one error line naming the bases there are."""
    urdf = str(Path(zrm_pin.__file__).parent / "data" / "zrm.urdf")
    rc, _, err = call(["simulate", "--urdf", urdf, "--from", "0", "0", "0", "--to", "0.1",
                       "0.1", "0.1", "--base", "compliant"], capsys)
    assert "'compliant' is not one of fixed, floating" in assert_one_error_line(rc, err)


def test_help_states_the_compliant_options(capsys):
    """`zrm simulate --help` lists the compliant base's options with their units and defaults."""
    rc, out, _ = call(["simulate", "--help"], capsys)
    assert rc == 0
    flat = " ".join(out.split())
    for text in ("--base-stiffness", "N m/rad", "--base-damping", "--settle", "--shaper {zv,zvd}"):
        assert text in flat
