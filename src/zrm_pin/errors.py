"""One exception root for zrm_pin, with subclasses that carry data.

Every error a user can cause (bad numbers, bad files, impossible requests)
is a :class:`ZrmError`. Its message is one line that names the problem and
how to fix it; the CLI prints it and exits with status 2.
"""

from __future__ import annotations

from collections.abc import Sequence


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


class InputFileError(ZrmError, OSError):
    """An input or output file cannot be used (missing, unreadable, malformed).

    Attributes:
        path: The path concerned.
    """

    def __init__(self, path: str, message: str) -> None:
        self.path = str(path)
        super().__init__(message)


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


class PlanningError(ZrmError, ValueError):
    """A reactionless planning request cannot be met (reach, plane, limits)."""


class TimingError(ZrmError, ValueError):
    """A path cannot be timed as asked (infeasible limits, bad duration)."""


class SimulationError(ZrmError, ValueError):
    """A simulation request is invalid or its integration failed."""


class ViewerError(ZrmError, RuntimeError):
    """The meshcat viewer cannot be started or exported."""
