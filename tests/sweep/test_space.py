"""Tests of zrm_pin.sweep.space: the space file, its refusals, and the seeded draws."""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np
import pytest

from zrm_pin import TABLE_I
from zrm_pin.errors import InputFileError, ZrmError
from zrm_pin.model.parameters import save_params
from zrm_pin.sweep.space import MAX_SPACE_BYTES, VARIABLES, Space, SweepError, load_space, parse_space

ISSUE_SPACE = """
[vary]                  # name = [low, high]; names as in a parameter file
l1 = [0.40, 0.60]       # lengths tied to l1 by a parallelogram follow it
l5 = [0.36, 0.56]
l9 = [0.25, 0.40]
m9 = [0.15, 0.40]       # m1..m9, I1..I9, l1..l9, payload
"""


def _write(folder, text: str, name: str = "space.toml") -> str:
    path = os.path.join(folder, name)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return path


@pytest.fixture()
def space(tmp_path) -> Space:
    return load_space(_write(tmp_path, ISSUE_SPACE))


def test_the_issue_s_space_reads_with_table_i_and_the_paper_s_motion(space):
    """The issue's example reads: its four variables in order, Table I for the rest, the paper's A to B."""
    assert space.variables == ("l1", "l5", "l9", "m9")
    assert space.base == TABLE_I
    assert space.ranges["l5"] == (0.36, 0.56)
    assert space.motion.start == (0.50, 0.50) and space.motion.goal == (0.55, 0.90)
    assert space.motion.tau_max is None and space.robustness is None


def test_design_0_is_the_base_and_the_others_lie_in_their_ranges(space):
    """Row 0 of the draws is the base design's values; every other row lies inside the ranges."""
    x = space.designs(64, seed=3)
    np.testing.assert_array_equal(x[0], [TABLE_I.l[0], TABLE_I.l[4], TABLE_I.l[8], TABLE_I.m[8]])
    low = np.array([space.ranges[v][0] for v in space.variables])
    high = np.array([space.ranges[v][1] for v in space.variables])
    assert np.all((x[1:] >= low) & (x[1:] <= high))
    assert len(np.unique(x[1:], axis=0)) == 63


def test_design_i_depends_on_the_seed_and_i_alone(space):
    """The first designs of a longer sweep are those of a shorter one, bit for bit; another seed draws others."""
    short, long = space.designs(5, seed=11), space.designs(37, seed=11)
    np.testing.assert_array_equal(short, long[:5])
    other = space.designs(5, seed=12)
    np.testing.assert_array_equal(other[0], short[0])
    assert not np.any(np.all(other[1:] == short[1:], axis=1))


def test_the_draws_fill_the_space_like_a_low_discrepancy_sequence(space):
    """Scrambled Sobol points: each variable's 256 draws fall 64 into each quarter of its range (a Sobol
    property at a power of 2 that random draws hold with a probability of about 1e-4)."""
    x = space.designs(257, seed=0)[1:]
    for j, v in enumerate(space.variables):
        lo, hi = space.ranges[v]
        quarters = np.floor(4 * (x[:, j] - lo) / (hi - lo)).astype(int)
        assert np.bincount(quarters, minlength=4).tolist() == [64, 64, 64, 64]


def test_lengths_tied_by_a_parallelogram_follow_their_lead(space):
    """Setting l1 moves l4 and l6, l5 moves l8; masses change alone; the CMs stay the base's."""
    p, payload = space.params_of([0.55, 0.40, 0.33, 0.3])
    assert p.l[0] == p.l[3] == p.l[5] == 0.55
    assert p.l[4] == p.l[7] == 0.40 and p.l[8] == 0.33
    assert p.l[2] == p.l[6] == TABLE_I.l[2] and p.l[1] == TABLE_I.l[1]
    assert p.m[8] == 0.3 and p.m[:8] == TABLE_I.m[:8] and p.I == TABLE_I.I and p.lc == TABLE_I.lc
    assert payload is None


def test_l3_moves_l7_and_payload_and_inertias_are_variables(tmp_path):
    """l3 moves l7; a payload range gives the design a payload of that mass; I2 is set alone."""
    s = load_space(_write(tmp_path, "[vary]\nl3 = [0.1, 0.3]\npayload = [0.0, 1.0]\nI2 = [0.001, 0.01]\n"))
    assert s.variables == ("l3", "I2", "payload")
    p, payload = s.params_of([0.25, 0.005, 0.7])
    assert p.l[2] == p.l[6] == 0.25 and p.I[1] == 0.005 and payload.mass == 0.7
    assert s.params_of([0.25, 0.005, 0.0])[1] is None


