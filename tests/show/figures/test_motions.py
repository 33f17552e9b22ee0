"""Tests of zrm_pin.show.figures.motions: Fig. 5's shared scales, legends and links, a trajectory's limit lines.

Read from the Figure objects (drawn with Agg), not from pixel hashes.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.lines import Line2D

from zrm_pin.model.urdf import SET_COLOURS
from zrm_pin.planning.kinematics import forward_kinematics
from zrm_pin.show.figures import plot_cases, plot_trajectory
from zrm_pin.show.links import link_segments

from .support import assert_legends_off_the_data, assert_texts_inside, assert_wide, handles_of, rendered, rgb_of

LONG_TITLE = ("a single case whose description is far longer than the figure is wide, "
              "the way zrm simulate --png titles its picture: case name, path, timing and design, "
              "all of it on what would be one line")


def test_cases_share_the_torque_scale_and_the_picture_scale(arm, runs):
    """The torque panels of Fig. 5 share one y range covering every case; the snapshot panels share their limits."""
    fig = rendered(plot_cases(arm, runs, "two motions"))
    tops = [ax for ax in fig.axes if ax.get_title().endswith("the nine links")]
    plots = [ax for ax in fig.axes if ax not in tops]
    assert len(tops) == len(plots) == 2
    assert plots[0].get_ylim() == plots[1].get_ylim()
    lo, hi = plots[0].get_ylim()
    for r in runs.values():
        assert lo <= min(r.tau.min(), r.wrench[:, 5].min()) and max(r.tau.max(), r.wrench[:, 5].max()) <= hi
    assert tops[0].get_xlim() == tops[1].get_xlim() and tops[0].get_ylim() == tops[1].get_ylim()


def test_cases_legends_name_every_colour_style_and_fading(arm, runs):
    """Each link colour, the faint and dark ends of the fading, the tip path's style and each torque have an entry."""
    fig = rendered(plot_cases(arm, runs, "two motions"))
    handles = handles_of(fig)
    colours = {rgb_of(h) for h in handles}
    styles = {h.get_linestyle() for h in handles if isinstance(h, Line2D)}
    alphas = {1.0 if h.get_alpha() is None else round(h.get_alpha(), 3) for h in handles}
    for ax in fig.axes:
        for line in ax.lines:
            if line.get_marker() in ("+",):
                assert any(isinstance(h, Line2D) and h.get_marker() == "+" for h in handles)
                continue
            assert rgb_of(line) in colours, f"colour {rgb_of(line)} has no legend entry"
            assert line.get_linestyle() in styles
    drawn_alphas = {round(line.get_alpha(), 3) for ax in fig.axes for line in ax.lines if line.get_alpha() is not None}
    assert min(drawn_alphas) in alphas and max(drawn_alphas) in alphas
    labels = " ".join(h.get_label() for h in handles)
    assert "faint" in labels and "start" in labels and "dark" in labels and "end" in labels
    for group in SET_COLOURS:
        assert tuple(np.round(SET_COLOURS[group][:3], 3)) in colours
    assert_legends_off_the_data(fig)


def test_cases_panel_letters_follow_the_columns(arm, runs):
    """Top panels read (a1), (b1) left to right and each bottom panel has its column's letter with a 2."""
    fig = rendered(plot_cases(arm, runs))
    found = {}
    for ax in fig.axes:
        match = re.match(r"\(([a-z])([12])\) (\w+)", ax.get_title())
        assert match, ax.get_title()
        found[(match[1], match[2])] = (ax.get_position().x0, match[3])
    assert set(found) == {("a", "1"), ("a", "2"), ("b", "1"), ("b", "2")}
    for letter in "ab":
        assert found[(letter, "1")][1] == found[(letter, "2")][1]  # the same case in one column
        assert found[(letter, "1")][0] == pytest.approx(found[(letter, "2")][0], abs=0.05)
    assert found[("a", "1")][0] < found[("b", "1")][0]
    assert [found[("a", "1")][1], found[("b", "1")][1]] == list(runs)


