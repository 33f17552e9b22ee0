"""Input shaping: the ZV and ZVD impulse trains cancel a damped mode; the shaped trajectory is the sum of copies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin import Arm, ChoiceError, TimingError
from zrm_pin.cases import build_case
from zrm_pin.timing.shaping import ShapedTrajectory, Shaper, shaper


def _impulse_residual(sh, w, z, t):
    """The damped oscillator's response (natural frequency ``w`` [rad/s], ratio ``z``) to the shaper's impulses at
    times ``t`` after the last one, from its impulse response ``exp(-z w t) sin(wd t) / wd``."""
    wd = w * math.sqrt(1 - z * z)
    out = np.zeros_like(t)
    for a, ti in zip(sh.amplitudes, sh.times, strict=True):
        out += a * np.exp(-z * w * (t - ti)) * np.sin(wd * (t - ti)) / wd
    return out


@pytest.mark.parametrize("kind", ["zv", "zvd"])
@pytest.mark.parametrize(("w", "z"), [(12.0, 0.0), (7.0, 0.05), (30.0, 0.3)])
def test_shaper_leaves_no_vibration_of_its_mode(kind, w, z):
    """The impulses sum to 1, and the mode they are tuned to is left at rest after the last (its response below
    1e-12 of one impulse's), while a mode 20 % off keeps ringing."""
    sh = shaper(kind, w, z)
    assert sum(sh.amplitudes) == pytest.approx(1.0, abs=1e-15)
    t = sh.length + np.linspace(0.0, 3.0, 301)
    alone = np.abs(_impulse_residual(Shaper("one", (1.0,), (0.0,), w, z), w, z, t)).max()
    assert np.abs(_impulse_residual(sh, w, z, t)).max() <= 1e-12 * alone
    assert np.abs(_impulse_residual(sh, 1.2 * w, z, t)).max() > 1e-3 * alone


@pytest.mark.parametrize(("kind", "periods"), [("zv", 0.5), ("zvd", 1.0)])
def test_shaper_lengthens_the_move_by_half_or_one_damped_period(kind, periods):
    """ZV adds half a damped period, ZVD one: ``pi / wd`` and ``2 pi / wd``."""
    w, z = 9.0, 0.1
    assert shaper(kind, w, z).length == pytest.approx(periods * 2 * math.pi / (w * math.sqrt(1 - z * z)))


def test_shaped_trajectory_is_the_sum_of_shifted_copies():
    """The shaped Cartesian case starts and ends where the reference does, at rest, lasts the shaper's length longer,
    and at any instant equals the amplitudes' sum of the reference's shifted samples."""
    ref = build_case("cartesian", Arm.exact()).trajectory
    sh = shaper("zv", 12.0, 0.05)
    shaped = ShapedTrajectory(ref, sh)
    assert shaped.duration == pytest.approx(ref.duration + sh.length)
    q, qd, qdd = shaped.sample(np.array([0.0, shaped.duration]))
    q_ref = ref.sample(np.array([0.0, ref.duration]))[0]
    assert np.allclose(q, q_ref, atol=1e-12)
    assert np.allclose(qd, 0.0, atol=1e-12)
    t = 0.9
    expect = sum(a * ref.sample(np.array([min(max(t - ti, 0.0), ref.duration)]))[0][0]
                 for a, ti in zip(sh.amplitudes, sh.times, strict=True))
    assert np.allclose(shaped.sample(np.array([t]))[0][0], expect, atol=1e-14)
    # the rates are the derivative of the angles (central differences)
    h = 1e-5
    dq = (shaped.sample(np.array([t + h]))[0] - shaped.sample(np.array([t - h]))[0]) / (2 * h)
    assert np.allclose(shaped.sample(np.array([t]))[1], dq, atol=1e-6)


@pytest.mark.parametrize(("args", "error", "message"), [
    (("zv", 0.0, 0.0), TimingError, "shaper frequency = 0 must be finite and > 0"),
    (("zv", 10.0, 1.0), TimingError, "overdamped mode has no damped period"),
    (("zv", 10.0, -0.1), TimingError, r"not in \[0, 1\)"),
    (("zvdd", 10.0, 0.0), ChoiceError, "zvdd"),
])
def test_bad_shaper_is_refused(args, error, message):
    """A frequency that is not > 0, a ratio outside [0, 1) or an unknown kind raises naming it."""
    with pytest.raises(error, match=message):
        shaper(*args)
