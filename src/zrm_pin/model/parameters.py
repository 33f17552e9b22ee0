"""The physical parameters of the 9-link manipulator and their files.

A :class:`Params` holds, for links 1..9 (index ``i - 1`` for link ``i``):
lengths ``l`` [m], masses ``m`` [kg], moments of inertia about each link's own
centre of mass ``I`` [kg m^2] and the signed CM distances ``lc`` [m] measured
as in ``shared/notes/mechanism.md``; plus the gravity magnitude ``g`` [m/s^2]
(0 for space). :data:`TABLE_I` is the paper's Table I.

Parameter files are TOML (``l``, ``m``, ``I`` and ``lc`` required; ``g`` 9.81 m/s^2 when left out)::

    g = 9.81
    l  = [0.50, 0.18, ...]   # nine values [m]
    m  = [7.00, 1.45, ...]   # [kg]
    I  = [0.2501, ...]       # [kg m^2]
    lc = [-0.2214, ...]      # [m]

and may carry what a real arm adds (:mod:`zrm_pin.model.hardware`), each table optional (a file without
them is the paper's ideal arm) and each key of a table optional (its default in brackets)::

    [payload]
    mass = 0.5               # [kg] (0)
    inertia = 0.001          # about its CM, about z [kg m^2] (0)
    offset = [0.0, 0.0]      # its CM from the end effector, in link 9's frame [m] ((0, 0))

    [motors]
    rotor_inertia = 1e-4     # per motor q1, q2, q3, or one for all [kg m^2] (0)
    gear_ratio = [50, 50, 50]  # rotor turns per joint turn, or one for all [-] (1)

    [friction]
    coulomb = 0.0            # per joint j1..j9, or one for all [N m] (0)
    viscous = 0.0            # [N m s/rad] (0)

    [base]                   # a free-floating base (the arm on a satellite; needs g = 0)
    mass = 100.0             # [kg] (required)
    inertia = 10.0           # about the motor axis, about z [kg m^2] (required)
    cm = [0.0, 0.0]          # its CM from the motor axis, in the base frame [m] ((0, 0))

:func:`load_design` reads all of it, :func:`load_params` the parameter set alone; :func:`save_params` writes
both, and what it writes reads back exactly.
"""

from __future__ import annotations

import itertools
import math
import os
import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, fields, replace
from typing import Any, NamedTuple

from .._checks import params_error, real_number, shown
from ..errors import InputFileError, ParamsError
from ..files import read_bounded, write_atomic
from .hardware import FloatingBase, Friction, Motors, Payload

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Largest parameter file read [bytes]; a real one is under 1 kB.
MAX_PARAMS_FILE_BYTES = 64 * 1024

#: Relative tolerance of the shared lengths l1 = l4 = l6, l5 = l8, l3 = l7.
SHARED_LENGTH_RTOL = 1e-9

#: Groups of links that must share one length (1-based link numbers).
SHARED_LENGTHS = ((1, 4, 6), (5, 8), (3, 7))

_VECTOR_FIELDS = ("l", "m", "I", "lc")

#: Largest magnitude of any parameter (m, kg, kg m^2, m/s^2): beyond it the design's products overflow.
MAX_MAGNITUDE = 1e6

#: Smallest length [m] and mass [kg]: below them Eq. (10)'s system underflows to singular.
MIN_LENGTH_MASS = 1e-6

#: The range of every physical value, shared by :class:`Params` and the URDF reader, so that the URDF writer
#: never writes what the reader refuses: kind -> (lowest, highest, unit), both ends allowed.
BOUNDS: dict[str, tuple[float, float, str]] = {
    "length": (MIN_LENGTH_MASS, MAX_MAGNITUDE, "m"),
    "mass": (MIN_LENGTH_MASS, MAX_MAGNITUDE, "kg"),
    "inertia": (math.ulp(0.0), MAX_MAGNITUDE, "kg m^2"),  # any positive value
    "inertia product": (-MAX_MAGNITUDE, MAX_MAGNITUDE, "kg m^2"),
    "offset": (-MAX_MAGNITUDE, MAX_MAGNITUDE, "m"),
    "angle": (-MAX_MAGNITUDE, MAX_MAGNITUDE, "rad"),
    "gravity": (0.0, MAX_MAGNITUDE, "m/s^2"),
}

#: The kind of each field of :class:`Params` in :data:`BOUNDS`.
FIELD_KINDS = {"l": "length", "m": "mass", "I": "inertia", "lc": "offset", "g": "gravity"}


