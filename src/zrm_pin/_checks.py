"""Every input check of zrm_pin, once: numbers, flags, counts, points, configurations, arrays.

Each check returns the value in the form the caller computes with, or raises the caller's error class
(a :class:`~zrm_pin.errors.ZrmError` subclass) with one line that names the problem and the fix.
Units are given by the caller and printed in the message.

What a number is: a real, finite int or float (numpy's too) of bounded size. Text (``"9.81"``), booleans
(``True`` is no angle), complex numbers (their imaginary part would be dropped), ``None`` and other objects
are refused, and so is NaN: no check lets a NaN through to give NaN results (but the one that takes a
diverging run's arrays for the simulator to report, ``finite=False``). Arrays are refused whole when one
element is bad, and the message names that element (``q[2, 1] = nan``).

The dynamics (:mod:`zrm_pin.model`, the verdict) take their arguments through :func:`state`, :func:`states`
and :func:`state_batch` (one state, rows of states, states of any leading shape) and
:func:`~zrm_pin.model.parameters.a_params`, and
raise :class:`~zrm_pin.errors.ParamsError` naming the argument (:func:`params_error`). They bound angles and
positions at :data:`MAX_INPUT` and rates, accelerations and torques at :data:`MAX_RATE`, so that no result
overflows: a value beyond is refused with its bound stated.

The checks that an argument is one of zrm_pin's own objects stand beside its class, above this module:
:func:`~zrm_pin.model.parameters.a_params`, :func:`~zrm_pin.limits.a_limits`, :func:`~zrm_pin.arm.an_arm` and
:func:`~zrm_pin.arm.a_robot`.
"""

from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ChoiceError, ParamsError, PlanningError, ZrmError

#: Largest coordinate [m] or pose constant [rad] taken: the arm is about 1.3 m long (a bound keeps
#: squares and sign products finite).
MAX_INPUT = 1e6

#: Largest rate [rad/s, m/s], acceleration [rad/s^2] or torque [N m] the dynamics (:mod:`zrm_pin.model`) take.
#: Every parameter is at most 1e6 in SI units, so inertias with their parallel-axis and reflected-rotor terms
#: stay below about 1e30 kg m^2: squared rates and the products of the equations of motion stay below 1e100,
#: far inside a float's range (1.8e308), and no result overflows.
MAX_RATE = 1e30

#: Most samples along one curve: alpha1 samples of a self-motion, knots or checks of a path, RK4 steps
#: (about 0.1 s and a few tens of MB each at this bound; the defaults are a few thousand).
MAX_SAMPLES = 100_000

#: What a check raises: a :class:`~zrm_pin.errors.ZrmError` subclass taking the message, or a function making
#: one from it (:func:`params_error` for :class:`~zrm_pin.errors.ParamsError`, which also carries the field).
ErrorClass = Callable[[str], ZrmError]


def params_error(field: str, value: object = None) -> Callable[[str], ParamsError]:
    """Return the error maker of a check for :class:`~zrm_pin.errors.ParamsError` naming ``field`` and ``value``."""
    def make(message: str) -> ParamsError:
        return ParamsError(field, value, message)

    return make


def shown(value: object) -> str:
    """Return a value as a user reads it in a message, never raising.

    ``0.5`` for ``np.float64(0.5)``, ``[1, 2]`` for arrays, a huge integer by its digit count, a long list or
    a table by its size, a long text cut after 40 characters.
    """
    try:
        return _shown(value)
    except (ValueError, OverflowError, TypeError, RecursionError):  # e.g. a list holding a 5000-digit integer
        return f"a {type(value).__name__}"


def _shown(value: object) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, numbers.Integral):
        v = int(value)
        if abs(v) < 10**15:
            return str(v)
        digits = int(math.log10(abs(v))) + 1
        return f"an integer of about {digits} digits"
    if isinstance(value, numbers.Real):
        return f"{float(value):.6g}"
    if isinstance(value, np.ndarray):
        if value.ndim <= 2 and value.size <= 12:
            return _shown(value.tolist())
        return "an array of shape " + " x ".join(str(n) for n in value.shape)
    if isinstance(value, (list, tuple)):
        if len(value) <= 12:
            return "[" + ", ".join(_shown(v) for v in value) + "]"
        return f"a {type(value).__name__} of {len(value)} items"
    if isinstance(value, dict):
        return f"a table of {len(value)} key{'s' * (len(value) != 1)}"
    if isinstance(value, (complex, np.complexfloating)):
        return f"{complex(value).real:.6g}{complex(value).imag:+.6g}j"
    if isinstance(value, bytes):
        return _shown(value.decode("utf-8", "replace"))
    if isinstance(value, str):
        return repr(value) if len(value) <= 40 else repr(value[:40]) + "..."
    if value is None:
        return "nothing"
    text = str(value)
    return text if len(text) <= 60 and not text.startswith("<") else f"a {type(value).__name__}"


