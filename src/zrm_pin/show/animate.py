"""A motion in meshcat: checked, resampled in real time and keyed into a ``meshcat.animation``, one or several.

:mod:`zrm_pin.show.scene` draws the arm (links through Pinocchio's MeshcatVisualizer, our overlay and
camera: x to the right, y up, the base-moment bar below the arm, a caption above it); this module turns
a motion into a ``meshcat.animation`` (:func:`animation`: every link, the end effector and the bar keyed
in real time) and several motions into one, side by side and in step on one clock
(:func:`comparison_animation`). :mod:`zrm_pin.show.pages` writes these as self-contained pages and
:mod:`zrm_pin.show.viewer` serves them live.

Every motion is shown with its name (``title=``) and its peak base moment [N m] above the arm. The moment
bar's scale (``moment_scale=``, the moment at the bar's end tick [N m]) defaults to a round number above the
motion's own peak; give several motions one scale (:func:`shared_moment_scale`) so that their bars compare:
a near-zero moment then shows a near-zero bar next to a large one. A floating base's pose is drawn magnified
(:func:`base_exaggeration`).

The public functions take an :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`) and unwrap it
once (:func:`zrm_pin.show._inputs.robot_of`); what they call takes the Robot.

Units: times [s], angles [rad], lengths [m], moments [N m].
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING

import meshcat
import meshcat.animation
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import positive, shown
from ..errors import ViewerError
from . import _inputs
from .scene import Scene, draw_side_by_side

if TYPE_CHECKING:
    from ..arm import Arm
    from ..model.robot import Robot

__all__ = [
    "MAX_COMPARED",
    "MAX_EXAGGERATION",
    "MAX_FRAMES",
    "MAX_TIME",
    "MAX_TITLE",
    "MIN_MOMENT_SCALE",
    "SHOWN_ATTITUDE",
    "animation",
    "base_exaggeration",
    "comparison_animation",
    "comparison_heading",
    "motion_heading",
    "shared_moment_scale",
]

#: Smallest scale of the moment bar [N m], so that round-off (a reactionless
#: motion gives |n_z| ~ 1e-12 N m) is not blown up to a full bar.
MIN_MOMENT_SCALE = 1e-3

#: Most frames an animation may have (at 30 fps: 55 min), over all the arms it moves.
MAX_FRAMES = 100_000

#: Most motions one comparison page shows side by side.
MAX_COMPARED = 6

#: Longest title or motion name [characters].
MAX_TITLE = 200

#: Largest sample time taken [s] (about 32 years: any real clock; keeps differences of times finite).
MAX_TIME = 1e9

#: A floating base's attitude is drawn magnified to at least this peak [rad] (about 3 degrees) ...
SHOWN_ATTITUDE = 0.05

#: ... by a power of ten at most this.
MAX_EXAGGERATION = 1e6

# -- motions -------------------------------------------------------------------


def _nice_scale(peak: float) -> float:
    """Return the smallest of 1, 2, 5 x 10^k at or above ``peak`` (at least MIN_MOMENT_SCALE) [N m]."""
    peak = max(float(peak), MIN_MOMENT_SCALE)
    k = np.floor(np.log10(peak))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10**k >= peak * (1 - 1e-12):
            return float(m * 10**k)
    return float(10 ** (k + 1))  # pragma: no cover


def _fps(fps: object) -> float:
    try:
        value = float(fps)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ViewerError(f"fps must be a number of frames per second (e.g. 30), got {shown(fps)}") from None
    if not (np.isfinite(value) and 1 <= value <= 240):
        raise ViewerError(f"fps {value:g} is out of range; give 1 to 240 frames per second")
    return value


def _title(title: object, what: str = "title") -> str:
    """Return a title or motion name as one line of text (at most MAX_TITLE characters)."""
    if not isinstance(title, str):
        raise ViewerError(f"{what} must be text, got a {type(title).__name__}")
    line = " ".join(title.split())
    if len(line) > MAX_TITLE:
        raise ViewerError(f"{what} has {len(line)} characters; give at most {MAX_TITLE}")
    return line


def _checked(times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike
             ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Check a motion; return its times from 0 [s], angles (N, 3) [rad] (unwrapped) and base moments (N,) [N m]."""
    t = _inputs.real_array(times, "times", "s", MAX_TIME).reshape(-1)
    n = _inputs.real_array(base_moment, "base_moment", "N m", _inputs.MAX_MOMENT).reshape(-1)
    q = _inputs.configurations(qs, "qs")
    if not (t.shape[0] == q.shape[0] == n.shape[0]):
        raise ViewerError(f"times ({t.shape[0]}), qs ({q.shape[0]}) and base_moment ({n.shape[0]}) "
                          "must have the same number of samples")
    if t.shape[0] > 1 and not np.all(np.diff(t) > 0):
        raise ViewerError("times must be strictly increasing (seconds)")
    return t - t[0], np.unwrap(q, axis=0), n