def bound_problem(kind: str, value: float) -> str | None:
    """Return what is wrong with a finite ``value`` of a kind of :data:`BOUNDS` and the fix, or None if it is in range.

    The text follows the value in a message: ``"l2 = 0"`` + ``" must be positive; give a value > 0 [m]"``.
    """
    low, high, unit = BOUNDS[kind]
    fix = "give a real gravity" if kind == "gravity" else "give a real link (SI units: m, kg, kg m^2)"
    if value < low:
        if low > 0.0 and value <= 0.0:
            return f"must be positive; give a value > 0 [{unit}]"
        if low > 0.0:
            return f"is below {low:g} {unit}; {fix}"
        if low == 0.0:
            return f"is negative; give a magnitude >= 0 [{unit}]"
        return f"is beyond {high:g} {unit} in magnitude; {fix}"
    if value > high:
        return f"is beyond {high:g} {unit}; {fix}"
    return None


def shown_exactly(value: float) -> str:
    """Return a float for a message with the digits that tell it from a bound (``1000001`` not ``1e+06``)."""
    text = shown(value)
    return text if float(text) == value else f"{value:.17g}"


@dataclass(frozen=True)
class Params:
    """Physical parameters of the manipulator, in SI units.

    Attributes:
        l: Link lengths l1..l9 [m].
        m: Link masses m1..m9 [kg].
        I: Link moments of inertia about their own CMs, I1..I9 [kg m^2].
        lc: Signed CM distances lc1..lc9 [m] (see the mechanism notes).
        g: Gravity magnitude [m/s^2], acting along -y; 0 for space.
    """

    l: tuple[float, ...]
    m: tuple[float, ...]
    I: tuple[float, ...]  # noqa: E741 - the paper's name
    lc: tuple[float, ...]
    g: float = 9.81

    def __post_init__(self) -> None:
        for name in _VECTOR_FIELDS:
            object.__setattr__(self, name, _nine(name, getattr(self, name)))
        object.__setattr__(self, "g", checked_value("g", self.g, FIELD_KINDS["g"]))
        for group in SHARED_LENGTHS:
            ref = self.l[group[0] - 1]
            for k in group[1:]:
                v = self.l[k - 1]
                if abs(v - ref) > SHARED_LENGTH_RTOL * abs(ref):
                    names = " = ".join(f"l{j}" for j in group)
                    raise ParamsError(
                        "l", v,
                        f"l{k} = {shown(v)} but l{group[0]} = {shown(ref)}: the mechanism needs {names}; "
                        "make them equal",
                    )

    def as_dict(self) -> dict[str, object]:
        """Return the parameters as plain lists and floats (for JSON/TOML)."""
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v)
                for f in fields(self)}


def a_params(value: object, name: str = "p") -> Params:
    """Return ``value`` if it is a :class:`~zrm_pin.model.parameters.Params`, else raise a ParamsError naming it."""
    if not isinstance(value, Params):
        raise ParamsError(name, value, f"{name} = {shown(value)} is not a Params; give zrm_pin.TABLE_I, "
                          "Arm.exact().params, load_params(path) or Params(l, m, I, lc)")
    return value


def _nine(name: str, values: object) -> tuple[float, ...]:
    """Return nine parameters as floats; at most ten items of an iterable are ever read."""
    if isinstance(values, (str, bytes, dict)) or not isinstance(values, Iterable):
        raise ParamsError(name, values, f"{name} must be a list of nine numbers, got {shown(values)}")
    try:
        seq = list(itertools.islice(values, 10))
    except TypeError:  # a zero-dimensional array
        raise ParamsError(name, values, f"{name} must be a list of nine numbers, got {shown(values)}") from None
    if len(seq) != 9:
        count = "more than nine" if len(seq) == 10 else str(len(seq))
        raise ParamsError(name, values, f"{name} has {count} values; give nine (links 1..9)")
    return tuple(checked_value(name, v, FIELD_KINDS[name], i) for i, v in enumerate(seq))


def checked_value(name: str, value: object, kind: str, index: int | None = None) -> float:
    """Return a parameter as a float within :data:`BOUNDS` for its kind.

    Args:
        name: The field (``"m"``) or argument (``"gravity"``) named in the message.
        value: What was given: a real number (a Python or numpy integer or float).
        kind: Its kind in :data:`BOUNDS` (``"mass"``).
        index: Its index in a list of nine, if it is in one (the message says ``m3``).

    Raises:
        ParamsError: Not a real number, not finite, or out of its bounds.
    """
    label = name if index is None else f"{name}{index + 1}"
    v = real_number(value, label, params_error(name, value), "give a real number",
                    f"is beyond {MAX_MAGNITUDE:g} in magnitude; give a real link (SI units: m, kg, kg m^2, m/s^2)",
                    "give a finite number")
    problem = bound_problem(kind, v)
    if problem is not None:
        raise ParamsError(name, v, f"{label} = {shown_exactly(v)} {problem}")
    return v


