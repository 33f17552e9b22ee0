"""Tests of zrm_pin.report._common: the figures of the report folder and the helpers of its text."""

from __future__ import annotations

import re

import numpy as np

from zrm_pin.report._common import FIGURES, _fig, _iv, _pt


def test_intervals_and_points_read_back_at_their_printed_precision():
    """_iv prints each interval to 3 decimals (``none`` for no interval) and _pt a point to 2; read back, they are
    the values to half a unit in their last digit."""
    rng = np.random.default_rng(3)
    intervals = [tuple(sorted(rng.uniform(-4, 4, 2))) for _ in range(3)]
    read = [tuple(map(float, m)) for m in re.findall(r"\[(-?\d+\.\d{3}), (-?\d+\.\d{3})\]", _iv(intervals))]
    np.testing.assert_allclose(read, intervals, atol=5e-4 + 1e-12)
    assert _iv([]) == "none"
    point = rng.uniform(-1, 1, 2)
    printed = re.fullmatch(r"\((-?\d+\.\d\d), (-?\d+\.\d\d)\)", _pt(point))
    assert printed is not None, _pt(point)
    np.testing.assert_allclose([float(v) for v in printed.groups()], point, atol=5e-3 + 1e-12)


def test_a_figure_is_embedded_with_its_caption():
    """_fig embeds each figure of FIGURES as a markdown image whose text is its caption."""
    for name, caption in FIGURES.items():
        embedded = re.fullmatch(r"!\[(.+)\]\((.+)\)", _fig(name))
        assert embedded is not None and embedded.groups() == (caption, name), _fig(name)
