"""Tests of zrm_pin.model.parameter_file: the TOML parameter file, read and written, with its tables."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from zrm_pin import TABLE_I, InputFileError, Params, ParamsError, load_params, save_params
from zrm_pin.model.hardware import Friction, Motors, Payload
from zrm_pin.model.parameter_file import Design, load_design
from zrm_pin.model.parameters import MAX_MAGNITUDE

from ..conftest import random_params


def test_toml_round_trip_is_exact(tmp_path):
    """Saving then loading a parameter set gives the same values bit for bit."""
    p = dataclasses.replace(TABLE_I, g=0.0, lc=tuple(x * 1.000001 for x in TABLE_I.lc))
    path = tmp_path / "p.toml"
    save_params(p, path)
    assert load_params(path) == p
    assert not [f for f in tmp_path.iterdir() if f.name != "p.toml"]


def _file_text(params: Params, keys) -> str:
    """Return the TOML lines of the given keys of a parameter set."""
    return "".join(f"{k} = {list(getattr(params, k)) if k != 'g' else params.g!r}\n" for k in keys)


@pytest.mark.parametrize("missing", [c for n in range(1, 5) for c in itertools.combinations(("l", "m", "I", "lc"), n)])
def test_a_file_missing_a_required_key_is_refused_naming_it(tmp_path, missing):
    """A file without l, m, I or lc (any of them) is refused in one line naming every missing key and the fix, never
    filled in from Table I; without lc it names the command that designs it."""
    path = tmp_path / "partial.toml"
    p = dataclasses.replace(TABLE_I, g=1.62, lc=tuple(x * 1.01 for x in TABLE_I.lc))
    path.write_text(_file_text(p, [k for k in ("g", "l", "m", "I", "lc") if k not in missing]))
    with pytest.raises(ParamsError) as info:
        load_design(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message and info.value.field == missing[0]
    assert all(f"{key} (" in message for key in missing), message
    assert all(f"{key} (" not in message for key in ("l", "m", "I", "lc") if key not in missing), message
    assert ("zrm design --params" in message) == ("lc" in missing), message


def test_gravity_may_be_left_out_and_is_then_earths(tmp_path):
    """A file with l, m, I and lc but no g is read with g = 9.81 m/s^2, the other values as written."""
    path = tmp_path / "no_g.toml"
    p = dataclasses.replace(TABLE_I, lc=tuple(x * 1.01 for x in TABLE_I.lc), g=0.0)
    path.write_text(_file_text(p, ("l", "m", "I", "lc")))
    assert load_params(path) == dataclasses.replace(p, g=9.81)


@pytest.mark.parametrize("seed", range(5))
def test_design_lc_designs_a_missing_lc_by_eq_10(tmp_path, seed):
    """With design_lc, a file of random l, m, I without lc gets Eq. (10)'s weighted minimum-norm lc (A lc = r to
    rounding), the file's other values and tables kept; a file with lc is read as written."""
    from zrm_pin.model.design import solve_balance, unmet_conditions

    p = random_params(np.random.default_rng(seed))
    path = tmp_path / "no_lc.toml"
    path.write_text(_file_text(p, ("g", "l", "m", "I")) + "[payload]\nmass = 0.5\n")
    d = load_design(path, design_lc=True)
    assert (d.params.l, d.params.m, d.params.I, d.params.g) == (p.l, p.m, p.I, p.g)
    assert d.params == solve_balance(dataclasses.replace(p, lc=(0.0,) * 9)) and d.payload == Payload(0.5)
    assert unmet_conditions(d.params) == [] and unmet_conditions(p) != []
    save_params(p, path)
    assert load_design(path, design_lc=True).params == p


def test_values_given_are_checked_before_a_missing_key(tmp_path):
    """A file with a bad value and a missing key names the bad value first (m3 here), and a bad table too."""
    path = tmp_path / "bad.toml"
    path.write_text("m = [1, 1, -1, 1, 1, 1, 1, 1, 1]\n")
    with pytest.raises(ParamsError, match="m3"):
        load_design(path, design_lc=True)
    path.write_text(_file_text(TABLE_I, ("l", "m", "I")) + "[payload]\nmass = -1\n")
    with pytest.raises(ParamsError, match="payload.mass"):
        load_design(path, design_lc=True)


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


