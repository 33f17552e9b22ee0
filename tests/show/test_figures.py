"""Tests of zrm_pin.show.figures: legends for what is drawn, shared scales, unclipped text, size.

Read from the Figure objects (drawn with Agg), not from pixel hashes.
"""

from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from PIL import Image

from zrm_pin import Arm
from zrm_pin.model.urdf import SET_COLOURS
from zrm_pin.planning.kinematics import forward_kinematics
from zrm_pin.planning.reach import reach
from zrm_pin.planning.selfmotion import self_motion
from zrm_pin.show.figures import DPI, plot_cases, plot_reach, plot_trajectory, save_png
from zrm_pin.show.links import link_segments

POINT_A, POINT_B = (0.50, 0.50), (0.55, 0.90)
SPLIT_A, SPLIT_B = (0.4924, -0.0053), (0.6222, -0.0460)  # common planes where no motion joins them, and others
Q_A = np.array([1.69, 3.72, 2.18])
LONG_TITLE = ("a single case whose description is far longer than the figure is wide, "
              "the way zrm simulate --png titles its picture: case name, path, timing and design, "
              "all of it on what would be one line")


@pytest.fixture(scope="module")
def arm():
    return Arm.exact()


def _run(arm, q_goal, duration=1.5, n=121):
    """A quintic joint line from Q_A to q_goal with its inverse-dynamics torques and base wrench."""
    t = np.linspace(0.0, duration, n)
    s = t / duration
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    d1 = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration
    d2 = (60 * s - 180 * s**2 + 120 * s**3) / duration**2
    dq = np.asarray(q_goal) - Q_A
    q, qd, qdd = Q_A + np.outer(shape, dq), np.outer(d1, dq), np.outer(d2, dq)
    robot = arm.robot
    tau = np.array([robot.inverse_dynamics(*k) for k in zip(q, qd, qdd, strict=True)])
    wrench = np.array([robot.base_wrench(*k) for k in zip(q, qd, qdd, strict=True)])
    return SimpleNamespace(t=t, q=q, tau=tau, wrench=wrench, end_effector=forward_kinematics(arm, q))


@pytest.fixture(scope="module")
def runs(arm):
    """Two motions with very different torques: a slow small move and a fast large one."""
    return {"small": _run(arm, Q_A + [-0.05, 0.10, 0.10], 2.0),
            "large": _run(arm, Q_A + [-0.20, 0.50, 0.95], 1.0)}


def _drawn(fig: Figure) -> Figure:
    FigureCanvasAgg(fig).draw()
    return fig


def _legends(fig: Figure):
    return [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None] + list(fig.legends)


def _handles(fig: Figure):
    return [h for legend in _legends(fig) for h in legend.legend_handles]


def _assert_texts_inside(fig: Figure) -> None:
    """Every title, axis label and legend lies inside the figure (nothing cut at an edge)."""
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    texts = [t for t in ([fig._suptitle] if fig._suptitle is not None else [])]
    for ax in fig.axes:
        texts += [ax.title, ax._left_title, ax.xaxis.label, ax.yaxis.label]
    items = [t for t in texts if t.get_text()] + _legends(fig)
    assert items
    for item in items:
        ext = item.get_window_extent(renderer)
        assert box.x0 - 0.5 <= ext.x0 and ext.x1 <= box.x1 + 0.5, f"{item} cut left/right: {ext} vs {box}"
        assert box.y0 - 0.5 <= ext.y0 and ext.y1 <= box.y1 + 0.5, f"{item} cut top/bottom: {ext} vs {box}"


def _assert_legends_off_the_data(fig: Figure) -> None:
    """No legend overlaps the data area of any axes."""
    renderer = fig.canvas.get_renderer()
    for legend in _legends(fig):
        ext = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not ext.overlaps(ax.bbox), "a legend covers the data of an axes"


def _assert_wide(fig: Figure, tmp_path) -> None:
    """At the default size and DPI the figure, and the PNG save_png writes, are at least 1600 px wide."""
    assert fig.get_figwidth() * DPI >= 1600
    save_png(fig, tmp_path / "f.png")
    with Image.open(tmp_path / "f.png") as img:
        assert img.width >= 1600
        assert img.width == pytest.approx(fig.get_figwidth() * DPI, abs=1)


