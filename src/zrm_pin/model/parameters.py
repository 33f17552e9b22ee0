"""The physical parameters of the 9-link manipulator.

A :class:`Params` holds, for links 1..9 (index ``i - 1`` for link ``i``):
lengths ``l`` [m], masses ``m`` [kg], moments of inertia about each link's own
centre of mass ``I`` [kg m^2] and the signed CM distances ``lc`` [m] measured
as in ``shared/notes/mechanism.md``; plus the gravity magnitude ``g`` [m/s^2]
(0 for space). :data:`TABLE_I` is the paper's Table I. :data:`BOUNDS` is the range of every physical value
(shared with the URDF reader), :func:`lump` and :func:`loaded_params` the equivalent links of bodies fixed on
them (a payload on link 9).

The TOML parameter files that hold a :class:`Params` (and what a real arm adds) are read and written by
:mod:`zrm_pin.model.parameter_file`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, fields, replace

from .._checks import params_error, real_number, shown
from ..errors import ParamsError
from .hardware import Payload

#: Relative tolerance of the shared lengths l1 = l4 = l6, l5 = l8, l3 = l7.
SHARED_LENGTH_RTOL = 1e-9

#: Groups of links that must share one length (1-based link numbers).
SHARED_LENGTHS = ((1, 4, 6), (5, 8), (3, 7))

#: The fields of :class:`Params` that hold nine values, one per link.
VECTOR_FIELDS = ("l", "m", "I", "lc")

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
        for name in VECTOR_FIELDS:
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


def payload_body(params: Params, payload: Payload | None) -> list[tuple[int, float, float, float]]:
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
    return lump(params, payload_body(params, payload))
