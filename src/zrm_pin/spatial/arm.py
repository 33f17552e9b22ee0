"""The spatial arm as one object: its design, its home, its URDF and MuJoCo models, and what ``zrm design`` prints.

:func:`spatial_arm` designs the arm (:func:`~zrm_pin.spatial.design.design_spatial`) and finds its home
(:func:`~zrm_pin.spatial.home.find_home`); :class:`SpatialArm` writes the URDF (:mod:`zrm_pin.spatial.urdf`,
assembled at home) and the MJCF (:mod:`zrm_pin.spatial.mjcf`), loads the URDF through the general multibody
layer (:meth:`~zrm_pin.multibody.Multibody.from_string`: the six motors move, the twelve passive joints follow
the closures), and summarises the design (:meth:`SpatialArm.summary`, :func:`format_spatial`).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .design import DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE, SpatialDesign, design_spatial
from .home import Home, find_home
from .layers import LAYER_SPACING, centred, cm_coefficients, layer_moments, nominal_heights
from .mjcf import spatial_mjcf_string
from .urdf import spatial_urdf_string

if TYPE_CHECKING:
    from ..multibody import Multibody

__all__ = ["CHECK_CONFIGURATIONS", "CHECK_SPREAD", "SpatialArm", "cm_offsets", "fixed_place_penalty",
           "format_spatial", "paper_layer_moments", "spatial_arm"]

#: Configurations of the CM check ``zrm design --arm spatial`` prints, and how far from home they are drawn:
#: each motor angle uniform within this many radians of home [rad].
CHECK_CONFIGURATIONS = 50
CHECK_SPREAD = 0.3


@dataclass(frozen=True, eq=False)
class SpatialArm:
    """A spatial two-module arm and its home.

    Attributes:
        design: The design.
        home: The home and the reaction-free lines checked around it.
    """

    design: SpatialDesign
    home: Home

    def urdf(self) -> str:
        """The URDF text (18 links, six closures, assembled at home)."""
        return spatial_urdf_string(self.design, self.home.q)

    def mjcf(self, gravity: bool = False) -> str:
        """The MuJoCo model (six ``connect`` closures, six motors; gravity along -z when on)."""
        return spatial_mjcf_string(self.design, self.home.q, gravity)

    @functools.cache  # noqa: B019 - one model per arm and gravity, kept with the arm
    def multibody(self, gravity: bool = False) -> Multibody:
        """The URDF read by the general layer, on a fixed base (gravity 9.81 m/s^2 along -z when on)."""
        from ..multibody import Multibody

        return Multibody.from_string(self.urdf(), gravity=gravity)

    def configuration(self, q: Sequence[float]) -> NDArray[np.float64]:
        """The full configuration of :meth:`multibody` at motor angles ``q`` (6) [rad], the closures followed from
        home."""
        return self.multibody().configuration(np.asarray(q, dtype=float))

    def summary(self, n: int = CHECK_CONFIGURATIONS, seed: int = 0) -> dict[str, Any]:
        """Return what ``zrm design --arm spatial`` prints (JSON-ready, SI units).

        Returns:
            ``home`` (six motor angles [rad]), ``home_tip`` [m], ``home_sigma_square``, ``home_sigma_tip``
            [m/rad], ``reach`` (the ball check), ``design`` (``axis``, ``mount`` [m], ``scale``,
            ``mount_height`` [m], ``module2_mass`` [kg]), ``penalty`` (:meth:`SpatialDesign.penalty`, and
            :func:`fixed_place_penalty` beside it),
            ``layers`` (the heights [m] and each module's ``G_k`` [kg m^2] after the layer balance, and the paper's
            arm's ``G_k`` on the nominal stack), ``check`` (the largest CM offset from O [m] and linear momentum
            per unit motor rate [kg m/rad s^-1... kg m] on ``n`` configurations near home, Pinocchio through
            the general layer).
        """
        d = self.design
        g1, g2 = d.layer_moments()
        cm, momentum = cm_offsets(self, n, seed)
        return {**self.home.as_dict(),
                "design": {"axis": d.axis.tolist(), "mount": d.mount, "scale": d.scale,
                           "mount_height": d.mount_height, "module2_mass": d.mass2, "placement": d.placement},
                "penalty": d.penalty() | fixed_place_penalty(d),
                "layers": {"heights1": d.heights1.tolist(), "heights2": d.heights2.tolist(),
                           "nominal1": d.nominal1.tolist(), "nominal2": d.nominal2.tolist(),
                           "G1": g1.tolist(), "G2": g2.tolist(), "paper_arm_nominal_G": paper_layer_moments().tolist()},
                "check": {"configurations": n, "spread": CHECK_SPREAD, "max_cm_offset": cm,
                          "max_linear_momentum_per_rate": momentum}}


def fixed_place_penalty(d: SpatialDesign) -> dict[str, Any]:
    """Return what the fixed-place re-balancing (:data:`~zrm_pin.spatial.design.PLACEMENTS` ``"fixed"``) would add
    for the same module 2 and mount: ``fixed_place_added_mass`` [kg], or None with ``fixed_place_refusal`` (its
    one line) when those places cannot balance it."""
    from ..errors import ParamsError
    from .design import PLACEMENTS

    try:
        return {"fixed_place_added_mass": PLACEMENTS["fixed"](d.rebalanced.original).added_mass,
                "fixed_place_refusal": None}
    except ParamsError as exc:
        return {"fixed_place_added_mass": None, "fixed_place_refusal": str(exc)}


def cm_offsets(arm: SpatialArm, n: int, seed: int = 0) -> tuple[float, float]:
    """Return the largest distance of the 18 links' CM from O [m], and the largest linear momentum per unit motor
    rate [kg m/rad], over ``n`` configurations within :data:`CHECK_SPREAD` of home (Pinocchio, closures followed)."""
    body = arm.multibody()
    rng = np.random.default_rng(seed)
    cm = momentum = 0.0
    for _ in range(n):
        q = body.configuration(arm.home.q + rng.uniform(-CHECK_SPREAD, CHECK_SPREAD, 6))
        cm = max(cm, float(np.linalg.norm(pin.centerOfMass(body.model, body.data, q))))
        A = pin.computeCentroidalMap(body.model, body.data, q)[:3, 6:] @ body.velocity_map(q)
        momentum = max(momentum, float(np.abs(A).max()))
    return cm, momentum


def paper_layer_moments() -> NDArray[np.float64]:
    """Return ``G_k`` (3,) [kg m^2] of the paper's arm (the exact design) with its links on the nominal stack
    (:func:`~zrm_pin.spatial.layers.nominal_heights`): the in-plane angular momentum the planar model hides is
    ``z x sum_k G_k d/dt e(q_k)``."""
    from ..arm import Arm

    p = Arm.exact().params
    z = nominal_heights(1.0)
    return layer_moments(p.m, z - centred(p.m, z), cm_coefficients(p))


def spatial_arm(axis: Sequence[float] = DEFAULT_AXIS, mount: float = DEFAULT_MOUNT, scale: float = DEFAULT_SCALE,
                placement: str = "least-mass", samples: int = 1500, seed: int = 0) -> SpatialArm:
    """Design the spatial arm and find its home (see the module; the arguments of
    :func:`~zrm_pin.spatial.design.design_spatial`, and the home search's ``samples`` and ``seed``)."""
    d = design_spatial(axis, mount, scale, placement)
    return SpatialArm(d, find_home(d, samples=samples, seed=seed))


def _vec(v: Sequence[float], fmt: str = ".4f") -> str:
    return "(" + ", ".join(f"{x:{fmt}}" for x in v) + ")"


def format_spatial(s: dict[str, Any]) -> str:
    """Return a :meth:`SpatialArm.summary` as the text ``zrm design --arm spatial`` prints."""
    d, pen, lay, r, c = s["design"], s["penalty"], s["layers"], s["reach"], s["check"]
    lines = [f"Spatial arm: module 1 the paper's exact design, module 2 its copy at scale {d['scale']:g} "
             f"({d['module2_mass']:.4f} kg) on link 9 at {d['mount']:g} m from S towards E, "
             f"{d['mount_height']:.4f} m above O",
             f"module 2's axis in link 9's frame {_vec(d['axis'])}",
             f"penalty ({d['placement']} counter-masses on module 1): added {pen['added_mass']:.4f} kg "
             f"({pen['added_per_module2_mass']:.3f} x module 2's mass); total {pen['total_mass']:.4f} kg "
             f"(the paper's arm {pen['paper_arm_mass']:.4f} kg)"]
    for cm in pen["counter_masses"]:
        lines.append(f"  counter-mass on link {cm['link']} at {cm['position']:.4f} m: {cm['mass']:.4f} kg")
    if pen["fixed_place_added_mass"] is None:
        lines.append(f"  (the fixed places of the planar re-balancing cannot balance it: {pen['fixed_place_refusal']})")
    else:
        fixed = pen["fixed_place_added_mass"]
        lines.append(f"  (the fixed places of the planar re-balancing would add {fixed:.4f} kg, "
                     f"{fixed / pen['module2_mass']:.3f} x module 2's mass)")
    lines += [f"module 1's h_ii [kg m^2]: {_vec(pen['h1_before'])} -> {_vec(pen['h1_after'])} "
              f"(sum x {pen['h_sum_ratio']:.3f})",
              f"layers balanced (G_k = sum m_i z_i c_ik): largest height change {pen['height_change'][0]:.4f} m "
              f"(module 1), {pen['height_change'][1]:.4f} m (module 2); G left {_vec(lay['G1'], '.1e')}, "
              f"{_vec(lay['G2'], '.1e')} kg m^2",
              f"  module 1 heights [m]: {_vec(lay['heights1'])}",
              f"  module 2 heights [m]: {_vec(lay['heights2'])}",
              f"the paper's arm on the nominal stack ({100 * LAYER_SPACING:g} cm layers): "
              f"G = {_vec(lay['paper_arm_nominal_G'])} kg m^2, "
              "an in-plane angular momentum the planar model does not see",
              f"home {_vec(s['home'])} rad, tip {_vec(s['home_tip'])} m; smallest singular value of [J; C] "
              f"{s['home_sigma_square']:.4f}",
              f"reaction-free lines of {r['radius']:g} m from home: {r['admissible']} of {r['directions']} "
              f"directions admissible; least singular value {r['min_sigma_square']:.3e}, least parallelogram "
              f"margin {r['min_flat_margin']:.3f} rad, least joint-limit slack {r['min_limit_slack']:.3f} rad"]
    if r["first_failure"]:
        lines.append(f"  NOT every point within {r['radius']:g} m is reachable: {r['first_failure']}")
    lines.append(f"Pinocchio (general layer) on {c['configurations']} configurations within {c['spread']:g} rad of "
                 f"home: max |r_cm| {c['max_cm_offset']:.2e} m, max linear momentum per unit rate "
                 f"{c['max_linear_momentum_per_rate']:.2e} kg m")
    return "\n".join(lines)
