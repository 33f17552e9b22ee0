"""The spatial zero-reaction arm: two planar modules of the paper's kind in series, with tip lines in 3-D that
push nothing into the base (see ``docs/spatial.md``).

* :mod:`~zrm_pin.spatial.layers`: the layer heights of a module's links and the layer balance;
* :mod:`~zrm_pin.spatial.design`: the two-module design (module 2 scaled, module 1 re-balanced for it);
* :mod:`~zrm_pin.spatial.kinematics`: the tip, its Jacobian, the reaction-free rows and the conditioning;
"""
