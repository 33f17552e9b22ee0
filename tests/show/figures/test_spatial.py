"""Tests of zrm_pin.show.figures.spatial: the conditioning maps of the spatial arm's design search, in 3-D, and the
chosen design's ball of reaction-free lines."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.show.figures.spatial import plot_conditioning
from zrm_pin.spatial.design import DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE
from zrm_pin.spatial.home import DIRECTIONS, RADIUS, SIGMA_FLOOR, STEPS, lines_from, sphere
from zrm_pin.spatial.kinematics import conditioning, limit_slack, reaction_free_basis, tip
from zrm_pin.spatial.search import conditioning_map, evaluate, rank

from .support import assert_legends_off_the_data, assert_texts_inside, assert_wide, rendered

#: Samples per map in these tests, and their spread [rad] and seed.
N, SPREAD, SEED = 400, 0.5, 3


@pytest.fixture(scope="module")
def candidates():
    """Three axes of the search at the default mount and scale, ranked (the default first)."""
    return rank(evaluate(axis, DEFAULT_MOUNT, DEFAULT_SCALE) for axis in (DEFAULT_AXIS, (-1.0, 1.0, 0.0),
                                                                          (0.0, 1.0, 0.0)))


@pytest.fixture(scope="module")
def figure(candidates):
    """The figure of the three candidates, drawn."""
    return rendered(plot_conditioning(candidates, n=N, spread=SPREAD, seed=SEED))


def _scatter(ax):
    """The panel's scatter coloured by the singular values: its 3-D points (k, 3) and values (k,)."""
    (coll,) = [c for c in ax.collections if c.get_array() is not None]
    return coll, np.column_stack(coll._offsets3d), np.asarray(coll.get_array())


def _sorted_rows(colours):
    colours = np.round(np.asarray(colours, dtype=float), 6)
    return colours[np.lexsort(colours.T[::-1])]


def _samples(c):
    """The map's configurations recomputed as conditioning_map documents them: home + N x, x uniform within
    SPREAD per coordinate (seed SEED), those within the joint limits kept."""
    rng = np.random.default_rng(SEED)
    q = c.home.q + rng.uniform(-SPREAD, SPREAD, (N, 3)) @ reaction_free_basis(c.design).T
    return q[limit_slack(q) >= 0.0]


def test_map_panels_plot_each_maps_tips_and_singular_values(candidates, figure):
    """Each candidate's panel plots the tips of its admissible reaction-free configurations less its home's tip,
    coloured by the square system's smallest singular value, recomputed at those configurations; the colours
    drawn are the colour map's of those values."""
    for ax, c in zip(figure.axes, candidates, strict=False):
        coll, points, values = _scatter(ax)
        q = _samples(c)
        assert np.abs(points - (tip(c.design, q) - c.home.tip)).max() <= 1e-12
        assert np.abs(values - conditioning(c.design, q)[0]).max() <= 1e-12
        tips, sigma = conditioning_map(c.design, c.home.q, n=N, spread=SPREAD, seed=SEED)
        assert np.array_equal(values, sigma) and np.allclose(points, tips - c.home.tip, rtol=0, atol=1e-15)
        assert np.allclose(_sorted_rows(coll.get_facecolor()), _sorted_rows(coll.cmap(coll.norm(values))))
        assert f"{len(values)} reaction-free configurations" in ax.get_title()


def test_ball_panel_is_the_ranking_rows_ball(candidates, figure):
    """The last panel plots the chosen design's reaction-free lines of the ball check, each point coloured by the
    singular value recomputed there; their least is the ranking row's min_sigma_square, above the floor."""
    chosen = candidates[0]
    lines = lines_from(chosen.design, chosen.home.q, sphere(DIRECTIONS), RADIUS, STEPS)
    _, points, values = _scatter(figure.axes[len(candidates)])
    solved = lines.solved.reshape(-1)
    q = lines.q.reshape(-1, 6)[solved]
    assert solved.all() and len(values) == (STEPS + 1) * DIRECTIONS
    assert np.abs(values - conditioning(chosen.design, q)[0]).max() <= 1e-12
    assert np.abs(points - (tip(chosen.design, q) - chosen.home.tip)).max() <= 1e-12
    assert np.linalg.norm(points, axis=1).max() == pytest.approx(RADIUS, abs=1e-9)
    row = chosen.as_dict()
    assert values.min() == row["min_sigma_square"] >= SIGMA_FLOOR
    title = figure.axes[len(candidates)].get_title()
    assert f"{row['admissible_lines']} of {row['lines']} directions admissible" in title


def test_the_axes_differ_and_the_chosen_one_ranks_first(candidates, figure):
    """The default axis ranks first and reaches; the axis across link 9 does not and its ball falls below the
    floor; the three maps differ (their tips and least singular values), though drawn on one colour scale."""
    assert np.allclose(candidates[0].design.axis, DEFAULT_AXIS)
    across = [c for c in candidates if np.allclose(c.design.axis, (0.0, 1.0, 0.0))][0]
    assert candidates[0].reaches and not across.reaches and across.home.check.square < SIGMA_FLOOR
    maps = [_scatter(ax) for ax in figure.axes[:len(candidates)]]
    lows = [float(v.min()) for _, _, v in maps]
    assert len(set(np.round(lows, 6))) == len(lows)
    for (_, a, _), (_, b, _) in zip(maps, maps[1:], strict=False):
        assert a.shape != b.shape or np.abs(a - b).max() > 1e-3
    norms = {(coll.norm.vmin, coll.norm.vmax) for coll, _, _ in maps}
    assert len(norms) == 1
    (vmin, vmax), = norms
    assert vmin <= min(lows) and vmin < SIGMA_FLOOR and vmax >= max(float(v.max()) for _, _, v in maps)


def test_a_design_that_does_not_reach_shows_its_failing_points(candidates):
    """Drawn first, the axis across link 9 gets the ball panel: its inadmissible points are crossed, as many as
    the lines' points that are solved but not admissible, and the title counts its admissible directions."""
    across = [c for c in candidates if np.allclose(c.design.axis, (0.0, 1.0, 0.0))][0]
    fig = plot_conditioning([across], n=100, seed=SEED)
    ball = fig.axes[1]
    lines = lines_from(across.design, across.home.q, sphere(DIRECTIONS), RADIUS, STEPS)
    bad = int((~lines.admissible() & lines.solved).sum())
    crosses = [c for c in ball.collections if c.get_array() is None and len(c._offsets3d[0]) > 1]
    assert bad > 0 and len(crosses) == 1 and len(crosses[0]._offsets3d[0]) == bad
    assert f"{across.home.check.admissible} of {DIRECTIONS} directions admissible" in ball.get_title()


def test_the_figure_explains_itself_and_is_wide(figure, tmp_path):
    """Titles, labels and the legend lie inside the figure, the legend off the data, at least 1600 px wide."""
    assert_texts_inside(figure)
    assert_legends_off_the_data(figure)
    assert_wide(figure, tmp_path)


def test_no_candidate_is_refused():
    """An empty list raises a ValueError saying what to give."""
    with pytest.raises(ValueError, match="at least one candidate"):
        plot_conditioning([])
