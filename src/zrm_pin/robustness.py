"""Tolerances: the base moment a motion planned and controlled on the nominal arm puts on real arms.

The paper's zero reaction holds for the arm as designed. A built arm differs from it by its manufacturing
errors, so :func:`robustness` runs one motion, planned on the nominal arm and tracked by the computed-torque
law on the nominal model (the *controller*), on many perturbed arms (the *plants*), each simulated in closed
loop (:func:`zrm_pin.simulation.simulate` with ``controller=``), and reports the distribution of the peak
base moment ``max |n_z|`` about O (p50, p95, max) and the share of arms within a budget.

The errors are those of :mod:`zrm_pin.robustness_tolerances` (:class:`Tolerances`, 32 :data:`PARAMETERS` per
arm, drawn reproducibly: a result depends on the seed and the sample count only, not on the number of worker
processes nor on their order); every name of that module is importable from this one too. A payload, motors
and friction the nominal arm carries are carried by every plant too; the controller compensates the nominal
friction.

The linear map. On a reactionless motion of a balanced design the base moment is zero, so to first order it
is linear in the errors: ``n_z(t) = n_0(t) + sum_k J_k(t) e_k``. :func:`robustness` computes the map once,
by forward differences of the simulated moment (:data:`DIFFERENCE_STEP` on each of the 32 parameters, 33
closed-loop runs). ``linear_p95`` is its independent prediction of the Monte Carlo: the p95 of
``max_t |n_0 + J e|`` on :data:`LINEAR_DRAWS` fresh errors (:func:`fresh_normals`, a seed stream of its own,
not the Monte Carlo's arms); the agreement says whether it lies inside the Monte Carlo p95's interval. The
linear model on the Monte Carlo's own errors (``linear_peaks``) checks the linearity arm by arm instead.
``sensitivity[k] = max_t |J_k(t)|`` is the peak base moment per unit error of parameter ``k`` alone [N m per m
for lc and l, N m per unit fraction for m and I]. On a balanced design the map is the plant's own base moment
along the nominal reference (the torque the controller's model misses) seen through the closed loop
``(Kd s + Kp) / (s^2 + Kd s + Kp)``; the tests check it against that second computation.

How sure. The p50 and p95 come with distribution-free 95 % intervals from the order statistics
(:func:`~zrm_pin.robustness_stats.quantile_interval`), the max with the population share it stands for, and
the result says how many arms a p95 of a requested relative precision needs
(:func:`~zrm_pin.robustness_stats.samples_for_precision`). :mod:`zrm_pin.robustness_budget` turns the question
round: the tolerances that keep the p95 within a budget.

The runs go in batches on the engine of the design sweeps (:class:`zrm_pin.cluster.Engine`, Dask): in this
process for one worker, on a local Dask cluster of worker processes, or on an existing Dask cluster
(``scheduler=``). A worker builds the controller and samples the reference once per analysis, and runs each
arm unobserved (:func:`zrm_pin.simulation.base_wrench`: the wrench alone, bit for bit that of ``simulate``, without
the tip, the goal and the verdict the result never reads), so that an arm's time is its compiled loop's; ``zrm
bench`` times one arm both ways. Units: SI (m, kg, kg m^2, rad, s, N m).
"""

from __future__ import annotations

import functools
import pickle
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._checks import count, finite, shown
from .arm import Arm, an_arm
from .cluster import CONNECT_TIMEOUT, MAX_WORKERS, Engine, Failed, local_cores
from .errors import SimulationError
from .limits import Limits
from .model.parameters import Params
from .reaction import DEFAULT_TOLERANCE
from .robustness_result import DIFFERENCE_STEP, LinearMap, RobustnessResult, linear_peaks
from .robustness_stats import DEFAULT_PRECISION, checked_precision
from .robustness_tolerances import (
    DEFAULT_TOLERANCES,
    KINDS,
    LENGTH_GROUPS,
    LINEAR_DRAWS,
    MAX_DRAWS,
    MAX_RUNS,
    MAX_SEED,
    MAX_SIGMA_FRACTION,
    MAX_SIGMA_LENGTH_SHARE,
    PARAMETER_KINDS,
    PARAMETERS,
    Tolerances,
    fresh_normals,
    parameter_errors,
    perturbed_params,
)