def _rgb(artist) -> tuple[float, ...]:
    colour = artist.get_facecolor() if isinstance(artist, Patch) else artist.get_color()
    return tuple(np.round(to_rgb(colour), 3))


# -- Fig. 3 ---------------------------------------------------------------------


@pytest.mark.parametrize(("start", "goal", "b_mark"), [(POINT_A, POINT_B, 2.4), (SPLIT_A, SPLIT_B, None)])
def test_reach_legend_lists_exactly_the_drawn_branches_and_points(arm, tmp_path, start, goal, b_mark):
    """Fig. 3's legend has a style per branch self_motion finds, a colour per point, and shades on reach's planes."""
    fig = _drawn(plot_reach(arm, start, goal, b_mark=b_mark))
    branches = {p.branch for point in (start, goal) for p in self_motion(arm, point)}
    expected = {{"elbow+": "-", "elbow-": "--"}[b] for b in branches}
    handles = _handles(fig)
    absent = {"elbow+", "elbow-"} - branches
    notes = [h for h in handles if h.get_label().startswith("no ")]  # a branch the legend says is not drawn
    assert len(notes) == (1 if branches and absent else 0)
    assert all(branch in notes[0].get_label() for branch in absent) if notes else True
    assert all(branch not in notes[0].get_label() for branch in branches) if notes else True
    black = [h for h in handles if isinstance(h, Line2D) and _rgb(h) == (0.0, 0.0, 0.0) and h.get_linestyle() != ":"]
    assert {h.get_linestyle() for h in black} == expected
    ax = fig.axes[0]
    curve_colours = {_rgb(line) for line in ax.lines if line.get_linestyle() in ("-", "--")
                     and _rgb(line) != (0.0, 0.0, 0.0)}
    patch_colours = {_rgb(h) for h in handles if isinstance(h, Patch)}
    assert curve_colours and curve_colours <= patch_colours
    for handle in handles:  # every shade in the legend is drawn
        if isinstance(handle, Patch) and _rgb(handle) not in curve_colours and handle not in notes:
            assert any(_rgb(p) == _rgb(handle) for p in ax.patches), handle.get_label()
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
    _assert_texts_inside(fig)
    _assert_legends_off_the_data(fig)
    _assert_wide(fig, tmp_path)


# -- Fig. 5 ---------------------------------------------------------------------


def test_cases_share_the_torque_scale_and_the_picture_scale(arm, runs):
    """The torque panels of Fig. 5 share one y range covering every case; the snapshot panels share their limits."""
    fig = _drawn(plot_cases(arm, runs, "two motions"))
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
    fig = _drawn(plot_cases(arm, runs, "two motions"))
    handles = _handles(fig)
    colours = {_rgb(h) for h in handles}
    styles = {h.get_linestyle() for h in handles if isinstance(h, Line2D)}
    alphas = {1.0 if h.get_alpha() is None else round(h.get_alpha(), 3) for h in handles}
    for ax in fig.axes:
        for line in ax.lines:
            if line.get_marker() in ("+",):
                assert any(isinstance(h, Line2D) and h.get_marker() == "+" for h in handles)
                continue
            assert _rgb(line) in colours, f"colour {_rgb(line)} has no legend entry"
            assert line.get_linestyle() in styles
    drawn_alphas = {round(line.get_alpha(), 3) for ax in fig.axes for line in ax.lines if line.get_alpha() is not None}
    assert min(drawn_alphas) in alphas and max(drawn_alphas) in alphas
    labels = " ".join(h.get_label() for h in handles)
    assert "faint" in labels and "start" in labels and "dark" in labels and "end" in labels
    for group in SET_COLOURS:
        assert tuple(np.round(SET_COLOURS[group][:3], 3)) in colours
    _assert_legends_off_the_data(fig)


