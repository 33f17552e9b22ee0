"""The benchmarks of ``zrm bench`` on one core and on the shared local Dask cluster: robustness and the sweep.

:func:`_open_pool` opens the cluster of one worker per core once, timed; :func:`_bench_robustness` measures
perturbed arms per second of :func:`zrm_pin.robustness.robustness` and :func:`_bench_sweep` designs per second of
:func:`zrm_pin.sweep.sweep`, each in this process on its one core and on the pool, side by side;
:func:`parallel_note` says, from the CPU load measured during both, why a pool slower than one core was.
"""

from __future__ import annotations

import math
import os
import time
from typing import Any

import numpy as np

from ._common import ROBUSTNESS_ARMS, SWEEP_DESIGNS, motion_name
from ._measure import _cpu_clock, _load, _stats, _timed

#: The CM-distance tolerance of the robustness measurement's perturbed arms [m].
ROBUSTNESS_SIGMA_LC = 1e-3

#: The space of the sweep measurement: that of ``examples/space.toml`` (four variables around Table I, every
#: other key at its default; tests/bench/test_parallel.py holds the two equal).
SWEEP_SPACE: dict[str, Any] = {"vary": {"l1": [0.40, 0.60], "l5": [0.36, 0.56], "l9": [0.25, 0.40],
                                        "m9": [0.15, 0.40]}}

#: The sweep space's name in the figures.
SWEEP_SPACE_NAME = "the space of examples/space.toml (l1, l5, l9, m9 around Table I)"


def _open_pool(cores: set[int] | None) -> tuple[Any, dict[str, Any]]:
    """Open the local Dask cluster of one worker per core the process may use, timed; return it and its figures.

    ``cores``: the CPUs the process may use (restored while the workers are spawned, so that they run on every
    core, then the process is pinned to one again), or None where the system has no affinity (then
    :func:`os.cpu_count` workers).
    """
    from ..cluster import Engine

    many = len(cores) if cores else (os.cpu_count() or 1)
    if cores:
        os.sched_setaffinity(0, cores)
    try:
        start = time.perf_counter()
        engine = Engine(workers=many)
        engine.open()  # spawned after the affinity is restored: on every core; the workers import zrm_pin
        startup = time.perf_counter() - start
    finally:
        if cores:
            os.sched_setaffinity(0, {min(cores)})
    return engine, {"workers": many, "startup_s": startup, "engine": engine.describe()}


def parallel_note(one: dict[str, float] | None, many: dict[str, float] | None, cores: int) -> str:
    """Return why an all-cores measurement was slower than the one-core one, from what was measured during both.

    Args:
        one, many: :func:`_load` of the one-core and the all-cores runs (None: not measured).
        cores: Worker processes of the all-cores run.

    Returns:
        One clause: the cores other programs kept busy during the all-cores run (out of ``cores``), and the CPU
        time per item the workers spent against the one-core run's; "" when nothing was measured.
    """
    if one is None or many is None:
        return ""
    parts = []
    if many["other_cores"] >= 0.25:
        parts.append(f"other programs kept {many['other_cores']:.1f} of the {cores} cores busy during it "
                     f"({one['other_cores']:.1f} during the one-core run)")
    per_item = many["cpu_s_per_item"] / one["cpu_s_per_item"] if one["cpu_s_per_item"] > 0 else math.nan
    if per_item >= 1.25:
        parts.append(f"its workers spent {per_item:.2f}x the one-core run's CPU time per item")
    idle = 1.0 - many["own_cores"] / cores
    if not parts:
        parts.append(f"with the machine otherwise idle ({many['other_cores']:.1f} cores busy elsewhere), its "
                     f"workers sat idle {100 * max(idle, 0.0):.0f} % of the time (Dask's scheduling and transfer)")
    return "; ".join(parts)


def _why_slower(load: dict[str, dict[str, float] | None], cores: int, speedup: float) -> str:
    """Return :func:`parallel_note` of a measurement whose all-cores figure is below its one-core one, else ""."""
    if speedup >= 1:
        return ""
    return (parallel_note(load["one_core"], load["all_cores"], cores)
            or "the load during it could not be measured (psutil could not read the CPU times)")


