"""The simulation benchmark of ``zrm bench``: the compiled loop's speed, beside MuJoCo and a ``solve_ivp`` baseline.

:func:`_bench_simulation` times :func:`zrm_pin.simulation.simulate` (compiled loop, beside the Python loop) on case
1 on Table I as printed with gravity, side by side with MuJoCo on the arm's export (:func:`mujoco_run`), and the
same closed loop on the analytic reduced equations integrated by ``scipy.integrate.solve_ivp`` at matched accuracy
(RK45 on the loosest rung of :data:`RTOL_LADDER` whose error is at most ours).

The MuJoCo comparison (:func:`mujoco_run`): the export of :mod:`zrm_pin.mjcf` (RK4, Newton, the same 1 ms step),
with a force and a torque sensor on ``base_link`` at O, replays the torques zrm_pin's run applied (open loop, each
held over its period, as :func:`zrm_pin.crosscheck.replay` does) through ``mujoco.rollout``, MuJoCo's compiled
loop, recording the motor angles and the base wrench at every step. Each one's accuracy is its largest motor-angle
and base-moment error against a fine run of its own model: ours on :data:`SIZES` sub-steps, MuJoCo on
:data:`MUJOCO_FINE` steps per period (0.1 ms), the same torques. Beside it, MuJoCo's step on the export with
and without the sensors, RK4 and Euler (:func:`mujoco_variants`), and the proximal passes our constraint solves
took, with the iterations Pinocchio's own loop takes at the same states (:func:`proximal_figures`).

The baseline (:func:`ivp_run`): the same controller as :func:`zrm_pin.simulation.simulate` (computed torque with
the default :class:`~zrm_pin.simulation.Gains`, the torque held over each control period) acting on the paper's
reduced equations ``H(q) qdd + V(q, qd) + G(q) = tau`` (Appendix A, corrected; H, V and G in full,
so an unbalanced design such as Table I as printed is simulated with its couplings and its weight),
integrated by :func:`scipy.integrate.solve_ivp` over each period. The right-hand side is written with
:mod:`math` on Python floats and a 3 x 3 Cramer solve, the leanest form of the appendix, so that the
baseline is not slowed by numpy's per-call overhead on 3-vectors; tests/bench/test_simulation.py holds it to
:mod:`zrm_pin.model.analytic` and to Pinocchio's constraint dynamics.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._common import SIZES, motion_name
from ._measure import _stats, _timed

#: The case of the simulation benchmark, on Table I as printed with gravity (see :func:`run_benchmarks`).
SIM_CASE = "cartesian"

#: RK45 relative tolerances tried for the matched-accuracy baseline, loosest first.
RTOL_LADDER = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)

#: MuJoCo steps per control period of its fine reference (0.1 ms steps for the 1 ms period).
MUJOCO_FINE = 10

#: The base sensors added to the export: a force and a torque sensor on ``base_link`` at O, then the motor angles.
_MUJOCO_SENSORS = ('  <sensor>\n    <force name="base_force" site="base_wrench"/>\n'
                   '    <torque name="base_torque" site="base_wrench"/>\n'
                   + "".join(f'    <jointpos name="q{i}" joint="j{i}"/>\n' for i in (1, 2, 3)) + "  </sensor>\n")


def _bench_simulation(arm: Any, case: Any, reps: int, quick: bool) -> dict[str, Any]:
    from ..simulation import simulate

    robot, params = arm.robot, arm.params
    ref = case.trajectory
    T = ref.duration
    dt = 1e-3
    load_before = os.getloadavg()
    res = simulate(robot, ref, dt=dt, backend="compiled")
    mj = MujocoExport(arm)
    loop = loop_call(robot, ref, res.t, dt)
    # side by side, alternating: the whole simulation, its compiled loop alone, and MuJoCo replaying its torques
    times, loop_times, mj_times = _side_by_side((lambda: simulate(robot, ref, dt=dt, backend="compiled"), loop,
                                                 lambda: mujoco_run(mj, res.q[0], res.qd[0], res.tau, dt)), reps)
    # side by side: the same control loop in Python (the reference the compiled loop is tested against)
    py_times, res_py = _timed(lambda: simulate(robot, ref, dt=dt, backend="python"), max(1, min(reps, 3)))
    n = len(res.t) - 1
    # accuracy of ours: against the same closed loop integrated with RK4 on sub-steps
    substeps = SIZES["accuracy reference sub-steps"][0 if quick else 1]
    fine = simulate(robot, ref, dt=dt, backend="python", substeps=substeps)
    q_fine = fine.q
    err_ours = float(np.max(np.abs(res.q - q_fine)))
    mujoco = _mujoco_figures(mj, res, fine, dt, times, loop_times, mj_times)
    mujoco["step_us_by_variant"] = mujoco_variants(arm, res, dt, max(1, min(reps, 3)))
    # the baseline: solve_ivp RK45 on the analytic equations, per control period
    samples = ref.sample(np.minimum(np.arange(n + 1) * dt, T))
    q_ivp_fine = ivp_run(params, samples, dt, "DOP853", 1e-12 if quick else 1e-13).q
    ladder = RTOL_LADDER[::2] if quick else RTOL_LADDER
    chosen, err_ivp, steps, tried = ladder[-1], math.inf, 0, []
    for rtol in ladder:
        run = ivp_run(params, samples, dt, "RK45", rtol)
        err = float(np.max(np.abs(run.q - q_ivp_fine)))
        tried.append((rtol, err))
        chosen, err_ivp, steps = rtol, err, run.steps
        if err <= err_ours:
            break
    ivp_times, _ = _timed(lambda: ivp_run(params, samples, dt, "RK45", chosen), max(1, min(reps, 3)), warmup=0)
    rounding = float(np.spacing(np.max(np.abs(res.q))) * math.sqrt(n))
    factor = [T / t for t in times]
    return {
        "motion": motion_name(case.name, arm),
        "case": case.name,
        "design": arm.name,
        "gravity_m_s2": arm.gravity,
        "sim_time_s": T,
        "dt_s": dt,
        "peak_base_moment_nm": float(np.max(np.abs(res.wrench[:, 5]))),
        "reduced_model_along_motion": _model_magnitudes(params, samples),
        "wall_s": _stats(times),
        "realtime_factor": _stats(factor),
        "steps": n,
        "step_us": 1e6 * float(np.median(times)) / n,
        "python_loop_realtime_factor": T / float(np.median(py_times)),
        "compiled_over_python_loop": float(np.median(py_times) / np.median(times)),
        "python_loop_max_difference_rad": float(np.max(np.abs(res.q - res_py.q))),
        "error_rad": err_ours,
        "reference_substeps": substeps,
        "models_agree_rad": float(np.max(np.abs(q_fine - q_ivp_fine))),
        "rounding_scale_rad": rounding,
        "solve_ivp_rtol": chosen,
        "solve_ivp_atol": chosen / 100,
        "solve_ivp_error_rad": err_ivp,
        "solve_ivp_ladder": tried,
        "solve_ivp_accuracy_matched": bool(err_ivp <= err_ours),
        "solve_ivp_ladder_exercised": bool(chosen != ladder[0]),
        "solve_ivp_steps_per_period": steps / n,
        "solve_ivp_wall_s": _stats(ivp_times),
        "speedup_vs_solve_ivp": float(np.median(ivp_times) / np.median(times)),
        "moment_error_nm": float(np.max(np.abs(res.wrench[:, 5] - fine.wrench[:, 5]))),
        "mujoco": mujoco,
        **proximal_figures(robot, loop()),
        "speedup_vs_mujoco": mujoco["speedup"],
        "load_average": {"before": list(load_before), "after": list(os.getloadavg())},
    }


def _side_by_side(calls: tuple[Callable[[], Any], ...], repeats: int) -> tuple[list[float], ...]:
    """Time ``calls`` alternately, ``repeats`` rounds after one untimed round; return each one's wall times [s].

    Alternating puts both under the same load of the machine's other programs, so their ratio holds where their
    times drift.
    """
    for call in calls:
        call()
    times: tuple[list[float], ...] = tuple([] for _ in calls)
    for _ in range(repeats):
        for call, out in zip(calls, times, strict=True):
            t0 = time.perf_counter()
            call()
            out.append(time.perf_counter() - t0)
    return times


def loop_call(robot: Any, reference: Any, t: NDArray[np.float64], dt: float) -> Callable[[], Any]:
    """Return a call of the compiled control loop alone on ``reference`` sampled at ``t`` [s]: what
    :func:`zrm_pin.simulation.simulate` runs (default gains, the base wrench from the momentum rates), without
    its checks before and its observations and verdict after; it returns the loop's run (``LoopRun``)."""
    from ..simulation import Gains
    from ..simulation._inputs import reference_samples
    from ..simulation.closed_loop import BAUMGARTE, ClosedLoop, compiled_run
    from ..simulation.control import ComputedTorque

    loop, law = ClosedLoop(robot), ComputedTorque(robot, Gains())
    q, qd, qdd = (np.ascontiguousarray(x) for x in reference_samples(reference, np.asarray(t, dtype=float)))
    return lambda: compiled_run(robot, loop, q, qd, qdd, dt, law, BAUMGARTE)


