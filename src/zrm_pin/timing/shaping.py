"""Input shaping: Singer and Seering's zero-vibration shapers, applied to a timed joint trajectory.

A shaper is a short train of impulses ``(A_i, t_i)``, ``sum A_i = 1``, timed to a mode of natural frequency ``w``
[rad/s] and damping ratio ``zeta``; with ``K = exp(-zeta pi / sqrt(1 - zeta^2))`` and the damped period
``Td = 2 pi / (w sqrt(1 - zeta^2))``:

* ZV (zero vibration): ``A = (1, K) / (1 + K)`` at ``t = (0, Td / 2)``;
* ZVD (zero vibration and derivative, more robust to a mistuned mode): ``A = (1, 2K, K^2) / (1 + K)^2`` at
  ``t = (0, Td / 2, Td)``.

For a linear system lightly excited by the motion, convolving the command with the train leaves no residual
vibration of that mode at the end; the move lengthens by the train's last time (half a damped period for ZV,
one for ZVD). :class:`ShapedTrajectory` is the convolution of a timed reference with the train: the sum of its
time-shifted copies ``q_s(t) = sum A_i q(t - t_i)`` (before its start a copy holds the start, after its end the
end, at rest), and its rates and accelerations the same sums, so it starts and ends where the reference does.

Units: s, rad/s, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import choice, finite, positive, shown
from ..errors import TimingError

__all__ = ["SHAPERS", "ShapedTrajectory", "Shaper", "shaper"]

#: The shapers :func:`shaper` builds.
SHAPERS = ("zv", "zvd")


@dataclass(frozen=True)
class Shaper:
    """A train of impulses for one mode.

    Attributes:
        kind: ``"zv"`` or ``"zvd"``.
        amplitudes: The impulses' amplitudes [-], summing to 1.
        times: Their times [s], the first 0.
        frequency: The mode's natural frequency it is tuned to [rad/s].
        damping: The mode's damping ratio it is tuned to [-].
    """

    kind: str
    amplitudes: tuple[float, ...]
    times: tuple[float, ...]
    frequency: float
    damping: float

    @property
    def length(self) -> float:
        """How much the shaper lengthens a move: its last impulse's time [s]."""
        return self.times[-1]


def shaper(kind: str, frequency: float, damping: float = 0.0) -> Shaper:
    """Return the ZV or ZVD shaper for a mode (see the module notes).

    Args:
        kind: ``"zv"`` or ``"zvd"``.
        frequency: The mode's natural (undamped) frequency [rad/s], > 0.
        damping: Its damping ratio [-], in [0, 1) (an overdamped mode has no period to time impulses to).

    Raises:
        TimingError: A frequency that is not > 0 or a damping ratio outside [0, 1).
        ChoiceError: An unknown ``kind``.
    """
    kind = choice(kind, "shaper", SHAPERS)
    w = positive(frequency, "shaper frequency", "rad/s", TimingError)
    z = finite(damping, "shaper damping ratio", TimingError, bound=None)
    if not 0.0 <= z < 1.0:
        raise TimingError(f"shaper damping ratio = {shown(damping)} is not in [0, 1): an overdamped mode has no damped "
                          "period to time the impulses to; shape for a mode with zeta < 1, or do not shape")
    root = math.sqrt(1.0 - z * z)
    K = math.exp(-z * math.pi / root)
    half = math.pi / (w * root)
    if kind == "zv":
        return Shaper(kind, (1 / (1 + K), K / (1 + K)), (0.0, half), w, z)
    d = (1 + K) ** 2
    return Shaper(kind, (1 / d, 2 * K / d, K * K / d), (0.0, half, 2 * half), w, z)


class ShapedTrajectory:
    """A timed joint trajectory convolved with a shaper's impulses (see the module notes).

    Args:
        reference: The timed trajectory (``duration`` [s], ``sample(t)`` -> (q, qd, qdd), each (N, 3)), starting
            and ending at rest.
        shaper: The impulse train.

    Raises:
        TimingError: ``shaper`` is not a :class:`Shaper` or ``reference`` has no ``duration`` and ``sample``.
    """

    def __init__(self, reference: Any, shaper: Shaper) -> None:
        if not isinstance(shaper, Shaper):
            raise TimingError(f"shaper = {shown(shaper)} is not a Shaper; give zrm_pin.timing.shaping.shaper('zv', w)")
        if not (hasattr(reference, "duration") and callable(getattr(reference, "sample", None))):
            raise TimingError(f"reference = {shown(reference)} is not a timed trajectory (duration, sample(t)); give "
                              "e.g. a zrm_pin.timing.Trajectory")
        self.reference = reference
        self.shaper = shaper

    @property
    def duration(self) -> float:
        """The shaped move's duration: the reference's plus the shaper's length [s]."""
        return float(self.reference.duration) + self.shaper.length

    def sample(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(q, qd, qdd)`` [rad, rad/s, rad/s^2] at times ``t`` [s], each (N, 3): the sums of the shifted
        copies."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        T = float(self.reference.duration)
        q, qd, qdd = np.zeros((len(t), 3)), np.zeros((len(t), 3)), np.zeros((len(t), 3))
        for a, ti in zip(self.shaper.amplitudes, self.shaper.times, strict=True):
            local = t - ti
            inside = (local >= 0.0) & (local <= T)
            qi, qdi, qddi = self.reference.sample(np.clip(local, 0.0, T))
            q += a * np.asarray(qi)
            qd += a * np.where(inside[:, None], qdi, 0.0)
            qdd += a * np.where(inside[:, None], qddi, 0.0)
        return q, qd, qdd