def _per_run(arm: Any, reference: Any, reps: int) -> dict[str, Any]:
    """Where one perturbed arm's time goes: the median wall time [ms] of its run observed
    (:func:`~zrm_pin.simulation.simulate`, as one sample took it before) and unobserved
    (:func:`~zrm_pin.simulation.base_wrench`, as the Monte Carlo takes it), on this process's core, and whether
    the two gave the same base wrench."""
    from ..robustness import Tolerances, parameter_errors, perturbed_params
    from ..simulation import base_wrench, simulate

    errors = parameter_errors(Tolerances(lc=ROBUSTNESS_SIGMA_LC), 1, 0)[0]
    plant = type(arm)(perturbed_params(arm.params, errors), arm.limits, f"{arm.name}, perturbed")
    slow_times, slow = _timed(lambda: simulate(plant, reference, controller=arm), reps)
    fast_times, fast = _timed(lambda: base_wrench(plant, reference, controller=arm), reps)
    return {"simulate_ms": 1e3 * _stats(slow_times)["median"], "base_wrench_ms": 1e3 * _stats(fast_times)["median"],
            "same_wrench": bool(np.array_equal(slow.wrench, fast[1]))}


def _bench_robustness(arm: Any, case: Any, reps: int, quick: bool, engine: Any) -> dict[str, Any]:
    """Perturbed arms per second of :func:`~zrm_pin.robustness.robustness`, on one core and on the pool ``engine``
    (:func:`_open_pool`), with the machine's load averages before and after, and one arm's run observed and not
    (:func:`_per_run`)."""
    from ..cluster import Engine
    from ..robustness import robustness

    n = ROBUSTNESS_ARMS[0 if quick else 1]
    reps = max(1, min(reps, 3))

    def run(eng: Engine) -> Any:
        return robustness(arm, case.trajectory, sigma_lc=ROBUSTNESS_SIGMA_LC, n=n, seed=0, engine=eng,
                          linear=False)

    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    c0 = _cpu_clock()
    one_times, one = _timed(lambda: run(Engine(workers=1)), reps, warmup=0)
    c1 = _cpu_clock()
    start = time.perf_counter()
    run(engine)  # untimed: the workers' first runs (their caches cold) are not the rate
    warm_up = time.perf_counter() - start
    c2 = _cpu_clock()
    many_times, res = _timed(lambda: run(engine), reps, warmup=0)
    c3 = _cpu_clock()
    load_after = os.getloadavg() if load_before else None
    one_rate, many_rate = _stats([n / t for t in one_times]), _stats([n / t for t in many_times])
    load = {"one_core": _load(c0, c1, n * reps), "all_cores": _load(c2, c3, n * reps)}
    speedup = many_rate["median"] / one_rate["median"]
    return {
        "motion": motion_name(case.name, arm),
        "sigma_lc_m": ROBUSTNESS_SIGMA_LC,
        "arms": n,
        "cores": engine.workers,
        "samples_per_s_one_core": one_rate,
        "samples_per_s_all_cores": many_rate,
        "speedup": speedup,
        "identical": bool(np.array_equal(one.peaks, res.peaks)),
        "p95_nm": res.percentiles["p95"],
        "linear_map_runs": "left out (33 more runs per analysis)",
        "warm_up_s": warm_up,
        "load": load,
        "load_average": {"before": list(load_before) if load_before else None,
                         "after": list(load_after) if load_after else None},
        "per_run": _per_run(arm, case.trajectory, reps),
        "slower_because": _why_slower(load, engine.workers, speedup),
    }


def _merged(loads: list[dict[str, float] | None]) -> dict[str, float] | None:
    """Return the :func:`_load` of several timed runs taken together (None if one was not measured)."""
    if not loads or any(x is None for x in loads):
        return None
    wall = math.fsum(x["wall_s"] for x in loads if x)
    cpu = math.fsum(x["cpu_s"] for x in loads if x)
    items = math.fsum(x["cpu_s"] / x["cpu_s_per_item"] for x in loads if x and x["cpu_s_per_item"] > 0)
    other = math.fsum(x["other_cores"] * x["wall_s"] for x in loads if x)
    return {"wall_s": wall, "cpu_s": cpu, "cpu_s_per_item": cpu / max(items, 1.0), "own_cores": cpu / wall,
            "other_cores": other / wall}