#: Hostile parameter files of :mod:`tests.hostile` -> a word of the one-line reason they are refused with.
HOSTILE_TOML = {
    "deep_array.toml": "too deeply", "deep_table.toml": "too deeply", "nested_list.toml": "m1 = [1] is not a number",
    "table_value.toml": "a table", "int_400_digits.toml": "about 401 digits is beyond 1e+06",
    "int_5000_digits.toml": "more than 4300 digits", "int_in_list.toml": "m1 = an integer of about 400 digits",
    "long_key.toml": "unknown key", "huge.toml": "lc1 = 1e+300 is beyond 1e+06 m", "tiny.toml": "l1 = 1e-300 is below",
    "big_mass.toml": "m1 = 1e+300 is beyond 1e+06 kg", "neg_g.toml": "g = -1 is negative",
}


@pytest.mark.parametrize("name", sorted(HOSTILE_TOML))
def test_hostile_parameter_files_give_one_short_line(name, dirs):
    """Deep nesting, integers past the float range or Python's digit limit, tables and long keys: one short line."""
    data, _, _ = dirs
    with pytest.raises((InputFileError, ParamsError)) as info:
        load_params(data / name)
    message = str(info.value)
    assert HOSTILE_TOML[name] in message and "\n" not in message and len(message) < 300, message


def test_the_largest_mass_in_a_file_is_taken(dirs):
    """A file with a 1e6 kg link (the bound itself) is read."""
    data, _, _ = dirs
    assert load_params(data / "mass_1e6.toml").m[0] == MAX_MAGNITUDE


def _random_hardware(rng):
    """Return a random payload, motors and friction with awkward floats (not short decimals)."""
    return (Payload(float(rng.uniform(0, 3)), float(rng.uniform(0, 0.1)), tuple(rng.normal(0, 0.1, 2))),
            Motors(tuple(rng.uniform(0, 1e-3, 3)), tuple(rng.uniform(0.1, 200, 3))),
            Friction(tuple(rng.uniform(0, 1, 9)), tuple(rng.exponential(1e-3, 9))))


def test_tables_round_trip_exactly(tmp_path):
    """save_params with a payload, motors and friction (any subset) is read back by load_design bit for bit."""
    rng = np.random.default_rng(40)
    path = tmp_path / "real.toml"
    for k in range(8):
        params = dataclasses.replace(TABLE_I, lc=tuple(rng.uniform(-0.3, 0.3, 9)))
        given = [x if (k >> i) & 1 else None for i, x in enumerate(_random_hardware(rng))]
        save_params(params, path, *given)
        assert load_design(path) == Design(params, *given)
        assert load_params(path) == params  # the tables read and left out


def test_a_file_without_tables_is_the_paper_arm(tmp_path):
    """A file without tables has no payload, motors or friction; tables with only some keys take the defaults."""
    path = tmp_path / "plain.toml"
    save_params(TABLE_I, path)
    assert load_design(path) == Design(TABLE_I, None, None, None)
    path.write_text(_file_text(TABLE_I, ("g", "l", "m", "I", "lc"))
                    + "[payload]\nmass = 0.5\n[motors]\ngear_ratio = 50\n[friction]\n")
    d = load_design(path)
    assert d.params == TABLE_I and d.payload == Payload(0.5) and d.motors == Motors(gear_ratio=(50.0,) * 3)
    assert d.friction == Friction()


