"""Benchmarks (``zrm bench``): speed and accuracy figures, side by side, on one core.

:func:`run_benchmarks` measures, in one process pinned to one CPU core (and
with ``OMP_NUM_THREADS`` / ``OPENBLAS_NUM_THREADS`` = 1 for libraries loaded
afterwards), every figure several times and reports its median and spread
(interquartile range, min, max):

1. ``sim_realtime_factor``: simulated seconds per wall second of
   :func:`zrm_pin.simulation.simulate` (1 kHz computed-torque control, RK4 on
   Pinocchio's constraint dynamics, observation pass included) by the compiled
   loop, beside the same loop in Python (``details``), on a motion where the
   dynamics matter: case 1 (:data:`SIM_CASE`, the Cartesian line) on Table I as
   printed with gravity, whose H is not diagonal and whose V and G are not zero
   (``details.simulation.motion`` names it; ``reduced_model_along_motion`` gives
   the size of those terms along it). ``sim_speedup_vs_solve_ivp``: the same
   motion and controller (computed torque, same gains, zero-order hold at
   1 kHz) on the analytic reduced equations in full (H, V, G;
   :mod:`zrm_pin.bench.simulation`), integrated by ``scipy.integrate.solve_ivp``
   (RK45) over each control period, timed in the same run, at matched
   accuracy: each method's error is the largest motor-angle difference at the
   control instants from a fine solution of *its own* model (ours: the same
   closed loop with RK4 on ``substeps`` sub-steps per period; RK45's: DOP853
   at rtol = atol = 1e-13), and RK45 gets the loosest rtol (atol = rtol / 100)
   of a decade ladder whose error is at most ours. The two fine solutions are
   compared too (``models_agree_rad``): the baseline simulates the same motion.
   On a smooth motion the ladder stops at its first rung, whatever the design:
   the zero-order hold restarts solve_ivp every period, so RK45 takes at least
   one step per period (``solve_ivp_steps_per_period``), and one 5th-order step
   of 1 ms is then as accurate as our one RK4 step or more; the speed-up is
   against RK45 at its cheapest matched setting. ``solve_ivp_ladder_exercised``
   says whether it went further, ``rounding_scale_rad`` (one unit in the last
   place of the largest angle per step, accumulated as a random walk) is the
   size below which an error is rounding. ``sim_speedup_vs_mujoco``: MuJoCo's
   time over ours on the same motion and 1 ms step, loop against loop: the
   export (:mod:`zrm_pin.mjcf`, RK4) replaying our run's torques open loop in
   ``mujoco.rollout`` with the base wrench recorded by sensors each step,
   against our compiled loop alone, timed alternately (``details.simulation.
   mujoco``: both times, the whole ``simulate()`` against MuJoCo, and each
   one's angle and base-moment error against a fine run of its own model).
2. ``plan_latency_ms``: one query from two points to a TOPPRA-timed
   trajectory: :func:`~zrm_pin.planning.reach.choose_plane` (reachability of both
   points, the plane), :func:`~zrm_pin.planning.reach.endpoints` (IK at both ends on
   it) and :func:`~zrm_pin.timing.time_optimal` on the straight joint line,
   under fixed motor limits, with the closed-form dynamics
   (:class:`zrm_pin.model.analytic.InverseDynamicsFunction`, whose vectorized form
   computes TOPPRA's coefficients and the dense torque check; it equals
   Pinocchio to 1e-10, tests/test_analytic.py) and :data:`PLAN_GRID_POINTS`
   grid points. Median over distinct random point pairs near the paper's A
   and B; the arm's self-motion curves are cleared before every query, so each
   starts cold.
3. ``workspace_samples_per_s``: :func:`~zrm_pin.planning.workspace.workspace` with
   10^6 samples (b = 2.4 rad).
4. ``toppra_over_quintic``: TOPPRA's duration over the quintic's at the same
   peak torques (:func:`~zrm_pin.timing.matched_quintic`), TOPPRA timing a
   quintic case's path under that quintic's peak torques (Pinocchio dynamics),
   on the reactionless line of the balanced design: a double integrator
   (constant H, V = G = 0), whose bang-bang optimum is the known floor
   :data:`~zrm_pin.timing.QUINTIC_FLOOR`. ``toppra_max_torque_excess``: the
   largest excess over a torque limit under :data:`DENSE_SAMPLES` samples, the
   worse of that line and case 1's curved path on Table I as printed with
   gravity (``details.time_optimality_cartesian``), where the torque bounds
   vary along the path and the dense check can find what TOPPRA's grid
   missed (on the line the grid is exact). Deterministic: no spread.
5. ``verify_states_per_s``: random states per second of the
   analytic-versus-Pinocchio check of H, V and G (:func:`verify_dynamics`), on
   Table I as printed with gravity (on the balanced design V and G vanish, and
   the check would compare zeros).
6. ``robustness_samples_per_s`` and ``robustness_samples_per_s_all_cores``:
   perturbed arms per second of :func:`zrm_pin.robustness.robustness` (the
   paper's reactionless motion on the exact design, ``sigma_lc`` = 1 mm, each arm
   one closed-loop run under the nominal arm's computed torque), side by side in
   the same run: in this process on its one core, and on a pool of one worker
   process per core the process may use (its affinity is restored while the
   pool starts); the linear map (33 more runs) is left out, so the
   figure is the sampling rate. ``details.robustness.identical`` says whether
   the two gave the same peaks (they must).
7. ``sweep_designs_per_s`` and ``sweep_designs_per_s_all_cores``: designs per
   second of :func:`zrm_pin.sweep.sweep` (:data:`SWEEP_SPACE`, the space of
   ``examples/space.toml``: l1, l5, l9 and m9 varied around Table I; each design
   balanced, its reactionless workspace area converged, the paper's A to B timed
   by TOPPRA), side by side in the same run: in this process on its one core,
   and on the same pool. ``details.sweep.identical`` says whether the two gave
   the same table (they must).

Beside them, ``reaction_query_ms``: one floating-base reaction query
(:func:`zrm_pin.multibody.reaction.reaction`, measured by :mod:`~zrm_pin.bench.reaction`) on the Panda of
example-robot-data on a 100 kg spacecraft: the base pose integrated along a joint line and its samples, the
median over repeats, the arm read once before them.

The pool of 6 and 7 is one local Dask cluster (:class:`zrm_pin.cluster.Engine`),
opened once before their timed runs, and each measurement runs once on it
untimed first (its workers' caches are cold on their first items): the start-up
(``details.cluster.startup_s``) and the warm-up runs (``warm_up_s``) are
reported apart, not in the rates. On a machine whose other programs keep its
cores busy, the pool can be slower than one core: every one-core and all-cores
measurement records the CPU time this run's processes and the machine as a whole
spent during it (``load``: the cores busy elsewhere on average), and the table
says beside a parallel figure below its one-core one what was measured during it
(:func:`parallel_note`). The run's wall time, per benchmark, is in
``details.wall_s`` and on the table's last line.

The package: :mod:`~zrm_pin.bench.run` runs the families in order; one module per family measures
(:mod:`~zrm_pin.bench.simulation` 1 and its ``solve_ivp`` baseline, :mod:`~zrm_pin.bench.planning` 2 to 4,
:mod:`~zrm_pin.bench.verification` 5, :mod:`~zrm_pin.bench.parallel` 6 and 7 and the pool);
:mod:`~zrm_pin.bench.table` prints the figures and holds the goals; ``_measure`` holds the timer, the statistics,
the CPU load and the one-core pinning, ``_common`` the run sizes and the motions' names.
"""

from __future__ import annotations

from ._common import ROBUSTNESS_ARMS, SIZES, SWEEP_DESIGNS, motion_name, quick_text
from ._measure import machine_info
from .parallel import ROBUSTNESS_SIGMA_LC, SWEEP_SPACE, SWEEP_SPACE_NAME, parallel_note
from .planning import DENSE_SAMPLES, PLAN_GRID_POINTS, plan_query
from .run import run_benchmarks
from .simulation import RTOL_LADDER, SIM_CASE
from .table import GOALS, KEYS, format_table
from .verification import verify_dynamics

__all__ = [
    "DENSE_SAMPLES", "GOALS", "KEYS", "PLAN_GRID_POINTS", "ROBUSTNESS_ARMS", "ROBUSTNESS_SIGMA_LC", "RTOL_LADDER",
    "SIM_CASE", "SIZES", "SWEEP_DESIGNS", "SWEEP_SPACE", "SWEEP_SPACE_NAME", "format_table", "machine_info",
    "motion_name", "parallel_note", "plan_query", "quick_text", "run_benchmarks", "verify_dynamics",
]
