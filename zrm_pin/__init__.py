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
from .kinematics import DEFAULT_LIMITS, Limits
from .motion import Motion, plan
from .parameters import TABLE_I, Params, load_params, save_params
from .planning import reach, workspace
from .selfmotion import ik_on_plane
from .simulation import simulate

__all__ = [
    "ChoiceError",
    "DEFAULT_LIMITS",
    "InputFileError",
    "Limits",
    "Motion",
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
    "ik_on_plane",
    "load_params",
    "load_robot",
    "plan",
    "reach",
    "save_params",
    "simulate",
    "solve_balance",
    "workspace",
]