def test_cases_panel_letters_follow_the_columns(arm, runs):
    """Top panels read (a1), (b1) left to right and each bottom panel has its column's letter with a 2."""
    fig = _drawn(plot_cases(arm, runs))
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
    fig = _drawn(plot_cases(arm, {"large": runs["large"]}, LONG_TITLE))
    assert fig._suptitle.get_text().replace("\n", " ") == LONG_TITLE
    _assert_texts_inside(fig)
    _assert_legends_off_the_data(fig)
    _assert_wide(fig, tmp_path)


def test_three_cases_fit_and_are_wide(arm, runs, tmp_path):
    """Three columns keep their texts and legends inside the figure and off the data."""
    fig = _drawn(plot_cases(arm, dict(runs, again=runs["small"]), "Fig. 5 remade"))
    _assert_texts_inside(fig)
    _assert_legends_off_the_data(fig)
    _assert_wide(fig, tmp_path)


# -- a timed trajectory -----------------------------------------------------------


def test_trajectory_labels_each_limit_line(runs, tmp_path):
    """Every dotted limit line of plot_trajectory has a legend entry of its colour giving its value in N m."""
    r = runs["large"]
    limits = np.abs(r.tau).max(axis=0) * 1.1
    fig = _drawn(plot_trajectory(r.t, r.q, r.tau, r.wrench[:, 5], LONG_TITLE, tau_max=limits))
    dotted = [line for ax in fig.axes for line in ax.lines if line.get_linestyle() == ":"]
    assert len(dotted) == 6
    entries = [h for h in _handles(fig) if isinstance(h, Line2D) and h.get_linestyle() == ":"]
    for line in dotted:
        value = abs(line.get_ydata()[0])
        match = [h for h in entries if _rgb(h) == _rgb(line)]
        assert len(match) == 1 and f"{value:.3g} N m" in match[0].get_label()
    _assert_texts_inside(fig)
    _assert_legends_off_the_data(fig)
    _assert_wide(fig, tmp_path)



def _png_chunks(data: bytes) -> list[bytes]:
    """Return the chunk types of a PNG file, read from its bytes (signature, then length, type, data, CRC)."""
    import struct

    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    kinds, at = [], 8
    while at < len(data):
        (length,) = struct.unpack(">I", data[at:at + 4])
        kinds.append(data[at + 4:at + 8])
        at += 12 + length
    return kinds


def test_save_png_gives_the_same_bytes_for_the_same_figure_with_no_text(runs, tmp_path):
    """Two figures built alike and saved apart are byte-identical PNGs holding pixels only (no text or time chunk)."""
    res = runs["small"]
    paths = [tmp_path / "one.png", tmp_path / "two.png"]
    for path in paths:
        save_png(plot_trajectory(res.t, res.q, res.tau, res.wrench[:, 5], "same", tau_max=1.0), path)
    first, second = (p.read_bytes() for p in paths)
    assert first == second
    kinds = _png_chunks(first)
    assert kinds[0] == b"IHDR" and kinds[-1] == b"IEND" and b"IDAT" in kinds
    assert not {b"tEXt", b"zTXt", b"iTXt", b"tIME"} & set(kinds), kinds


def test_cases_snapshots_draw_all_nine_links_where_the_robot_puts_them(arm, runs):
    """Each snapshot of Fig. 5 draws nine segments in their set's colours whose ends are the robot's link ends
    (Pinocchio), link 9's free end the forward kinematics' tip, so that the three parallelograms close."""
    snapshots = 4
    fig = _drawn(plot_cases(arm, runs, snapshots=snapshots))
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
            assert _rgb(line) == tuple(np.round(SET_COLOURS[sets[name]][:3], 3))
        ends = np.array([p for a, b in segments.values() for p in (a, b)])
        tip = forward_kinematics(arm, run.q[k])
        assert np.min(np.linalg.norm(ends - tip, axis=1)) < 1e-9  # link 9 ends at the tip of Eq. (16)
    labels = " ".join(h.get_label() for h in _handles(fig))
    for group in (1, 2, 3):
        names = sorted(link.removeprefix("link") for link, g in sets.items() if g == group)
        assert all(n in labels for n in names) and f"set {group}" in labels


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

    fig = _drawn(plot_robustness(robust))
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
    _assert_texts_inside(fig)
    _assert_wide(fig, tmp_path)
