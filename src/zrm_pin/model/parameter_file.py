"""The TOML parameter file: a parameter set and what a real arm adds, read and written.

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

    [[counter_mass]]         # a counter-mass as built, one entry each (any number)
    link = 1                 # the link that carries it, 1..9 (required)
    mass = 2.0               # [kg] > 0 (required)
    position = -0.5          # on the link's line, measured like its lc [m] (required)
    inertia = 0.0            # about its own CM [kg m^2] (0: a point mass)

The ``[[counter_mass]]`` entries stay apart from the links: ``l``, ``m``, ``I`` and ``lc`` are the links' own
values, and loading folds the counter-masses into them (:func:`~zrm_pin.model.parameters.lump`, the parallel
axis theorem): :attr:`Design.params` is the arm's dynamics, :attr:`Design.links` the links as the file gives
them.

:func:`load_design` reads all of it, :func:`load_params` the parameter set alone; :func:`save_params` writes
both, and what it writes reads back exactly.

With ``design_lc`` (``zrm design``) a file without ``lc`` is read too, its ``lc`` designed by Eq. (10)
(:func:`~zrm_pin.model.design.solve_balance`), which is why the file stands apart from the parameter set.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import fields
from typing import Any, NamedTuple

from .._checks import shown
from ..errors import InputFileError, ParamsError
from ..files import read_bounded, write_atomic
from .design import solve_balance
from .hardware import POSITIONS, CounterMassBody, FloatingBase, Friction, Motors, Payload
from .parameters import MAX_MAGNITUDE, TABLE_I, VECTOR_FIELDS, Params, lump

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Largest parameter file read [bytes]; a real one is under 1 kB.
MAX_PARAMS_FILE_BYTES = 64 * 1024


class Design(NamedTuple):
    """What a parameter file describes: the links and what a real arm adds (None where the file has no table).

    Attributes:
        params: The parameter set.
        payload: The ``[payload]`` table, or None.
        motors: The ``[motors]`` table, or None.
        friction: The ``[friction]`` table, or None.
        base: The ``[base]`` table (a free-floating base), or None (fixed).
        counter_masses: The ``[[counter_mass]]`` entries (none: no counter-mass).
        own: The links as the file gives them when it has counter-masses (``params`` then has them folded in),
            else None.
    """

    params: Params
    payload: Payload | None = None
    motors: Motors | None = None
    friction: Friction | None = None
    base: FloatingBase | None = None
    counter_masses: tuple[CounterMassBody, ...] = ()
    own: Params | None = None

    @property
    def links(self) -> Params:
        """The links as the file gives them, before its counter-masses are folded in (``params`` without any)."""
        return self.params if self.own is None else self.own


#: The ``[[counter_mass]]`` entries' keys, and the most entries read.
COUNTER_MASS_KEYS = tuple(f.name for f in fields(CounterMassBody))
MAX_COUNTER_MASS_ENTRIES = 64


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
    numbers (``g``) or flat lists of nine numbers, each within :data:`~zrm_pin.model.parameters.BOUNDS`; the
    tables' values as :mod:`zrm_pin.model.hardware` checks them. Every value given is checked before a missing
    key is reported.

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
    unknown = sorted(set(doc) - set(valid) - set(TABLES) - {"counter_mass"})
    if unknown:
        raise ParamsError(unknown[0], doc[unknown[0]], f"{path}: unknown key {shown(unknown[0])}; valid keys: "
                          f"{', '.join(valid)}, the tables [{'], ['.join(TABLES)}] and [[counter_mass]] entries")
    given: dict[str, Any] = {k: v for k, v in doc.items() if k not in TABLES and k != "counter_mass"}
    checked: dict[str, Any] = TABLE_I.as_dict() | given
    Params(**checked)  # each value given checked (with Table I's in the others' places)
    tables = {name: _table(path, name, doc[name]) for name in TABLES if name in doc}
    extra = _counter_mass_entries(path, doc["counter_mass"]) if "counter_mass" in doc else ()
    missing = [key for key in VECTOR_FIELDS if key not in given]
    if extra and "lc" in missing:
        raise ParamsError("lc", None, f"{path} has [[counter_mass]] entries but no lc: counter-masses are added to "
                          "links as built; give lc = [lc1, ..., lc9] [m], or leave the entries out to design lc")
    if extra and not missing:
        own = Params(**given)
        return Design(lump(own, [c.body() for c in extra]), **tables, counter_masses=extra, own=own)
    if missing == ["lc"] and design_lc:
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


def _counter_mass_entries(path: str | os.PathLike[str], value: object) -> tuple[CounterMassBody, ...]:
    """Return the ``[[counter_mass]]`` entries of a parameter file, each checked."""
    how = "write each as [[counter_mass]] with link, mass [kg], position [m] (and inertia [kg m^2])"
    if isinstance(value, Mapping) or not isinstance(value, list):
        raise ParamsError("counter_mass", value, f"{path}: counter_mass = {shown(value)} is not a list of "
                          f"entries; {how}")
    if len(value) > MAX_COUNTER_MASS_ENTRIES:
        raise ParamsError("counter_mass", len(value), f"{path}: more than {MAX_COUNTER_MASS_ENTRIES} "
                          "[[counter_mass]] entries; give fewer (one per place)")
    out = []
    for k, entry in enumerate(value):
        if not isinstance(entry, Mapping):
            raise ParamsError("counter_mass", entry, f"{path}: counter_mass entry {k + 1} = {shown(entry)} is not "
                              f"a table; {how}")
        unknown = sorted(set(entry) - set(COUNTER_MASS_KEYS))
        if unknown:
            raise ParamsError(f"counter_mass.{unknown[0]}", entry[unknown[0]], f"{path}: unknown key "
                              f"{shown(unknown[0])} in [[counter_mass]] entry {k + 1}; valid keys: "
                              f"{', '.join(COUNTER_MASS_KEYS)}")
        absent = [key for key in COUNTER_MASS_KEYS[:3] if key not in entry]
        if absent:
            raise ParamsError(f"counter_mass.{absent[0]}", None, f"{path}: [[counter_mass]] entry {k + 1} has no "
                              f"{absent[0]}; {how}")
        try:
            out.append(CounterMassBody(**entry))
        except ParamsError as exc:
            raise ParamsError(exc.field, exc.value, f"{path}: [[counter_mass]] entry {k + 1}: {exc}") from None
    return tuple(out)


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
                   friction: Friction | None = None, base: FloatingBase | None = None,
                   counter_masses: Iterable[CounterMassBody] = ()) -> str:
    """Return the TOML text of a parameter set and its tables, for those given (round-trips exactly).

    With ``counter_masses``, ``params`` are the links' own values and each counter-mass is a ``[[counter_mass]]``
    entry (loading folds them in).
    """
    lines = ["# zrm_pin parameter set (SI units); index i-1 is link i", f"g = {params.g!r}  # [m/s^2]"]
    units = {"l": "m", "m": "kg", "I": "kg m^2", "lc": "m"}
    for name in VECTOR_FIELDS:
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
    for c in counter_masses:
        if not isinstance(c, CounterMassBody):
            raise ParamsError("counter_masses", c, f"counter_masses holds {shown(c)}, not a CounterMassBody; give "
                              "CounterMassBody(link, mass, position, inertia)")
        frm, to = POSITIONS[c.link]
        lines += ["", f"[[counter_mass]]  # on link {c.link}: position from {frm} towards {to} [m], mass [kg], "
                  "inertia about its CM [kg m^2]"]
        lines += [f"{key} = {value!r}" for key, value in c.as_dict().items()]
    return "\n".join(lines) + "\n"


def save_params(params: Params, path: str | os.PathLike[str], payload: Payload | None = None,
                motors: Motors | None = None, friction: Friction | None = None,
                base: FloatingBase | None = None, counter_masses: Iterable[CounterMassBody] = ()) -> None:
    """Write a parameter set and the tables given as TOML, atomically (:func:`load_design` reads it back exactly).

    With ``counter_masses``, ``params`` are the links' own values (see :func:`params_to_toml`).

    Raises:
        ParamsError: A table is not of its class (a :class:`~zrm_pin.model.hardware.Payload`, ...).
    """
    write_atomic(path, params_to_toml(params, payload, motors, friction, base, tuple(counter_masses)))
