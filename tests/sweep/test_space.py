"""Tests of zrm_pin.sweep.space: the space file, its refusals, its example and the README's table of its keys."""

from __future__ import annotations

import os
from dataclasses import replace

import pytest

from zrm_pin import TABLE_I
from zrm_pin.errors import InputFileError, ZrmError
from zrm_pin.model.parameter_file import save_params
from zrm_pin.robustness import DEFAULT_TOLERANCES
from zrm_pin.sweep.space import (
    MAX_PAYLOAD,
    MAX_SEED,
    MAX_SPACE_BYTES,
    TABLES,
    Robustness,
    Space,
    SweepError,
    load_space,
    parse_space,
)

from ..test_examples import EXAMPLES, readme_section
from .support import write_space


def test_a_four_variable_space_reads_with_table_i_and_the_paper_s_motion(space):
    """Four variables around Table I read in order, with Table I for the rest and the paper's A to B."""
    assert space.variables == ("l1", "l5", "l9", "m9")
    assert space.base == TABLE_I
    assert space.ranges["l5"] == (0.36, 0.56)
    assert space.motion.start == (0.50, 0.50) and space.motion.goal == (0.55, 0.90)
    assert space.motion.tau_max is None and space.robustness is None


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
    path = write_space(tmp_path, text)
    with pytest.raises(ZrmError) as info:
        load_space(path)
    message = str(info.value)
    assert needle in message and "\n" not in message and "Traceback" not in message


def test_the_base_file_is_read_relative_to_the_space_file(tmp_path, monkeypatch):
    """base = "arm.toml" is read from the space file's folder (whatever the current folder) and is design 0."""
    arm = replace(TABLE_I, m=(*TABLE_I.m[:8], 0.31))
    save_params(arm, tmp_path / "arm.toml")
    monkeypatch.chdir(os.path.dirname(tmp_path))
    s = load_space(write_space(tmp_path, "base = \"arm.toml\"\n[vary]\nl9 = [0.25, 0.40]\n"))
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
        load_space(write_space(folder, f"base = \"{base}\"\n[vary]\nl1 = [0.4, 0.6]\n"))
    assert ("absolute" in str(info.value) or "outside the space file's folder" in str(info.value))


def test_a_huge_space_file_is_refused_before_parsing(tmp_path):
    """A space file over MAX_SPACE_BYTES is refused by its size."""
    path = write_space(tmp_path, "[vary]\nl1 = [0.4, 0.6]\n" + "#" * MAX_SPACE_BYTES)
    with pytest.raises(InputFileError, match="larger than"):
        load_space(path)



# -- the example file and the README's table of keys ---------------------------------------------------------
def _readme_keys() -> dict[str, list[str]]:
    """Return the rows of the README's table of space-file keys: the key cell -> the other cells."""
    rows = {}
    for line in readme_section("The space file").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `") and len(cells) == 4:
            rows[cells[0]] = cells[1:]
    return rows


def _default_of(space: Space, rob: Robustness, key: str) -> object:
    """Return the code's default of a dotted key (from a space that sets nothing but one variable)."""
    table, name = key.split(".")
    owner = {"motion": space.motion, "limits": space.limits, "robustness": rob}.get(table, space)
    value = getattr(owner, name)
    return list(value) if isinstance(value, tuple) else value


def test_the_example_space_file_loads_with_every_written_key_at_its_default():
    """examples/space.toml loads; its four variables are as the README shows, and the keys it writes out are the
    defaults (it is the Space of its [vary] table alone), as its header says."""
    example = load_space(EXAMPLES / "space.toml")
    assert example.variables == ("l1", "l5", "l9", "m9")
    vary = {v: list(example.ranges[v]) for v in example.variables}
    assert replace(example, name="space") == parse_space({"vary": vary})


def test_a_small_sweep_of_the_example_space_runs_with_design_0_feasible():
    """Two designs of examples/space.toml, in this process: design 0 (Table I made exact) is balanced, mapped and
    planned reactionless."""
    from zrm_pin.sweep import sweep

    result = sweep(load_space(EXAMPLES / "space.toml"), 2, workers=1)
    assert result.n == 2 and result.rows[0]["feasible"] and result.rows[0]["reason"] == ""


def test_the_readme_lists_every_table_and_key_of_the_space_file_with_its_unit():
    """Every key of TABLES has its row in the README's table (each variable in a [vary] row), and each unit
    column is one of the units the code uses."""
    rows = _readme_keys()
    assert "`base`" in rows and "`[vary]`" in rows and "`[robustness]`" in rows
    vary_rows = " ".join(k for k in rows if k.startswith("`vary."))
    for table, keys in TABLES.items():
        for key in keys:
            if table == "vary":
                assert f"`{key}`" in vary_rows or f"`vary.{key}`" in vary_rows or key[0] in "mI" and \
                    f"`vary.{key[0]}1` ... `{key[0]}9`" in vary_rows, key
            else:
                assert f"`{table}.{key}`" in rows, f"{table}.{key}"
    for key, (unit, _, _) in rows.items():
        assert unit in ("-", "m", "kg", "kg m^2", "rad", "s", "N m", "rad/s"), key


