"""Shared fixtures of the tests of zrm_pin.bench: one quick run of every benchmark, the designs, the
simulation benchmark's motion (each built once for the whole folder)."""

from __future__ import annotations

import os

import pytest

from zrm_pin import Arm, bench
from zrm_pin.cases import build_case


@pytest.fixture(scope="package")
def results():
    before = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    out = bench.run_benchmarks(quick=True, repeats=1)
    if before is not None:
        assert os.sched_getaffinity(0) == before  # the pinning to one core is undone
    return out


@pytest.fixture(scope="package")
def arms():
    return {d: Arm.design(d) for d in ("exact", "table-i")}


@pytest.fixture(scope="package")
def bench_motion(arms):
    """The simulation benchmark's motion, built here: case 1 on Table I as printed, gravity on."""
    return build_case("cartesian", arms["table-i"])