def proximal_figures(robot: Any, run: Any) -> dict[str, Any]:
    """Return how many proximal passes the compiled loop's constraint solves took, and Pinocchio's own loop's.

    ``proximal_passes_per_solve``: the run's solves per number of passes (the compiled loop stops when the
    multipliers' error, estimated from the last two passes' contraction, is within the accuracy);
    ``pinocchio_iterations_per_solve``: the iterations ``pin::constraintDynamics`` takes on the same settings at
    the run's sampled states, under the torques the run applied there (its criterion, a change within the
    accuracy, asks for one more pass).

    Args:
        robot: The plant.
        run: Its compiled run (``LoopRun``, with its pass counts).
    """
    from ..simulation.closed_loop import BAUMGARTE, ClosedLoop, _native

    native, motor = _native(robot, BAUMGARTE), ClosedLoop(robot).motor
    iterations: dict[str, int] = {}
    tau9 = np.zeros(robot.model.nv)
    for th, v, tau in zip(run.thetas, run.vs, run.tau, strict=True):
        tau9[motor] = tau
        native.pinocchio_acceleration(th, v, tau9)
        key = str(native.pinocchio_iterations)
        iterations[key] = iterations.get(key, 0) + 1
    passes = {str(p): int(c) for p, c in enumerate(run.proximal_passes) if c}
    return {"proximal_passes_per_solve": passes, "pinocchio_iterations_per_solve": dict(sorted(iterations.items()))}


