"""Tolerances: the base moment a motion planned and controlled on the nominal arm puts on real arms.

The paper's zero reaction holds for the arm as designed. A built arm differs from it by its manufacturing
errors, so :func:`robustness` runs one motion, planned on the nominal arm and tracked by the computed-torque
law on the nominal model (the *controller*), on many perturbed arms (the *plants*), each simulated in closed
loop (:func:`zrm_pin.simulation.simulate` with ``controller=``), and reports the distribution of the peak
base moment ``max |n_z|`` about O (p50, p95, max) and the share of arms within a budget.

The errors (:class:`Tolerances`) are normal, independent, with the standard deviations the user gives (at least
one of them above zero: with none, every plant would be the nominal arm, and that is refused;
:data:`DEFAULT_TOLERANCES` are the machining and weighing tolerances ``zrm robustness`` assumes when none is given):

* ``lc``: each CM distance ``lc_i`` [m], ``lc_i + e``;
* ``m``: each mass, as a fraction, ``m_i (1 + e)``;
* ``I``: each moment of inertia about its own CM, as a fraction, ``I_i (1 + e)``;
* ``l``: each length [m]; the lengths the parallelograms tie together (``l1 = l4 = l6``, ``l5 = l8``,
  ``l3 = l7``) move together, one error per group, or the loops would not close.

That makes :data:`PARAMETERS`, 32 errors per arm. A payload, motors and friction the nominal arm carries
(``arm.payload``, ``arm.motors``, ``arm.friction``) are carried by every plant too; the controller
compensates the nominal friction.

Reproducible: the errors of arm ``i`` come from ``numpy.random.SeedSequence(seed, spawn_key=(i,))`` alone,
so a result depends on the seed and the sample count only, not on the number of worker processes nor on
their order (the first ``k`` arms of a run of ``n`` are those of a run of ``k``), and every parameter gets
its draw whether its sigma is zero or not (a sigma changes only the errors of its own kind).

The linear map. On a reactionless motion of a balanced design the base moment is zero, so to first order it
is linear in the errors: ``n_z(t) = n_0(t) + sum_k J_k(t) e_k``. :func:`robustness` computes the map once,
by forward differences of the simulated moment (:data:`DIFFERENCE_STEP` on each of the 32 parameters, 33
closed-loop runs), and evaluates the linear model on the same errors as the Monte Carlo runs:
``linear_p95`` is the p95 of ``max_t |n_0 + J e|``, which matches the simulated p95 as long as the
tolerances are small. ``sensitivity[k] = max_t |J_k(t)|`` is the peak base moment per unit error of
parameter ``k`` alone [N m per m for lc and l, N m per unit fraction for m and I]. On a balanced design
the map is the plant's own base moment along the nominal reference (the torque the controller's model
misses) seen through the closed loop ``(Kd s + Kp) / (s^2 + Kd s + Kp)``; the tests check it against
that second computation.

The runs go in batches on the engine of the design sweeps (:class:`zrm_pin.cluster.Engine`, Dask): in this
process for one worker, on a local Dask cluster of worker processes, or on an existing Dask cluster
(``scheduler=``); each run takes about 0.05 s with the compiled loop. Units: SI (m, kg, kg m^2, rad, s, N m).
"""

from __future__ import annotations

import functools
import pickle
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._checks import count, finite, shown
from .arm import Arm, an_arm
from .cluster import CONNECT_TIMEOUT, MAX_WORKERS, Engine, Failed, local_cores
from .errors import ParamsError, SimulationError
from .limits import Limits
from .model.parameters import SHARED_LENGTHS, Params
from .reaction import DEFAULT_TOLERANCE

__all__ = ["DEFAULT_TOLERANCES", "DIFFERENCE_STEP", "KINDS", "LENGTH_GROUPS", "MAX_RUNS", "MAX_SEED",
           "MAX_SIGMA_FRACTION", "MAX_SIGMA_LENGTH_SHARE", "MAX_WORKERS", "PARAMETERS", "PARAMETER_KINDS",
           "RobustnessResult", "Tolerances",
           "linear_peaks", "local_cores", "parameter_errors", "perturbed_params", "robustness"]

#: The kinds of error, in the order of :data:`PARAMETERS`, with their units.
KINDS: dict[str, str] = {"lc": "m", "m": "fraction", "I": "fraction", "l": "m"}