def test_single_case_long_title_is_wrapped_not_cut(arm, runs, tmp_path):
    """plot_cases with one result and a long title keeps the title and every label inside a >= 1600 px figure."""
    fig = rendered(plot_cases(arm, {"large": runs["large"]}, LONG_TITLE))
    assert fig._suptitle.get_text().replace("\n", " ") == LONG_TITLE
    assert_texts_inside(fig)
    assert_legends_off_the_data(fig)
    assert_wide(fig, tmp_path)


def test_three_cases_fit_and_are_wide(arm, runs, tmp_path):
    """Three columns keep their texts and legends inside the figure and off the data."""
    fig = rendered(plot_cases(arm, dict(runs, again=runs["small"]), "Fig. 5 remade"))
    assert_texts_inside(fig)
    assert_legends_off_the_data(fig)
    assert_wide(fig, tmp_path)


# -- a timed trajectory -----------------------------------------------------------


def test_trajectory_labels_each_limit_line(runs, tmp_path):
    """Every dotted limit line of plot_trajectory has a legend entry of its colour giving its value in N m."""
    r = runs["large"]
    limits = np.abs(r.tau).max(axis=0) * 1.1
    fig = rendered(plot_trajectory(r.t, r.q, r.tau, r.wrench[:, 5], LONG_TITLE, tau_max=limits))
    dotted = [line for ax in fig.axes for line in ax.lines if line.get_linestyle() == ":"]
    assert len(dotted) == 6
    entries = [h for h in handles_of(fig) if isinstance(h, Line2D) and h.get_linestyle() == ":"]
    for line in dotted:
        value = abs(line.get_ydata()[0])
        match = [h for h in entries if rgb_of(h) == rgb_of(line)]
        assert len(match) == 1 and f"{value:.3g} N m" in match[0].get_label()
    assert_texts_inside(fig)
    assert_legends_off_the_data(fig)
    assert_wide(fig, tmp_path)




def test_cases_snapshots_draw_all_nine_links_where_the_robot_puts_them(arm, runs):
    """Each snapshot of Fig. 5 draws nine segments in their set's colours whose ends are the robot's link ends
    (Pinocchio), link 9's free end the forward kinematics' tip, so that the three parallelograms close."""
    snapshots = 4
    fig = rendered(plot_cases(arm, runs, snapshots=snapshots))
    top = next(ax for ax in fig.axes if ax.get_title().startswith("(a1)"))
    links = [line for line in top.lines if line.get_linestyle() == "-" and line.get_marker() in ("None", "", None)]
    assert len(links) == 9 * snapshots
    run = runs["small"]
    picks = np.linspace(0, len(run.t) - 1, snapshots).astype(int)
    sets = arm.robot.mechanism.link_sets
    for j, k in enumerate(picks):
        drawn = links[9 * j: 9 * (j + 1)]
        segments = link_segments(arm.robot, run.q[k])
        assert len(segments) == 9
        for line, (name, (a, b)) in zip(drawn, segments.items(), strict=True):
            np.testing.assert_allclose(np.column_stack([line.get_xdata(), line.get_ydata()]), [a, b], atol=1e-12)
            assert rgb_of(line) == tuple(np.round(SET_COLOURS[sets[name]][:3], 3))
        ends = np.array([p for a, b in segments.values() for p in (a, b)])
        tip = forward_kinematics(arm, run.q[k])
        assert np.min(np.linalg.norm(ends - tip, axis=1)) < 1e-9  # link 9 ends at the tip of Eq. (16)
    labels = " ".join(h.get_label() for h in handles_of(fig))
    for group in (1, 2, 3):
        names = sorted(link.removeprefix("link") for link, g in sets.items() if g == group)
        assert all(n in labels for n in names) and f"set {group}" in labels

