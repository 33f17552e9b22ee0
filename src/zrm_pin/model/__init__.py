"""The model of the arm: its parameters, the balancing design, the paper's equations and the Pinocchio model.

* :mod:`~zrm_pin.model.parameters`: :class:`Params` (lengths, masses, inertias, CM distances, gravity; SI),
  Table I, the bounds of every value;
* :mod:`~zrm_pin.model.design` (a package): Eq. (10), the CM distances that balance the arm, the design
  objectives and the balancing penalty;
* :mod:`~zrm_pin.model.parameter_file`: the TOML parameter files, read and written (a missing ``lc`` designed);
* :mod:`~zrm_pin.model.hardware`: the real arm's payload, motors, friction, and a floating base;
* :mod:`~zrm_pin.model.analytic`: Appendix A, the closed-form dynamics (the independent reference);
* :mod:`~zrm_pin.model.urdf_writer`: the mechanism's tree as the files write it, and its URDF text;
* :mod:`~zrm_pin.model.urdf`: the safe, checking URDF reader (it also gives the writer's names);
* :mod:`~zrm_pin.model.robot` (a package): the Pinocchio model, a URDF tree with three loop closures, and its
  check of a design;
* :mod:`~zrm_pin.model.floating`: the same on a free-floating planar base (a satellite).

What takes an :class:`~zrm_pin.arm.Arm` stands above it: :mod:`zrm_pin.rebalancing` (a loaded arm re-balanced)
and :mod:`zrm_pin.mjcf` (the MuJoCo model of the arm).
"""
