"""The physical parameters of the 9-link manipulator and their files.

A :class:`Params` holds, for links 1..9 (index ``i - 1`` for link ``i``):
lengths ``l`` [m], masses ``m`` [kg], moments of inertia about each link's own
centre of mass ``I`` [kg m^2] and the signed CM distances ``lc`` [m] measured
as in ``shared/notes/mechanism.md``; plus the gravity magnitude ``g`` [m/s^2]
(0 for space). :data:`TABLE_I` is the paper's Table I.

Parameter files are TOML::

    g = 9.81
    l  = [0.50, 0.18, ...]   # nine values [m]
    m  = [7.00, 1.45, ...]   # [kg]
    I  = [0.2501, ...]       # [kg m^2]
    lc = [-0.2214, ...]      # [m]
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, fields

from .._checks import shown
from ..errors import InputFileError, ParamsError
from ..files import read_bounded, write_atomic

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
        g = _number("g", self.g)
        if g < 0:
            raise ParamsError("g", g, f"g = {shown(g)} is negative; give the gravity magnitude >= 0 [m/s^2]")
        object.__setattr__(self, "g", g)
        if g > MAX_MAGNITUDE:
            raise ParamsError("g", g, f"g = {shown(g)} is larger than {MAX_MAGNITUDE:g} m/s^2; give a real gravity")
        for name in ("l", "m", "I"):
            for i, v in enumerate(getattr(self, name)):
                if v <= 0:
                    raise ParamsError(
                        name, v, f"{name}{i + 1} = {shown(v)} must be positive; give a value > 0"
                    )
                if name != "I" and v < MIN_LENGTH_MASS:
                    raise ParamsError(name, v, f"{name}{i + 1} = {shown(v)} is below {MIN_LENGTH_MASS:g}; "
                                      "give a real link (SI units: m, kg)")
        for name in _VECTOR_FIELDS:
            for i, v in enumerate(getattr(self, name)):
                if abs(v) > MAX_MAGNITUDE:
                    raise ParamsError(name, v, f"{name}{i + 1} = {shown(v)} is beyond {MAX_MAGNITUDE:g} in magnitude; "
                                      "give a real link (SI units: m, kg, kg m^2)")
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


def _number(name: str, value: object, index: int | None = None) -> float:
    label = name if index is None else f"{name}{index + 1}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            import numpy as np

            if isinstance(value, np.generic) and np.issubdtype(type(value), np.number):
                value = float(value)
            else:
                raise TypeError
        except TypeError:
            raise ParamsError(name, value, f"{label} = {shown(value)} is not a number; give a real number") from None
    v = float(value)
    if not math.isfinite(v):
        raise ParamsError(name, v, f"{label} = {shown(v)} is not finite; give a finite number")
    return v


def _nine(name: str, values: object) -> tuple[float, ...]:
    try:
        seq = list(values)  # type: ignore[call-overload]
    except TypeError:
        raise ParamsError(name, values, f"{name} must be a list of nine numbers, got {shown(values)}") from None
    if len(seq) != 9:
        raise ParamsError(name, values, f"{name} has {len(seq)} values; give nine (links 1..9)")
    return tuple(_number(name, v, i) for i, v in enumerate(seq))


#: The paper's Table I (lengths [m], masses [kg], inertias [kg m^2], CM distances [m]).
TABLE_I = Params(
    l=(0.50, 0.18, 0.20, 0.50, 0.46, 0.50, 0.20, 0.46, 0.30),
    m=(7.00, 1.45, 2.00, 1.50, 0.70, 1.50, 1.15, 0.50, 0.25),
    I=(0.2501, 0.0025, 0.0180, 0.0199, 0.0215, 0.0419, 0.0143, 0.0162, 0.0058),
    lc=(-0.2214, -0.1111, -0.1605, 0.2016, -0.0110, -0.0349, -0.0682, 0.0032, 0.0027),
    g=9.81,
)


def load_params(path: str | os.PathLike[str]) -> Params:
    """Read a TOML parameter file.

    Missing keys are taken from :data:`TABLE_I`; unknown keys are an error.

    Raises:
        InputFileError: The file cannot be read or is not TOML.
        ParamsError: A value is invalid.
    """
    data = read_bounded(path, MAX_PARAMS_FILE_BYTES)
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputFileError(str(path), f"{path} is not valid TOML ({exc}); give keys g, l, m, I, lc "
                             "(nine values each, SI)") from None
    valid = [f.name for f in fields(Params)]
    unknown = sorted(set(doc) - set(valid))
    if unknown:
        raise ParamsError(unknown[0], doc[unknown[0]],
                          f"{path}: unknown key {unknown[0]!r}; valid keys: {', '.join(valid)}")
    merged = TABLE_I.as_dict() | doc
    return Params(**merged)


def params_to_toml(params: Params) -> str:
    """Return the TOML text of a parameter set (round-trips exactly)."""
    lines = ["# zrm_pin parameter set (SI units); index i-1 is link i", f"g = {params.g!r}  # [m/s^2]"]
    units = {"l": "m", "m": "kg", "I": "kg m^2", "lc": "m"}
    for name in _VECTOR_FIELDS:
        vals = ", ".join(repr(v) for v in getattr(params, name))
        lines.append(f"{name} = [{vals}]  # [{units[name]}]")
    return "\n".join(lines) + "\n"


def save_params(params: Params, path: str | os.PathLike[str]) -> None:
    """Write a parameter set as TOML, atomically."""
    write_atomic(path, params_to_toml(params))