#: The paper's Table I (lengths [m], masses [kg], inertias [kg m^2], CM distances [m]).
TABLE_I = Params(
    l=(0.50, 0.18, 0.20, 0.50, 0.46, 0.50, 0.20, 0.46, 0.30),
    m=(7.00, 1.45, 2.00, 1.50, 0.70, 1.50, 1.15, 0.50, 0.25),
    I=(0.2501, 0.0025, 0.0180, 0.0199, 0.0215, 0.0419, 0.0143, 0.0162, 0.0058),
    lc=(-0.2214, -0.1111, -0.1605, 0.2016, -0.0110, -0.0349, -0.0682, 0.0032, 0.0027),
    g=9.81,
)


class Design(NamedTuple):
    """What a parameter file describes: the links and what a real arm adds (None where the file has no table).

    Attributes:
        params: The parameter set.
        payload: The ``[payload]`` table, or None.
        motors: The ``[motors]`` table, or None.
        friction: The ``[friction]`` table, or None.
        base: The ``[base]`` table (a free-floating base), or None (fixed).
    """

    params: Params
    payload: Payload | None = None
    motors: Motors | None = None
    friction: Friction | None = None
    base: FloatingBase | None = None


#: The tables of a parameter file: name -> (the class it makes, its keys).
TABLES: dict[str, tuple[Callable[..., Any], tuple[str, ...]]] = {
    "payload": (Payload, tuple(f.name for f in fields(Payload))),
    "motors": (Motors, tuple(f.name for f in fields(Motors))),
    "friction": (Friction, tuple(f.name for f in fields(Friction))),
    "base": (FloatingBase, tuple(f.name for f in fields(FloatingBase))),
}


def load_design(path: str | os.PathLike[str], design_lc: bool = False) -> Design:
    """Read a TOML parameter file with its ``[payload]``, ``[motors]``, ``[friction]`` and ``[base]`` tables.

    ``l``, ``m``, ``I`` and ``lc`` are required (nine values each); ``g`` may be left out (9.81 m/s^2). With
    ``design_lc`` a file without ``lc`` is taken too: its ``lc`` is designed from its ``m`` and ``l`` by Eq. (10)
    (:func:`~zrm_pin.model.design.solve_balance`, the weighted minimum norm, weights ``m_i``), as
    ``zrm design`` does. A missing table is None (the paper's ideal arm); unknown keys are an error. Values are
    numbers (``g``) or flat lists of nine numbers, each within :data:`BOUNDS`; the tables' values as
    :mod:`zrm_pin.model.hardware` checks them. Every value given is checked before a missing key is reported.

    Raises:
        InputFileError: The file cannot be read, is not TOML, or nests values too deeply to read.
        ParamsError: A value is invalid, a table is not a table or has an unknown key, or ``l``, ``m``, ``I``
            or ``lc`` is missing (the message names them, and for ``lc`` how to design it).
    """
    data = read_bounded(path, MAX_PARAMS_FILE_BYTES)
    hint = "give keys g, l, m, I, lc (nine values each, SI)"
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        reason = " ".join(str(exc).split())
        raise InputFileError(str(path), f"{path} is not valid TOML ({reason}); {hint}") from None
    except RecursionError:
        raise InputFileError(str(path), f"{path} nests arrays or tables too deeply to read; {hint}: a number "
                             "or a flat list of numbers") from None
    except ValueError:  # Python's limit on the digits of an integer
        raise InputFileError(str(path), f"{path} holds an integer of more than {_max_int_digits()} digits; every "
                             f"parameter is at most {MAX_MAGNITUDE:g} in magnitude: {hint}") from None
    valid = [f.name for f in fields(Params)]
    unknown = sorted(set(doc) - set(valid) - set(TABLES))
    if unknown:
        raise ParamsError(unknown[0], doc[unknown[0]], f"{path}: unknown key {shown(unknown[0])}; valid keys: "
                          f"{', '.join(valid)} and the tables [{'], ['.join(TABLES)}]")
    given: dict[str, Any] = {k: v for k, v in doc.items() if k not in TABLES}
    checked: dict[str, Any] = TABLE_I.as_dict() | given
    Params(**checked)  # each value given checked (with Table I's in the others' places)
    tables = {name: _table(path, name, doc[name]) for name in TABLES if name in doc}
    missing = [key for key in _VECTOR_FIELDS if key not in given]
    if missing == ["lc"] and design_lc:
        from .design import solve_balance

        unbalanced: dict[str, Any] = given | {"lc": (0.0,) * 9}
        return Design(solve_balance(Params(**unbalanced)), **tables)
    if missing:
        raise ParamsError(missing[0], None, _missing_text(path, missing))
    return Design(Params(**given), **tables)


