"""What a real arm adds to the paper's nine links: a payload, the motors' rotors and gears, joint friction.

The paper's arm is ideal: direct drive, no payload, no friction. A builder's arm is not:

* :class:`Payload`: a body carried at the end effector: mass [kg], rotational inertia about its own CM
  [kg m^2] and the offset of its CM from the end-effector point, in link 9's frame [m].
* :class:`Motors`: per motor (q1, q2, q3), the rotor inertia about its spin axis [kg m^2] and the gear ratio
  N (rotor turns per joint turn; 1 for the paper's direct drive). The rotor spins relative to the base at
  ``N qd``: it adds ``J N^2`` to the joint's reflected inertia and ``J N qd`` to the angular momentum about
  the base axis, two effects that do not scale alike with N.
* :class:`Friction`: Coulomb [N m] and viscous [N m s/rad] friction at each of the nine joints of the tree
  (the three motors and the six passive joints), ``tau_f = -(c sign(qd) + v qd)``.
* :class:`CounterMassBody`: a counter-mass as built, fixed on a link: the link (1..9), its mass [kg], its position
  on the link's line measured like the link's ``lc`` [m] and its inertia about its own CM [kg m^2] (0: a point
  mass). Parameter files carry them as ``[[counter_mass]]`` entries, apart from the links' own values.
* :class:`FloatingBase`: the base itself as a free body (the arm on a satellite): its mass [kg], its rotational
  inertia about the motor axis [kg m^2] and the offset of its CM from the axis in the base frame [m];
  :data:`EXAMPLE_BASE` (``FloatingBase.example()``) is a made-up small spacecraft, not a real mission's.

Each is a frozen dataclass that checks its values on creation (finite, non-negative, gear ratios > 0) and
raises :class:`~zrm_pin.errors.ParamsError` naming the field and the fix. Parameter files carry them as
``[payload]``, ``[motors]`` and ``[friction]`` tables.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterable
from dataclasses import dataclass, fields

import numpy as np

from .._checks import params_error, real_number, shown
from ..errors import ParamsError

__all__ = ["EXAMPLE_BASE", "MAX_HARDWARE", "POSITIONS", "CounterMassBody", "FloatingBase", "Friction", "Motors",
           "Payload", "hardware_of"]

#: Where a position on each link is measured from and towards (as its ``lc``): link -> (from, towards).
POSITIONS = {1: ("O", "P"), 2: ("O", "Q"), 3: ("O", "T"), 4: ("Q", "R"), 5: ("P", "S"), 6: ("T", "U"),
             7: ("P", "U"), 8: ("U", "W"), 9: ("S", "E")}

#: Largest magnitude of any payload, motor or friction value (kg, kg m^2, m, N m, N m s/rad, gear ratio).
MAX_HARDWARE = 1e6


def _number(label: str, value: object, unit: str) -> float:
    """Return ``value`` as a finite float (:func:`~zrm_pin._checks.real_number`, in this module's words)."""
    return real_number(value, label, params_error(label, value), f"give a value [{unit}]",
                       f"is above {MAX_HARDWARE:g} [{unit}]; give a real value", f"give a finite value [{unit}]")


def _value(owner: str, name: str, value: object, unit: str, positive: bool = False) -> float:
    """Return ``value`` as a float in [0, MAX_HARDWARE] (or (0, MAX_HARDWARE] when ``positive``)."""
    label = f"{owner}.{name}"
    v = _number(label, value, unit)
    if v < 0 or (positive and v == 0):
        need = "> 0" if positive else ">= 0"
        raise ParamsError(label, value, f"{label} = {shown(value)} must be {need} [{unit}]; give a value {need}")
    if v > MAX_HARDWARE:
        raise ParamsError(label, value, f"{label} = {shown(value)} is above {MAX_HARDWARE:g} [{unit}]; "
                          "give a real value")
    return v


def _items(label: str, value: object, n: int, unit: str, what: str) -> list[object]:
    """Return the ``n`` items of a list (at most ``n + 1`` are ever read), or raise saying what to give."""
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, Iterable):
        raise ParamsError(label, value, f"{label} = {shown(value)} is not a list; give {what} [{unit}]")
    try:
        items = list(itertools.islice(value, n + 1))
    except TypeError:  # a zero-dimensional array
        raise ParamsError(label, value, f"{label} = {shown(value)} is not a list; give {what} [{unit}]") from None
    if len(items) != n:
        many = f"more than {n}" if len(items) > n else str(len(items))
        raise ParamsError(label, value, f"{label} has {many} value{'s' * (many != '1')}; give {what} [{unit}]")
    return items


