"""zrm_pin: the zero-reaction manipulator of Papadopoulos and Abu-Abed."""

from .errors import (
    ChoiceError,
    InputFileError,
    ParamsError,
    PlanningError,
    SimulationError,
    TimingError,
    UrdfError,
    ViewerError,
    ZrmError,
)
from .parameters import TABLE_I, Params, load_params, save_params

__all__ = [
    "TABLE_I",
    "ChoiceError",
    "InputFileError",
    "Params",
    "ParamsError",
    "PlanningError",
    "SimulationError",
    "TimingError",
    "UrdfError",
    "ViewerError",
    "ZrmError",
    "load_params",
    "save_params",
]