def mujoco_variants(arm: Any, res: Any, dt: float, repeats: int) -> dict[str, float]:
    """Return MuJoCo's step [us] on the export replaying the run's torques, with and without the base sensors,
    RK4 (the export's) and Euler: ``mujoco.rollout`` over the run, timed alternately, the median of ``repeats``."""
    import mujoco
    from mujoco import rollout

    from ..mjcf import mjcf_string

    models = {}
    for sensors, xml in (("sensors", MujocoExport(arm).xml), ("no_sensors", mjcf_string(arm))):
        for name, integrator in (("rk4", mujoco.mjtIntegrator.mjINT_RK4), ("euler", mujoco.mjtIntegrator.mjINT_EULER)):
            model = mujoco.MjModel.from_xml_string(xml)
            model.opt.integrator = integrator
            model.opt.timestep = dt
            models[f"{name}_{sensors}"] = model
    P = MujocoExport(arm).P
    control = np.ascontiguousarray(np.asarray(res.tau, dtype=float))
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS

    def call(model: Any) -> Callable[[], Any]:
        data = mujoco.MjData(model)
        data.qpos[:], data.qvel[:] = P @ res.q[0], P @ res.qd[0]
        state = np.zeros(mujoco.mj_stateSize(model, spec))
        mujoco.mj_getState(model, data, state, spec)
        return lambda: rollout.rollout(model, data, state, control)

    times = _side_by_side(tuple(call(m) for m in models.values()), repeats)
    return {name: 1e6 * float(np.median(t)) / len(control) for name, t in zip(models, times, strict=True)}