def _values(owner: str, name: str, value: object, n: int, unit: str, positive: bool = False) -> tuple[float, ...]:
    """Return ``n`` checked values (a single number applies to all ``n``)."""
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):
        value = [value] * n
    items = _items(f"{owner}.{name}", value, n, unit, f"{n} values (or one for all)")
    return tuple(_value(owner, f"{name}[{i}]", v, unit, positive) for i, v in enumerate(items))


@dataclass(frozen=True)
class Payload:
    """A payload carried at the end effector.

    Attributes:
        mass: Mass [kg], >= 0 (0: no payload).
        inertia: Rotational inertia about its own CM, about z [kg m^2], >= 0.
        offset: Its CM relative to the end-effector point, in link 9's frame (x along link 9) [m].
    """

    mass: float
    inertia: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _value("payload", "mass", self.mass, "kg"))
        object.__setattr__(self, "inertia", _value("payload", "inertia", self.inertia, "kg m^2"))
        pair = _items("payload.offset", self.offset, 2, "m", "a pair (x, y)")
        x, y = (_number(f"payload.offset[{i}]", v, "m") for i, v in enumerate(pair))
        for i, v in enumerate((x, y)):
            if abs(v) > MAX_HARDWARE:
                raise ParamsError(f"payload.offset[{i}]", v, f"payload.offset[{i}] = {shown(v)} is beyond "
                                  f"{MAX_HARDWARE:g} in magnitude [m]; give a real offset")
        object.__setattr__(self, "offset", (x, y))

    def as_dict(self) -> dict[str, object]:
        """Return the ``[payload]`` table of a parameter file."""
        return {"mass": self.mass, "inertia": self.inertia, "offset": list(self.offset)}


@dataclass(frozen=True)
class CounterMassBody:
    """A counter-mass as built: a body fixed on a link's line (a ``[[counter_mass]]`` entry of a parameter file).

    Attributes:
        link: The link that carries it, 1..9.
        mass: Mass [kg], > 0.
        position: Where its CM sits on the link's line [m], measured like the link's ``lc`` (from the same joint,
            in the same direction; negative is behind that joint).
        inertia: Rotational inertia about its own CM, about z [kg m^2], >= 0 (0: a point mass).
    """

    link: int
    mass: float
    position: float
    inertia: float = 0.0

    def __post_init__(self) -> None:
        link = self.link
        if isinstance(link, (bool, np.bool_)) or not isinstance(link, (int, np.integer)) or not 1 <= link <= 9:
            raise ParamsError("counter_mass.link", link, f"counter_mass.link = {shown(link)} is not a link; give a "
                              "link number 1..9")
        object.__setattr__(self, "link", int(link))
        object.__setattr__(self, "mass", _value("counter_mass", "mass", self.mass, "kg", positive=True))
        pos = _number("counter_mass.position", self.position, "m")
        if abs(pos) > MAX_HARDWARE:
            raise ParamsError("counter_mass.position", pos, f"counter_mass.position = {shown(pos)} is beyond "
                              f"{MAX_HARDWARE:g} in magnitude [m]; give a position on link {link}")
        object.__setattr__(self, "position", pos)
        object.__setattr__(self, "inertia", _value("counter_mass", "inertia", self.inertia, "kg m^2"))

    def body(self) -> tuple[int, float, float, float]:
        """Return ``(link, position [m], mass [kg], inertia [kg m^2])``, as
        :func:`~zrm_pin.model.parameters.lump` takes a body."""
        return self.link, self.position, self.mass, self.inertia

    def as_dict(self) -> dict[str, object]:
        """Return the ``[[counter_mass]]`` entry of a parameter file."""
        return {"link": self.link, "mass": self.mass, "position": self.position, "inertia": self.inertia}


