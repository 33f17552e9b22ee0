"""Tests of zrm_pin.model.parameters: the parameter set, its bounds and its checks."""

from __future__ import annotations

import dataclasses
import itertools
import math
import re
from fractions import Fraction

import numpy as np
import pytest

from zrm_pin import TABLE_I, Params, ParamsError
from zrm_pin.model.parameters import BOUNDS, bound_problem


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


def test_params_are_immutable():
    """A parameter set cannot be changed in place."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        TABLE_I.g = 0.0  # type: ignore[misc]
    assert isinstance(TABLE_I, Params)


@pytest.mark.parametrize(
    ("value", "pattern"),
    [(10**400, "g = an integer of about 401 digits is beyond 1e+06"),
     (10**5000, "g = an integer of about 5001 digits is beyond 1e+06"),
     (-(10**309), "about 310 digits"), (Fraction(10**400, 3), "beyond 1e+06"), (1e6 + 1, "g = 1000001 is beyond"),
     (3 + 0j, "not a number"), ([9.81], "not a number"), (np.bool_(True), "not a number")],
    ids=["int-401-digits", "int-5001-digits", "int-negative", "fraction", "just-past", "complex", "list", "np-bool"],
)
def test_gravity_beyond_every_float_is_refused_by_its_size(value, pattern):
    """Integers past the float range or Python's 4300-digit limit, and non-reals, are refused naming g and the bound."""
    with pytest.raises(ParamsError, match=re.escape(pattern)) as info:
        dataclasses.replace(TABLE_I, g=value)
    assert info.value.field == "g"


def test_integer_and_numpy_parameters_are_taken_exactly():
    """Python and numpy integers and floats within the bounds are taken as the same floats."""
    p = dataclasses.replace(TABLE_I, g=np.float32(9.5), m=(7, *TABLE_I.m[1:]), I=np.array(TABLE_I.I))
    assert p.g == 9.5 and p.m[0] == 7.0 and p.I == TABLE_I.I
    assert all(type(v) is float for v in (p.g, *p.m, *p.I))


def test_endless_or_shapeless_lists_are_refused_without_reading_them_all():
    """An endless iterator, a text, a 0-d array or a table for a list of nine is refused, reading at most ten items."""
    with pytest.raises(ParamsError, match="more than nine"):
        dataclasses.replace(TABLE_I, m=itertools.count(1))
    for bad in ("abcdefghi", np.array(1.0), {"a": 1}, None):
        with pytest.raises(ParamsError, match="list of nine"):
            dataclasses.replace(TABLE_I, m=bad)


@pytest.mark.parametrize("kind", sorted(BOUNDS))
def test_bounds_take_their_ends_and_refuse_past_them(kind):
    """Every kind of value is accepted at both ends of its bounds and refused just past each end, naming the bound."""
    low, high, unit = BOUNDS[kind]
    assert bound_problem(kind, low) is None and bound_problem(kind, high) is None
    assert bound_problem(kind, (low + high) / 2) is None
    past_low, past_high = np.nextafter(low, -math.inf), np.nextafter(high, math.inf)
    assert f"{high:g}" in bound_problem(kind, past_high) and unit in bound_problem(kind, past_high)
    assert bound_problem(kind, past_low) is not None and unit in bound_problem(kind, past_low)


# --------------------------------------------------------------------------- the [payload], [motors], [friction] tables