class MujocoExport:
    """The arm's MuJoCo export (:func:`zrm_pin.mjcf.mjcf_string`) with the base sensors of :data:`_MUJOCO_SENSORS`."""

    def __init__(self, arm: Any) -> None:
        import mujoco

        from ..mjcf import mjcf_string, qpos_map

        xml = mjcf_string(arm)
        anchor = '<body name="base_link" pos="0 0 0">'
        if xml.count(anchor) != 1 or xml.count("</mujoco>") != 1:
            raise RuntimeError("the MuJoCo export has no single base_link body to put the base sensors on")
        xml = xml.replace(anchor, anchor + '\n      <site name="base_wrench" pos="0 0 0"/>')
        self.xml = xml.replace("</mujoco>", _MUJOCO_SENSORS + "</mujoco>")
        self.mujoco = mujoco
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.P = qpos_map(arm)
        self.step = float(self.model.opt.timestep)


@dataclass(frozen=True)
class MujocoRun:
    """A MuJoCo replay, sampled at the control instants.

    Attributes:
        q: Motor angles [rad], (N, 3).
        wrench: The wrench the manipulator exerts on its base, about O, ``[fx, fy, fz, nx, ny, nz]`` [N, N m],
            (N, 6): zrm_pin's convention (``SimulationResult.wrench``), the opposite of the base sensors'.
    """

    q: NDArray[np.float64]
    wrench: NDArray[np.float64]


def mujoco_run(mj: MujocoExport, q0: NDArray[np.float64], qd0: NDArray[np.float64], tau: NDArray[np.float64],
               dt: float, per_period: int = 1) -> MujocoRun:
    """Replay motor torques on the export from a start, open loop, in MuJoCo's compiled loop (``mujoco.rollout``).

    Args:
        mj: The export with its base sensors.
        q0, qd0: The start's motor angles [rad] and rates [rad/s], (3,) each.
        tau: The motor torques [N m], (N, 3), row k held over the period from ``k dt``.
        dt: The control period [s].
        per_period: MuJoCo steps per period (1: its own step of ``dt``; more for a fine reference).

    Raises:
        ValueError: ``dt / per_period`` is not the export's step (it is the model's own setting).
    """
    from mujoco import rollout

    mujoco = mj.mujoco
    model, data = mj.model, mj.data
    if per_period == 1:
        if abs(mj.step - dt) > 1e-12 * dt:
            raise ValueError(f"the export's step is {mj.step:g} s, not the control period {dt:g} s")
    else:
        model = mujoco.MjModel.from_xml_string(mj.xml)
        model.opt.timestep = dt / per_period
        data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    data.qpos[:] = mj.P @ q0
    data.qvel[:] = mj.P @ qd0
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    control = np.ascontiguousarray(np.repeat(np.asarray(tau, dtype=float), per_period, axis=0))
    _, sensors = rollout.rollout(model, data, state, control)
    at = sensors[0, ::per_period]  # the sensors of the state each step starts from: the control instants
    return MujocoRun(np.array(at[:, 6:9]), -np.array(at[:, :6]))