@dataclass(frozen=True)
class Motors:
    """The motors' rotors and gears (the paper's arm: direct drive, rotors part of the links).

    Attributes:
        rotor_inertia: Rotor inertia about its spin axis, per motor (q1, q2, q3) [kg m^2], >= 0.
        gear_ratio: Rotor turns per joint turn, per motor, > 0 (1: direct drive).
    """

    rotor_inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gear_ratio: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "rotor_inertia", _values("motors", "rotor_inertia", self.rotor_inertia, 3, "kg m^2"))
        object.__setattr__(self, "gear_ratio", _values("motors", "gear_ratio", self.gear_ratio, 3, "-", positive=True))

    @property
    def reflected_inertia(self) -> tuple[float, float, float]:
        """``J N^2`` per motor [kg m^2]: what the rotor adds to its joint's inertia."""
        return tuple(j * n * n for j, n in zip(self.rotor_inertia, self.gear_ratio, strict=True))  # type: ignore[return-value]

    @property
    def momentum_gain(self) -> tuple[float, float, float]:
        """``J N`` per motor [kg m^2]: the rotor's angular momentum about the base axis per unit joint rate."""
        return tuple(j * n for j, n in zip(self.rotor_inertia, self.gear_ratio, strict=True))  # type: ignore[return-value]

    def as_dict(self) -> dict[str, object]:
        """Return the ``[motors]`` table of a parameter file."""
        return {f.name: list(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class Friction:
    """Coulomb and viscous friction at the nine joints of the tree (motors and passive joints).

    The order is the tree's joints ``j1`` .. ``j9`` (joint ``ji`` carries link i; j1, j2, j3 are the motors), as
    ``Robot.joint_names`` lists them; ``Robot.joint_indices`` places each in the tree's velocity vector. A single
    number applies to all nine.

    Attributes:
        coulomb: Coulomb friction torque per joint [N m], >= 0.
        viscous: Viscous coefficient per joint [N m s/rad], >= 0.
    """

    coulomb: tuple[float, ...] = (0.0,) * 9
    viscous: tuple[float, ...] = (0.0,) * 9

    def __post_init__(self) -> None:
        object.__setattr__(self, "coulomb", _values("friction", "coulomb", self.coulomb, 9, "N m"))
        object.__setattr__(self, "viscous", _values("friction", "viscous", self.viscous, 9, "N m s/rad"))

    @property
    def is_zero(self) -> bool:
        """Whether every coefficient is zero (the paper's ideal joints)."""
        return not any(self.coulomb) and not any(self.viscous)

    def as_dict(self) -> dict[str, object]:
        """Return the ``[friction]`` table of a parameter file."""
        return {f.name: list(getattr(self, f.name)) for f in fields(self)}


@dataclass(frozen=True)
class FloatingBase:
    """The base as a free body in the plane (the arm on a satellite), instead of fixed to the ground.

    The base frame has its origin on the motor axis O; the base turns about z and translates in the plane. Its
    inertia about its own CM, ``inertia - mass |cm|^2`` (parallel axis), must be > 0.

    Attributes:
        mass: Mass of the base (the spacecraft without the arm) [kg], > 0.
        inertia: Its rotational inertia about the motor axis O, about z [kg m^2], > 0.
        cm: Its CM relative to O, in the base frame (x, y) [m].
        name: A label for reports (``"custom"``; :data:`EXAMPLE_BASE` is ``"example-smallsat"``), printable
            characters only (no control characters, which a terminal would act on).

    Raises:
        ParamsError: A value that is not a finite number, a mass or inertia that is not > 0, an inertia
            about the CM that is not > 0, or a name that is not printable text.
    """

    mass: float
    inertia: float
    cm: tuple[float, float] = (0.0, 0.0)
    name: str = "custom"

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", _value("base", "mass", self.mass, "kg", positive=True))
        object.__setattr__(self, "inertia", _value("base", "inertia", self.inertia, "kg m^2", positive=True))
        pair = _items("base.cm", self.cm, 2, "m", "a pair (x, y)")
        x, y = (_number(f"base.cm[{i}]", v, "m") for i, v in enumerate(pair))
        for i, v in enumerate((x, y)):
            if abs(v) > MAX_HARDWARE:
                raise ParamsError(f"base.cm[{i}]", v, f"base.cm[{i}] = {shown(v)} is beyond {MAX_HARDWARE:g} in "
                                  "magnitude [m]; give a real offset")
        object.__setattr__(self, "cm", (x, y))
        if not isinstance(self.name, str):
            raise ParamsError("base.name", self.name, f"base.name = {shown(self.name)} is not text; give a label")
        if not self.name.isprintable():
            raise ParamsError("base.name", self.name, f"base.name = {shown(self.name)} holds a control (non-printable) "
                              "character; give a label of printable characters")
        own = self.inertia - self.mass * (x * x + y * y)
        if not own > 0:
            raise ParamsError("base.inertia", self.inertia, f"base.inertia = {self.inertia:g} kg m^2 about the axis "
                              f"leaves {own:.4g} kg m^2 about the base's own CM (mass {self.mass:g} kg at "
                              f"{math.hypot(x, y):g} m from the axis); give an inertia above "
                              f"{self.mass * (x * x + y * y):g} kg m^2 or a smaller CM offset")

    @property
    def inertia_about_cm(self) -> float:
        """The base's inertia about its own CM, ``inertia - mass |cm|^2`` [kg m^2]."""
        return self.inertia - self.mass * (self.cm[0] ** 2 + self.cm[1] ** 2)

    @classmethod
    def example(cls) -> FloatingBase:
        """Return :data:`EXAMPLE_BASE`, a made-up small spacecraft (see there)."""
        return EXAMPLE_BASE

    def scaled(self, factor: float) -> FloatingBase:
        """Return this base with its mass and inertia times ``factor`` (> 0), the CM offset kept (a heavier base)."""
        f = _value("base", "scale factor", factor, "-", positive=True)
        return FloatingBase(self.mass * f, self.inertia * f, self.cm, self.name)

    def as_dict(self) -> dict[str, object]:
        """Return the ``[base]`` table of a parameter file."""
        return {"mass": self.mass, "inertia": self.inertia, "cm": list(self.cm), "name": self.name}


#: An example spacecraft, made up for the examples and the docs (not a real mission's): 150 kg, 30 kg m^2 about
#: the motor axis, its CM 0.1 m from the axis along the base x axis (28.5 kg m^2 about its own CM).
EXAMPLE_BASE = FloatingBase(150.0, 30.0, (0.1, 0.0), "example-smallsat")


def hardware_of(payload: object, motors: object) -> tuple[Payload | None, Motors | None]:
    """Return a payload and motors checked for their type; ones that change nothing become None.

    A payload of zero mass and inertia, and motors whose rotors all have zero inertia, are the paper's ideal
    arm (None).

    Raises:
        ParamsError: ``payload`` is not a :class:`~zrm_pin.model.hardware.Payload` or None, ``motors`` not a
            :class:`~zrm_pin.model.hardware.Motors` or None.
    """
    if payload is not None and not isinstance(payload, Payload):
        raise ParamsError("payload", payload, f"payload = {shown(payload)} is not a Payload; give "
                          "Payload(mass=..., inertia=..., offset=(x, y)) or None")
    if motors is not None and not isinstance(motors, Motors):
        raise ParamsError("motors", motors, f"motors = {shown(motors)} is not a Motors; give "
                          "Motors(rotor_inertia=..., gear_ratio=...) or None")
    if payload is not None and payload.mass == 0.0 and payload.inertia == 0.0:
        payload = None
    if motors is not None and not any(motors.rotor_inertia):
        motors = None
    return payload, motors