def has_shape(shape: tuple[int, ...]) -> str:
    """Return ``"is a single number"``, ``"has shape 2"`` or ``"has shape 4 x 3"`` for an array shape."""
    if not shape:
        return "is a single number"
    return "has shape " + " x ".join(str(int(n)) for n in shape)


def _is_text(value: object) -> bool:
    return isinstance(value, (str, bytes, np.str_, np.bytes_))


def finite(value: object, name: str, error: ErrorClass = PlanningError, bound: float | None = MAX_INPUT) -> float:
    """Return ``value`` as a finite float (at most ``bound`` in magnitude, when one is given).

    Text, booleans, complex numbers and arrays of more than one number are refused.
    """
    if _is_text(value) or isinstance(value, (bool, np.bool_, complex, np.complexfloating)) \
            or (isinstance(value, np.ndarray) and value.ndim > 0):
        raise error(f"{name} = {shown(value)} is not a real number; give a finite real number")
    try:
        v = float(value)  # type: ignore[arg-type]
    except OverflowError:
        raise error(f"{name} = {shown(value)} is beyond {bound or MAX_INPUT:g}; give a finite real number") from None
    except (TypeError, ValueError):
        raise error(f"{name} = {shown(value)} is not a number; give a finite real number") from None
    if not math.isfinite(v):
        raise error(f"{name} = {shown(value)} is not finite; give a finite real number")
    if bound is not None and abs(v) > bound:
        raise error(f"{name} = {shown(value)} is beyond {bound:g}; give a value near the arm's range")
    return v