def _mujoco_figures(mj: MujocoExport, res: Any, fine: Any, dt: float, times: list[float], loop_times: list[float],
                    mj_times: list[float]) -> dict[str, Any]:
    """Return MuJoCo's side of the comparison: its wall times, its accuracy, and the speed-ups of ours over it.

    ``speedup`` is loop against loop (MuJoCo's replay against our compiled loop: both record the base wrench
    each step, ours computes the control law too), ``speedup_whole_simulate`` MuJoCo's replay against the whole
    :func:`~zrm_pin.simulation.simulate` (its checks, observations and verdict too); each the median of the
    ratios of the alternating rounds.
    """
    coarse = mujoco_run(mj, res.q[0], res.qd[0], res.tau, dt)
    ref = mujoco_run(mj, res.q[0], res.qd[0], res.tau, dt, MUJOCO_FINE)
    ratios = [m / o for m, o in zip(mj_times, loop_times, strict=True)]
    whole = [m / o for m, o in zip(mj_times, times, strict=True)]
    T = float(res.t[-1])
    model = mj.model
    return {
        "what": "the export of zrm_pin.mjcf replaying the compiled run's motor torques open loop (mujoco.rollout), "
                "base wrench and motor angles recorded by sensors at every step",
        "mujoco_version": mj.mujoco.__version__,
        "integrator": "RK4" if int(model.opt.integrator) == int(mj.mujoco.mjtIntegrator.mjINT_RK4)
        else str(int(model.opt.integrator)),
        "step_s": mj.step,
        "solver_tolerance": float(model.opt.tolerance),
        "steps": len(res.tau),
        "wall_s": _stats(mj_times),
        "realtime_factor": T / float(np.median(mj_times)),
        "step_us": 1e6 * float(np.median(mj_times)) / len(res.tau),
        "loop_wall_s": _stats(loop_times),
        "loop_step_us": 1e6 * float(np.median(loop_times)) / max(len(res.tau) - 1, 1),
        "speedup": float(np.median(ratios)),
        "speedup_spread": _stats(ratios),
        "speedup_whole_simulate": float(np.median(whole)),
        "fine_steps_per_period": MUJOCO_FINE,
        "error_rad": float(np.max(np.abs(coarse.q - ref.q))),
        "moment_error_nm": float(np.max(np.abs(coarse.wrench[:, 5] - ref.wrench[:, 5]))),
        "peak_base_moment_nm": float(np.max(np.abs(coarse.wrench[:, 5]))),
        "fine_solutions_agree_rad": float(np.max(np.abs(ref.q - fine.q))),
        "fine_moments_agree_nm": float(np.max(np.abs(ref.wrench[:, 5] - fine.wrench[:, 5]))),
    }


def _model_magnitudes(params: Any, samples: tuple[NDArray[np.float64], ...]) -> dict[str, float]:
    """Return the largest coupling, centripetal and gravity terms of the baseline's model along a reference.

    ``max_offdiag_H`` [kg m^2] (against the smallest diagonal term ``min_diag_H``), ``max_V`` and
    ``max_G`` [N m] (against ``max_H_qdd``, the inertial torque): how far the motion's reduced
    dynamics are from the double integrator of a balanced design.
    """
    hvg = reduced_model(params)
    zero = [0.0, 0.0, 0.0]
    off, v, g, hqdd = 0.0, 0.0, 0.0, 0.0
    for q, qd, qdd in zip(*(x.tolist() for x in samples), strict=True):
        H, vg = hvg(q, qd)
        _, grav = hvg(q, zero)
        off = max(off, abs(H[0][1]), abs(H[0][2]), abs(H[1][2]))
        v = max(v, *(abs(a - b) for a, b in zip(vg, grav, strict=True)))
        g = max(g, *(abs(x) for x in grav))
        hqdd = max(hqdd, *(abs(sum(H[i][j] * qdd[j] for j in range(3))) for i in range(3)))
    H0, _ = hvg(samples[0][0].tolist(), zero)
    diag = float(min(H0[i][i] for i in range(3)))
    return {"max_offdiag_H": off, "min_diag_H": diag, "max_V": v, "max_G": g, "max_H_qdd": hqdd}


#: ``(q, qd) -> (H, V + G)`` on Python lists [rad, rad/s -> kg m^2, N m].
ReducedModel = Callable[[list[float], list[float]], tuple[list[list[float]], list[float]]]


def reduced_model(params: Any) -> ReducedModel:
    """Return ``(q, qd) -> (H, V + G)`` of the analytic equations, written with :mod:`math` (a lean baseline).

    Args:
        params: The parameter set (:class:`~zrm_pin.model.parameters.Params`); its ``g`` is used.
    """
    from ..model import analytic

    c12, c13, c23 = analytic.coupling_coefficients(params)
    h11, h22, h33 = (float(x) for x in analytic.mass_matrix_diagonal(params))
    g1, g2, g3 = (float(x) for x in params.g * analytic.gravity_coefficients(params))

    def hvg(q: list[float], qd: list[float]) -> tuple[list[list[float]], list[float]]:
        q1, q2, q3 = q
        w1, w2, w3 = qd[0] ** 2, qd[1] ** 2, qd[2] ** 2
        d12, d13, d23 = q1 - q2, q1 - q3, q2 - q3
        h12, h13, h23 = c12 * math.cos(d12), c13 * math.cos(d13), c23 * math.cos(d23)
        s12, s13, s23 = c12 * math.sin(d12), c13 * math.sin(d13), c23 * math.sin(d23)
        vg = [s12 * w2 + s13 * w3 + g1 * math.cos(q1), -s12 * w1 + s23 * w3 + g2 * math.cos(q2),
              -s13 * w1 - s23 * w2 + g3 * math.cos(q3)]
        return [[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]], vg

    return hvg


