"""Tests of zrm_pin.bench.parallel: robustness and the sweep on one core and on all cores, and the note
that says why a pool was slower."""

from __future__ import annotations

import os

import pytest

from zrm_pin import bench
from zrm_pin.bench.parallel import _bench_sweep, _per_run


def test_robustness_bench_measures_one_core_and_all_cores_with_the_same_peaks(results):
    """The robustness figures are positive rates on one core and on every core the process may use, side by
    side, and both measurements simulated the same arms to the same peaks."""
    rob = results["details"]["robustness"]
    assert results["robustness_samples_per_s"] == rob["samples_per_s_one_core"]["median"] > 0
    assert results["robustness_samples_per_s_all_cores"] == rob["samples_per_s_all_cores"]["median"] > 0
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert rob["cores"] == cores
    assert rob["identical"]
    assert rob["arms"] == bench.ROBUSTNESS_ARMS[0]  # a quick run
    assert rob["speedup"] == pytest.approx(rob["samples_per_s_all_cores"]["median"]
                                           / rob["samples_per_s_one_core"]["median"])
    text = bench.format_table(results)
    assert "robustness, perturbed arms" in text and f"all {cores} cores" in text
    if hasattr(os, "getloadavg"):
        assert all(len(rob["load_average"][k]) == 3 for k in ("before", "after"))
    assert rob["per_run"]["same_wrench"] and rob["per_run"]["base_wrench_ms"] > 0
    from zrm_pin.bench.table import GOALS

    op, goal, words = GOALS["robustness_samples_per_s_all_cores"]
    line = next(x for x in text.splitlines() if x.startswith(f"  the same on all {cores} cores [1/s]"))
    met = results["robustness_samples_per_s_all_cores"] >= goal
    status = line.rstrip().rsplit("  ", 1)[-1].strip()  # the last column
    assert op == ">=" and words in line and status == ("met" if met else "not met")


def test_a_perturbed_arm_run_observed_and_not_gives_the_same_wrench():
    """The per-run figures time one perturbed arm simulated and run unobserved, and the two runs' base wrenches
    are the same, bit for bit."""
    from zrm_pin import Arm
    from zrm_pin.cases import build_case

    arm = Arm.exact()
    per_run = _per_run(arm, build_case("reactionless", arm).trajectory, 1)
    assert per_run["same_wrench"] is True
    assert per_run["simulate_ms"] > 0 and per_run["base_wrench_ms"] > 0


def test_the_bench_section_measures_one_core_and_all_cores_on_the_same_table():
    """`zrm bench`'s sweep section: positive designs per second on one core and on a local cluster of every core
    the process may use, side by side, with the same table from both (quick mode, 8 designs)."""
    swp = _bench_sweep(True, None, reps=2)
    assert swp["designs"] == bench.SWEEP_DESIGNS[0] and swp["identical"] and swp["repeats"] == 2
    assert swp["designs_per_s_one_core"] == swp["rates_one_core"]["median"] > 0
    assert swp["designs_per_s_all_cores"] == swp["rates_all_cores"]["median"] > 0
    assert swp["rates_one_core"]["n"] == swp["rates_all_cores"]["n"] == 2
    assert swp["speedup"] == pytest.approx(swp["designs_per_s_all_cores"] / swp["designs_per_s_one_core"])
    assert swp["cores"] == (os.cpu_count() or 1) and "Dask" in swp["engine"]
    assert swp["startup_s"] > 0
    areas = swp["areas"]
    assert areas["found"] == "front" and areas["converged"] + areas["coarse"] + areas["bounds"] == swp["designs"]
    for side in ("stages_one_core", "stages_all_cores"):  # every design evaluated first, then some areas refined
        stages = swp[side]
        assert next(iter(stages)) == "evaluate" and stages["evaluate"]["designs"] == swp["designs"]
        assert all(v["wall_s"] > 0 for v in stages.values())
    assert swp["load"]["one_core"]["wall_s"] > 0 and swp["load"]["all_cores"]["wall_s"] > 0


def test_the_sweep_bench_space_is_the_example_space_file():
    """The benchmark sweeps the space of examples/space.toml: the same Space, apart from its name."""
    from dataclasses import replace

    from zrm_pin.sweep import load_space, parse_space

    from ..test_examples import EXAMPLES

    example = load_space(EXAMPLES / "space.toml")
    assert replace(parse_space(bench.SWEEP_SPACE), name="x") == replace(example, name="x")


def test_parallel_note_names_what_was_measured():
    """The note names the cores other programs kept busy when they did, the workers' extra CPU time per item when
    it was larger, and otherwise the workers' idle share; nothing measured gives no note."""
    one = {"wall_s": 2.0, "cpu_s": 2.0, "cpu_s_per_item": 0.25, "own_cores": 1.0, "other_cores": 0.1}
    busy = {"wall_s": 3.0, "cpu_s": 3.0, "cpu_s_per_item": 0.25, "own_cores": 1.0, "other_cores": 1.5}
    note = bench.parallel_note(one, busy, 2)
    assert note == "other programs kept 1.5 of the 2 cores busy during it (0.1 during the one-core run)"
    costly = dict(busy, other_cores=0.0, cpu_s_per_item=0.5)
    assert bench.parallel_note(one, costly, 2) == "its workers spent 2.00x the one-core run's CPU time per item"
    idle = dict(busy, other_cores=0.0, own_cores=0.5)
    assert "workers sat idle 75 % of the time" in bench.parallel_note(one, idle, 2)
    assert bench.parallel_note(None, busy, 2) == ""
