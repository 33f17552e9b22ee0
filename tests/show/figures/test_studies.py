"""Tests of zrm_pin.show.figures.studies: the robustness figure shows a tiny budget apart and fills its width."""

from __future__ import annotations

import pytest

from .support import assert_texts_inside, assert_wide, rendered


@pytest.fixture(scope="module")
def robust(arm):
    """The reactionless case on 12 arms with 1 mm CM errors, against the 1e-6 N m reactionless budget."""
    from zrm_pin.cases import build_case
    from zrm_pin.robustness import robustness

    return robustness(arm, build_case("reactionless", arm).trajectory, sigma_lc=1e-3, n=12, seed=3, workers=1,
                      budget=1e-6)


def test_robustness_figure_shows_a_tiny_budget_apart_and_fills_its_width(robust, tmp_path):
    """The histogram's log axis reaches the 1e-6 N m budget, whose line stands decades left of every arm's peak
    (the legend says the axis is logarithmic); each legend sits below its panel, within its width, so the
    panels fill the figure; each standard deviation of the title stays whole on one line."""
    from zrm_pin.show.figures import plot_robustness

    fig = rendered(plot_robustness(robust))
    hist, bars = fig.axes[:2]
    assert hist.get_xscale() == "log"
    lo, hi = hist.get_xlim()
    assert lo < robust.budget < float(robust.peaks.min()) and hi > float(robust.peaks.max())
    budget = next(line for line in hist.lines if tuple(line.get_xdata()) == (robust.budget, robust.budget))
    to_px = hist.transData.transform
    budget_px = to_px((robust.budget, 1.0))[0]
    assert budget_px - hist.bbox.x0 > 10
    assert to_px((float(robust.peaks.min()), 1.0))[0] - budget_px > 0.3 * hist.bbox.width
    assert "log" in budget.get_label() and "1e-06 N m" in budget.get_label()
    renderer = fig.canvas.get_renderer()
    for ax in (hist, bars):
        box = ax.get_legend().get_window_extent(renderer)
        assert box.y1 < ax.bbox.y0 and ax.bbox.x0 - 2 <= box.x0 and box.x1 <= ax.bbox.x1 + 2  # below, not beside
    width = sum(ax.bbox.width for ax in (hist, bars))
    assert width > 0.8 * fig.bbox.width  # no empty column left beside a legend
    lines = fig._suptitle.get_text().replace("\u00a0", " ").split("\n")
    for phrase in ("lc 1 mm", "m 0 %", "I 0 %", "l 0 mm"):
        assert any(phrase in line for line in lines), phrase
    assert_texts_inside(fig)
    assert_wide(fig, tmp_path)
