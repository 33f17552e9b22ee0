"""Tests of zrm_pin.show.figures.planning: Fig. 3's legend lists what is drawn, its texts stay inside.

Read from the Figure objects (drawn with Agg), not from pixel hashes.
"""

from __future__ import annotations

import pytest
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from zrm_pin.planning.reach import reach
from zrm_pin.planning.selfmotion import self_motion
from zrm_pin.show.figures import plot_reach

from .support import assert_legends_off_the_data, assert_texts_inside, assert_wide, handles_of, rendered, rgb_of

POINT_A, POINT_B = (0.50, 0.50), (0.55, 0.90)
SPLIT_A, SPLIT_B = (0.4924, -0.0053), (0.6222, -0.0460)  # common planes where no motion joins them, and others


# -- Fig. 3 ---------------------------------------------------------------------


@pytest.mark.parametrize(("start", "goal", "b_mark"), [(POINT_A, POINT_B, 2.4), (SPLIT_A, SPLIT_B, None)])
def test_reach_legend_lists_exactly_the_drawn_branches_and_points(arm, tmp_path, start, goal, b_mark):
    """Fig. 3's legend has a style per branch self_motion finds, a colour per point, and shades on reach's planes."""
    fig = rendered(plot_reach(arm, start, goal, b_mark=b_mark))
    branches = {p.branch for point in (start, goal) for p in self_motion(arm, point)}
    expected = {{"elbow+": "-", "elbow-": "--"}[b] for b in branches}
    handles = handles_of(fig)
    absent = {"elbow+", "elbow-"} - branches
    notes = [h for h in handles if h.get_label().startswith("no ")]  # a branch the legend says is not drawn
    assert len(notes) == (1 if branches and absent else 0)
    assert all(branch in notes[0].get_label() for branch in absent) if notes else True
    assert all(branch not in notes[0].get_label() for branch in branches) if notes else True
    black = [h for h in handles if isinstance(h, Line2D) and rgb_of(h) == (0.0, 0.0, 0.0) and h.get_linestyle() != ":"]
    assert {h.get_linestyle() for h in black} == expected
    ax = fig.axes[0]
    curve_colours = {rgb_of(line) for line in ax.lines if line.get_linestyle() in ("-", "--")
                     and rgb_of(line) != (0.0, 0.0, 0.0)}
    patch_colours = {rgb_of(h) for h in handles if isinstance(h, Patch)}
    assert curve_colours and curve_colours <= patch_colours
    for handle in handles:  # every shade in the legend is drawn
        if isinstance(handle, Patch) and rgb_of(handle) not in curve_colours and handle not in notes:
            assert any(rgb_of(p) == rgb_of(handle) for p in ax.patches), handle.get_label()
    labels = " ".join(h.get_label() for h in handles)
    assert (b_mark is None) == ("plane b =" not in labels)
    r = reach(arm, start, goal)
    shaded = {"motion joins": r.connected_b, "no motion": r.separated_b}
    for key, intervals in shaded.items():  # each kind of vertical shade spans exactly reach's intervals of b
        entry = [h for h in handles if key in h.get_label()]
        assert len(entry) == (1 if intervals else 0)
    vertical = [p for p in ax.patches if (p.get_bbox().y0, p.get_bbox().y1) == (0.0, 1.0)]  # axvspan: y in axes
    drawn = sorted((round(p.get_bbox().x0, 9), round(p.get_bbox().x1, 9)) for p in vertical)
    planes = sorted((round(lo, 9), round(hi, 9)) for lo, hi in r.connected_b + r.separated_b)
    assert drawn == planes
    assert_texts_inside(fig)
    assert_legends_off_the_data(fig)
    assert_wide(fig, tmp_path)


# -- Fig. 5 ---------------------------------------------------------------------