#: The length groups the errors of ``l`` move together (1-based links): the parallelograms' shared lengths,
#: then the lengths of their own.
LENGTH_GROUPS: tuple[tuple[int, ...], ...] = tuple(sorted(
    [*SHARED_LENGTHS, *((k,) for k in range(1, 10) if not any(k in g for g in SHARED_LENGTHS))]))

#: The 32 parameters an arm's errors perturb: lc1..lc9, m1..m9, I1..I9, then one per length group.
PARAMETERS: tuple[str, ...] = (*(f"lc{i}" for i in range(1, 10)), *(f"m{i}" for i in range(1, 10)),
                               *(f"I{i}" for i in range(1, 10)),
                               *("=".join(f"l{k}" for k in group) for group in LENGTH_GROUPS))

#: The kind of each parameter of :data:`PARAMETERS` (a key of :data:`KINDS`).
PARAMETER_KINDS: tuple[str, ...] = ("lc",) * 9 + ("m",) * 9 + ("I",) * 9 + ("l",) * len(LENGTH_GROUPS)

#: The forward-difference step of the linear map, per parameter (m for lc and l, fraction for m and I).
DIFFERENCE_STEP = 1e-6

#: Largest standard deviation of a mass or an inertia, as a fraction: at 10 % a negative mass is a
#: 10-sigma draw; beyond, the errors are no tolerances and the arm would not be built.
MAX_SIGMA_FRACTION = 0.1

#: Largest standard deviation of a length or a CM distance, as a share of the arm's shortest link.
MAX_SIGMA_LENGTH_SHARE = 0.1

#: Most perturbed arms one analysis takes (about 0.05 s each on one core).
MAX_RUNS = 100_000

#: Largest seed [-] (numpy's SeedSequence takes any integer >= 0; this one is exact in a float).
MAX_SEED = 2**32 - 1

#: Perturbed arms per task sent to a worker.
_CHUNK = 4

#: Samples of the linear model evaluated at once (bounds its memory: time samples x this).
_LINEAR_BLOCK = 512

#: The nominal arm's hardware a plant carries too (read from the arm when it has them).
_HARDWARE = ("payload", "motors", "friction")