__all__ = ["DEFAULT_TOLERANCES", "DIFFERENCE_STEP", "KINDS", "LENGTH_GROUPS", "LINEAR_DRAWS", "MAX_DRAWS",
           "MAX_RUNS", "MAX_SEED", "MAX_SIGMA_FRACTION", "MAX_SIGMA_LENGTH_SHARE", "MAX_WORKERS", "PARAMETERS",
           "PARAMETER_KINDS", "LinearMap", "RobustnessResult", "Tolerances", "default_motion", "fresh_normals",
           "linear_peaks", "local_cores", "parameter_errors", "perturbed_params", "robustness"]

#: Perturbed arms per task sent to a worker.
_CHUNK = 4

#: The nominal arm's hardware a plant carries too (read from the arm when it has them).
_HARDWARE = ("payload", "motors", "friction")


@dataclass(frozen=True)
class _Job:
    """What a worker needs to simulate perturbed arms: the nominal arm's description and the reference."""

    params: Params
    limits: Limits
    name: str
    hardware: dict[str, Any]
    reference: Any

    def arm(self, params: Params | None = None, name: str | None = None) -> Arm:
        """Return the nominal arm, or a plant of other parameters carrying the same hardware."""
        return Arm(self.params if params is None else params, self.limits, self.name if name is None else name,
                   **self.hardware)

    @functools.cached_property
    def controller(self) -> Arm:
        """The nominal arm, the controller's model, built once per job (per worker)."""
        return self.arm()

    @functools.cached_property
    def sampled(self) -> _SampledOnce:
        """The reference, each set of instants sampled once per job (per worker) and shared by its runs."""
        return _SampledOnce(self.reference)


