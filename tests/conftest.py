"""Shared fixtures: the designs and robots of the paper."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import TABLE_I
from zrm_pin.design import solve_balance
from zrm_pin.dynamics import load_robot
from zrm_pin.parameters import Params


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


def random_params(rng: np.random.Generator) -> Params:
    """Return a random valid parameter set (shared lengths kept)."""
    l = rng.uniform(0.1, 0.8, 9)
    l[3] = l[5] = l[0]
    l[7] = l[4]
    l[6] = l[2]
    return Params(l=tuple(l), m=tuple(rng.uniform(0.2, 5.0, 9)), I=tuple(rng.uniform(0.001, 0.3, 9)),
                  lc=tuple(rng.uniform(-0.3, 0.3, 9)), g=float(rng.uniform(0.0, 12.0)))
