"""The spatial zero-reaction arm: two planar modules of the paper's kind in series, with tip lines in 3-D that
push nothing into the base (see ``docs/spatial.md``).

* :mod:`~zrm_pin.spatial.layers`: the layer heights of a module's links and the layer balance;
* :mod:`~zrm_pin.spatial.design`: the two-module design (module 2 scaled, module 1 re-balanced for it, the layers);
* :mod:`~zrm_pin.spatial.kinematics`: the tip, its Jacobian, the reaction-free rows and the conditioning;
* :mod:`~zrm_pin.spatial.home`: reaction-free tip lines, the ball check around a home and the home search;
* :mod:`~zrm_pin.spatial.search`: the design search over axes, mounts and scales;
* :mod:`~zrm_pin.spatial.plan`: a timed straight tip line (reaction-free or least-norm), its base wrench measured
  by the general layer, its samples as CSV for a replay;
* :mod:`~zrm_pin.spatial.simulate`: that line in closed loop on the URDF through the general layer, on a held base
  or a floating spacecraft, under the reaction-free law (on the structural rows) or plain computed torque;
* :mod:`~zrm_pin.spatial.replay`: a planned line's CSV replayed in MuJoCo on the export (closures, CM, momentum);
* :mod:`~zrm_pin.spatial.urdf`, :mod:`~zrm_pin.spatial.mjcf`, :mod:`~zrm_pin.spatial.design_file`: the URDF tree
  of the 18 links with six closures, the MuJoCo model, the design as TOML;
* :mod:`~zrm_pin.spatial.arm`: :func:`spatial_arm` -> :class:`SpatialArm` (design and home, its models, loaded
  through the general multibody layer, and what ``zrm design --arm spatial`` prints).
"""

from __future__ import annotations

from .arm import SpatialArm, spatial_arm
from .design import SpatialDesign, design_spatial
from .replay import mujoco_replay
from .simulate import SpatialSimulation, simulate_spatial

__all__ = ["SpatialArm", "SpatialDesign", "SpatialSimulation", "design_spatial", "mujoco_replay", "simulate_spatial",
           "spatial_arm"]