def solve3(H: list[list[float]], r: list[float]) -> list[float]:
    """Solve the symmetric 3 x 3 system ``H x = r`` by Cramer's rule (faster than numpy for one system)."""
    (a, b, c), (_, d, e), (_, _, f) = H
    A11, A12, A13 = d * f - e * e, c * e - b * f, b * e - c * d
    det = a * A11 + b * A12 + c * A13
    A22, A23, A33 = a * f - c * c, b * c - a * e, a * d - b * b
    x, y, z = r
    return [(A11 * x + A12 * y + A13 * z) / det, (A12 * x + A22 * y + A23 * z) / det,
            (A13 * x + A23 * y + A33 * z) / det]


def forward_dynamics(params: Any) -> Callable[[list[float], list[float], list[float]], list[float]]:
    """Return ``(q, qd, tau) -> qdd = H^-1 (tau - V - G)`` [rad/s^2], the baseline's right-hand side.

    Args:
        params: The parameter set; its ``g`` is used.
    """
    hvg = reduced_model(params)

    def qdd(q: list[float], qd: list[float], tau: list[float]) -> list[float]:
        H, vg = hvg(q, qd)
        return solve3(H, [tau[0] - vg[0], tau[1] - vg[1], tau[2] - vg[2]])

    return qdd


@dataclass(frozen=True)
class IvpRun:
    """A baseline run.

    Attributes:
        q: Motor angles at the control instants [rad], (N + 1, 3).
        steps: Accepted solve_ivp steps over the run (at least one per control period).
    """

    q: NDArray[np.float64]
    steps: int


def ivp_run(params: Any, samples: tuple[NDArray[np.float64], ...], dt: float, method: str,
            rtol: float) -> IvpRun:
    """Run the closed loop on the analytic model, computed torque held per period, by ``solve_ivp``.

    Args:
        params: The parameter set; its ``g`` is used.
        samples: The reference ``(q, qd, qdd)`` at the control instants ``k dt``, each (N + 1, 3).
        dt: Control period [s].
        method: The ``solve_ivp`` method (``"RK45"``, or ``"DOP853"`` for a fine reference).
        rtol: Relative tolerance; the absolute tolerance is ``rtol / 100`` [rad, rad/s].
    """
    from scipy.integrate import solve_ivp

    from ..simulation import Gains

    gains = Gains()
    hvg = reduced_model(params)
    qdd = forward_dynamics(params)
    q_ref, qd_ref, qdd_ref = samples
    n = len(q_ref) - 1

    def rhs(_t: float, x: NDArray[np.float64], tau: list[float]) -> NDArray[np.float64]:
        xs = x.tolist()
        return np.array(xs[3:] + qdd(xs[:3], xs[3:], tau))

    x = np.concatenate([q_ref[0], qd_ref[0]])
    out = np.zeros((n + 1, 3))
    steps = 0
    for k in range(n + 1):
        out[k] = x[:3]
        if k == n:
            break
        q, qd = x[:3], x[3:]
        a_cmd = gains.command(q_ref[k], qd_ref[k], qdd_ref[k], q, qd)
        H, vg = hvg(q.tolist(), qd.tolist())
        tau = [sum(H[i][j] * a_cmd[j] for j in range(3)) + vg[i] for i in range(3)]
        sol = solve_ivp(rhs, (k * dt, (k + 1) * dt), x, method=method, rtol=rtol, atol=rtol / 100, args=(tau,))
        steps += len(sol.t) - 1
        x = sol.y[:, -1]
    return IvpRun(out, steps)
