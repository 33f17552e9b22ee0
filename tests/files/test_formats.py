"""Tests of zrm_pin.files.formats: JSON is always valid, non-finite numbers are null."""

from __future__ import annotations

import json
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from zrm_pin.files import json_text

from ._shared import FAST

# --------------------------------------------------------------------------- JSON

_LEAF = (st.floats(allow_nan=True, allow_infinity=True) | st.integers(-10**30, 10**30) | st.booleans()
         | st.none() | st.text(max_size=5)
         | st.floats(allow_nan=True, allow_infinity=True, width=32).map(np.float32)
         | st.floats(allow_nan=True, allow_infinity=True).map(np.float64))
_TREE = st.recursive(_LEAF, lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=4), kids,
                                                                                         max_size=4), max_leaves=20)


def _expected(x):
    if isinstance(x, dict):
        return {k: _expected(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_expected(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    return x


def _refuse(constant: str):
    raise AssertionError(f"invalid JSON constant {constant}")


@FAST
@given(tree=_TREE)
def test_json_is_always_valid_and_non_finite_numbers_are_null(tree):
    """Any nest of numbers (numpy's too, inf and nan among them) gives strict JSON; non-finite numbers become null."""
    text = json_text(tree)
    assert json.loads(text, parse_constant=_refuse) == _expected(tree)


def test_json_of_arrays_with_non_finite_values():
    """numpy arrays with inf and nan give lists with null in their place."""
    data = {"a": np.array([1.5, np.inf, -np.inf, np.nan]), "b": np.float64("nan"), "c": (np.int64(3), np.bool_(True))}
    assert json.loads(json_text(data), parse_constant=_refuse) == {"a": [1.5, None, None, None], "b": None,
                                                                   "c": [3, True]}
