"""The planning benchmarks of ``zrm bench``: the two-point query, the workspace map, TOPPRA's time optimality.

:func:`_bench_planning` times :func:`plan_query` (plane, IK at both ends, TOPPRA on the joint line) on random point
pairs near the paper's A and B; :func:`_bench_workspace` the workspace map of 10^6 samples;
:func:`_bench_time_optimality` compares TOPPRA's duration with the quintic's at the same peak torques and checks
its torque limits on :data:`DENSE_SAMPLES` samples; :func:`_bench_rns` times the reaction null-space query;
:func:`_bench_urdf_rns` one reaction-free tip line of a real arm from its URDF (the Panda on a free-floating base).
"""

from __future__ import annotations

import time
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from ._common import motion_name
from ._measure import _stats, _timed

#: TOPPRA grid points of the planning query. A reactionless line of a balanced design has constant
#: acceleration bounds (H constant, V = G = 0), so a coarse grid with the midpoint on it loses nothing:
#: the benchmark reports the duration against the default grid (``duration_vs_default_grid``), and
#: time_optimal's dense check still holds every result to the limits.
PLAN_GRID_POINTS = 21

#: Samples of the dense torque-limit check of the time-optimality figure.
DENSE_SAMPLES = 20001


def plan_query(arm: Any, start: Any, goal: Any, tau_max: Any, inverse_dynamics: Any,
               grid_points: int = PLAN_GRID_POINTS) -> Any:
    """Plan from two points to a TOPPRA-timed reactionless trajectory (the timed query); return it."""
    from ..planning.paths import LinePath
    from ..planning.reach import choose_plane, endpoints
    from ..timing import time_optimal

    b, _ = choose_plane(arm, start, goal)
    ends = endpoints(arm, start, goal, b)
    return time_optimal(LinePath(ends.q_start, ends.q_goal), tau_max, inverse_dynamics, grid_points=grid_points)


def _bench_planning(arm: Any, n_queries: int) -> dict[str, Any]:
    from ..cases import PAPER_B, PAPER_DURATION, POINT_A, POINT_B
    from ..errors import ZrmError
    from ..model.analytic import InverseDynamicsFunction
    from ..planning.paths import LinePath
    from ..planning.reach import choose_plane, endpoints
    from ..timing import DEFAULT_GRID_POINTS, peak_torques, quintic, time_optimal

    inv = InverseDynamicsFunction(arm.params)
    line = LinePath(*endpoints(arm, POINT_A, POINT_B, PAPER_B))
    tau_max = peak_torques(quintic(line, PAPER_DURATION), inv)
    rng = np.random.default_rng(2024)
    pairs: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = [(np.array(POINT_A), np.array(POINT_B))]
    tries = 0
    while len(pairs) < n_queries and tries < 50 * n_queries:
        tries += 1
        a = np.array(POINT_A) + rng.uniform(-0.06, 0.06, 2)
        g = np.array(POINT_B) + rng.uniform(-0.06, 0.06, 2)
        try:
            plan_query(arm, a, g, tau_max, inv)
        except ZrmError:
            continue
        pairs.append((a, g))
    times, excess, grid_gap = [], [], []
    phases: dict[str, list[float]] = {"choose_plane": [], "endpoints": [], "time_optimal": []}
    for a, g in pairs:
        arm.curves.clear()
        t0 = time.perf_counter()
        traj = plan_query(arm, a, g, tau_max, inv)
        times.append(time.perf_counter() - t0)
        excess.append(traj.report.torque_excess)
        # the same query again, cold, phase by phase
        arm.curves.clear()
        t0 = time.perf_counter()
        b, _ = choose_plane(arm, a, g)
        t1 = time.perf_counter()
        ends = endpoints(arm, a, g, b)
        t2 = time.perf_counter()
        time_optimal(LinePath(ends.q_start, ends.q_goal), tau_max, inv, grid_points=PLAN_GRID_POINTS)
        t3 = time.perf_counter()
        for key, dt_ in zip(phases, (t1 - t0, t2 - t1, t3 - t2), strict=True):
            phases[key].append(1e3 * dt_)
    # what the small grid costs in duration, against the default grid, on a few queries
    for a, g in pairs[:5]:
        fine = plan_query(arm, a, g, tau_max, inv, grid_points=DEFAULT_GRID_POINTS)
        coarse = plan_query(arm, a, g, tau_max, inv)
        grid_gap.append(coarse.duration / fine.duration - 1.0)
    return {
        "latency_ms": _stats([1e3 * t for t in times]),
        "phase_ms": {k: _stats(v)["median"] for k, v in phases.items()},
        "queries": len(pairs),
        "grid_points": PLAN_GRID_POINTS,
        "max_torque_excess": float(max(excess)),
        "duration_vs_default_grid": {"grid_points": DEFAULT_GRID_POINTS, "max_rel": float(max(np.abs(grid_gap)))},
        "dynamics": "zrm_pin.model.analytic.InverseDynamicsFunction (vectorized TOPPRA coefficients and dense check)",
    }