def _sweep_times(ones: list[Any], manys: list[Any]) -> dict[str, Any]:
    """Return where the sweeps' time went, the median over the runs: ``cpu_ms_per_design`` on one core and on the
    workers (the engine's CPU time over the designs) [ms], and the all-cores run's ``idle_s`` (the workers' wall
    time not spent running batches: waiting for the scheduler, for the transfers, for the last rows before the
    refinements' rounds, and at the end) against its ``wall_s`` [s], with the areas computed ahead of their round
    (``ahead``) and those no round asked for (``unused``)."""
    def engine(run: Any, key: str) -> float:
        return float(run.stages.get("engine", {}).get(key, math.nan))

    def median(values: list[float]) -> float:
        return float(np.median(values))

    return {"cpu_ms_per_design": {"one_core": median([1e3 * engine(r, "cpu_s") / len(r.values) for r in ones]),
                                  "all_cores": median([1e3 * engine(r, "cpu_s") / len(r.values) for r in manys])},
            "idle_s_all_cores": {"idle_s": median([engine(r, "idle_s") for r in manys]),
                                 "wall_s": median([engine(r, "wall_s") for r in manys]),
                                 "ahead": median([engine(r, "ahead") for r in manys]),
                                 "unused": median([engine(r, "unused") for r in manys])}}


def _bench_sweep(quick: bool, engine: Any = None, reps: int = 1) -> dict[str, Any]:
    """Designs per second of :func:`~zrm_pin.sweep.sweep` in this process on one core and on the pool ``engine``
    (:func:`_open_pool`; None: a pool of :func:`os.cpu_count` workers opened here, its start-up in ``startup_s``),
    the two run in turn ``reps`` times (at most 3) and their medians taken; the rates are the sweeps' own wall
    times (the base design's motor sizing and the pool's start-up left out), with each run's stages (every design
    evaluated, then the areas refined) and the machine's load averages before and after.

    Where the time went (:func:`_sweep_times`): the CPU time per design of the one-core run and of the workers,
    and the time the workers of the all-cores run sat idle."""
    from ..cluster import Engine
    from ..sweep import parse_space, sweep

    n = SWEEP_DESIGNS[0 if quick else 1]
    reps = max(1, min(reps, 3))
    space = parse_space(SWEEP_SPACE, name=SWEEP_SPACE_NAME)
    own: dict[str, Any] = {}
    if engine is None:
        engine, own = _open_pool(None)
    load_before = os.getloadavg() if hasattr(os, "getloadavg") else None
    ones, manys = [], []
    try:
        start = time.perf_counter()
        sweep(space, engine.workers, engine=engine)  # untimed: each worker's first designs (cold caches)
        warm_up = time.perf_counter() - start
        c = [_cpu_clock()]
        for _ in range(reps):  # in turn, so that a change of the machine's load falls on both
            ones.append(sweep(space, n, engine=Engine(workers=1)))
            c.append(_cpu_clock())
            manys.append(sweep(space, n, engine=engine))
            c.append(_cpu_clock())
    finally:
        if own:
            engine.close()
    one_rate = _stats([n / r.wall_s for r in ones])
    many_rate = _stats([n / r.wall_s for r in manys])
    load = {"one_core": _merged([_load(c[k], c[k + 1], n) for k in range(0, 2 * reps, 2)]),
            "all_cores": _merged([_load(c[k], c[k + 1], n) for k in range(1, 2 * reps, 2)])}
    speedup = many_rate["median"] / one_rate["median"]
    one, res = ones[-1], manys[-1]
    return {
        "space": space.name,
        "variables": list(space.variables),
        "designs": n,
        "cores": engine.workers,
        "repeats": reps,
        "designs_per_s_one_core": one_rate["median"],
        "designs_per_s_all_cores": many_rate["median"],
        "rates_one_core": one_rate,
        "rates_all_cores": many_rate,
        "speedup": speedup,
        "identical": all(r.csv() == one.csv() for r in (*ones, *manys)),
        "feasible": int(one.feasible.sum()),
        "areas": one.summary()["areas"],
        "stages_one_core": one.stages,
        "stages_all_cores": res.stages,
        **_sweep_times(ones, manys),
        "engine": res.engine,
        "warm_up_s": warm_up,
        "load": load,
        "load_average": {"before": list(load_before) if load_before else None,
                         "after": list(os.getloadavg()) if load_before else None},
        "slower_because": _why_slower(load, engine.workers, speedup),
        **({"startup_s": own["startup_s"]} if own else {}),
    }
