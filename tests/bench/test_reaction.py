"""Tests of zrm_pin.bench.reaction: the floating-base reaction query on the Panda, timed.

No timing thresholds: the figures depend on the machine.
"""

from __future__ import annotations

import math

import pytest

from zrm_pin.bench.reaction import (
    REACTION_BASE_INERTIA,
    REACTION_BASE_MASS,
    REACTION_JOINTS,
    REACTION_LINE,
    _bench_reaction,
)
from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.reaction import reaction


def test_reaction_benchmark_times_the_query_it_answers():
    """The benchmark's latency is a positive median over its repeats, and the answer it reports is the reaction's
    own: the final attitude of the same query, its momentum and CM checks small."""
    out = _bench_reaction(2)
    assert out["latency_ms"]["n"] == 2 and out["latency_ms"]["median"] > 0
    body = Multibody.from_urdf(robot_urdf("panda"), joints=REACTION_JOINTS, base="floating",
                               base_mass=REACTION_BASE_MASS, base_inertia=REACTION_BASE_INERTIA, gravity=False)
    q0, q1, duration = REACTION_LINE
    s = reaction(body, q0, q1, duration=duration).summary()
    assert out["base_attitude_final_rad"] == pytest.approx(s["base_attitude_final"], rel=1e-12)
    assert out["samples"] == s["samples"] and math.isfinite(out["momentum_drift"])
    assert out["momentum_drift"] < 1e-12 and out["cm_drift_m"] < 1e-10