BAD_SPACES = [
    ("empty range", "[vary]\nl1 = [0.5, 0.5]\n", "empty range"),
    ("inverted range", "[vary]\nm9 = [0.4, 0.15]\n", "inverted"),
    ("unknown variable", "[vary]\nq7 = [0.1, 0.2]\n", "not a design variable"),
    ("a tied length", "[vary]\nl4 = [0.4, 0.6]\n", "vary l1"),
    ("a CM", "[vary]\nlc1 = [-0.3, -0.1]\n", "solved by the balance"),
    ("not a range", "[vary]\nl1 = 0.5\n", "not a range"),
    ("three numbers", "[vary]\nl1 = [0.4, 0.5, 0.6]\n", "not a range"),
    ("text in a range", "[vary]\nl1 = [\"a\", 0.6]\n", "not a finite number"),
    ("a negative mass", "[vary]\nm2 = [-1.0, 1.0]\n", "must be positive"),
    ("a negative payload", "[vary]\npayload = [-1.0, 1.0]\n", "negative"),
    ("no variable", "[vary]\n", "names no variable"),
    ("no vary table", "[motion]\nduration = 1.0\n", "names no variable"),
    ("unknown key", "foo = 1\n[vary]\nl1 = [0.4, 0.6]\n", "unknown key 'foo'"),
    ("unknown motion key", "[vary]\nl1 = [0.4, 0.6]\n[motion]\nspeed = 2\n", "unknown key 'speed'"),
    ("bad torques", "[vary]\nl1 = [0.4, 0.6]\n[motion]\ntau_max = [1, 0, 1]\n", "motion.tau_max"),
    ("bad limits", "[vary]\nl1 = [0.4, 0.6]\n[limits]\nalpha1 = [2.0, 1.0]\n", "[limits]"),
    ("bad objective", "[vary]\nl1 = [0.4, 0.6]\n[balance]\nobjective = \"lightest\"\n", "balance.objective"),
    ("bad mesh", "[vary]\nl1 = [0.4, 0.6]\n[workspace]\nmesh = 0.0001\n", "workspace.mesh"),
    ("bad robustness", "[vary]\nl1 = [0.4, 0.6]\n[robustness]\nn = 0\n", "robustness.n"),
    ("vary not a table", "vary = 3\n", "not a table"),
    ("not TOML", "[vary\nl1 = ", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "needle"), [case[1:] for case in BAD_SPACES], ids=[c[0] for c in BAD_SPACES])
def test_a_bad_space_is_a_one_line_error_naming_it(tmp_path, text, needle):
    """Each malformed space is refused by one line that names the problem (and the file)."""
    path = _write(tmp_path, text)
    with pytest.raises(ZrmError) as info:
        load_space(path)
    message = str(info.value)
    assert needle in message and "\n" not in message and "Traceback" not in message


def test_the_base_file_is_read_relative_to_the_space_file(tmp_path, monkeypatch):
    """base = "arm.toml" is read from the space file's folder (whatever the current folder) and is design 0."""
    arm = replace(TABLE_I, m=(*TABLE_I.m[:8], 0.31))
    save_params(arm, tmp_path / "arm.toml")
    monkeypatch.chdir(os.path.dirname(tmp_path))
    s = load_space(_write(tmp_path, "base = \"arm.toml\"\n[vary]\nl9 = [0.25, 0.40]\n"))
    assert s.base == arm
    assert s.params_of(s.designs(1)[0])[0] == arm


@pytest.mark.parametrize("base", ["/etc/passwd", "../outside.toml", "sub/../../outside.toml", "link.toml"])
def test_a_base_outside_the_space_file_s_folder_is_refused_unread(tmp_path, base):
    """An absolute path, a way out by .. or a link leading out of the folder is refused in one line."""
    folder = tmp_path / "space"
    folder.mkdir()
    save_params(TABLE_I, tmp_path / "outside.toml")
    os.symlink(tmp_path / "outside.toml", folder / "link.toml")
    with pytest.raises(InputFileError) as info:
        load_space(_write(folder, f"base = \"{base}\"\n[vary]\nl1 = [0.4, 0.6]\n"))
    assert ("absolute" in str(info.value) or "outside the space file's folder" in str(info.value))


def test_a_huge_space_file_is_refused_before_parsing(tmp_path):
    """A space file over MAX_SPACE_BYTES is refused by its size."""
    path = _write(tmp_path, "[vary]\nl1 = [0.4, 0.6]\n" + "#" * MAX_SPACE_BYTES)
    with pytest.raises(InputFileError, match="larger than"):
        load_space(path)


@pytest.mark.parametrize(("n", "seed"), [(0, 0), (-1, 0), (2.5, 0), (10**6, 0), (5, -1), (5, 2**40)])
def test_bad_counts_and_seeds_of_the_draws_are_refused(space, n, seed):
    """n from 1 to MAX_DESIGNS and a seed from 0 to MAX_SEED; anything else is one SweepError line."""
    with pytest.raises(SweepError) as info:
        space.designs(n, seed)
    assert "\n" not in str(info.value)


def test_every_variable_name_is_a_parameter_file_field_and_no_tied_length_is_one():
    """The variables are l1 l2 l3 l5 l9, m1..m9, I1..I9 and payload."""
    assert list(VARIABLES) == ["l1", "l2", "l3", "l5", "l9", *(f"m{i}" for i in range(1, 10)),
                               *(f"I{i}" for i in range(1, 10)), "payload"]
    assert parse_space({"vary": {"I9": [0.001, 0.01]}}).variables == ("I9",)
