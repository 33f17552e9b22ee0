"""zrm_pin: the zero-reaction manipulator of Papadopoulos and Abu-Abed."""

from . import analytic
from .design import solve_balance
from .dynamics import Robot, load_robot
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
    "ChoiceError",
    "InputFileError",
    "Params",
    "ParamsError",
    "PlanningError",
    "Robot",
    "SimulationError",
    "TABLE_I",
    "TimingError",
    "UrdfError",
    "ViewerError",
    "ZrmError",
    "analytic",
    "load_params",
    "load_robot",
    "save_params",
    "solve_balance",
]
