"""Design sweeps (``zrm sweep``): many designs of a space evaluated on Dask, their table and Pareto fronts.

* :mod:`zrm_pin.sweep.design_space`: the design variables, what every design is measured on, the seeded Sobol
  draws and a draw's parameter set;
* :mod:`zrm_pin.sweep.space`: the space file (the variables' ranges, the base design, the reference motion,
  the limits), read into a :class:`Space`;
* :mod:`zrm_pin.sweep.evaluate`: one design's balance, penalty, workspace area and motion time;
* :mod:`zrm_pin.sweep.pareto`: the Pareto fronts;
* :mod:`zrm_pin.sweep.shortcut`: which designs need their converged area (those that can reach a front);
* :mod:`zrm_pin.sweep.run`: :func:`sweep`, the designs evaluated on the engine;
* :mod:`zrm_pin.sweep.result`: its :class:`SweepResult`, the table, the fronts and the folder it writes.

The engine is :class:`zrm_pin.cluster.Engine`.
"""

from __future__ import annotations

from .pareto import dominated_by, pareto_front
from .result import FRONTS, SweepResult
from .run import sweep
from .space import Space, SweepError, load_space, parse_space

__all__ = ["FRONTS", "Space", "SweepError", "SweepResult", "dominated_by", "load_space", "pareto_front",
           "parse_space", "sweep"]