def real_number(value: object, name: str, error: ErrorClass, fix: str, beyond: str, not_finite: str) -> float:
    """Return ``value`` as a finite float: a real number (a Python or numpy int or float, a fraction), not text,
    a flag, a complex number or an array.

    The caller's words end each message: ``"{name} = {value} is not a number; {fix}"``,
    ``"{name} = {value} {beyond}"`` for an integer (or a fraction) beyond every float, and
    ``"{name} = {value} is not finite; {not_finite}"``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise error(f"{name} = {shown(value)} is not a number; {fix}")
    try:
        v = float(value)
    except (OverflowError, ValueError):  # an integer (or a fraction) beyond every float
        raise error(f"{name} = {shown(value)} {beyond}") from None
    if not math.isfinite(v):
        raise error(f"{name} = {shown(value)} is not finite; {not_finite}")
    return v


def positive(value: object, name: str, unit: str, error: ErrorClass) -> float:
    """Return ``value`` as a finite float > 0 [unit] (text, booleans and complex numbers refused)."""
    if _is_text(value) or isinstance(value, (bool, np.bool_, complex, np.complexfloating)) \
            or (isinstance(value, np.ndarray) and value.ndim > 0):
        raise error(f"{name} = {shown(value)} is not a real number; give a positive value [{unit}]")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise error(f"{name} = {shown(value)} is not a number; give a positive value [{unit}]") from None
    if not math.isfinite(v) or v <= 0:
        raise error(f"{name} = {shown(value)} must be finite and > 0 [{unit}]; give a positive value")
    return v


def count(value: object, name: str, minimum: int, error: ErrorClass, maximum: int | None = None,
          what: str = "") -> int:
    """Return ``value`` as an int of at least ``minimum`` and, when given, at most ``maximum``.

    Booleans and floats are refused. ``what`` says what the count is (``"alpha1 samples"``) in the message.
    """
    noun = f" {what}" if what else ""
    if maximum is None:
        span, fix = f">= {minimum}", "give a larger count"
    else:
        span, fix = f"from {minimum} to {maximum}", f"give at least {minimum} and at most {maximum}{noun}"
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_, numbers.Integral)):
        raise error(f"{name} = {float(value)!r} is a float, not an integer; give an integer {span}")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise error(f"{name} = {shown(value)} must be an integer {span}; {fix}")
    if maximum is not None and value > maximum:
        raise error(f"{name} = {shown(value)} is more than {maximum}{noun}; {fix}")
    return int(value)


def flag(value: object, name: str, error: Callable[[str], ZrmError] = PlanningError, meaning: str = "") -> bool:
    """Return ``value`` as a bool: only ``True`` or ``False`` (numpy's too) are taken, not ``"yes"`` or 9.81.

    ``meaning`` says in the message what true means (``"gravity on"``).
    """
    if not isinstance(value, (bool, np.bool_)):
        what = f" ({meaning})" if meaning else ""
        raise error(f"{name} = {shown(value)} is not true or false; give {name}=True{what} or {name}=False")
    return bool(value)


def reals(value: object, name: str, error: ErrorClass = PlanningError, unit: str = "rad",
          bound: float | None = MAX_INPUT, fix: str = "", finite: bool = True) -> NDArray[np.float64]:
    """Return ``value`` as a new float array of finite real numbers [unit], of any shape.

    Text, booleans, complex numbers, ``None`` and ragged lists are refused; so is the first element that is
    not finite, or (with ``bound``) larger than ``bound`` in magnitude; ``fix`` ends the message. With
    ``finite=False`` (and no bound) NaN and infinities are taken: only for the arrays of a run that may have
    diverged, whose caller reports the divergence itself.
    """
    if isinstance(value, float) and (math.isfinite(value) if bound is None else -bound <= value <= bound):
        return np.array(float(value))  # a single float (np.float64 too), fast
    if type(value) is np.ndarray and value.dtype == np.float64 and value.size <= 64:  # the common case, fast
        out = value.copy()
        flat = out.ravel().tolist()
        if bound is None:
            if all(math.isfinite(v) for v in flat):
                return out
        elif all(-bound <= v <= bound for v in flat):
            return out
    if isinstance(value, (list, tuple)) and len(value) <= 64 and all(type(v) is float for v in value):
        flat = list(value)  # a short flat list of floats, fast
        if all(math.isfinite(v) for v in flat) if bound is None else all(-bound <= v <= bound for v in flat):
            return np.array(flat, dtype=np.float64)
    fix = fix or f"give finite real numbers [{unit}]"
    if _is_text(value):
        raise error(f"{name} = {shown(value)} is text, not numbers; {fix}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise error(f"{name} = {shown(value)} is not an array of numbers (ragged or mixed); {fix}") from None
    kind = arr.dtype.kind
    if kind == "O":  # objects: None, Decimal, Fraction, huge ints; numbers are taken, the rest refused
        items = arr.reshape(-1).tolist()
        if all(isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_)) for x in items):
            try:
                arr = np.array([float(x) for x in items], dtype=np.float64).reshape(arr.shape)
            except OverflowError:
                raise error(f"{name} = {shown(value)} holds a number beyond {MAX_INPUT:g}; {fix}") from None
            kind = "f"
        elif any(isinstance(x, (complex, np.complexfloating)) for x in items):
            kind = "c"
    if kind == "c":
        raise error(f"{name} = {shown(value)} is complex; {fix} (an imaginary part is not dropped silently)")
    if kind == "b":
        raise error(f"{name} = {shown(value)} is true/false, not numbers; {fix}")
    if kind not in "iuf":
        raise error(f"{name} = {shown(value)} is not numeric; {fix}")
    with np.errstate(over="ignore"):
        out = arr.astype(np.float64)  # a copy: the caller may change it
    bad = ~np.isfinite(out) if finite else np.zeros(out.shape, dtype=bool)
    if bound is not None:
        bad |= np.abs(out) > bound
    if bad.any():
        where = np.argwhere(bad)[0]
        index = f"[{', '.join(str(int(i)) for i in where)}]" if out.ndim else ""
        v = arr[tuple(where)] if out.ndim else arr[()]
        problem = "is not finite" if not np.isfinite(out[tuple(where)]) else f"is beyond {bound:g} {unit}"
        raise error(f"{name}{index} = {shown(v)} {problem}; {fix}")
    return out


def broadcast(*named: tuple[str, ArrayLike], unit: str = "rad") -> list[NDArray[np.float64]]:
    """Return the named arrays of finite reals [unit] broadcast together (``("alpha1", a1), ("alpha2", a2)``).

    Raises:
        PlanningError: An array is not finite reals, or the shapes do not broadcast (the message gives them).
    """
    arrays = [reals(v, name, unit=unit) for name, v in named]
    try:
        return list(np.broadcast_arrays(*arrays))
    except ValueError:
        shapes = ", ".join(f"{name} {has_shape(a.shape)}" for (name, _), a in zip(named, arrays, strict=True))
        raise PlanningError(f"the shapes do not fit together ({shapes}); give arrays of one shape, or single "
                            "numbers") from None


def point(value: ArrayLike, name: str = "point") -> tuple[float, float]:
    """Return one end-effector point ``(x, y)`` [m] as floats."""
    if type(value) is tuple and len(value) == 2 and all(isinstance(v, float) and -MAX_INPUT <= v <= MAX_INPUT
                                                         for v in value):
        return float(value[0]), float(value[1])  # the common case, fast: a pair of finite floats
    arr = reals(value, name, PlanningError, "m", fix="give one finite point (x, y) [m] near the arm")
    if arr.shape != (2,):
        raise PlanningError(f"{name} {shown(value)} {has_shape(arr.shape)}; give one point (x, y) [m]")
    return float(arr[0]), float(arr[1])


def points(value: ArrayLike, name: str = "points") -> NDArray[np.float64]:
    """Return end-effector points of shape (..., 2) [m] as a float array."""
    arr = reals(value, name, PlanningError, "m", fix="give finite (x, y) pairs [m], shape (..., 2)")
    if arr.shape[-1:] != (2,):
        raise PlanningError(f"{name} {has_shape(arr.shape)}; give (x, y) pairs [m], shape (..., 2)")
    return arr


def configurations(q: ArrayLike, name: str = "q") -> NDArray[np.float64]:
    """Return finite configurations of shape (..., 3) [rad] as a new float array."""
    qa = reals(q, name, PlanningError, "rad", fix="give finite angles [q1, q2, q3] [rad], shape (..., 3)")
    if qa.shape[-1:] != (3,):
        raise PlanningError(f"{name} {has_shape(qa.shape)}; give configurations [q1, q2, q3] of shape (..., 3) [rad]")
    return qa


def configuration(q: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return one finite configuration ``[q1, q2, q3]`` [rad] as a new array."""
    qa = reals(q, name, PlanningError, "rad", fix="give three finite angles [q1, q2, q3] [rad]")
    if qa.shape != (3,):
        raise PlanningError(f"{name} {has_shape(qa.shape)}; give one configuration [q1, q2, q3] [rad]")
    return qa


def per_motor(value: object, name: str, unit: str, error: ErrorClass) -> NDArray[np.float64]:
    """Return three finite positive limits [unit], one per motor (a scalar applies to all three)."""
    arr = reals(value, name, error, unit, bound=None, fix=f"give three positive limits [{unit}], one per motor")
    if arr.ndim == 0:
        arr = np.full(3, float(arr))
    if arr.shape != (3,):
        raise error(f"{name} {has_shape(arr.shape)}; give three limits [{unit}], one per motor")
    bad = ~(arr > 0)
    if np.any(bad):
        j = int(np.argmax(bad))
        raise error(f"{name}[{j}] = {shown(arr[j])} must be finite and > 0 [{unit}]; give a positive limit")
    return arr


def vector(value: object, name: str, unit: str, error: ErrorClass = PlanningError, size: int = 3,
           bound: float | None | str = "angles", what: str = "") -> NDArray[np.float64]:
    """Return ``value`` as a new finite float array of shape ``(size,)`` [unit]: one value per motor, per joint.

    Args:
        bound: Largest magnitude taken; ``"angles"`` (the default): :data:`MAX_INPUT` for values in rad and no
            bound for other units.
        what: What each value belongs to, in the message (default: ``"motor"`` for 3 values, ``"tree joint"``
            for 9).
    """
    per = what or ("motor" if size == 3 else "tree joint" if size == 9 else "")
    one = f", one per {per}" if per else ""
    arr = reals(value, name, error, unit, bound=_bound(unit, bound), fix=f"give {size} finite values [{unit}]{one}")
    if arr.shape != (size,):
        raise error(f"{name} {has_shape(arr.shape)}; give {size} values [{unit}]{one}")
    return arr


def state_rows(value: object, name: str, unit: str, error: ErrorClass = PlanningError, width: int = 3,
               rows: int | None = None, bound: float | None | str = "angles",
               single: bool = False, finite: bool = True) -> NDArray[np.float64]:
    """Return ``value`` as a new finite float array of shape ``(N, width)`` [unit], N >= 1 (``rows`` when given).

    Args:
        bound: As for :func:`vector`.
        single: Also take one row of shape ``(width,)`` (returned as it is, 1-D).
        finite: As for :func:`reals` (False: NaN and infinities taken; give no bound then).
    """
    fix = f"give {'finite ' if finite else ''}values [{unit}], one row of {width} per state"
    arr = reals(value, name, error, unit, bound=_bound(unit, bound), fix=fix, finite=finite)
    if single and arr.shape == (width,):
        return arr
    if arr.ndim != 2 or arr.shape[1] != width or arr.shape[0] < 1:
        one = f" (or {width} values for one state)" if single else ""
        raise error(f"{name} {has_shape(arr.shape)}; give an N x {width} array [{unit}], one row of {width} per "
                    f"state{one}")
    if rows is not None and arr.shape[0] != rows:
        raise error(f"{name} has {arr.shape[0]} rows, not {rows}; give one row per state, as many as the others")
    return arr


def state(value: object, name: str, unit: str, size: int = 3, bound: float | None | str = "dynamics",
          what: str = "") -> NDArray[np.float64]:
    """Return one state's values for the dynamics API (:mod:`zrm_pin.model`): ``size`` finite reals [unit].

    Args:
        bound: Largest magnitude taken. ``"dynamics"`` (the default): angles [rad] and positions [m] at most
            :data:`MAX_INPUT` (1e6), rates, accelerations and torques at most :data:`MAX_RATE` (1e30): with every
            parameter bounded too, no result overflows.

    Raises:
        ParamsError: Naming ``name``: not real numbers, not finite, beyond the bound, or not of shape ``(size,)``.
    """
    return vector(value, name, unit, params_error(name, value), size, bound, what)


def states(value: object, name: str, unit: str, width: int = 3, rows: int | None = None,
           bound: float | None | str = "dynamics", single: bool = False, finite: bool = True) -> NDArray[np.float64]:
    """Return states for the dynamics API as an ``(N, width)`` array [unit] (see :func:`state` for the bound).

    Raises:
        ParamsError: Naming ``name``, as :func:`state`; or not of shape ``(N, width)`` (``rows`` rows when given;
            with ``single``, one row of shape ``(width,)`` is taken too and returned 1-D).
    """
    return state_rows(value, name, unit, params_error(name, value), width, rows, bound, single, finite)


def state_batch(value: object, name: str, unit: str, width: int = 3,
                bound: float | None | str = "dynamics") -> NDArray[np.float64]:
    """Return states for the dynamics API as an array of shape ``(..., width)`` [unit] (the bound of :func:`state`).

    Raises:
        ParamsError: Naming ``name``, as :func:`state`; or the last axis is not of length ``width``.
    """
    error = params_error(name, value)
    arr = reals(value, name, error, unit, bound=_bound(unit, bound), fix=f"give finite values [{unit}], shape (..., "
                f"{width})")
    if arr.shape[-1:] != (width,):
        raise error(f"{name} {has_shape(arr.shape)}; give states of shape (..., {width}) [{unit}], {width} values "
                    "per state")
    return arr


@functools.lru_cache(maxsize=256)
def _bound(unit: str, bound: float | None | str) -> float | None:
    """Return the largest magnitude a check takes: ``"angles"`` is :data:`MAX_INPUT` in rad, no bound otherwise;
    ``"dynamics"`` is :data:`MAX_INPUT` for angles and positions (units rad, m, -), :data:`MAX_RATE` otherwise."""
    if bound == "angles":
        return MAX_INPUT if unit == "rad" else None
    if bound == "dynamics":
        return MAX_INPUT if set(unit.split(", ")) <= {"rad", "m", "-"} else MAX_RATE
    return None if bound is None else float(bound)


class _Readable(str):
    """Text that a :class:`~zrm_pin.errors.ChoiceError` message prints as it is (its repr is itself)."""

    def __repr__(self) -> str:
        return str(self)


def choice(value: object, name: str, choices: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``choices`` (text); else raise ChoiceError showing it as a user reads it."""
    if isinstance(value, str) and type(value) is str and value in choices:
        return value
    shown_value = value if type(value) is str else _Readable(shown(value))
    raise ChoiceError(name, shown_value, choices)