class _SampledOnce:
    """A reference whose samples at a set of instants are computed once and then given again (as copies).

    Every run of one analysis samples the same reference at the same instants (the control instants, the dense
    check of the limits, the end): the first run computes them, the others read them, the same numbers.
    """

    def __init__(self, reference: Any) -> None:
        self.reference = reference
        self._kept: dict[bytes, tuple[NDArray[np.float64], ...]] = {}

    @property
    def duration(self) -> float:
        """The reference's duration [s]."""
        return float(self.reference.duration)

    def sample(self, t: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Return the reference's ``(q, qd, qdd)`` at the instants ``t`` [s], each (len(t), 3)."""
        t = np.asarray(t, dtype=np.float64)
        key = t.tobytes()
        if key not in self._kept:
            self._kept[key] = tuple(np.array(x, dtype=np.float64) for x in self.reference.sample(t))
        return tuple(x.copy() for x in self._kept[key])


def _job(arm: Arm, reference: Any) -> _Job:
    """Return the job of an arm and a reference."""
    hardware = {name: value for name in _HARDWARE if (value := getattr(arm, name, None)) is not None}
    return _Job(arm.params, arm.limits, arm.name, hardware, reference)


def _moment(plant: Arm, controller: Arm, reference: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the times [s] and the base moment about O [N m] of the plant tracking the reference under the
    controller's computed torque (compensating the controller's friction, when it has one): the wrench of
    :func:`zrm_pin.simulation.simulate`'s run, unobserved (:func:`zrm_pin.simulation.base_wrench`: the result reads
    no tip, goal nor verdict)."""
    from .simulation import base_wrench

    t, wrench = base_wrench(plant, reference, controller=controller,
                            compensation=getattr(controller, "friction", None))
    return t, wrench[:, 5]


#: One run: ``(kind, index, errors)``; kind "sample" (a Monte Carlo arm) or "map" (the linear map: index -1
#: is the nominal arm, k the step on parameter k).
_Row = tuple[str, int, NDArray[np.float64]]


def _run_row(job: _Job, row: _Row) -> Any:
    """Simulate one run; return its peak base moment [N m] (a sample) or ``(t, moment)`` (a step of the map).

    The engine's function (:meth:`zrm_pin.cluster.Engine.map`): an error is recorded there, with the row.
    """
    kind, _, errors = row
    plant = job.arm(perturbed_params(job.params, errors), f"{job.name}, perturbed")
    t, moment = _moment(plant, job.controller, job.sampled)
    return float(np.max(np.abs(moment))) if kind == "sample" else (t, moment)


def _execute(job: _Job, rows: list[_Row], workers: int | None, scheduler: str | None, engine: Engine | None,
             timeout: float, done: Callable[[int], None]) -> list[Any]:
    """Run the rows on the engine (one given, or one of ``workers`` / ``scheduler``) in batches of
    :data:`_CHUNK`, stopping at the first failure; ``done(runs)`` after each batch. Return one result per row."""
    local = engine.local if engine is not None else (scheduler is None and (workers == 1 or len(rows) <= _CHUNK))
    if not local:
        try:
            pickle.dumps(job)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            raise SimulationError(f"the reference cannot be sent to worker processes ({exc}); give workers=1 or a "
                                  "zrm_pin.timing.Trajectory") from None
    state = {"done": 0}

    def progress(count_done: int, total: int) -> None:
        done(count_done - state["done"])
        state["done"] = count_done

    if engine is not None:
        return engine.map(_run_row, job, rows, batch=_CHUNK, progress=progress, stop_on_failure=True)
    with Engine(1 if local and scheduler is None else workers, scheduler, timeout=timeout) as own:
        return own.map(_run_row, job, rows, batch=_CHUNK, progress=progress, stop_on_failure=True)


def robustness(arm: Arm, reference: Any = None, *, sigma_lc: float = 0.0, sigma_m: float = 0.0,
               sigma_I: float = 0.0, sigma_l: float = 0.0, n: int = 200, seed: int = 0,  # noqa: N803
               budget: float = DEFAULT_TOLERANCE, workers: int | None = None, linear: bool = True,
               progress: Callable[[int, int], None] | None = None, motion: str | None = None,
               scheduler: str | None = None, engine: Engine | None = None, timeout: float = CONNECT_TIMEOUT,
               draws: int = LINEAR_DRAWS, precision: float = DEFAULT_PRECISION,
               linear_map: LinearMap | None = None) -> RobustnessResult:
    """Run a motion planned and controlled on the nominal arm on ``n`` perturbed arms; see the module docstring.

    Args:
        arm: The nominal arm: the controller's model, and what the plants perturb (with its payload, motors
            and friction, when it has them).
        reference: The timed motion (a :class:`~zrm_pin.timing.Trajectory`, at least
            :data:`~zrm_pin.simulation.MIN_CONTROL_STEPS` control periods long); default: the paper's reactionless
            motion from A to B in 1.5 s, planned on ``arm`` (:func:`zrm_pin.cases.build_case`) on the plane
            :func:`zrm_pin.cases.case_plane` gives (b = 2.4 rad while it joins A and B on the arm, else the one
            ``zrm plan`` chooses).
        sigma_lc: Standard deviation of the CM distances [m]. At least one of the four is above zero
            (:data:`DEFAULT_TOLERANCES` are typical ones).
        sigma_m: Of the masses, as a fraction [-] (at most :data:`MAX_SIGMA_FRACTION`).
        sigma_I: Of the moments of inertia, as a fraction [-] (at most :data:`MAX_SIGMA_FRACTION`).
        sigma_l: Of the lengths [m] (one error per group the parallelograms tie). ``sigma_lc`` and ``sigma_l``
            are at most :data:`MAX_SIGMA_LENGTH_SHARE` of the shortest link.
        n: Perturbed arms, 1 to :data:`MAX_RUNS`.
        seed: Seed of their errors, 0 to :data:`MAX_SEED`.
        budget: The peak base moment [N m] an arm must keep to be within budget (default the reactionless
            tolerance, 1e-6 N m).
        workers: Processes running the arms, 1 to :data:`MAX_WORKERS` (1: this process alone, more: a local
            Dask cluster); default all the local cores (:func:`local_cores`). The result does not depend on it.
        linear: Compute the linear map (33 more runs): the sensitivities and ``linear_p95``.
        progress: Called as ``progress(runs_done, runs_total)`` after each batch of runs (a progress bar).
        motion: One line naming the motion in the result (default: the reference's, when it is the default).
        scheduler: The address of an existing Dask scheduler (``tcp://HOST:PORT``) to run the arms on instead
            of local workers (not with ``workers``).
        engine: An open :class:`~zrm_pin.cluster.Engine` to run the arms on (instead of ``workers`` and
            ``scheduler``), so that several analyses share one cluster.
        timeout: Seconds to wait for the scheduler to answer [s].
        draws: The fresh errors the linear map predicts the p95 on, 1 to :data:`MAX_DRAWS` (with the map).
        precision: The relative half-width of the p95's 95 % interval the result sizes a Monte Carlo for,
            in (0, 1) [-] (:attr:`RobustnessResult.samples_needed`).
        linear_map: The map of an earlier result on the same arm and reference
            (:attr:`RobustnessResult.linear_map`), used instead of its 33 runs (with ``linear``).

    Returns:
        The :class:`RobustnessResult`.

    Raises:
        SimulationError: A bad tolerance, or all four zero; a bad count, seed, budget, worker count, flag,
            callback, draw count, precision or map; a reference that is not a timed trajectory or is too short
            to control; or a run that fails (its error, naming the arm).
        ClusterError: ``workers`` and ``scheduler`` both given, a bad address, an unreachable scheduler.
        PlanningError: ``arm`` is not an :class:`~zrm_pin.arm.Arm`, or the default motion cannot be planned on it.
    """
    arm = an_arm(arm, "robustness")
    tolerances = Tolerances(lc=sigma_lc, m=sigma_m, I=sigma_I, l=sigma_l)
    tolerances.check_lengths(arm.params)
    n, seed, budget, workers = _checked_run(n, seed, budget, workers, scheduler, engine, linear, motion, progress)
    draws = count(draws, "draws", 1, SimulationError, maximum=MAX_DRAWS, what="fresh draws of the linear map")
    precision = checked_precision(precision)
    reference, motion = _nominal_motion(arm, reference, motion, tolerances)
    errors = parameter_errors(tolerances, n, seed)
    rows = _rows(errors, linear and linear_map is None)
    job = _job(arm, reference)
    results = _execute(job, rows, workers, scheduler, engine, timeout, _counter(progress, len(rows)))
    peaks, series = _outcomes(rows, results, n)
    moment_map: NDArray[np.float64] | None
    if linear and linear_map is not None:
        times, nominal, moment_map = _given_map(linear_map)
    else:
        times, nominal, moment_map = _linear_model(series, linear)
    lin: NDArray[np.float64] | None = None
    fresh: NDArray[np.float64] | None = None
    if moment_map is not None:
        lin = linear_peaks(nominal, moment_map, errors)
        fresh = linear_peaks(nominal, moment_map, fresh_normals(draws, seed) * tolerances.per_parameter())
    return RobustnessResult(n, seed, tolerances, budget, motion, arm.name, arm.gravity, errors, peaks, times, nominal,
                            moment_map, lin, dict(job.hardware), fresh, precision)


def _checked_run(n: int, seed: int, budget: float, workers: int | None, scheduler: str | None,
                 engine: Engine | None, linear: bool, motion: str | None,
                 progress: Callable[[int, int], None] | None) -> tuple[int, int, float, int | None]:
    """Check the run's settings of :func:`robustness`; return ``n``, ``seed``, ``budget`` [N m] and ``workers``.

    Raises:
        SimulationError: A bad count, seed, budget, worker count, engine, flag, motion name or callback.
    """
    n = count(n, "n", 1, SimulationError, maximum=MAX_RUNS, what="perturbed arms")
    seed = count(seed, "seed", 0, SimulationError, maximum=MAX_SEED)
    budget = finite(budget, "budget", SimulationError, bound=None)
    if budget < 0:
        raise SimulationError(f"budget = {shown(budget)} N m must be >= 0; give the largest peak base moment an arm "
                              "may put on its base [N m]")
    if workers is not None:
        workers = count(workers, "workers", 1, SimulationError, maximum=MAX_WORKERS, what="processes")
    elif scheduler is None and engine is None:
        workers = local_cores()
    if engine is not None and not isinstance(engine, Engine):
        raise SimulationError(f"engine = {shown(engine)} is not an Engine; give zrm_pin.cluster.Engine(...) or None")
    if not isinstance(linear, (bool, np.bool_)):
        raise SimulationError(f"linear = {shown(linear)} is not true or false; give linear=True (the linear map) or "
                              "linear=False")
    if motion is not None and not isinstance(motion, str):
        raise SimulationError(f"motion = {shown(motion)} is not text; give one line naming the motion, or None")
    if progress is not None and not callable(progress):
        raise SimulationError(f"progress = {shown(progress)} is not callable; give a function (done, total) or None")
    return n, seed, budget, workers


def default_motion(arm: Arm) -> tuple[Any, str]:
    """Return the reference :func:`robustness` runs when given none, and its one-line name: the paper's
    reactionless motion from A to B in 1.5 s planned on ``arm``, on the plane :func:`zrm_pin.cases.case_plane`
    gives.

    Raises:
        PlanningError: The motion cannot be planned on ``arm``.
    """
    from .cases import build_case, case_plane

    case = build_case("reactionless", arm, b=case_plane(arm)[0])
    return case.trajectory, f"the reactionless motion from A to B ({case.description}; {case.plane_reason})"


def _nominal_motion(arm: Arm, reference: Any, motion: str | None, tolerances: Tolerances) -> tuple[Any, str]:
    """Return the reference (the paper's reactionless motion planned on ``arm`` when None) and its one-line name,
    once the reference is long enough to control and some tolerance is above zero.

    Raises:
        SimulationError: A reference too short to control, or every standard deviation zero.
        PlanningError: The default motion cannot be planned on ``arm``.
    """
    if reference is None:
        reference, default = default_motion(arm)
        motion = motion or default
    from .cases import CONTROL_PERIOD
    from .simulation._inputs import reference_duration

    reference_duration(reference, CONTROL_PERIOD)  # the period the plants are simulated at
    if not tolerances.any():
        d = DEFAULT_TOLERANCES
        raise SimulationError("every standard deviation is 0 (sigma_lc, sigma_m, sigma_I, sigma_l): each perturbed arm "
                              "would be the nominal arm; give at least one above 0 (zrm robustness: --sigma-lc and so "
                              f"on), e.g. the usual tolerances lc {d.lc:g} m, m {d.m:g}, I {d.I:g}, l {d.l:g} m")
    return reference, motion or "the given reference"


def _rows(errors: NDArray[np.float64], linear: bool) -> list[_Row]:
    """Return the runs: the linear map's (the nominal arm, then one step per parameter) when ``linear``, then one
    per perturbed arm of ``errors``."""
    rows: list[_Row] = [("sample", i, errors[i]) for i in range(len(errors))]
    if linear:
        steps = DIFFERENCE_STEP * np.eye(len(PARAMETERS))
        rows = [("map", -1, np.zeros(len(PARAMETERS))), *(("map", k, steps[k]) for k in range(len(PARAMETERS))),
                *rows]
    return rows


def _counter(progress: Callable[[int, int], None] | None, total: int) -> Callable[[int], None]:
    """Return ``done(runs)``, which adds up the runs done and reports them as ``progress(done, total)``."""
    state = {"done": 0}

    def done(runs: int) -> None:
        state["done"] += runs
        if progress is not None:
            progress(state["done"], total)

    return done


def _outcomes(rows: list[_Row], results: list[Any],
              n: int) -> tuple[NDArray[np.float64], dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]]]:
    """Return each perturbed arm's peak base moment [N m], (n,), and the linear map's runs ``{index: (t, moment)}``.

    Raises:
        SimulationError: A run failed (the first, naming its arm, with its error).
    """
    failure = next((k for k, item in enumerate(results) if isinstance(item, Failed)), None)
    if failure is not None:
        kind, index, _ = rows[failure]
        which = (f"perturbed arm {index}" if kind == "sample" else "the nominal arm"
                 if index < 0 else f"the linear map's step on {PARAMETERS[index]}")
        raise SimulationError(f"the run of {which} failed: {results[failure].message}")
    peaks = np.empty(n)
    series: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
    for (kind, index, _), value in zip(rows, results, strict=True):
        if kind == "sample":
            peaks[index] = value
        else:
            series[index] = value
    return peaks, series


def _linear_model(series: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]]],
                  linear: bool) -> LinearMap | tuple[NDArray[np.float64], NDArray[np.float64], None]:
    """Return the times [s], the nominal moment ``n_0`` [N m] and the map ``J`` by forward differences from the
    linear map's runs (empty, empty, None without the map: ``linear`` false)."""
    if not linear:
        return np.zeros(0), np.zeros(0), None
    times, nominal = series[-1]
    moment_map = np.column_stack([(series[k][1] - nominal) / DIFFERENCE_STEP for k in range(len(PARAMETERS))])
    return times, nominal, moment_map


def _given_map(linear_map: object) -> LinearMap:
    """Return a map given as ``(times, nominal_moment, moment_map)``, of shapes (N,), (N,), (N, 32), as floats.

    Raises:
        SimulationError: It is not three finite arrays of those shapes.
    """
    try:
        times, nominal, moment_map = (np.asarray(a, dtype=float) for a in linear_map)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        times = nominal = moment_map = np.zeros((0, 0))
    size = len(times)
    if (times.shape != (size,) or size == 0 or nominal.shape != (size,) or moment_map.shape != (size, len(PARAMETERS))
            or not all(np.all(np.isfinite(a)) for a in (times, nominal, moment_map))):
        raise SimulationError(f"linear_map = {shown(linear_map)} is not (times, nominal_moment, moment_map) of shapes "
                              f"(N,), (N,), (N, {len(PARAMETERS)}); give an earlier result's .linear_map or None")
    return times, nominal, moment_map
