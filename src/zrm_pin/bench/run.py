"""The run of ``zrm bench``: every benchmark, in one process pinned to one core, and the figures they give.

:func:`run_benchmarks` runs the families in order (simulation, planning, workspace, time optimality, dynamics
check, RNS planning, an RNS line of a URDF arm, a floating-base reaction, then robustness and the sweep on one
shared cluster), laps their wall times and gathers the headline figures (:data:`~zrm_pin.bench.table.KEYS`), their
details, the load and the machine.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..timing import QUINTIC_FLOOR
from ._common import SIZES
from ._measure import _cpu_clock, _load, _one_core_run, machine_info
from .parallel import _bench_robustness, _bench_sweep, _open_pool
from .planning import _bench_planning, _bench_rns, _bench_time_optimality, _bench_urdf_rns, _bench_workspace
from .reaction import _bench_reaction
from .simulation import SIM_CASE, _bench_simulation
from .verification import _bench_verification

if TYPE_CHECKING:
    from ..arm import Arm
    from ..cases import Case


def run_benchmarks(quick: bool = False, repeats: int | None = None) -> dict[str, Any]:
    """Run every benchmark and return the figures.

    Args:
        quick: Fewer repeats and smaller sizes (:data:`SIZES`, :func:`quick_text`):
            planning queries, random states, perturbed arms, sweep designs, and a
            coarser accuracy reference (fewer sub-steps, a shorter RK45 ladder).
        repeats: Timed repetitions of each measurement (default 3 quick, 7 full).

    Returns:
        A dict with the keys of :data:`KEYS` (each a median; larger is better
        except ``plan_latency_ms`` and ``toppra_max_torque_excess``), a
        ``details`` dict per benchmark (all samples' statistics, accuracies,
        the chosen tolerances), ``machine`` and ``quick``.
    """
    reps = SIZES["repeats"][0 if quick else 1] if repeats is None else int(repeats)
    if reps < 1:
        raise ValueError(f"repeats = {repeats!r}: give at least 1")
    with _one_core_run() as saved:
        from ..arm import Arm
        from ..cases import build_case

        wall: dict[str, float] = {}
        clock = time.perf_counter()
        cpu_start = _cpu_clock()

        def lap(name: str) -> None:
            nonlocal clock
            now = time.perf_counter()
            wall[name] = now - clock
            clock = now

        arm = Arm.exact()
        # the motion where the dynamics matter: Table I as printed (H not diagonal, V and G non-zero), case 1
        table_i = Arm.table_i()
        cartesian = build_case(SIM_CASE, table_i)
        details: dict[str, Any] = {}
        out: dict[str, Any] = {}
        lap("set-up")

        _one_core_families(arm, table_i, cartesian, reps, quick, out, details, lap)
        engine, cluster = _open_pool(saved)
        lap("cluster start-up")
        try:
            rob = _bench_robustness(arm, build_case("reactionless", arm), reps, quick, engine)
            lap("robustness")
            swp = _bench_sweep(quick, engine, reps)
            lap("sweep")
        finally:
            engine.close()
        rob["startup_s"] = swp["startup_s"] = cluster["startup_s"]
        out["robustness_samples_per_s"] = rob["samples_per_s_one_core"]["median"]
        out["robustness_samples_per_s_all_cores"] = rob["samples_per_s_all_cores"]["median"]
        details["robustness"] = rob
        out["sweep_designs_per_s"] = swp["designs_per_s_one_core"]
        out["sweep_designs_per_s_all_cores"] = swp["designs_per_s_all_cores"]
        details["sweep"] = swp
        details["cluster"] = cluster
        details["wall_s"] = {"total": math.fsum(wall.values()), **wall}
        details["load"] = _load(cpu_start, _cpu_clock(), 1)
        out["details"] = details
        out["machine"] = machine_info()
        out["quick"] = bool(quick)
        out["repeats"] = reps
        return out


def _one_core_families(arm: Arm, table_i: Arm, cartesian: Case, reps: int, quick: bool, out: dict[str, Any],
                       details: dict[str, Any], lap: Callable[[str], None]) -> None:
    """Run the benchmarks of one core, in order, into ``out`` (the headline figures) and ``details``, lapping each."""
    from ..cases import build_case

    sim = _bench_simulation(table_i, cartesian, reps, quick)
    out["sim_realtime_factor"] = sim["realtime_factor"]["median"]
    out["sim_speedup_vs_solve_ivp"] = sim["speedup_vs_solve_ivp"]
    out["sim_speedup_vs_mujoco"] = sim["speedup_vs_mujoco"]
    details["simulation"] = sim
    lap("simulation")
    plan = _bench_planning(arm, SIZES["planning queries"][0 if quick else 1])
    out["plan_latency_ms"] = plan["latency_ms"]["median"]
    details["planning"] = plan
    lap("planning")
    ws = _bench_workspace(arm, reps)
    out["workspace_samples_per_s"] = ws["samples_per_s"]["median"]
    details["workspace"] = ws
    lap("workspace")
    # the reactionless line of the balanced design is a double integrator (constant H, V = G = 0): TOPPRA
    # must reach the bang-bang floor; case 1's curved path on Table I as printed has varying torque
    # bounds, where the grid and the dense torque check can differ
    opt = _bench_time_optimality(arm, build_case("reactionless", arm), floor=QUINTIC_FLOOR)
    opt_cart = _bench_time_optimality(table_i, cartesian)
    out["toppra_over_quintic"] = opt["ratio"]
    out["toppra_max_torque_excess"] = max(opt["max_torque_excess"], opt_cart["max_torque_excess"])
    details["time_optimality"] = opt
    details["time_optimality_cartesian"] = opt_cart
    lap("time optimality")
    ver = _bench_verification(table_i, reps, SIZES["random states"][0 if quick else 1])
    out["verify_states_per_s"] = ver["states_per_s"]["median"]
    details["verification"] = ver
    lap("dynamics check")
    rns = _bench_rns(table_i.without_gravity(), 3 if quick else reps)
    out["rns_plan_latency_ms"] = rns["latency_ms"]["median"]
    details["rns_planning"] = rns
    lap("RNS planning")
    line = _bench_urdf_rns(3 if quick else reps)
    out["rns_urdf_line_ms"] = line["latency_ms"]["median"]
    details["rns_urdf_line"] = line
    lap("RNS line of a URDF arm")
    react = _bench_reaction(3 if quick else reps)
    out["reaction_query_ms"] = react["latency_ms"]["median"]
    details["reaction"] = react
    lap("floating-base reaction")
