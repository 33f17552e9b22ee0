"""zrm_pin: the zero-reaction manipulator of Papadopoulos and Abu-Abed.

Start from an :class:`Arm` (``Arm.exact()``, ``Arm.table_i()``, ``Arm.from_file(path)``): every planning,
timing and simulation function takes it first. The layout follows the data:

* :mod:`zrm_pin.model`: parameters, Eq. (10), Appendix A, the URDF and the Pinocchio model;
* :mod:`zrm_pin.arm`, :mod:`zrm_pin.limits`: the arm and its joint limits;
* :mod:`zrm_pin.planning`: kinematics, self-motion, IK, reach, workspace, paths;
* :mod:`zrm_pin.timing`: the quintic and TOPPRA timing laws;
* :mod:`zrm_pin.motion`: :func:`plan`, points to a checked reactionless motion;
* :mod:`zrm_pin.simulation`: the closed-loop mechanism under computed torque;
* :mod:`zrm_pin.cases`: the paper's Fig. 5 motions;
* :mod:`zrm_pin.show`: figures, the meshcat viewer and its loopback server;
* :mod:`zrm_pin.report`, :mod:`zrm_pin.cli`, :mod:`zrm_pin.bench`: ``zrm reproduce``, the command line,
  ``zrm bench``.
"""

from importlib.metadata import version as _version

from .arm import Arm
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
from .limits import DEFAULT_LIMITS, Limits
from .model import analytic
from .model.design import solve_balance
from .model.parameters import TABLE_I, Params, load_params, save_params
from .model.robot import Robot, load_robot
from .motion import Motion, plan
from .planning.ik import ik_on_plane
from .planning.reach import reach
from .planning.workspace import workspace
from .simulation import simulate

#: The installed version of zrm_pin (``zrm --version``).
__version__ = _version("zrm_pin")

__all__ = [
    "Arm",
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