#: What each required key of a parameter file holds, for the message that names a missing one.
_KEY_TEXT = {"l": "the link lengths [m]", "m": "the link masses [kg]", "I": "the inertias about the CMs [kg m^2]",
             "lc": "the CM distances [m]"}


def _missing_text(path: str | os.PathLike[str], missing: list[str]) -> str:
    """Return the one line that names the missing required keys of a parameter file and the fix."""
    keys = ", ".join(f"{key} ({_KEY_TEXT[key]})" for key in missing)
    what = (f"{missing[0]} = [{missing[0]}1, ..., {missing[0]}9]" if len(missing) == 1 else
            f"{', '.join(missing[:-1])} and {missing[-1]}, nine values each (links 1..9)")
    text = f"{path} has no {keys}; give {what}"
    if "lc" in missing:
        text += (f"; to design lc from m and l by Eq. (10), {'give l, m and I, then ' if len(missing) > 1 else ''}"
                 f"run zrm design --params {path} --write-params OUT")
    return text


def _table(path: str | os.PathLike[str], name: str, value: object) -> Any:
    """Return the object of one table of a parameter file (a Payload, Motors or Friction)."""
    make, keys = TABLES[name]
    if not isinstance(value, Mapping):
        raise ParamsError(name, value, f"{path}: {name} = {shown(value)} is not a table; write it as [{name}] "
                          f"with keys {', '.join(keys)}")
    unknown = sorted(set(value) - set(keys))
    if unknown:
        raise ParamsError(f"{name}.{unknown[0]}", value[unknown[0]], f"{path}: unknown key "
                          f"{shown(unknown[0])} in [{name}]; valid keys: {', '.join(keys)}")
    if name == "payload" and "mass" not in value:
        raise ParamsError("payload.mass", None, f"{path}: [payload] has no mass; give mass = ... [kg] (0 for none)")
    for key, unit in (("mass", "kg"), ("inertia", "kg m^2 about the motor axis")):
        if name == "base" and key not in value:
            raise ParamsError(f"base.{key}", None, f"{path}: [base] has no {key}; give {key} = ... [{unit}]")
    try:
        return make(**value)
    except ParamsError as exc:
        raise ParamsError(exc.field, exc.value, f"{path}: {exc}") from None


def load_params(path: str | os.PathLike[str]) -> Params:
    """Read the parameter set of a TOML parameter file (its tables are read and checked, then left out).

    See :func:`load_design`, which returns the tables too.

    Raises:
        InputFileError: The file cannot be read, is not TOML, or nests values too deeply to read.
        ParamsError: A value is invalid.
    """
    return load_design(path).params


def _max_int_digits() -> int:
    """Return Python's limit on the digits of an integer read from text (4300 unless changed)."""
    return sys.get_int_max_str_digits() if hasattr(sys, "get_int_max_str_digits") else 4300


def params_to_toml(params: Params, payload: Payload | None = None, motors: Motors | None = None,
                   friction: Friction | None = None, base: FloatingBase | None = None) -> str:
    """Return the TOML text of a parameter set and its tables, for those given (round-trips exactly)."""
    lines = ["# zrm_pin parameter set (SI units); index i-1 is link i", f"g = {params.g!r}  # [m/s^2]"]
    units = {"l": "m", "m": "kg", "I": "kg m^2", "lc": "m"}
    for name in _VECTOR_FIELDS:
        vals = ", ".join(repr(v) for v in getattr(params, name))
        lines.append(f"{name} = [{vals}]  # [{units[name]}]")
    tables = {"payload": (payload, Payload, "a payload at the end effector: offset in link 9's frame [kg, kg m^2, m]"),
              "motors": (motors, Motors, "rotor inertia [kg m^2] and gear ratio [-] per motor q1, q2, q3"),
              "friction": (friction, Friction, "Coulomb [N m] and viscous [N m s/rad] friction per joint j1..j9"),
              "base": (base, FloatingBase, "a free-floating base: mass [kg], inertia about the motor axis [kg m^2], "
                       "CM from the axis [m]")}
    for name, (table, kind, about) in tables.items():
        if table is None:
            continue
        if not isinstance(table, kind):
            raise ParamsError(name, table, f"{name} = {shown(table)} is not a {kind.__name__}; give "
                              f"{kind.__name__}(...) or None")
        lines += ["", f"[{name}]  # {about}"]
        for key, value in table.as_dict().items():
            text = f"[{', '.join(repr(v) for v in value)}]" if isinstance(value, list) else repr(value)
            lines.append(f"{key} = {text}")
    return "\n".join(lines) + "\n"


