"""Tests of zrm_pin.parameters."""

from __future__ import annotations

import dataclasses
import math

import pytest

from zrm_pin import TABLE_I, InputFileError, Params, ParamsError, load_params, save_params


def test_table_i_has_nine_links_and_earth_gravity():
    """Table I holds nine values per field, as printed, and g = 9.81 m/s^2."""
    assert all(len(getattr(TABLE_I, f)) == 9 for f in ("l", "m", "I", "lc"))
    assert TABLE_I.l[0] == 0.50 and TABLE_I.m[0] == 7.00 and TABLE_I.lc[8] == 0.0027
    assert TABLE_I.g == 9.81


def test_replace_revalidates():
    """dataclasses.replace builds a new checked parameter set."""
    p = dataclasses.replace(TABLE_I, lc=(0.0,) * 9)
    assert p.lc == (0.0,) * 9 and p.l == TABLE_I.l
    with pytest.raises(ParamsError, match="m2"):
        dataclasses.replace(TABLE_I, m=(1.0, -1.0) + (1.0,) * 7)


@pytest.mark.parametrize(
    ("field", "index", "value", "pattern"),
    [("l", 1, 0.0, "l2 = 0 must be positive"), ("I", 8, -0.1, "I9"), ("lc", 0, math.nan, "lc1 = nan is not finite"),
     ("m", 3, math.inf, "not finite"), ("l", 3, 0.6, "l4 = 0.6 but l1 = 0.5"), ("l", 7, 0.4, "l8"),
     ("l", 6, 0.3, "l7")],
)
def test_invalid_values_name_field_and_value(field, index, value, pattern):
    """A non-positive, non-finite or broken shared length names the field and the value."""
    vals = list(getattr(TABLE_I, field))
    vals[index] = value
    with pytest.raises(ParamsError, match=pattern) as info:
        dataclasses.replace(TABLE_I, **{field: vals})
    assert info.value.field == field


def test_wrong_length_and_gravity_are_rejected():
    """Eight values, a text value or a negative gravity are errors."""
    with pytest.raises(ParamsError, match="nine"):
        dataclasses.replace(TABLE_I, m=(1.0,) * 8)
    with pytest.raises(ParamsError, match="not a number"):
        dataclasses.replace(TABLE_I, m=("a",) * 9)
    with pytest.raises(ParamsError, match="negative"):
        dataclasses.replace(TABLE_I, g=-1.0)


def test_toml_round_trip_is_exact(tmp_path):
    """Saving then loading a parameter set gives the same values bit for bit."""
    p = dataclasses.replace(TABLE_I, g=0.0, lc=tuple(x * 1.000001 for x in TABLE_I.lc))
    path = tmp_path / "p.toml"
    save_params(p, path)
    assert load_params(path) == p
    assert not [f for f in tmp_path.iterdir() if f.name != "p.toml"]


def test_partial_file_takes_table_i_for_missing_keys(tmp_path):
    """A file that sets only g keeps Table I for the rest."""
    path = tmp_path / "space.toml"
    path.write_text("g = 0.0\n")
    assert load_params(path) == dataclasses.replace(TABLE_I, g=0.0)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [("", "empty"), ("g = [", "not valid TOML"), ("mass = 3", "unknown key 'mass'"),
     ("m = [1, 2]", "nine"), ("m = [1, 1, 1, 1, -1, 1, 1, 1, 1]", "m5")],
)
def test_bad_files_give_clear_errors(tmp_path, text, pattern):
    """Empty, malformed, unknown-key and bad-value files give errors that say what is wrong."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises((InputFileError, ParamsError), match=pattern):
        load_params(path)


def test_missing_directory_and_huge_files(tmp_path):
    """A missing file, a directory and an oversized file are refused."""
    with pytest.raises(InputFileError, match="does not exist"):
        load_params(tmp_path / "nope.toml")
    with pytest.raises(InputFileError, match="directory"):
        load_params(tmp_path)
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * 70000)
    with pytest.raises(InputFileError, match="larger"):
        load_params(big)


def test_params_are_immutable():
    """A parameter set cannot be changed in place."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        TABLE_I.g = 0.0  # type: ignore[misc]
    assert isinstance(TABLE_I, Params)
