"""One exception root for zrm_pin, with subclasses that carry data.

Every error a user can cause (bad numbers, bad files, impossible requests)
is a :class:`ZrmError`. Its message is one line that names the problem and
how to fix it; the CLI prints it and exits with status 2. Where a caller
would act on it, the error also carries what the message says as data: the
field or file at fault, or (planning, timing, simulation) the limit broken,
by how much, and where (the model is pink's ``NotWithinConfigurationLimits``
with its ``joint``, ``value``, ``lower`` and ``upper``).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import SupportsInt

__all__ = ["ChoiceError", "ClusterError", "InputFileError", "ParamsError", "PlanningError", "SimulationError",
           "SweepError", "TimingError", "UrdfError", "ViewerError", "ZrmError"]


class ZrmError(Exception):
    """Root of every zrm_pin error a user can cause."""


class ParamsError(ZrmError, ValueError):
    """A parameter set, or an argument of the dynamics (:mod:`zrm_pin.model`), is invalid.

    Attributes:
        field: Name of the offending field (``"l"``, ``"m"``, ``"I"``,
            ``"lc"``, ``"g"`` or a file key) or argument (``"q"``, ``"near"``).
        value: The offending value.
    """

    def __init__(self, field: str, value: object, message: str) -> None:
        self.field = field
        self.value = value
        super().__init__(message)

    def __reduce__(self) -> tuple[type, tuple[str, object, str]]:
        return type(self), (self.field, self.value, str(self))


class InputFileError(ZrmError, OSError):
    """An input or output file cannot be used (missing, unreadable, malformed).

    Attributes:
        path: The path concerned.
    """

    def __init__(self, path: str, message: str) -> None:
        self.path = str(path)
        super().__init__(message)

    def __reduce__(self) -> tuple[type, tuple[str, str]]:
        return type(self), (self.path, str(self))


class UrdfError(ZrmError, ValueError):
    """A URDF file does not describe the zero-reaction mechanism.

    Attributes:
        path: The file (or ``"<string>"``).
        item: The joint, link or closure at fault, if one is.
    """

    def __init__(self, path: str, message: str, item: str | None = None) -> None:
        self.path = str(path)
        self.item = item
        super().__init__(message)

    def __reduce__(self) -> tuple[type, tuple[str, str, str | None]]:
        return type(self), (self.path, str(self), self.item)


class ChoiceError(ZrmError, ValueError):
    """A named option is not one of the valid choices.

    Attributes:
        name: The option.
        value: What was given.
        choices: The valid choices.
    """

    def __init__(self, name: str, value: object, choices: Sequence[str]) -> None:
        self.name = name
        self.value = value
        self.choices = tuple(choices)
        super().__init__(
            f"{name} {value!r} is not valid; choose one of: {', '.join(self.choices)}"
        )

    def __reduce__(self) -> tuple[type, tuple[str, object, tuple[str, ...]]]:
        return type(self), (self.name, self.value, self.choices)


class _LocatedError(ZrmError):
    """A request that cannot be met, with the limit it breaks and where, as far as the raise site knows them.

    Every attribute is None unless the error sets it.

    Attributes:
        joint: The joint limit broken: a relative angle (``"alpha1"``, ``"alpha2"``, Eq. 20) or the
            parallelogram kept ``margin`` from flat (``"O-P-R-Q"``, ``"P-U-W-S"``, ``"O-P-U-T"``).
        motor: The motor whose torque limit cannot be kept: 0, 1 or 2, the index into ``q`` and ``tau_max``.
        limit: The name of another bound broken (``"radius"``, ``"rank_tol"``, ``"dt"``,
            ``"friction_smoothing"``).
        value: The value at fault, in the unit of what it bounds: for a joint the relative angle, or the
            parallelogram's angle modulo pi [rad]; for a motor its torque [N m]; else as ``limit`` says.
        lower: The least value allowed (same unit).
        upper: The largest value allowed (same unit).
        excess: The fraction by which the limits are exceeded (0.01 = 1 %).
        s: The path parameter in [0, 1] where the request fails.
        t: The time where it fails [s].
        q: The configuration at fault ``(q1, q2, q3)`` [rad].
        point: The end-effector point at fault ``(x, y)`` [m].
        b: The plane ``lambda . q = b`` concerned [rad].
        b_ranges: The planes on which the request would work, as ``(lo, hi)`` intervals of b [rad].
    """

    def __init__(
        self, message: str, *, breach: tuple[str, float, float, float] | None = None, motor: SupportsInt | None = None,
        limit: str | None = None, value: float | None = None, lower: float | None = None,
        upper: float | None = None, excess: float | None = None, s: float | None = None, t: float | None = None,
        q: Iterable[float] | None = None, point: Iterable[float] | None = None, b: float | None = None,
        b_ranges: Iterable[tuple[float, float]] | None = None,
    ) -> None:
        """Keep the message and the data given.

        Args:
            message: The one line.
            breach: The joint limit broken, ``(joint, value, lower, upper)`` (a
                :class:`~zrm_pin.limits.LimitBreach`): sets the four attributes.
            motor, limit, value, lower, upper, excess, s, t, q, point, b, b_ranges: The attributes.
        """
        self.joint: str | None = None
        if breach is not None:
            self.joint, value, lower, upper = breach
        self.motor = None if motor is None else int(motor)
        self.limit = limit
        self.value, self.lower, self.upper, self.excess, self.s, self.t, self.b = (
            None if v is None else float(v) for v in (value, lower, upper, excess, s, t, b))
        self.q = None if q is None else tuple(float(v) for v in q)
        self.point = None if point is None else tuple(float(v) for v in point)
        self.b_ranges = None if b_ranges is None else tuple((float(lo), float(hi)) for lo, hi in b_ranges)
        super().__init__(message)


class PlanningError(_LocatedError, ValueError):
    """A reactionless planning request cannot be met (reach, plane, limits).

    Attributes: those of every located error (``joint``, ``value``, ``lower``, ``upper``, ``s``, ``q``,
    ``point``, ``b``, ``b_ranges``...), set where the planner knows them.
    """


class TimingError(_LocatedError, ValueError):
    """A path cannot be timed as asked (infeasible limits, bad duration).

    Attributes: those of every located error (``motor``, ``value``, ``upper``, ``excess``, ``s``, ``q``...),
    set where the timing knows them.
    """


class SimulationError(_LocatedError, ValueError):
    """A simulation request is invalid or its integration failed.

    Attributes: those of every located error (``joint``, ``value``, ``lower``, ``upper``, ``t``, ``q``,
    ``point``, ``b``, ``limit``...), set where the simulator knows them.
    """


class ViewerError(ZrmError, RuntimeError):
    """The meshcat viewer cannot be started or exported."""


class ClusterError(ZrmError, RuntimeError):
    """The Dask engine cannot run: a bad worker count or address, a scheduler that does not answer."""


class SweepError(ZrmError, ValueError):
    """A sweep's input is invalid (its count, seed, a design variable's range, a table of the space file)."""