@pytest.mark.parametrize(
    ("text", "pattern"),
    [("payload = 0.5", "payload = 0.5 is not a table; write it as \\[payload\\]"),
     ("[payload]\nmas = 1", "unknown key 'mas' in \\[payload\\]; valid keys: mass, inertia, offset"),
     ("[payload]\ninertia = 1e-3", "has no mass"),
     ("[payload]\nmass = -0.5", "payload.mass = -0.5 must be >= 0"),
     ("[payload]\nmass = nan", "payload.mass = nan is not finite"),
     ("[payload]\nmass = 1\noffset = [0.1]", "payload.offset has 1 value"),
     ("[payload]\nmass = '1'", "payload.mass = '1' is not a number"),
     ("[motors]\nrotor_inertia = -1e-4", r"motors.rotor_inertia\[0\] = -0.0001 must be >= 0"),
     ("[motors]\ngear_ratio = [50, 0, 50]", r"motors.gear_ratio\[1\] = 0 must be > 0"),
     ("[motors]\ngear_ratio = inf", "not finite"),
     ("[friction]\ncoulomb = [1, 2]", "friction.coulomb has 2 values; give 9"),
     ("[friction]\nviscous = -inf", "not finite"),
     ("[friction]\nstiction = 1", "unknown key 'stiction' in \\[friction\\]"),
     ("[gearbox]\nratio = 2", "unknown key 'gearbox'"),
     ("[motors.extra]\nx = 1", "unknown key 'extra' in \\[motors\\]")],
)
def test_bad_tables_give_one_line_errors(tmp_path, text, pattern):
    """A bad table, key or value names the file, the field and the fix in one line."""
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n")
    with pytest.raises(ParamsError, match=pattern) as info:
        load_design(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message and "np." not in message


def test_save_params_refuses_tables_of_the_wrong_kind(tmp_path):
    """A payload that is not a Payload (and so on) is refused before anything is written."""
    path = tmp_path / "p.toml"
    with pytest.raises(ParamsError, match="payload = 0.5 is not a Payload"):
        save_params(TABLE_I, path, payload=0.5)  # type: ignore[arg-type]
    with pytest.raises(ParamsError, match="is not a Friction"):
        save_params(TABLE_I, path, friction=Motors())  # type: ignore[arg-type]
    assert not path.exists()


def test_counter_mass_entries_round_trip_to_the_dynamics_of_the_merged_links(tmp_path):
    """A file with [[counter_mass]] entries reads back bit for bit (the links' own values kept apart) and loads to
    the dynamics of the merged file (the counter-masses lumped into m, I and lc): same parameters to rounding, same
    Pinocchio mass matrix and gravity torque at random configurations."""
    from zrm_pin.model.hardware import CounterMassBody
    from zrm_pin.model.parameters import lump
    from zrm_pin.model.robot import load_robot

    rng = np.random.default_rng(41)
    own, merged = tmp_path / "own.toml", tmp_path / "merged.toml"
    for _ in range(4):
        params = dataclasses.replace(TABLE_I, lc=tuple(rng.uniform(-0.3, 0.3, 9)))
        bodies = tuple(CounterMassBody(int(rng.integers(1, 10)), float(rng.uniform(0.01, 3)),
                                       float(rng.uniform(-0.5, 0.5)), float(rng.uniform(0, 0.01)))
                       for _ in range(int(rng.integers(1, 5))))
        payload = Payload(float(rng.uniform(0, 1)))
        save_params(params, own, payload=payload, counter_masses=bodies)
        d = load_design(own)
        assert d.links == params and d.counter_masses == bodies and d.payload == payload
        save_params(lump(params, [(c.link, c.position, c.mass, c.inertia) for c in bodies]), merged)
        m = load_params(merged)
        for name in ("m", "I", "lc"):
            assert np.allclose(getattr(d.params, name), getattr(m, name), rtol=1e-13, atol=1e-15)
        a, b = load_robot(d.params), load_robot(m)
        for q in rng.uniform(-np.pi, np.pi, size=(5, 3)):
            assert np.allclose(a.mass_matrix(q), b.mass_matrix(q), rtol=1e-12, atol=1e-14)
            assert np.allclose(a.gravity(q), b.gravity(q), rtol=1e-12, atol=1e-12)
        assert load_params(own) == d.params


@pytest.mark.parametrize(
    ("text", "pattern"),
    [("[[counter_mass]]\nlink = 1\nmass = 1", "entry 1 has no position"),
     ("[[counter_mass]]\nlink = 1\nmass = 1\nposition = 0.1\nwhere = 2", "unknown key 'where' in \\[\\[counter_mass"),
     ("[[counter_mass]]\nlink = 10\nmass = 1\nposition = 0.1", "counter_mass.link = 10 is not a link"),
     ("[[counter_mass]]\nlink = 1\nmass = 0\nposition = 0.1", "entry 1: counter_mass.mass = 0 must be > 0"),
     ("[counter_mass]\nlink = 1", "is not a list of entries"),
     ("counter_mass = [1, 2]", "entry 1 = 1 is not a table")],
)
def test_bad_counter_mass_entries_give_one_line_errors(tmp_path, text, pattern):
    """A bad [[counter_mass]] entry names the file, the entry and the fix in one line."""
    path = tmp_path / "bad.toml"
    save_params(TABLE_I, path)
    path.write_text(path.read_text() + text + "\n")
    with pytest.raises(ParamsError, match=pattern) as info:
        load_design(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)


def test_counter_masses_need_the_links_lc(tmp_path):
    """A file with [[counter_mass]] entries but no lc is refused even for design: entries go on links as built."""
    path = tmp_path / "no_lc.toml"
    entry = "[[counter_mass]]\nlink = 1\nmass = 1\nposition = -0.2\n"
    path.write_text(_file_text(TABLE_I, ("g", "l", "m", "I")) + entry)
    with pytest.raises(ParamsError, match="has \\[\\[counter_mass\\]\\] entries but no lc"):
        load_design(path, design_lc=True)
