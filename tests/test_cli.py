"""Tests of the zrm command line: outputs, exit codes and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from zrm_pin import TABLE_I
from zrm_pin.cli import main
from zrm_pin.urdf import urdf_string


def run(*args: str) -> subprocess.CompletedProcess:
    """Run ``python -m zrm_pin`` as a user would."""
    return subprocess.run([sys.executable, "-m", "zrm_pin", *args], capture_output=True, text=True, timeout=300)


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
    params.write_text("g = 0.0\n")
    out = tmp_path / "x.urdf"
    assert main(["urdf", "--params", str(params), "--out", str(out)]) == 0
    assert out.read_text() == urdf_string(TABLE_I)
    assert sorted(f.name for f in tmp_path.iterdir()) == ["p.toml", "x.urdf"]


@pytest.mark.parametrize(
    "args",
    [["design", "--params", "/nonexistent/p.toml"], ["design", "--bogus"], ["urdf", "--out", "/nonexistent/dir/x.urdf"],
     ["nosuchcommand"], ["design", "--configurations", "many"]],
)
def test_errors_are_one_line_and_exit_2(args):
    """Bad input exits with status 2 and one line on stderr, no traceback."""
    out = run(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("zrm: error:"), out.stderr
    assert "Traceback" not in out.stderr


def test_negative_mass_file_exit_2(tmp_path):
    """A parameter file with a negative mass gives one line naming m3."""
    p = tmp_path / "bad.toml"
    p.write_text("m = [1, 1, -1, 1, 1, 1, 1, 1, 1]\n")
    out = run("design", "--params", str(p))
    assert out.returncode == 2 and "m3" in out.stderr and len(out.stderr.strip().splitlines()) == 1
