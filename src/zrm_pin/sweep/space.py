"""The design space of a sweep: its TOML file, the designs it draws and how a draw becomes a parameter set.

A space file names the design variables and their ranges; everything else comes from a base design (the
README's section on the space file tabulates every key with its unit, default and bounds, and
``examples/space.toml`` is a file to start from)::

    base = "my_arm.toml"        # optional: a parameter file, relative to this file's folder (default Table I);
                                # its [payload] and [motors] are kept, a [base] table is not (the designs are
                                # measured on a fixed base: the reaction is what it feels)

    [vary]                      # name = [low, high]; names as in a parameter file
    l1 = [0.40, 0.60]           # lengths tied to l1 by a parallelogram (l4, l6) follow it
    l5 = [0.36, 0.56]           # (l8 follows l5, l7 follows l3)
    l9 = [0.25, 0.40]
    m9 = [0.15, 0.40]           # m1..m9 [kg], I1..I9 [kg m^2], l1 l2 l3 l5 l9 [m], payload [kg]

    [motion]                    # the reference motion (every key optional; defaults in brackets)
    start = [0.50, 0.50]        # [m] (the paper's A)
    goal = [0.55, 0.90]         # [m] (the paper's B)
    b = 2.4                     # its plane [rad] (chosen per design, as `zrm plan` chooses it)
    duration = 1.5              # the quintic that sizes the motors [s] (1.5, the paper's)
    tau_max = [0.6, 0.2, 0.4]   # the motors' torque limits [N m] (the base design's quintic peaks)
    vel_max = [5.0, 5.0, 5.0]   # joint rate limits [rad/s] (none)

    [limits]                    # the joint limits (the defaults of every command)
    alpha1 = [0.2, 2.9]         # [rad] ([0.2, pi - 0.2])
    alpha2 = [0.2, 2.9]         # [rad] ([0.2, pi - 0.2])
    margin = 0.1                # [rad] (0.1)

    [balance]
    objective = "nearest"       # "nearest" (the CMs nearest the base design's that solve Eq. (10), the way
                                # `zrm design` makes Table I exact; the default) or an objective of
                                # zrm_pin.model.design.OBJECTIVES
    counter_mass_links = []     # the links that may carry counter-masses (with an objective)

    [workspace]
    mesh = 0.04                 # the converged area's mesh step [rad] (zrm workspace's)

    [robustness]                # optional: the p95 of the peak base moment over perturbed arms
    n = 20                      # perturbed arms per design
    sigma_lc = 1e-3             # and sigma_m, sigma_I, sigma_l, seed, budget as zrm robustness takes them
                                # (each sigma defaults to zrm robustness's usual tolerance)

The variables (a length tied to another by a parallelogram is not one: vary its lead), the base design and
the seeded draws are :mod:`zrm_pin.sweep.design_space`'s; its names are importable from here too.

The file is untrusted: at most :data:`MAX_SPACE_BYTES`, read by :mod:`tomllib`, unknown keys refused, and the
only other file read is ``base``, which must lie in the space file's folder (no absolute path, no way out by
``..`` or a link). Every refusal is one line naming the file, the key and the fix.
"""

from __future__ import annotations

import math
import numbers
import os
import sys
from collections.abc import Mapping
from typing import Any

