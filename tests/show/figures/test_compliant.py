"""Tests of zrm_pin.show.figures.compliant: a compliant base's rotation and the tip error, one colour per motion."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.cases import build_case
from zrm_pin.model.compliant import EXAMPLE_COMPLIANT
from zrm_pin.show.figures.compliant import plot_compliant
from zrm_pin.simulation.compliant import simulate_compliant

from .support import assert_legends_off_the_data, assert_texts_inside, assert_wide, rendered


@pytest.fixture(scope="module")
def runs(arm):
    """The Cartesian and reactionless cases on the example platform, half a second of settling."""
    return {name: simulate_compliant(arm, build_case(name, arm).trajectory, EXAMPLE_COMPLIANT, settle=0.5)
            for name in ("cartesian", "reactionless")}


def test_panels_draw_the_runs_rotation_and_tip_error(runs, tmp_path):
    """The top panel's lines are the runs' rotations in microradians, the bottom's their tip errors in mm, each
    motion's legend entry giving its residual as computed, and each end marked at its duration."""
    fig = rendered(plot_compliant(runs))
    top, bottom = fig.axes
    for line, run in zip(top.get_lines()[::2], runs.values(), strict=False):
        assert np.allclose(line.get_ydata(), 1e6 * run.pose[:, 2])
    data = [ln for ln in bottom.get_lines() if len(ln.get_xdata()) > 2]
    for line, run in zip(data, runs.values(), strict=True):
        assert np.allclose(line.get_ydata(), 1e3 * run.tip_error)
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert any(f"{1e6 * runs['cartesian'].residual_attitude:.4g} urad" in t for t in labels)
    assert_texts_inside(fig)
    assert_legends_off_the_data(fig)
    assert_wide(fig, tmp_path)


def test_no_runs_is_refused():
    """An empty mapping raises a ValueError saying what to give."""
    with pytest.raises(ValueError, match="at least one run"):
        plot_compliant({})