def _bench_workspace(arm: Any, reps: int) -> dict[str, Any]:
    from ..cases import PAPER_B
    from ..planning.workspace import workspace

    n = 1_000_000
    times, ws = _timed(lambda: workspace(arm, PAPER_B, n=n), reps)
    return {
        "samples": n,
        "admissible": int(len(ws.points)),
        "time_ms": _stats([1e3 * t for t in times]),
        "samples_per_s": _stats([n / t for t in times]),
    }


def _bench_time_optimality(arm: Any, case: Any, floor: float | None = None) -> dict[str, Any]:
    """TOPPRA on a quintic case's path under the quintic's peak torques, against the quintic at TOPPRA's peaks.

    ``floor``: the known lower bound of the ratio, where there is one (a double integrator).
    """
    from ..timing import TimeOptimalReport, matched_quintic, max_limit_excess, peak_torques, time_optimal

    inv = arm.robot.inverse_dynamics
    tau_lim = peak_torques(case.trajectory, inv)
    traj = time_optimal(case.trajectory.path, tau_lim, inv)
    report = cast(TimeOptimalReport, traj.report)
    dense_t = traj.dense_times(DENSE_SAMPLES)
    excess = max_limit_excess(traj, inv, tau_lim, times=dense_t)
    peaks = peak_torques(traj, inv, times=dense_t)
    quint = matched_quintic(traj.path, peaks, inv)
    out = {
        "motion": motion_name(case.name, arm),
        "ratio": float(traj.duration / quint.duration),
        "max_torque_excess": float(excess),
        "toppra_duration_s": traj.duration,
        "quintic_duration_s": quint.duration,
        "tau_max_nm": [float(x) for x in tau_lim],
        "dense_samples": DENSE_SAMPLES,
        "grid_points": report.grid_points,
        "dynamics": "Pinocchio RNEA (robot.inverse_dynamics)",
    }
    if floor is not None:
        out["floor"] = floor
    return out