@dataclass(frozen=True)
class Tolerances:
    """Standard deviations of the manufacturing errors (normal, independent, mean zero).

    Attributes:
        lc: Of each CM distance [m].
        m: Of each mass, as a fraction of it [-].
        I: Of each moment of inertia about its CM, as a fraction of it [-].
        l: Of each length [m] (the lengths a parallelogram shares move together).

    Raises:
        SimulationError: A value is not a finite number >= 0, or a fraction is above :data:`MAX_SIGMA_FRACTION`.
    """

    lc: float = 0.0
    m: float = 0.0
    I: float = 0.0  # noqa: E741 - the paper's name
    l: float = 0.0  # noqa: E741 - the paper's name

    def __post_init__(self) -> None:
        for f in fields(self):
            unit = KINDS[f.name]
            value = finite(getattr(self, f.name), f"sigma_{f.name}", SimulationError, bound=None)
            what = "[m]" if unit == "m" else "(a fraction: 0.01 is 1 %)"
            if value < 0:
                raise SimulationError(f"sigma_{f.name} = {shown(value)} must be >= 0 {what}; give a standard "
                                      "deviation of 0 or more")
            if unit == "fraction" and value > MAX_SIGMA_FRACTION:
                raise SimulationError(f"sigma_{f.name} = {shown(value)} is more than {MAX_SIGMA_FRACTION:g} "
                                      f"({100 * MAX_SIGMA_FRACTION:g} %): such errors are no tolerances and give "
                                      f"negative {'masses' if f.name == 'm' else 'inertias'}; give at most "
                                      f"{MAX_SIGMA_FRACTION:g}")
            object.__setattr__(self, f.name, value)

    def any(self) -> bool:
        """Whether some standard deviation is above zero (else every perturbed arm is the nominal one)."""
        return any(getattr(self, f.name) > 0 for f in fields(self))

    def per_parameter(self) -> NDArray[np.float64]:
        """Return the standard deviation of each of the :data:`PARAMETERS` [m or -], (32,)."""
        return np.array([getattr(self, kind) for kind in PARAMETER_KINDS])

    def as_dict(self) -> dict[str, float]:
        """Return ``{"lc": ..., "m": ..., "I": ..., "l": ...}`` [m, -, -, m]."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def check_lengths(self, params: Params) -> None:
        """Refuse length tolerances above :data:`MAX_SIGMA_LENGTH_SHARE` of the shortest link of ``params``.

        Raises:
            SimulationError: ``lc`` or ``l`` is above the bound (the message gives it) [m].
        """
        shortest = min(params.l)
        bound = MAX_SIGMA_LENGTH_SHARE * shortest
        for name in ("lc", "l"):
            value = getattr(self, name)
            if value > bound:
                share = f"{100 * MAX_SIGMA_LENGTH_SHARE:g} %"
                raise SimulationError(f"sigma_{name} = {shown(value)} m is more than {share} of the shortest link "
                                      f"({shown(shortest)} m): such errors are no tolerances "
                                      f"(a length could turn negative); give at most {bound:.3g} m")


#: The tolerances ``zrm robustness`` assumes when none is given: an arm machined and weighed with ordinary
#: care, CM distances known to 1 mm (from CAD, not measured), masses weighed to 1 %, inertias (computed from
#: the CAD) to 2 %, lengths (bored centre to centre) to 0.1 mm.
DEFAULT_TOLERANCES = Tolerances(lc=1e-3, m=0.01, I=0.02, l=1e-4)


def parameter_errors(tolerances: Tolerances, n: int, seed: int) -> NDArray[np.float64]:
    """Return the errors of ``n`` perturbed arms, one row of the 32 :data:`PARAMETERS` each [m or -], (n, 32).

    Row ``i`` is ``sigma * z`` with ``z`` standard normal from ``SeedSequence(seed, spawn_key=(i,))``.

    Raises:
        SimulationError: ``tolerances`` is not a :class:`Tolerances`, ``n`` is not from 1 to :data:`MAX_RUNS`
            or ``seed`` not from 0 to :data:`MAX_SEED`.
    """
    if not isinstance(tolerances, Tolerances):
        raise SimulationError(f"tolerances is a {type(tolerances).__name__}, not a Tolerances; give "
                              "zrm_pin.robustness.Tolerances(lc=..., m=..., I=..., l=...)")
    n = count(n, "n", 1, SimulationError, maximum=MAX_RUNS, what="perturbed arms")
    seed = count(seed, "seed", 0, SimulationError, maximum=MAX_SEED)
    sigma = tolerances.per_parameter()
    z = np.array([np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(i,))).standard_normal(len(sigma))
                  for i in range(n)]).reshape(n, len(sigma))
    return z * sigma


def perturbed_params(params: Params, errors: Sequence[float] | NDArray[np.float64]) -> Params:
    """Return the parameter set with the errors of the 32 :data:`PARAMETERS` applied.

    ``lc_i + e``, ``m_i (1 + e)``, ``I_i (1 + e)``, and each length group of :data:`LENGTH_GROUPS` shifted by
    its one error, so that the parallelograms still close; ``g`` is kept.

    Raises:
        SimulationError: ``errors`` is not 32 finite numbers, or the arm they give is not physical (a
            mass, an inertia or a length that is not positive).
    """
    e = np.asarray(errors, dtype=float)
    if e.shape != (len(PARAMETERS),) or not np.all(np.isfinite(e)):
        raise SimulationError(f"errors {shown(errors)} are not {len(PARAMETERS)} finite numbers; give one per "
                              "parameter of zrm_pin.robustness.PARAMETERS")
    lc = np.asarray(params.lc) + e[:9]
    m = np.asarray(params.m) * (1.0 + e[9:18])
    inertia = np.asarray(params.I) * (1.0 + e[18:27])
    lengths = np.asarray(params.l, dtype=float)
    for group, de in zip(LENGTH_GROUPS, e[27:], strict=True):
        for k in group:
            lengths[k - 1] = params.l[group[0] - 1] + de
    try:
        return replace(params, l=tuple(lengths.tolist()), m=tuple(m.tolist()), I=tuple(inertia.tolist()),
                       lc=tuple(lc.tolist()))
    except ParamsError as exc:
        raise SimulationError(f"the errors give an arm that cannot be built ({exc}); lower the tolerances") from None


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


def _job(arm: Arm, reference: Any) -> _Job:
    """Return the job of an arm and a reference."""
    hardware = {name: value for name in _HARDWARE if (value := getattr(arm, name, None)) is not None}
    return _Job(arm.params, arm.limits, arm.name, hardware, reference)


def _moment(plant: Arm, controller: Arm, reference: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the times [s] and the base moment about O [N m] of the plant tracking the reference under the
    controller's computed torque (compensating the controller's friction, when it has one)."""
    from .simulation import simulate

    extra: dict[str, Any] = {}
    if getattr(controller, "friction", None) is not None:
        extra["compensation"] = controller.friction
    run = simulate(plant, reference, controller=controller, **extra)
    return run.t, run.wrench[:, 5]


