"""Tests of zrm_pin.report.build: `zrm reproduce`, the main job, and its build-and-swap of the report folder."""

from __future__ import annotations

import json
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from zrm_pin import InputFileError
from zrm_pin.cases import CASES
from zrm_pin.report import COMPARISON_PAGE, FIGURES, report_files, reproduce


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