def test_the_readme_s_defaults_are_the_code_s():
    """Each default the README's table writes as a value is the code's default; the others say what the code
    does (chosen per design, the base design's peaks, none, Table I)."""
    import math
    import sys

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    space = parse_space({"vary": {"l1": [0.4, 0.6]}})
    rob = parse_space({"vary": {"l1": [0.4, 0.6]}, "robustness": {}}).robustness
    assert rob is not None
    checked = 0
    for cell, (_, default, _) in _readme_keys().items():
        key = cell.strip("`")
        if "." not in key or key.startswith("vary."):
            continue
        code = _default_of(space, rob, key)
        written = default.split("`")[1] if default.startswith("`") else None
        if written is None:
            assert code is None, key  # b, tau_max, vel_max: chosen, sized by the base design, or none
        elif "pi" in written:
            assert written == "[0.2, pi - 0.2]" and code == [0.2, math.pi - 0.2], key
        else:
            assert tomllib.loads(f"v = {written}")["v"] == code, key
            checked += 1
    assert checked >= 12
    assert space.base == TABLE_I and "Table I" in _readme_keys()["`base`"][1]


def test_the_readme_s_bounds_are_the_code_s():
    """The bounds the README's table states are the constants the checks use."""
    from zrm_pin.model.parameters import MAX_MAGNITUDE, MIN_LENGTH_MASS
    from zrm_pin.planning.workspace import MAX_MESH, MIN_MESH
    from zrm_pin.robustness import MAX_RUNS, MAX_SIGMA_FRACTION, MAX_SIGMA_LENGTH_SHARE

    rows = {k: " | ".join(v) for k, v in _readme_keys().items()}
    assert f"[{MIN_LENGTH_MASS:g}, {MAX_MAGNITUDE:g}] m" in rows["`vary.l1` `l2` `l3` `l5` `l9`"]
    assert f"[{MIN_LENGTH_MASS:g}, {MAX_MAGNITUDE:g}] kg" in rows["`vary.m1` ... `m9`"]
    assert f"at most {MAX_MAGNITUDE:g} kg m^2" in rows["`vary.I1` ... `I9`"]
    assert f"[0, {MAX_PAYLOAD:g}] kg" in rows["`vary.payload`"]
    assert f"[{MIN_MESH:g}, {MAX_MESH:g}] rad" in rows["`workspace.mesh`"]
    assert f"1 to {MAX_RUNS}" in rows["`robustness.n`"] and f"0 to {MAX_SEED}" in rows["`robustness.seed`"]
    for key in ("sigma_m", "sigma_I"):
        assert f"at most {MAX_SIGMA_FRACTION:g}" in rows[f"`robustness.{key}`"]
    for key in ("sigma_lc", "sigma_l"):
        assert f"at most {MAX_SIGMA_LENGTH_SHARE:g} of the shortest link" in rows[f"`robustness.{key}`"]
    assert f"at most {MAX_SPACE_BYTES // 1024} KiB" in readme_section("The space file")


def test_a_robustness_table_with_every_sigma_at_zero_is_refused_when_the_space_is_read():
    """A [robustness] table whose four standard deviations are all 0 (identical arms) is refused at once, naming
    the keys; one left out takes zrm robustness's usual tolerance."""
    zeros = {"sigma_lc": 0.0, "sigma_m": 0.0, "sigma_I": 0.0, "sigma_l": 0.0}
    with pytest.raises(SweepError, match="every standard deviation is 0.*sigma_lc, sigma_m, sigma_I, sigma_l"):
        parse_space({"vary": {"l1": [0.4, 0.6]}, "robustness": zeros})
    one_left = {k: v for k, v in zeros.items() if k != "sigma_m"}
    rob = parse_space({"vary": {"l1": [0.4, 0.6]}, "robustness": one_left}).robustness
    assert rob is not None and rob.sigma_m == DEFAULT_TOLERANCES.m > 0 and rob.sigma_lc == 0.0