#: One run: ``(kind, index, errors)``; kind "sample" (a Monte Carlo arm) or "map" (the linear map: index -1
#: is the nominal arm, k the step on parameter k).
_Row = tuple[str, int, NDArray[np.float64]]


def _run_row(job: _Job, row: _Row) -> Any:
    """Simulate one run; return its peak base moment [N m] (a sample) or ``(t, moment)`` (a step of the map).

    The engine's function (:meth:`zrm_pin.cluster.Engine.map`): an error is recorded there, with the row.
    """
    kind, _, errors = row
    plant = job.arm(perturbed_params(job.params, errors), f"{job.name}, perturbed")
    t, moment = _moment(plant, job.controller, job.reference)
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


@dataclass(frozen=True)
class RobustnessResult:
    """The base moment of one motion on perturbed arms, and its linear model.

    Attributes:
        n: Perturbed arms simulated.
        seed: The seed of their errors.
        tolerances: The standard deviations of the errors.
        budget: The base-moment budget [N m].
        motion: One line saying which motion ran.
        design: The nominal arm's name.
        gravity: Its gravity [m/s^2].
        errors: Each arm's errors, one row of the 32 :data:`PARAMETERS` [m or -], (n, 32).
        peaks: Each arm's peak base moment ``max |n_z|`` about O [N m], (n,).
        times: The control instants of a run [s], (N,) (empty without the linear map).
        nominal_moment: The base moment of the nominal arm ``n_0(t)`` [N m], (N,) (empty without the map).
        moment_map: The linear map ``J_k(t) = d n_z(t) / d e_k``, (N, 32) [N m per m or per unit fraction]
            (None without it).
        linear_peaks: The linear model's peak ``max_t |n_0 + J e|`` for each arm's errors [N m], (n,) (None
            without the map).
        plant: The hardware every plant carries besides its links (``payload``, ``motors``, ``friction``).
    """

    n: int
    seed: int
    tolerances: Tolerances
    budget: float
    motion: str
    design: str
    gravity: float
    errors: NDArray[np.float64]
    peaks: NDArray[np.float64]
    times: NDArray[np.float64]
    nominal_moment: NDArray[np.float64]
    moment_map: NDArray[np.float64] | None
    linear_peaks: NDArray[np.float64] | None
    plant: dict[str, Any]

    @property
    def percentiles(self) -> dict[str, float]:
        """``p50``, ``p95``, ``max`` (and ``min``, ``mean``) of the peak base moment [N m]."""
        return _distribution(self.peaks)

    @property
    def within_budget_count(self) -> int:
        """How many arms keep their peak base moment within the budget."""
        return int(np.count_nonzero(self.peaks <= self.budget))

    @property
    def within_budget(self) -> float:
        """The share of arms [-] whose peak base moment is within the budget."""
        return self.within_budget_count / self.n

    @property
    def linear_p95(self) -> float | None:
        """The p95 of the linear model's peak on the same errors [N m], or None without the map."""
        return None if self.linear_peaks is None else _distribution(self.linear_peaks)["p95"]

    @property
    def sensitivity(self) -> dict[str, float] | None:
        """Per parameter, the peak base moment per unit error of it alone, ``max_t |J_k(t)|`` [N m per m (lc, l)
        or per unit fraction (m, I)]; None without the map."""
        if self.moment_map is None:
            return None
        return dict(zip(PARAMETERS, np.max(np.abs(self.moment_map), axis=0).tolist(), strict=True))

    @property
    def one_sigma(self) -> dict[str, float] | None:
        """Per parameter, the sensitivity times its standard deviation: the peak moment of a one-sigma error of
        it alone [N m] (0 for a parameter without tolerance); None without the map."""
        s = self.sensitivity
        if s is None:
            return None
        sigma = self.tolerances.per_parameter()
        return {name: s[name] * float(sd) for name, sd in zip(PARAMETERS, sigma, strict=True)}

    def summary(self) -> dict[str, Any]:
        """Return the figures as ``zrm robustness --json`` prints them (SI units; no timing, so that two runs of
        one seed print the same)."""
        lin = None if self.linear_peaks is None else _distribution(self.linear_peaks)
        p95 = self.percentiles["p95"]
        nominal = float(np.max(np.abs(self.nominal_moment))) if len(self.nominal_moment) else None
        return {
            "n": self.n,
            "seed": self.seed,
            "sigma": self.tolerances.as_dict(),
            "sigma_units": dict(KINDS),
            "budget": self.budget,
            "motion": self.motion,
            "design": self.design,
            "gravity": self.gravity,
            "plant": {k: (v.as_dict() if hasattr(v, "as_dict") else v) for k, v in self.plant.items()},
            "peak_base_moment": self.percentiles,
            "within_budget": self.within_budget,
            "within_budget_count": self.within_budget_count,
            "nominal_peak_base_moment": nominal,
            "linear_p95": None if lin is None else lin["p95"],
            "linear_p95_error": None if lin is None or p95 == 0 else lin["p95"] / p95 - 1.0,
            "linear_peak_base_moment": lin,
            "sensitivity": self.sensitivity,
            "sensitivity_units": {name: f"N m per {'m' if KINDS[k] == 'm' else 'unit fraction'}"
                                  for name, k in zip(PARAMETERS, PARAMETER_KINDS, strict=True)},
            "one_sigma": self.one_sigma,
            "linear_map": (f"forward differences of the simulated base moment, step {DIFFERENCE_STEP:g} per "
                           "parameter (m or fraction), from the nominal arm"),
        }

    def text(self) -> str:
        """Return the figures as a person reads them (units, percent)."""
        p = self.percentiles
        tol = self.tolerances
        lines = [f"robustness of {self.motion} on {self.n} perturbed arms of design {self.design} (seed {self.seed}),"
                 f" errors of standard deviation lc {1e3 * tol.lc:.4g} mm, m {100 * tol.m:.4g} %, I "
                 f"{100 * tol.I:.4g} %, l {1e3 * tol.l:.4g} mm",
                 f"  peak base moment: p50 {p['p50']:.4g} N m, p95 {p['p95']:.4g} N m, max {p['max']:.4g} N m",
                 f"  within the budget of {self.budget:.4g} N m: {self.within_budget_count} of {self.n} arms "
                 f"({100 * self.within_budget:.3g} %)"]
        if self.linear_peaks is not None and self.sensitivity is not None:
            lin = self.linear_p95 or 0.0
            gap = f" ({100 * (lin / p['p95'] - 1):+.2g} % from the simulated p95)" if p["p95"] > 0 else ""
            lines.append(f"  linear model (the moment's derivative in each error, from {len(PARAMETERS) + 1} runs): "
                         f"p95 {lin:.4g} N m{gap}; nominal arm's peak "
                         f"{float(np.max(np.abs(self.nominal_moment))):.3g} N m")
            one = self.one_sigma or {}
            given = sorted((name for name in one if one[name] > 0), key=lambda k: -one[k])[:5]
            if given:
                lines.append("  largest one-sigma errors alone: " + ", ".join(f"{name} {one[name]:.3g} N m"
                                                                           for name in given))
            per = {name: s * (1e-3 if KINDS[k] == "m" else 1e-2)
                   for (name, s), k in zip(self.sensitivity.items(), PARAMETER_KINDS, strict=True)}
            lines.append("  largest moments per 1 mm of a length or CM distance, 1 % of a mass or inertia: "
                         + ", ".join(f"{name} {per[name]:.3g} N m" for name in sorted(per, key=lambda k: -per[k])[:5]))
        return "\n".join(lines)