def _bench_rns(arm: Any, reps: int) -> dict[str, Any]:
    """Time the reaction null-space planning query: A to B's straight tip line with ``k(q)^T qd = 0`` on an
    arm that is not decoupled (Table I as printed, gravity off: no payload, no rotors), timed by TOPPRA on its default
    grid under the quintic's peaks with the dynamics the plane's query uses (the closed form of Appendix A, vectorised).

    Beside it: the two phases (the line, TOPPRA), the same query with Pinocchio's RNEA (as ``zrm plan`` times it) and
    its duration, and the line's accuracy: its largest joint-angle gap from the line integrated at the finest
    tolerance, the tip's largest distance from the straight line, and the angular momentum ``k(q) . dq/ds`` from
    Pinocchio's row, on 2001 points of ``s``.
    """
    from ..cases import PAPER_B, PAPER_DURATION, POINT_A, POINT_B
    from ..model.analytic import InverseDynamicsFunction
    from ..planning.kinematics import forward_kinematics
    from ..planning.reach import endpoints
    from ..planning.rns import RTOL_RANGE, rns_cartesian_line
    from ..timing import peak_torques, quintic, time_optimal

    q_start = endpoints(arm, POINT_A, POINT_B, PAPER_B).q_start
    inv = InverseDynamicsFunction(arm.params)
    tau_max = peak_torques(quintic(rns_cartesian_line(arm, q_start, POINT_B), PAPER_DURATION), inv)

    def query() -> tuple[float, float, Any]:
        t0 = time.perf_counter()
        path = rns_cartesian_line(arm, q_start, POINT_B)
        t1 = time.perf_counter()
        traj = time_optimal(path, tau_max, inv)
        return t1 - t0, time.perf_counter() - t1, traj

    query()  # warm-up: the momentum row's harmonics are fitted once per robot
    runs = [query() for _ in range(reps)]
    traj = runs[-1][2]
    pin = arm.robot.inverse_dynamics
    pin_times, pin_traj = _timed(lambda: time_optimal(rns_cartesian_line(arm, q_start, POINT_B), tau_max, pin),
                                 max(1, reps // 3), warmup=0)
    path, fine = traj.path, rns_cartesian_line(arm, q_start, POINT_B, rtol=RTOL_RANGE[0])
    s = np.linspace(0.0, 1.0, 2001)
    q, dq = path(s, 0), path(s, 1)
    p0, d = path.p0, path.p1 - path.p0
    off = forward_kinematics(arm, q) - p0
    momentum = np.array([arm.robot.momentum_row(x) @ v for x, v in zip(q, dq, strict=True)])
    return {"motion": "A to B, the straight tip line in the reaction null space, Table I as printed, gravity off",
            "latency_ms": _stats([1e3 * (a + b) for a, b, _ in runs]),
            "phase_ms": {"line": _stats([1e3 * a for a, _, _ in runs])["median"],
                         "time_optimal": _stats([1e3 * b for _, b, _ in runs])["median"]},
            "duration_s": traj.duration, "grid_points": traj.report.grid_points,
            "dynamics": "zrm_pin.model.analytic.InverseDynamicsFunction (vectorized TOPPRA coefficients and dense "
                        "check, as the plane's query)",
            "pinocchio": {"latency_ms": _stats([1e3 * t for t in pin_times]), "duration_s": pin_traj.duration,
                          "dynamics": "Pinocchio RNEA (robot.inverse_dynamics), as zrm plan times it"},
            "path": {"integration": "DOP853", "rtol": path.rtol, "gain": path.gain, "steps": len(path.s_steps) - 1,
                     "error_vs_finest_rad": float(np.abs(q - fine(s, 0)).max()), "finest_rtol": RTOL_RANGE[0],
                     "tip_line_error_m": float(np.abs(d[0] * off[:, 1] - d[1] * off[:, 0]).max() / np.hypot(*d)),
                     "momentum_max_kg_m2": float(np.abs(momentum).max())}}


#: The Panda's line of :func:`_bench_urdf_rns`: its seven joints' start [rad] and the TCP's step from there [m].
PANDA_START = (0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8)
PANDA_STEP = (0.1, 0.0, 0.0)

#: The spacecraft it is mounted on: mass [kg] and diagonal inertia [kg m^2].
SPACECRAFT = (100.0, (10.0, 10.0, 10.0))


def _bench_urdf_rns(reps: int) -> dict[str, Any]:
    """Time one reaction-free tip line of the Panda (example-robot-data's URDF, seven moving joints) on a free-floating
    base: the RNS path, TOPPRA under the URDF's velocity and effort limits, and the independent checks."""
    from ..errors import InputFileError
    from ..multibody import Multibody, robot_urdf
    from ..multibody.rns import plan_line

    mass, inertia = SPACECRAFT
    motion = (f"the Panda's TCP {float(np.linalg.norm(PANDA_STEP)):g} m along x in the reaction null space, on a "
              f"{mass:g} kg free-floating base, timed by TOPPRA under the URDF's limits")
    try:
        body = Multibody.from_urdf(robot_urdf("panda"), joints=[f"panda_joint{i}" for i in range(1, 8)],
                                   base="floating", base_mass=mass, base_inertia=inertia, gravity=False)
    except InputFileError as exc:  # example-robot-data is a test dependency
        return {"motion": motion, "latency_ms": _stats([float("nan")]), "skipped": str(exc)}
    qm = np.array(PANDA_START)
    goal = body.frame_position(body.configuration(qm), "panda_hand_tcp") + np.array(PANDA_STEP)
    times, plan = _timed(lambda: plan_line(body, qm, goal, "panda_hand_tcp"), reps)
    s = plan.summary()
    return {"motion": motion, "latency_ms": _stats([1e3 * t for t in times]), "duration_s": s["duration"],
            "base_attitude_peak_rad": s["base_attitude_peak"], "tip_line_error_m": s["tip_line_error"],
            "path_steps": plan.line.steps, "samples": s["samples"]}
