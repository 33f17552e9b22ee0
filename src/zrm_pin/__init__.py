"""zrm_pin: the zero-reaction manipulator of Papadopoulos and Abu-Abed.

Start from an :class:`Arm` (``Arm.exact()``, ``Arm.table_i()``, ``Arm.from_file(path)``): every planning,
timing and simulation function takes it first. The layout follows the data:

* :mod:`zrm_pin.model`: parameters, Eq. (10), Appendix A, the URDF and the Pinocchio model;
* :mod:`zrm_pin.arm`, :mod:`zrm_pin.limits`: the arm and its joint limits;
* :mod:`zrm_pin.planning`: kinematics, self-motion, IK, reach, workspace, paths;
* :mod:`zrm_pin.timing`: the quintic and TOPPRA timing laws;
* :mod:`zrm_pin.motion`: :func:`plan`, points to a checked reactionless motion;
* :mod:`zrm_pin.simulation`: the closed-loop mechanism under computed torque, on a fixed or a floating base;
* :mod:`zrm_pin.crosscheck`: MuJoCo replays the motions on the exported model (:mod:`zrm_pin.mjcf`);
* :mod:`zrm_pin.sweep`, :mod:`zrm_pin.cluster`: design sweeps and their Pareto fronts, on Dask;
* :mod:`zrm_pin.cases`: the paper's Fig. 5 motions;
* :mod:`zrm_pin.show`: figures, the meshcat viewer and its loopback server;
* :mod:`zrm_pin.report`, :mod:`zrm_pin.cli`, :mod:`zrm_pin.bench`: ``zrm reproduce``, the command line,
  ``zrm bench``.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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
    from .mjcf import mjcf_string
    from .model import analytic
    from .model.design import Balanced, Penalty, balance, solve_balance
    from .model.hardware import EXAMPLE_BASE, FloatingBase, Friction, Motors, Payload
    from .model.parameter_file import Design, load_design, load_params, save_params
    from .model.parameters import TABLE_I, Params
    from .model.robot import Robot, load_robot
    from .motion import Motion, plan
    from .planning.ik import ik_on_plane
    from .planning.reach import reach
    from .planning.workspace import workspace
    from .rebalancing import rebalance
    from .simulation import simulate
    from .sweep import SweepResult, load_space

    __version__: str

#: Each public name and the module that defines it, imported on first use: ``import zrm_pin`` (and so the
#: ``zrm`` command, before it installs its signal handlers) then loads neither numpy nor Pinocchio.
_EXPORTS = {
    "Arm": ".arm",
    **dict.fromkeys(("ChoiceError", "InputFileError", "ParamsError", "PlanningError", "SimulationError",
                     "TimingError", "UrdfError", "ViewerError", "ZrmError"), ".errors"),
    "DEFAULT_LIMITS": ".limits", "Limits": ".limits",
    **dict.fromkeys(("Balanced", "Penalty", "balance", "solve_balance"), ".model.design"),
    **dict.fromkeys(("EXAMPLE_BASE", "FloatingBase", "Friction", "Motors", "Payload"), ".model.hardware"),
    "mjcf_string": ".mjcf",
    "Design": ".model.parameter_file", "load_design": ".model.parameter_file",
    "rebalance": ".rebalancing",
    "TABLE_I": ".model.parameters", "Params": ".model.parameters", "load_params": ".model.parameter_file",
    "save_params": ".model.parameter_file",
    "Robot": ".model.robot", "load_robot": ".model.robot",
    "Motion": ".motion", "plan": ".motion",
    "ik_on_plane": ".planning.ik",
    "reach": ".planning.reach",
    "workspace": ".planning.workspace",
    "simulate": ".simulation",
    "SweepResult": ".sweep", "load_space": ".sweep",
}


#: The modules and subpackages, reachable as attributes after ``import zrm_pin`` (``zrm_pin.simulation``).
_SUBMODULES = frozenset({"arm", "bench", "cases", "cli", "cluster", "crosscheck", "errors", "files", "limits", "mjcf",
                         "model", "motion", "planning", "reaction", "rebalancing", "report", "robustness", "show",
                         "simulation", "sweep", "timing"})


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562); ``__version__`` is the installed version."""
    if name == "__version__":
        from importlib.metadata import version

        value: Any = version("zrm_pin")
    elif name == "analytic":
        value = importlib.import_module(".model.analytic", __name__)
    elif name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f".{name}", __name__)
    else:
        raise AttributeError(f"module 'zrm_pin' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__, "__version__"})


__all__ = [
    "Arm",
    "Balanced",
    "ChoiceError",
    "DEFAULT_LIMITS",
    "Design",
    "EXAMPLE_BASE",
    "FloatingBase",
    "Friction",
    "InputFileError",
    "Limits",
    "Motion",
    "Motors",
    "Params",
    "ParamsError",
    "Payload",
    "Penalty",
    "PlanningError",
    "Robot",
    "SimulationError",
    "SweepResult",
    "TABLE_I",
    "TimingError",
    "UrdfError",
    "ViewerError",
    "ZrmError",
    "analytic",
    "balance",
    "ik_on_plane",
    "load_design",
    "load_params",
    "load_robot",
    "load_space",
    "mjcf_string",
    "plan",
    "reach",
    "rebalance",
    "save_params",
    "simulate",
    "solve_balance",
    "workspace",
]
