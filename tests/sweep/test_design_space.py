"""Tests of zrm_pin.sweep.design_space: the design variables, the seeded draws and a draw's parameter set."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import TABLE_I
from zrm_pin.sweep.design_space import VARIABLES, SweepError
from zrm_pin.sweep.space import load_space, parse_space

from .support import write_space


def test_design_0_is_the_base_and_the_others_lie_in_their_ranges(space):
    """Row 0 of the draws is the base design's values; every other row lies inside the ranges."""
    x = space.designs(64, seed=3)
    np.testing.assert_array_equal(x[0], [TABLE_I.l[0], TABLE_I.l[4], TABLE_I.l[8], TABLE_I.m[8]])
    low = np.array([space.ranges[v][0] for v in space.variables])
    high = np.array([space.ranges[v][1] for v in space.variables])
    assert np.all((x[1:] >= low) & (x[1:] <= high))
    assert len(np.unique(x[1:], axis=0)) == 63


def test_design_i_depends_on_the_seed_and_i_alone(space):
    """The first designs of a longer sweep are those of a shorter one, bit for bit; another seed draws others."""
    short, long = space.designs(5, seed=11), space.designs(37, seed=11)
    np.testing.assert_array_equal(short, long[:5])
    other = space.designs(5, seed=12)
    np.testing.assert_array_equal(other[0], short[0])
    assert not np.any(np.all(other[1:] == short[1:], axis=1))


def test_the_draws_fill_the_space_like_a_low_discrepancy_sequence(space):
    """Scrambled Sobol points: each variable's 256 draws fall 64 into each quarter of its range (a Sobol
    property at a power of 2 that random draws hold with a probability of about 1e-4)."""
    x = space.designs(257, seed=0)[1:]
    for j, v in enumerate(space.variables):
        lo, hi = space.ranges[v]
        quarters = np.floor(4 * (x[:, j] - lo) / (hi - lo)).astype(int)
        assert np.bincount(quarters, minlength=4).tolist() == [64, 64, 64, 64]


def test_lengths_tied_by_a_parallelogram_follow_their_lead(space):
    """Setting l1 moves l4 and l6, l5 moves l8; masses change alone; the CMs stay the base's."""
    p, payload = space.params_of([0.55, 0.40, 0.33, 0.3])
    assert p.l[0] == p.l[3] == p.l[5] == 0.55
    assert p.l[4] == p.l[7] == 0.40 and p.l[8] == 0.33
    assert p.l[2] == p.l[6] == TABLE_I.l[2] and p.l[1] == TABLE_I.l[1]
    assert p.m[8] == 0.3 and p.m[:8] == TABLE_I.m[:8] and p.I == TABLE_I.I and p.lc == TABLE_I.lc
    assert payload is None


def test_l3_moves_l7_and_payload_and_inertias_are_variables(tmp_path):
    """l3 moves l7; a payload range gives the design a payload of that mass; I2 is set alone."""
    s = load_space(write_space(tmp_path, "[vary]\nl3 = [0.1, 0.3]\npayload = [0.0, 1.0]\nI2 = [0.001, 0.01]\n"))
    assert s.variables == ("l3", "I2", "payload")
    p, payload = s.params_of([0.25, 0.005, 0.7])
    assert p.l[2] == p.l[6] == 0.25 and p.I[1] == 0.005 and payload.mass == 0.7
    assert s.params_of([0.25, 0.005, 0.0])[1] is None


@pytest.mark.parametrize(("n", "seed"), [(0, 0), (-1, 0), (2.5, 0), (10**6, 0), (5, -1), (5, 2**40)])
def test_bad_counts_and_seeds_of_the_draws_are_refused(space, n, seed):
    """n from 1 to MAX_DESIGNS and a seed from 0 to MAX_SEED; anything else is one SweepError line."""
    with pytest.raises(SweepError) as info:
        space.designs(n, seed)
    assert "\n" not in str(info.value)


def test_every_variable_name_is_a_parameter_file_field_and_no_tied_length_is_one():
    """The variables are l1 l2 l3 l5 l9, m1..m9, I1..I9 and payload."""
    assert list(VARIABLES) == ["l1", "l2", "l3", "l5", "l9", *(f"m{i}" for i in range(1, 10)),
                               *(f"I{i}" for i in range(1, 10)), "payload"]
    assert parse_space({"vary": {"I9": [0.001, 0.01]}}).variables == ("I9",)
