"""Input shaping as the peer of the reactionless motion on a compliant base: residuals, durations, mistuning."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import Arm, SimulationError
from zrm_pin.cases import build_case
from zrm_pin.compliant_study import compare_on_compliant, shaped
from zrm_pin.model.compliant import EXAMPLE_COMPLIANT, CompliantBase
from zrm_pin.model.hardware import FloatingBase


@pytest.fixture(scope="module")
def comparison():
    """The exact design on the example platform: ZV-shaped against unshaped and reactionless, mistuned +-20 %."""
    return compare_on_compliant(Arm.exact(), EXAMPLE_COMPLIANT, "zv")


def test_zv_cuts_the_residual_by_95_percent_at_the_modelled_frequency(comparison):
    """Tuned to the model's mode, the ZV-shaped Cartesian motion leaves at most 5 % of the unshaped residual
    rotation and of its tip residual."""
    runs = comparison.runs
    assert comparison.cut >= 0.95
    assert runs["cartesian shaped"].tip_residual <= 0.05 * runs["cartesian"].tip_residual


def test_zv_lengthens_the_move_by_half_a_damped_period(comparison):
    """The shaped move is longer than the unshaped by half the damped period of the base's slowest mode, that
    period computed from its frequency and damping ratio."""
    runs, modes = comparison.runs, comparison.modes
    wd = modes.frequencies[0] * np.sqrt(1 - modes.damping_ratios[0] ** 2)
    assert runs["cartesian shaped"].duration - runs["cartesian"].duration == pytest.approx(np.pi / wd, rel=1e-12)
    assert runs["reactionless"].duration == runs["cartesian"].duration


def test_mistuned_shaper_leaves_a_residual_the_reactionless_motion_does_not(comparison):
    """On the base 20 % off in frequency the shaper tuned to the nominal base cuts less than on it (a residual of
    more than 5 % of the unshaped motion's), while the reactionless motion leaves the base at rest to rounding on
    every base."""
    for factor, runs in comparison.mistuned.items():
        left = runs["cartesian shaped"].residual_attitude / runs["cartesian"].residual_attitude
        assert left > 1.0 - comparison.cut, factor
        assert left > 0.05, factor
        assert runs["reactionless"].residual_attitude < 1e-12
        assert runs["cartesian"].modes.frequencies[0] == pytest.approx(
            factor * comparison.modes.frequencies[0], rel=0.05)
    assert comparison.runs["reactionless"].residual_attitude < 1e-12


def test_rows_cover_the_three_motions_on_the_three_bases(comparison):
    """The table has the three motions on the nominal and both mistuned bases, their residuals as the runs say."""
    rows = comparison.rows()
    assert [(r["frequency_factor"], r["motion"]) for r in rows] == [
        (f, m) for f in (1.0, 0.8, 1.2) for m in ("cartesian", "cartesian shaped", "reactionless")]
    assert rows[1]["base_residual_attitude"] == comparison.runs["cartesian shaped"].residual_attitude


def test_overdamped_base_cannot_be_shaped():
    """A base damped past critical is simulated but not shaped: one line saying it does not ring."""
    arm = Arm.exact()
    heavy = CompliantBase(FloatingBase(50.0, 5.0), 1000.0, 400.0)
    with pytest.raises(SimulationError, match="overdamped"):
        shaped(arm, build_case("cartesian", arm).trajectory, heavy)


def test_bad_mistuning_is_refused():
    """A mistuning of 1 or more is refused with the fix."""
    with pytest.raises(SimulationError, match="must be below 1"):
        compare_on_compliant(Arm.exact(), EXAMPLE_COMPLIANT, mistuning=1.0)
