"""Shared fixtures and property-test helpers: the designs and robots of the paper."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, settings
from hypothesis import strategies as st

from zrm_pin import TABLE_I, Arm
from zrm_pin.limits import DEFAULT_LIMITS, angles_from_relative
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameters import Params
from zrm_pin.model.robot import load_robot

from .hostile import dirs  # noqa: F401 - the hostile input files, a fixture of the hardening tests


@pytest.fixture(scope="session")
def exact_params() -> Params:
    """Table I made exact: Eq. (10)'s solution nearest the printed lc."""
    return solve_balance(TABLE_I, near=TABLE_I.lc)


@pytest.fixture(scope="session")
def table_robot():
    """The robot of Table I as printed."""
    return load_robot(TABLE_I)


@pytest.fixture(scope="session")
def exact_robot(exact_params):
    """The robot of the exact design."""
    return load_robot(exact_params)


@pytest.fixture(scope="module")
def arm() -> Arm:
    """The exact design as an Arm (a test module may define its own ``arm`` instead)."""
    return Arm.exact()


@pytest.fixture(scope="module")
def reference(arm: Arm) -> Any:
    """The reactionless reference motion of the module's ``arm`` (Fig. 5's case), as the robustness tests take it."""
    from zrm_pin.cases import build_case

    return build_case("reactionless", arm).trajectory


def random_params(rng: np.random.Generator) -> Params:
    """Return a random valid parameter set (shared lengths kept)."""
    l = rng.uniform(0.1, 0.8, 9)
    l[3] = l[5] = l[0]
    l[7] = l[4]
    l[6] = l[2]
    return Params(l=tuple(l), m=tuple(rng.uniform(0.2, 5.0, 9)), I=tuple(rng.uniform(0.001, 0.3, 9)),
                  lc=tuple(rng.uniform(-0.3, 0.3, 9)), g=float(rng.uniform(0.0, 12.0)))


# --------------------------------------------------------------------------- property tests on the exact design

#: Table I made exact, the arm of the property tests.
EXACT = Arm.exact()
PROPERTY = settings(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow,
                                                                             HealthCheck.filter_too_much])
ALPHA = st.floats(DEFAULT_LIMITS.alpha1[0], DEFAULT_LIMITS.alpha1[1], allow_nan=False)
Q1 = st.floats(-math.pi, math.pi, allow_nan=False, exclude_min=True)


def config_within_limits(q1: float, a1: float, a2: float, slack: float = 1e-3) -> np.ndarray:
    """Return the configuration (q1, a1, a2), assuming it lies ``slack`` [rad] inside the default limits."""
    q = angles_from_relative(q1, a1, a2)
    assume(float(DEFAULT_LIMITS.slack_relative(a1, a2)) > slack)
    return q


def on_plane(b: float, a1: float, a2: float) -> np.ndarray:
    """Return the configuration with relative angles (a1, a2) on the plane b of EXACT (q1 from Eq. 18)."""
    lam = EXACT.lam
    q1 = (b - lam[1] * a1 - lam[2] * (a1 + a2 - math.pi)) / lam.sum()
    return angles_from_relative(q1, a1, a2)