from .._checks import shown
from ..errors import InputFileError, ZrmError
from ..files import read_bounded
from ..limits import DEFAULT_LIMITS, Limits
from ..model.parameter_file import load_design
from ..model.parameters import SHARED_LENGTHS, TABLE_I, bound_problem
from ..robustness import MAX_RUNS, Tolerances
from .design_space import (
    BALANCE_NEAREST,
    FOLLOWS,
    MAX_DESIGNS,
    MAX_SEED,
    VARIABLES,
    ReferenceMotion,
    Robustness,
    Space,
    SweepError,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["BALANCE_NEAREST", "MAX_DESIGNS", "MAX_PAYLOAD", "MAX_SEED", "MAX_SPACE_BYTES", "TABLES", "VARIABLES",
           "ReferenceMotion", "Robustness", "Space", "SweepError", "load_space", "parse_space"]

#: Largest space file read [bytes].
MAX_SPACE_BYTES = 64 * 1024

#: Units of the kinds.
_UNITS = {"length": "m", "mass": "kg", "inertia": "kg m^2", "payload": "kg"}

#: Largest payload mass [kg].
MAX_PAYLOAD = 1e6

_TOP_KEYS = ("base", "vary", "motion", "limits", "balance", "workspace", "robustness")
_MOTION_KEYS = ("start", "goal", "b", "duration", "tau_max", "vel_max")
_LIMIT_KEYS = ("alpha1", "alpha2", "margin")
_BALANCE_KEYS = ("objective", "counter_mass_links")
_WORKSPACE_KEYS = ("mesh",)
_ROBUSTNESS_KEYS = ("n", "seed", "sigma_lc", "sigma_m", "sigma_I", "sigma_l", "budget")

#: The tables of a space file and the keys each takes (``[vary]`` takes the names of :data:`VARIABLES`;
#: ``base`` is a key of the file itself, not of a table).
TABLES: dict[str, tuple[str, ...]] = {"vary": tuple(VARIABLES), "motion": _MOTION_KEYS, "limits": _LIMIT_KEYS,
                                      "balance": _BALANCE_KEYS, "workspace": _WORKSPACE_KEYS,
                                      "robustness": _ROBUSTNESS_KEYS}


# -- reading ---------------------------------------------------------------------------------------------------
def load_space(path: str | os.PathLike[str]) -> Space:
    """Read a space file (see the module docstring).

    Raises:
        InputFileError: The file (or its base file) cannot be read, is not TOML, is too large, or names a base
            outside its folder.
        SweepError: An unknown key or variable, a range that is empty, inverted or outside the physical bounds,
            a bad table value.
        ParamsError: The base file's values are invalid.
    """
    text = os.fspath(path)
    data = read_bounded(text, MAX_SPACE_BYTES)
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        reason = " ".join(str(exc).split())
        raise InputFileError(text, f"{text} is not valid TOML ({reason}); write [vary] name = [low, high] "
                             "lines") from None
    except (RecursionError, ValueError):
        raise InputFileError(text, f"{text} nests too deeply or holds a huge integer; write [vary] name = [low, "
                             "high] lines with plain numbers") from None
    return parse_space(doc, name=text, folder=os.path.dirname(os.path.abspath(text)))


def parse_space(doc: Mapping[str, Any], name: str = "space", folder: str | None = None) -> Space:
    """Return the :class:`Space` of a space file's parsed TOML (a mapping); ``folder``: where ``base`` is read.

    Raises:
        SweepError, InputFileError, ParamsError: As :func:`load_space`.
    """
    if not isinstance(doc, Mapping):
        raise SweepError(f"{name}: the space is a {type(doc).__name__}, not a table; write [vary] name = [low, "
                         "high] lines")
    _keys(name, "the space file", doc, _TOP_KEYS)
    base, payload, motors, friction = TABLE_I, None, None, None
    if "base" in doc:
        design = load_design(_base_path(name, doc["base"], folder))
        base, payload, motors, friction = design.params, design.payload, design.motors, design.friction
    vary = _table(name, "vary", doc.get("vary", {}))
    if not vary:
        raise SweepError(f"{name}: [vary] names no variable; give at least one, e.g. l1 = [0.40, 0.60] (names: "
                         f"{', '.join(VARIABLES)})")
    ranges: dict[str, tuple[float, float]] = {}
    for var, value in vary.items():
        ranges[var] = _range(name, var, value)
    ranges = {v: ranges[v] for v in VARIABLES if v in ranges}
    motion = _motion(name, _table(name, "motion", doc.get("motion", {})))
    limits = _limits(name, _table(name, "limits", doc.get("limits", {})))
    objective, links = _balance(name, _table(name, "balance", doc.get("balance", {})))
    ws = _table(name, "workspace", doc.get("workspace", {}))
    _keys(name, "[workspace]", ws, _WORKSPACE_KEYS)
    mesh = _real(name, "workspace.mesh", ws.get("mesh", 0.04))
    from ..planning.workspace import MAX_MESH, MIN_MESH

    if not MIN_MESH <= mesh <= MAX_MESH:
        raise SweepError(f"{name}: workspace.mesh = {shown(mesh)} rad is outside [{MIN_MESH:g}, {MAX_MESH:g}] rad; "
                         "give e.g. 0.04 rad")
    rob = None
    if "robustness" in doc:
        rob = _robustness(name, _table(name, "robustness", doc["robustness"]))
    return Space(base, ranges, motion, limits, objective, links, mesh, rob, payload, motors, friction, name)


def _base_path(name: str, value: object, folder: str | None) -> str:
    """Return the base file's path: a relative path inside the space file's folder, or refuse it."""
    fix = "give a parameter file's name relative to the space file's folder (e.g. base = \"arm.toml\")"
    if not isinstance(value, str) or not value.strip():
        raise SweepError(f"{name}: base = {shown(value)} is not a file name; {fix}")
    if folder is None:
        raise SweepError(f"{name}: base = {shown(value)} needs the space file's folder; read the space with "
                         "load_space(path)")
    if os.path.isabs(value) or "\0" in value:
        raise InputFileError(value, f"{name}: base = {shown(value)} is an absolute path; {fix}")
    root = os.path.realpath(folder)
    target = os.path.realpath(os.path.join(root, value))
    if os.path.commonpath([root, target]) != root:
        raise InputFileError(value, f"{name}: base = {shown(value)} lies outside the space file's folder; {fix}")
    return target


def _keys(name: str, where: str, table: Mapping[str, Any], valid: tuple[str, ...]) -> None:
    unknown = sorted(set(table) - set(valid), key=str)
    if unknown:
        raise SweepError(f"{name}: unknown key {shown(unknown[0])} in {where}; valid keys: {', '.join(valid)}")


def _table(name: str, key: str, value: object) -> dict[str, Any]:
    if not isinstance(value, Mapping):
        raise SweepError(f"{name}: {key} = {shown(value)} is not a table; write it as [{key}] with its keys")
    return dict(value)


def _real(name: str, label: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise SweepError(f"{name}: {label} = {shown(value)} is not a finite number; give one (SI units)")
    return float(value)


def _reals(name: str, label: str, value: object, size: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != size:
        raise SweepError(f"{name}: {label} = {shown(value)} is not a list of {size} numbers; give "
                         f"[{', '.join(['x'] * size)}]")
    return tuple(_real(name, f"{label}[{i}]", v) for i, v in enumerate(value))


def _range(name: str, var: str, value: object) -> tuple[float, float]:
    """Return one variable's ``(low, high)``, or refuse it: unknown, tied, not two numbers, empty, inverted,
    out of bounds."""
    if var not in VARIABLES:
        if isinstance(var, str) and var[:1] == "l" and var[1:].isdigit() and int(var[1:]) in FOLLOWS:
            lead = FOLLOWS[int(var[1:])]
            group = next(g for g in SHARED_LENGTHS if g[0] == lead)
            raise SweepError(f"{name}: {var} follows l{lead} (a parallelogram: {' = '.join(f'l{k}' for k in group)}); "
                             f"vary l{lead}")
        hint = " (the CMs are solved by the balance, not varied)" if str(var).startswith("lc") else ""
        raise SweepError(f"{name}: [vary] names {shown(var)}, which is not a design variable{hint}; give names of "
                         f"{', '.join(VARIABLES)}")
    kind = VARIABLES[var]
    unit = _UNITS[kind]
    if not isinstance(value, list) or len(value) != 2:
        raise SweepError(f"{name}: {var} = {shown(value)} is not a range; give {var} = [low, high] [{unit}]")
    low, high = (_real(name, f"{var}[{i}]", v) for i, v in enumerate(value))
    if low == high:
        raise SweepError(f"{name}: {var} = [{shown(low)}, {shown(high)}] is an empty range; give low < high "
                         f"[{unit}], or leave {var} out of [vary] to keep the base design's value")
    if low > high:
        raise SweepError(f"{name}: {var} = [{shown(low)}, {shown(high)}] is inverted (low > high); give "
                         f"[{shown(high)}, {shown(low)}] [{unit}]")
    for end, v in (("low", low), ("high", high)):
        if kind == "payload":
            problem = ("is negative; give a mass >= 0 [kg]" if v < 0 else
                       f"is beyond {MAX_PAYLOAD:g} kg; give a real payload" if v > MAX_PAYLOAD else None)
        else:
            problem = bound_problem(kind, v)
        if problem is not None:
            raise SweepError(f"{name}: {var}'s {end} end {shown(v)} {problem}")
    return low, high


def _motion(name: str, t: dict[str, Any]) -> ReferenceMotion:
    _keys(name, "[motion]", t, _MOTION_KEYS)
    d = ReferenceMotion()
    start = _reals(name, "motion.start", t["start"], 2) if "start" in t else d.start
    goal = _reals(name, "motion.goal", t["goal"], 2) if "goal" in t else d.goal
    b = _real(name, "motion.b", t["b"]) if "b" in t else None
    duration = _real(name, "motion.duration", t.get("duration", d.duration))
    if not 0 < duration <= 3600:
        raise SweepError(f"{name}: motion.duration = {shown(duration)} s must be > 0 and at most 3600 s")
    limits: list[tuple[float, float, float] | None] = []
    for key, unit in (("tau_max", "N m"), ("vel_max", "rad/s")):
        if key not in t:
            limits.append(None)
            continue
        v = _reals(name, f"motion.{key}", t[key], 3)
        if min(v) <= 0:
            raise SweepError(f"{name}: motion.{key} = {shown(list(v))} must be three values > 0 [{unit}]")
        limits.append((v[0], v[1], v[2]))
    return ReferenceMotion((start[0], start[1]), (goal[0], goal[1]), b, duration, limits[0], limits[1])


def _limits(name: str, t: dict[str, Any]) -> Limits:
    _keys(name, "[limits]", t, _LIMIT_KEYS)
    d = DEFAULT_LIMITS
    try:
        a1 = _reals(name, "limits.alpha1", t["alpha1"], 2) if "alpha1" in t else d.alpha1
        a2 = _reals(name, "limits.alpha2", t["alpha2"], 2) if "alpha2" in t else d.alpha2
        margin = _real(name, "limits.margin", t["margin"]) if "margin" in t else d.margin
        return Limits((a1[0], a1[1]), (a2[0], a2[1]), margin)
    except SweepError:
        raise
    except ZrmError as exc:
        raise SweepError(f"{name}: [limits]: {exc}") from None


def _balance(name: str, t: dict[str, Any]) -> tuple[str, tuple[int, ...]]:
    _keys(name, "[balance]", t, _BALANCE_KEYS)
    objective = t.get("objective", BALANCE_NEAREST)
    valid = (BALANCE_NEAREST, *_objectives())
    if objective not in valid:
        raise SweepError(f"{name}: balance.objective = {shown(objective)} is not one of {', '.join(valid)}")
    links = t.get("counter_mass_links", [])
    if not isinstance(links, list) or any(isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 9
                                          for k in links) or len(set(links)) != len(links):
        raise SweepError(f"{name}: balance.counter_mass_links = {shown(links)} is not a list of distinct links "
                         "1..9; give e.g. [1, 5, 9]")
    if links and objective == BALANCE_NEAREST:
        raise SweepError(f"{name}: balance.counter_mass_links needs an objective ({', '.join(_objectives())}); "
                         f"\"{BALANCE_NEAREST}\" moves the CMs")
    return objective, tuple(int(k) for k in links)


def _objectives() -> tuple[str, ...]:
    """Return the design module's balancing objectives (none when it has no :func:`balance`)."""
    from ..model import design

    return tuple(getattr(design, "OBJECTIVES", ()))


def _robustness(name: str, t: dict[str, Any]) -> Robustness:
    _keys(name, "[robustness]", t, _ROBUSTNESS_KEYS)


    kw: dict[str, Any] = {}
    for key in ("n", "seed"):
        if key in t:
            v = t[key]
            if isinstance(v, bool) or not isinstance(v, int):
                raise SweepError(f"{name}: robustness.{key} = {shown(v)} is not a whole number")
            kw[key] = v
    if not 1 <= kw.get("n", 20) <= MAX_RUNS:
        raise SweepError(f"{name}: robustness.n = {shown(kw['n'])} must be from 1 to {MAX_RUNS}")
    if not 0 <= kw.get("seed", 0) <= MAX_SEED:
        raise SweepError(f"{name}: robustness.seed = {shown(kw['seed'])} must be from 0 to {MAX_SEED}")
    for key in ("sigma_lc", "sigma_m", "sigma_I", "sigma_l", "budget"):
        if key in t:
            kw[key] = _real(name, f"robustness.{key}", t[key])
            if kw[key] < 0:
                raise SweepError(f"{name}: robustness.{key} = {shown(kw[key])} must be >= 0")
    rob = Robustness(**kw)
    try:
        tolerances = Tolerances(lc=rob.sigma_lc, m=rob.sigma_m, I=rob.sigma_I, l=rob.sigma_l)
    except ZrmError as exc:
        raise SweepError(f"{name}: [robustness]: {exc}") from None
    if not tolerances.any():
        raise SweepError(f"{name}: [robustness]: every standard deviation is 0, so each perturbed arm would be the "
                         "nominal one; give at least one of sigma_lc, sigma_m, sigma_I, sigma_l above 0, or leave "
                         "them out for the usual tolerances")
    return rob
