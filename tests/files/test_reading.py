"""Tests of zrm_pin.files.reading: bounded reads of input files."""

from __future__ import annotations

import pytest

from zrm_pin.errors import InputFileError
from zrm_pin.files import read_bounded

from ._shared import one_line


@pytest.mark.parametrize(("path", "needle"), [("", "empty path"), ("n" * 300, "too long")])
def test_reading_an_empty_or_too_long_path_is_one_line(path, needle):
    """read_bounded refuses an empty path and an over-long name with one line that says so."""
    with pytest.raises(InputFileError) as info:
        read_bounded(path, 100)
    assert needle in one_line(info.value)
