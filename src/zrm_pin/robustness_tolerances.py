"""Tolerances: the manufacturing errors of a built arm, and the perturbed arms they draw.

The errors (:class:`Tolerances`) are normal, independent, with the standard deviations the user gives (at least
one of them above zero: with none, every plant would be the nominal arm, and that is refused;
:data:`DEFAULT_TOLERANCES` are the machining and weighing tolerances ``zrm robustness`` assumes when none is given):

* ``lc``: each CM distance ``lc_i`` [m], ``lc_i + e``;
* ``m``: each mass, as a fraction, ``m_i (1 + e)``;
* ``I``: each moment of inertia about its own CM, as a fraction, ``I_i (1 + e)``;
* ``l``: each length [m]; the lengths the parallelograms tie together (``l1 = l4 = l6``, ``l5 = l8``,
  ``l3 = l7``) move together, one error per group, or the loops would not close.

That makes :data:`PARAMETERS`, 32 errors per arm.

Reproducible: the errors of arm ``i`` come from ``numpy.random.SeedSequence(seed, spawn_key=(i,))`` alone,
so a result depends on the seed and the sample count only, not on the number of worker processes nor on
their order (the first ``k`` arms of a run of ``n`` are those of a run of ``k``), and every parameter gets
its draw whether its sigma is zero or not (a sigma changes only the errors of its own kind).
:func:`fresh_normals` draws a separate stream from the same seed (``spawn_key`` :data:`FRESH_STREAM`, two
words, which no arm's one-word index equals): the errors on which the linear map predicts the Monte Carlo
independently of the Monte Carlo's own arms.

:func:`zrm_pin.robustness.robustness` runs a motion on the arms they give; every name here is importable from
:mod:`zrm_pin.robustness` too. Units: SI (m, kg, kg m^2).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import numpy as np
from numpy.typing import NDArray

from ._checks import count, finite, shown
from .errors import ParamsError, SimulationError
from .model.parameters import SHARED_LENGTHS, Params

__all__ = ["DEFAULT_TOLERANCES", "FRESH_STREAM", "KINDS", "LENGTH_GROUPS", "LINEAR_DRAWS", "MAX_DRAWS", "MAX_RUNS",
           "MAX_SEED", "MAX_SIGMA_FRACTION", "MAX_SIGMA_LENGTH_SHARE", "PARAMETERS", "PARAMETER_KINDS", "Tolerances",
           "fresh_normals", "parameter_errors", "perturbed_params"]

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

#: Largest standard deviation of a mass or an inertia, as a fraction: at 10 % a negative mass is a
#: 10-sigma draw; beyond, the errors are no tolerances and the arm would not be built.
MAX_SIGMA_FRACTION = 0.1

#: Largest standard deviation of a length or a CM distance, as a share of the arm's shortest link.
MAX_SIGMA_LENGTH_SHARE = 0.1

#: Most perturbed arms one analysis takes (about 0.05 s each on one core).
MAX_RUNS = 100_000

#: The fresh draws on which the linear map predicts the Monte Carlo, by default (each about 2 us to evaluate).
LINEAR_DRAWS = 100_000

#: Most fresh draws one analysis takes.
MAX_DRAWS = 1_000_000

#: The ``spawn_key`` of the fresh draws' stream: two words, so no arm's (its one-word index) is the same.
FRESH_STREAM = (0, 1)

#: Largest seed [-] (numpy's SeedSequence takes any integer >= 0; this one is exact in a float).
MAX_SEED = 2**32 - 1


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


def fresh_normals(draws: int, seed: int) -> NDArray[np.float64]:
    """Return ``draws`` rows of 32 standard normal numbers [-] from the seed's fresh stream (``SeedSequence(seed,
    spawn_key=FRESH_STREAM)``), independent of every arm's errors of :func:`parameter_errors`; times
    :meth:`Tolerances.per_parameter` they are errors [m or -].

    Raises:
        SimulationError: ``draws`` is not from 1 to :data:`MAX_DRAWS`, or ``seed`` not from 0 to :data:`MAX_SEED`.
    """
    draws = count(draws, "draws", 1, SimulationError, maximum=MAX_DRAWS, what="fresh draws of the linear map")
    seed = count(seed, "seed", 0, SimulationError, maximum=MAX_SEED)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=FRESH_STREAM))
    return rng.standard_normal((draws, len(PARAMETERS)))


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
