"""Tests of zrm_pin.report: `zrm reproduce`, the main job."""

from __future__ import annotations

import json

import pytest

from zrm_pin import InputFileError
from zrm_pin.report import reproduce


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """Run the main job once into a fresh folder."""
    out = tmp_path_factory.mktemp("report") / "zrm-report"
    return out, reproduce(out, progress=False)


def test_reproduce_writes_every_file(report):
    """The report folder holds the figures, one page per case, summary.json and report.md, and nothing else."""
    out, _ = report
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(["fig3_reach.png", "fig4_workspace.png", "fig5_cases_exact.png", "fig5_cases_table_i.png",
                            "toppra.png", "summary.json", "report.md"]
                           + [f"motion_{c}.html" for c in ("cartesian", "joint", "reactionless", "toppra")])
    for name in names:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:4] == b"\x89PNG"


def test_summary_has_the_documented_keys(report):
    """summary.json has design, reach, workspace, cases, cases_table_i and timing with their keys."""
    out, summary = report
    s = json.loads((out / "summary.json").read_text())
    assert set(s) >= {"design", "reach", "workspace", "cases", "cases_table_i", "timing"}
    assert set(s["cases"]) == {"cartesian", "joint", "reactionless", "toppra"}
    assert set(s["timing"]) >= {"quintic_duration", "toppra_duration", "toppra_peak_torque_ratio"}
    assert s["cases"]["reactionless"]["peak_base_moment"] == summary["cases"]["reactionless"]["peak_base_moment"]


def test_the_papers_claims_come_out(report):
    """Reactionless is noise-level and the others are not; the 1.6-1.9 rad claim and b = 2.4 are reproduced."""
    _, s = report
    ex = s["cases"]
    assert ex["reactionless"]["peak_base_moment"] < 1e-10 and ex["toppra"]["peak_base_moment"] < 1e-10
    assert ex["cartesian"]["peak_base_moment"] > 1e-2 and ex["joint"]["peak_base_moment"] > 1e-3
    assert all(c["peak_dynamic_base_force"] < 1e-9 for c in ex.values())  # the CM is fixed on every path
    assert s["cases_table_i"]["reactionless"]["peak_base_moment"] > 1e-4  # printed digits are not enough
    (lo, hi), = s["reach"]["q1_start"]
    assert abs(lo - 1.6) < 0.05 and abs(hi - 1.9) < 0.05
    assert s["reach"]["b_paper_in_overlap"]
    assert s["workspace"]["contains"] == {"A": True, "B": True}
    t = s["timing"]
    assert t["toppra_duration"] < t["quintic_duration"] and abs(t["toppra_peak_torque_ratio"] - 1) < 0.005
    for c in ex.values():
        assert c["start_point"] == pytest.approx([0.50, 0.50], abs=1e-6)
        assert c["end_point"] == pytest.approx([0.55, 0.90], abs=1e-4)


def test_report_puts_results_beside_the_paper(report):
    """report.md names the paper's statements and the places where the results differ."""
    out, _ = report
    text = (out / "report.md").read_text()
    for phrase in ("1.6 to 1.9 rad", "Erratum", "unlike the paper", "Table I as printed", "TOPPRA"):
        assert phrase in text


def test_missing_parent_folder_is_refused(tmp_path):
    """A report folder whose parent does not exist is an input-file error, and nothing is created."""
    with pytest.raises(InputFileError, match="does not exist"):
        reproduce(tmp_path / "a" / "b", progress=False)
    assert list(tmp_path.iterdir()) == []