def _frame_times(duration: float, fps: float, arms: int = 1) -> NDArray[np.float64]:
    """Return frame times from 0 [s] at ``fps``; the last is ``duration`` exactly, even off the ``1 / fps`` grid."""
    count = np.floor(duration * fps + 1e-9) + 1  # a float: no overflow before the bound is checked
    if count * arms > MAX_FRAMES:
        raise ViewerError(f"the animation would have {count * arms:.3g} frames ({duration:.3g} s at {fps:g} fps"
                          f"{f', {arms} arms' if arms > 1 else ''}); give at most {MAX_FRAMES} frames: "
                          "lower fps or shorten the motion")
    count = int(count)
    tf = np.arange(count) / fps
    if count > 1 and tf[-1] < duration - 1e-9:  # keep the final pose exactly
        tf = np.append(tf, duration)
    return tf


def _resample(t: NDArray[np.float64], q: NDArray[np.float64], n: NDArray[np.float64], tf: NDArray[np.float64]
              ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Interpolate a checked motion linearly at the frame times ``tf`` [s]; after its end it holds its last pose."""
    qf = np.column_stack([np.interp(tf, t, q[:, j]) for j in range(3)])
    return qf, np.interp(tf, t, n)


def _trajectory(times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Check a motion and resample it at ``fps`` from its first time (real time).

    Returns:
        Frame times from 0 [s], angles (K, 3) [rad] (unwrapped) and base moments (K,) [N m]; the last
        frame is the last sample exactly, even off the ``1 / fps`` grid.
    """
    rate = _fps(fps)
    t, q, n = _checked(times, qs, base_moment)
    tf = _frame_times(float(t[-1]), rate)
    return (tf, *_resample(t, q, n, tf))


def _peak(base_moment: NDArray[np.float64]) -> float:
    """Return the largest |n_z| of the samples given [N m] (the number the page prints)."""
    return float(np.max(np.abs(base_moment)))


def _caption(name: str, peak: float) -> str:
    """Return the line drawn above an arm: its name and its peak base moment."""
    return f"{name}: peak |n_z| = {peak:.3g} N m" if name else f"peak base moment |n_z| = {peak:.3g} N m"


def shared_moment_scale(base_moments: Iterable[ArrayLike]) -> float:
    """Return one bar scale for several motions: the smallest 1, 2 or 5 x 10^k at or above their largest peak.

    Pass it as ``moment_scale=`` to every page (or the comparison page) so that their bars compare.

    Args:
        base_moments: The z base moments of each motion [N m], one array per motion.

    Returns:
        The moment at the bar's end tick [N m] (at least :data:`MIN_MOMENT_SCALE`).

    Raises:
        ViewerError: No motion, or moments that are not finite numbers.
    """
    peaks = []
    for m in base_moments:
        values = np.abs(_inputs.real_array(m, "base moments", "N m", _inputs.MAX_MOMENT)).reshape(-1)
        if not values.size:
            raise ViewerError("base moments must be non-empty arrays of numbers in N m")
        peaks.append(float(values.max()))
    if not peaks:
        raise ViewerError("give the base moments of at least one motion")
    return _nice_scale(max(peaks))


def _scale_of(moment_scale: float | None, peak: float) -> float:
    return _nice_scale(peak) if moment_scale is None else _inputs.moment_scale(moment_scale)


def _key(vis: meshcat.Visualizer, scenes: Sequence[Scene], tf: NDArray[np.float64],
         tracks: Sequence[tuple[NDArray[np.float64], NDArray[np.float64]]], fps: float, play: bool,
         poses: NDArray[np.float64] | None = None) -> meshcat.animation.Animation:
    """Draw each arm's tip path and first frame, then key every arm at the frame times ``tf`` on one clock.

    ``poses``: one arm's floating base pose (x, y, theta) at the frame times, (K, 3), as drawn (exaggerated), or
    None for a fixed base; the tip path is then drawn where the moving base puts it.
    """
    for scene, (q, n) in zip(scenes, tracks, strict=True):
        tips = np.array([scene.end_effector(qk) for qk in q]).T
        if poses is not None:
            c, sn = np.cos(poses[:, 2]), np.sin(poses[:, 2])
            tips = np.array([poses[:, 0] + c * tips[0] - sn * tips[1], poses[:, 1] + sn * tips[0] + c * tips[1],
                             tips[2]])
        scene.draw_path(tips)
        ee = scene.place(q[0])
        if poses is not None:
            scene.place_base(poses[0], tip=ee)
        scene.show_moment(n[0])
    anim = meshcat.animation.Animation(default_framerate=fps)
    for k, tk in enumerate(tf):
        # frame numbers at fps: the final pose, off the grid, keys its own time
        with anim.at_frame(vis, tk * fps if k == len(tf) - 1 else k) as frame:
            for scene, (q, n) in zip(scenes, tracks, strict=True):
                ee = scene.place(q[k], into=frame)
                scene.show_moment(n[k], into=frame)
                if poses is not None:
                    scene.place_base(poses[k], into=frame, tip=ee)
    if play:
        vis.set_animation(anim, play=True, repetitions=1)
    return anim


def base_exaggeration(base_pose: ArrayLike) -> float:
    """Return the factor a floating base's pose is drawn magnified by: the power of ten that makes its peak
    attitude at least :data:`SHOWN_ATTITUDE` rad (at most :data:`MAX_EXAGGERATION`), 1 if it already is or if the
    base does not turn (peak below 1e-9 rad: nothing to magnify).

    Raises:
        ViewerError: Not finite (N, 3) poses.
    """
    pose = _base_pose(base_pose)
    peak = float(np.abs(pose[:, 2]).max())
    if peak >= SHOWN_ATTITUDE or peak < 1e-9:
        return 1.0
    return float(min(10.0 ** math.ceil(math.log10(SHOWN_ATTITUDE / peak)), MAX_EXAGGERATION))


def _base_pose(base_pose: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    """Check floating base poses: finite (N, 3) [m, m, rad] (N = ``n`` if given)."""
    pose = np.asarray(_inputs.real_array(base_pose, "base_pose", "m, m, rad", 1e6), dtype=float)
    if pose.ndim != 2 or pose.shape[1] != 3 or len(pose) == 0 or (n is not None and len(pose) != n):
        raise ViewerError(f"base_pose must be (N, 3) poses (x, y, theta) [m, m, rad], one per sample"
                          f"{f' ({n})' if n is not None else ''}")
    return pose


def animation(vis: meshcat.Visualizer, arm: Arm | Robot, times: ArrayLike, qs: ArrayLike,
              base_moment: ArrayLike, fps: float = 30, *, play: bool = True, moment_scale: float | None = None,
              title: str = "", base_pose: ArrayLike | None = None, exaggeration: float | None = None,
              base_cm: ArrayLike = (0.0, 0.0)) -> meshcat.animation.Animation:
    """Draw the robot and build a real-time animation of a motion.

    Redraws the scene (a :class:`~zrm_pin.show.scene.Scene` framed on the whole motion, with the end
    effector's path as a magenta line and, above the arm, the title and the peak base moment of the
    samples given), then samples the motion at ``fps`` frames per second of real time (linear
    interpolation in time) and keys every link's pose (Pinocchio's ``MeshcatVisualizer.display``
    writing into the frame), the end effector and the base-moment bar.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
        times: Sample times, strictly increasing [s].
        qs: Absolute angles (N, 3) [rad].
        base_moment: z moment on the base at each sample (N,) [N m].
        fps: Frames per second of the animation.
        play: Also send it to ``vis`` (``vis.set_animation``), which plays it once
            in real time and holds the last frame.
        moment_scale: Moment at the bar's end tick [N m] (larger moments clip there); give several
            motions one scale (:func:`shared_moment_scale`) to compare their bars. Default the
            smallest 1/2/5 x 10^k at or above this motion's peak (at least :data:`MIN_MOMENT_SCALE`).
        title: The motion's name, drawn above the arm with its peak moment.
        base_pose: A floating base's pose ``(x, y, theta)`` at each sample (N, 3) [m, m, rad]
            (``SimulationResult.base_pose``): the base body (a grey square at ``base_cm`` [m]) and the arm on it
            are drawn there, the pose magnified by ``exaggeration`` (default :func:`base_exaggeration`), and the
            caption says by how much and the peak attitude. None: a fixed base.

    Returns:
        The ``meshcat.animation.Animation``.

    Raises:
        ViewerError: Inconsistent or non-finite inputs.
    """
    name = _title(title)
    tf, q, n = _trajectory(times, qs, base_moment, fps)
    t, _, moments = _checked(times, qs, base_moment)
    peak = _peak(moments)
    caption = _caption(name, peak)
    poses = None
    if base_pose is not None:
        pose = _base_pose(base_pose, len(t))
        factor = base_exaggeration(pose) if exaggeration is None else positive(exaggeration, "exaggeration", "-",
                                                                                 ViewerError)
        poses = factor * np.column_stack([np.interp(tf, t - t[0], pose[:, j]) for j in range(3)])
        caption += f"; base turns {float(np.abs(pose[:, 2]).max()):.3g} rad, drawn x{factor:g}"
    scene = Scene(vis, _inputs.robot_of(arm), q, _scale_of(moment_scale, peak), caption=caption)
    if poses is not None:
        scene.draw_spacecraft(base_cm)
    return _key(vis, [scene], tf, [(q, n)], _fps(fps), play, poses)


def _motions(motions: object) -> list[tuple[str, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]:
    """Check a comparison's motions: name -> (times [s], qs [rad], base_moment [N m]), two to MAX_COMPARED."""
    if not isinstance(motions, Mapping):
        raise ViewerError("motions must map each motion's name to (times, qs, base_moment)")
    if not 2 <= len(motions) <= MAX_COMPARED:
        raise ViewerError(f"give 2 to {MAX_COMPARED} motions to compare, got {len(motions)}")
    checked = []
    for name, motion in motions.items():
        label = _title(name, "a motion's name")
        if not (isinstance(motion, Sequence) and len(motion) == 3):
            raise ViewerError(f"motion {shown(label)} must be (times, qs, base_moment) in s, rad, N m")
        checked.append((label, *_checked(*motion)))
    return checked


def comparison_animation(vis: meshcat.Visualizer, arm: Arm | Robot,
                         motions: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], fps: float = 30, *,
                         play: bool = True, moment_scale: float | None = None) -> meshcat.animation.Animation:
    """Draw one arm per motion side by side and animate them in step, on one clock and one moment scale.

    The arms stand left to right in the order of ``motions`` (see
    :func:`~zrm_pin.show.scene.draw_side_by_side`), each with its tip path, its own moment bar and,
    above it, its name and peak base moment. Every arm is keyed at the same frame times, from 0 to
    the longest motion's duration (a shorter motion holds its last pose); each motion's clock
    starts at its first sample.

    Args:
        vis: A meshcat visualizer (``LoopbackServer().visualizer()``).
        arm: The :class:`~zrm_pin.arm.Arm` (or its :class:`~zrm_pin.model.robot.Robot`).
        motions: Name -> (times [s], qs (N, 3) [rad], base_moment (N,) [N m]), two to :data:`MAX_COMPARED`.
        fps: Frames per second of the animation.
        play: Also send it to ``vis``, which plays it once.
        moment_scale: Moment at every bar's end tick [N m]; default :func:`shared_moment_scale` of the motions.

    Returns:
        The ``meshcat.animation.Animation``.

    Raises:
        ViewerError: Bad or inconsistent inputs.
    """
    rate = _fps(fps)
    checked = _motions(motions)
    peaks = [_peak(n) for _, _, _, n in checked]
    scale = _scale_of(moment_scale, max(peaks))
    tf = _frame_times(max(float(t[-1]) for _, t, _, _ in checked), rate, arms=len(checked))
    tracks = [_resample(t, q, n, tf) for _, t, q, n in checked]
    scenes = draw_side_by_side(vis, arm, [q for q, _ in tracks], scale,
                               [_caption(name, peak) for (name, *_), peak in zip(checked, peaks, strict=True)])
    return _key(vis, scenes, tf, tracks, rate, play)


def motion_heading(times: ArrayLike, qs: ArrayLike, base_moment: ArrayLike, fps: float, title: str,
                   moment_scale: float | None, base_pose: ArrayLike | None = None) -> tuple[str, float, float]:
    """Check a motion as :func:`animation` will, before a server starts, and return what its page says of it.

    Args:
        times, qs, base_moment, fps, title, moment_scale, base_pose: As for :func:`animation` [s, rad, N m].

    Returns:
        The motion's name (one line), its peak |n_z| [N m] and the bar's scale [N m].

    Raises:
        ViewerError: Bad or inconsistent inputs.
    """
    name = _title(title)
    _trajectory(times, qs, base_moment, fps)
    moments = _checked(times, qs, base_moment)[2]
    peak = _peak(moments)
    scale = _scale_of(moment_scale, peak)
    if base_pose is not None:
        _base_pose(base_pose, len(moments))
    return name, peak, scale


def comparison_heading(motions: Mapping[str, tuple[ArrayLike, ArrayLike, ArrayLike]], fps: float, title: str,
                       moment_scale: float | None) -> tuple[str, list[tuple[str, float]], float]:
    """Check a comparison as :func:`comparison_animation` will, and return what its page says of it.

    Args:
        motions, fps, moment_scale: As for :func:`comparison_animation` [s, rad, N m].
        title: The page's title; default the names joined by "vs".

    Returns:
        The heading, each motion's (name, peak |n_z| [N m]) and the bars' one scale [N m].

    Raises:
        ViewerError: Bad or inconsistent inputs.
    """
    _fps(fps)
    checked = _motions(motions)
    peaks = [(name, _peak(n)) for name, _, _, n in checked]
    scale = _scale_of(moment_scale, max(p for _, p in peaks))
    heading = _title(title) or " vs ".join(name for name, _ in peaks)
    return heading, peaks, scale
