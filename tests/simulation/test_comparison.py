"""Tests of zrm_pin.simulation.comparison: both closed-loop laws on one plant and reference."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import SimulationError
from zrm_pin.simulation import simulate
from zrm_pin.simulation.comparison import compare_controllers

from ..timing.support import assert_clean_error

OFFSET = (0.005, 0.0)


def test_each_run_is_simulate_under_its_law(space, reference):
    """The comparison's two runs are simulate's runs under each law with the same options, sample for sample."""
    options = {"initial_offset": OFFSET, "t_end": reference.duration}
    runs = compare_controllers(space, reference, **options)
    assert not np.array_equal(runs.computed_torque.tau, runs.reaction_free.tau)  # the two laws differ here
    for run, control in ((runs.computed_torque, "computed-torque"), (runs.reaction_free, "reaction-free")):
        alone = simulate(space, reference, control=control, **options)
        assert np.array_equal(run.t, alone.t) and np.array_equal(run.q, alone.q) and np.array_equal(run.tau, alone.tau)
    summary = runs.summary()
    assert set(summary) == {"computed_torque", "reaction_free"}
    assert summary["reaction_free"]["peak_base_moment"] == runs.reaction_free.summary()["peak_base_moment"]


def test_a_law_given_is_refused(space, reference):
    """The comparison runs both laws: a control given is a one-line error."""
    with pytest.raises(SimulationError) as info:
        compare_controllers(space, reference, control="reaction-free", t_end=0.05)
    assert_clean_error(info.value, "control")