def _distribution(values: NDArray[np.float64]) -> dict[str, float]:
    """Return ``p50``, ``p95``, ``max``, ``min`` and ``mean`` of values (numpy's linear percentiles)."""
    p50, p95 = np.percentile(values, [50, 95])
    return {"p50": float(p50), "p95": float(p95), "max": float(np.max(values)), "min": float(np.min(values)),
            "mean": float(np.mean(values))}


def linear_peaks(nominal_moment: NDArray[np.float64], moment_map: NDArray[np.float64],
                 errors: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the linear model's peak base moment ``max_t |n_0(t) + J(t) e|`` for each row of errors [N m].

    Args:
        nominal_moment: ``n_0`` [N m], (N,).
        moment_map: ``J``, (N, 32) [N m per unit error].
        errors: The errors, (n, 32) [m or -].
    """
    out = np.empty(len(errors))
    for start in range(0, len(errors), _LINEAR_BLOCK):
        block = errors[start:start + _LINEAR_BLOCK]
        out[start:start + len(block)] = np.max(np.abs(nominal_moment[:, None] + moment_map @ block.T), axis=0)
    return out


def robustness(arm: Arm, reference: Any = None, *, sigma_lc: float = 0.0, sigma_m: float = 0.0,
               sigma_I: float = 0.0, sigma_l: float = 0.0, n: int = 200, seed: int = 0,  # noqa: N803
               budget: float = DEFAULT_TOLERANCE, workers: int | None = None, linear: bool = True,
               progress: Callable[[int, int], None] | None = None, motion: str | None = None,
               scheduler: str | None = None, engine: Engine | None = None,
               timeout: float = CONNECT_TIMEOUT) -> RobustnessResult:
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

    Returns:
        The :class:`RobustnessResult`.

    Raises:
        SimulationError: A bad tolerance, or all four zero; a bad count, seed, budget, worker count, flag or
            callback; a reference that is not a timed trajectory or is too short to control; or a run that fails
            (its error, naming the arm).
        ClusterError: ``workers`` and ``scheduler`` both given, a bad address, an unreachable scheduler.
        PlanningError: ``arm`` is not an :class:`~zrm_pin.arm.Arm`, or the default motion cannot be planned on it.
    """
    arm = an_arm(arm, "robustness")
    tolerances = Tolerances(lc=sigma_lc, m=sigma_m, I=sigma_I, l=sigma_l)
    tolerances.check_lengths(arm.params)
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
    if reference is None:
        from .cases import build_case, case_plane

        case = build_case("reactionless", arm, b=case_plane(arm)[0])
        reference = case.trajectory
        motion = motion or f"the reactionless motion from A to B ({case.description}; {case.plane_reason})"
    from .cases import CONTROL_PERIOD
    from .simulation._inputs import reference_duration

    reference_duration(reference, CONTROL_PERIOD)  # the period the plants are simulated at
    if not tolerances.any():
        d = DEFAULT_TOLERANCES
        raise SimulationError("every standard deviation is 0 (sigma_lc, sigma_m, sigma_I, sigma_l): each perturbed arm "
                              "would be the nominal arm; give at least one above 0 (zrm robustness: --sigma-lc and so "
                              f"on), e.g. the usual tolerances lc {d.lc:g} m, m {d.m:g}, I {d.I:g}, l {d.l:g} m")
    motion = motion or "the given reference"
    errors = parameter_errors(tolerances, n, seed)
    rows: list[_Row] = [("sample", i, errors[i]) for i in range(n)]
    if linear:
        steps = DIFFERENCE_STEP * np.eye(len(PARAMETERS))
        rows = [("map", -1, np.zeros(len(PARAMETERS))), *(("map", k, steps[k]) for k in range(len(PARAMETERS))),
                *rows]
    total, state = len(rows), {"done": 0}

    def done(runs: int) -> None:
        state["done"] += runs
        if progress is not None:
            progress(state["done"], total)

    job = _job(arm, reference)
    results = _execute(job, rows, workers, scheduler, engine, timeout, done)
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
    times, nominal, moment_map, lin = np.zeros(0), np.zeros(0), None, None
    if linear:
        times, nominal = series[-1]
        moment_map = np.column_stack([(series[k][1] - nominal) / DIFFERENCE_STEP for k in range(len(PARAMETERS))])
        lin = linear_peaks(nominal, moment_map, errors)
    return RobustnessResult(n, seed, tolerances, budget, motion, arm.name, arm.gravity, errors, peaks, times, nominal,
                            moment_map, lin, dict(job.hardware))