def save_params(params: Params, path: str | os.PathLike[str], payload: Payload | None = None,
                motors: Motors | None = None, friction: Friction | None = None,
                base: FloatingBase | None = None) -> None:
    """Write a parameter set and the tables given as TOML, atomically (:func:`load_design` reads it back exactly).

    Raises:
        ParamsError: A table is not of its class (a :class:`~zrm_pin.model.hardware.Payload`, ...).
    """
    write_atomic(path, params_to_toml(params, payload, motors, friction, base))


def lump(params: Params, bodies: Iterable[tuple[int, float, float, float]]) -> Params:
    """Return the equivalent link parameters with bodies lumped into their links (parallel axis, exact).

    Args:
        params: The links.
        bodies: ``(link, position, mass, inertia)`` each: link 1..9, position on its line measured like its
            ``lc`` [m], mass [kg] >= 0, inertia about the body's own CM [kg m^2] >= 0.

    Raises:
        ParamsError: A body has a negative or non-finite mass or inertia, or the lumped link leaves the bounds.
    """
    m, lc, inertia = list(params.m), list(params.lc), list(params.I)
    for link, s, mb, ib in bodies:
        if not (math.isfinite(mb) and mb >= 0 and math.isfinite(ib) and ib >= 0):
            raise ParamsError("bodies", (mb, ib), f"a body on link {link} has mass {shown(mb)} kg and inertia "
                              f"{shown(ib)} kg m^2; give finite values >= 0")
        if mb == 0 and ib == 0:
            continue
        i = link - 1
        total = m[i] + mb
        cm = (m[i] * lc[i] + mb * s) / total
        inertia[i] += m[i] * (lc[i] - cm) ** 2 + ib + mb * (s - cm) ** 2
        m[i], lc[i] = total, cm
    return replace(params, m=tuple(m), lc=tuple(lc), I=tuple(inertia))


def _payload_body(params: Params, payload: Payload | None) -> list[tuple[int, float, float, float]]:
    """Return the payload as a body on link 9 (none for no payload); refuse a perpendicular offset."""
    if payload is None or (payload.mass == 0 and payload.inertia == 0):
        return []
    if not isinstance(payload, Payload):
        raise ParamsError("payload", payload, f"payload = {shown(payload)} is not a Payload; give "
                          "zrm_pin.model.hardware.Payload(mass, inertia, offset) or nothing")
    for key, own, unit in (("mass", params.m[8], "kg"), ("inertia", params.I[8], "kg m^2")):
        most = MAX_MAGNITUDE - own
        value = getattr(payload, key)
        if value > most:  # checked here, before link 9 carries it: the lumped link would name m9 or I9 instead
            raise ParamsError(f"payload.{key}", value, f"payload.{key} = {shown_exactly(value)} {unit} is more than "
                              f"link 9 can carry: at most {shown_exactly(most)} {unit} (link 9's own {shown(own)} "
                              f"{unit} and the payload "
                              f"within {MAX_MAGNITUDE:g} {unit}); give a smaller payload {key}")
    dx, dy = payload.offset
    if dy != 0:
        raise ParamsError("payload.offset", payload.offset, f"payload.offset[1] = {shown(dy)} m puts the payload "
                          "off link 9's line, which Eq. (10)'s lc (and a parameter set) cannot hold; give an "
                          "offset along link 9, (x, 0) [m]")
    return [(9, params.l[8] - dx, payload.mass, payload.inertia)]


def loaded_params(params: Params, payload: Payload | None) -> Params:
    """Return the equivalent link parameters of links carrying a payload (lumped into link 9).

    Raises:
        ParamsError: The payload's offset is not along link 9 (see the module docstring).
    """
    return lump(params, _payload_body(params, payload))
