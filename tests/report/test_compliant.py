"""Tests of zrm_pin.report.compliant: the report's arm on a compliant base, shaping against the reactionless motion."""

from __future__ import annotations

import pytest

from zrm_pin import Arm
from zrm_pin.report.compliant import compliant_section, format_compliant


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    """The section computed once on the exact design, Fig. 7 drawn into a fresh folder."""
    out = tmp_path_factory.mktemp("compliant")
    return out, compliant_section(Arm.exact(), out)


def test_shapers_cut_the_residual_and_the_reactionless_motion_leaves_none(section):
    """ZV cuts the residual by at least 95 % and ZVD by more, each lengthening the move (ZVD twice as much); the
    reactionless motion leaves the base at rest to rounding on all three bases; Table I as printed leaves some."""
    out, c = section
    zv, zvd = c["shapers"]["zv"], c["shapers"]["zvd"]
    assert zv["cut"] >= 0.95 and zvd["cut"] > zv["cut"]
    assert zvd["lengthening"] == pytest.approx(2 * zv["lengthening"], rel=1e-12)
    assert zv["lengthening"] == pytest.approx(c["damped_period"] / 2, rel=1e-12)
    assert all(r["base_residual_attitude"] < 1e-12 for r in c["rows"] if r["motion"] == "reactionless")
    assert c["table_i_reactionless"]["base_residual_attitude"] > 1e-9
    assert all(left > 1 - zv["cut"] for left in zv["mistuned_left"])
    assert c["energy_balance_error"] < 1e-6
    assert (out / "fig7_compliant.png").read_bytes()[:4] == b"\x89PNG"


def test_text_states_the_computed_figures(section):
    """The section's text prints the cut, the mode and every row's residual as computed, and embeds Fig. 7."""
    _, c = section
    text = "\n".join(format_compliant(c))
    assert f"{100 * c['shapers']['zv']['cut']:.2f} %" in text
    assert f"{c['modes']['base_mode_frequencies_hz'][0]:.4g} Hz" in text
    for r in c["rows"]:
        assert f"{r['base_residual_attitude']:.3g}" in text
    assert "fig7_compliant.png" in text
