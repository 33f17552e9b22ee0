"""The two-module spatial arm: module 1 (the paper's arm) carrying module 2 (a scaled copy) on link 9.

**Module 1** is the paper's exact design (Table I made exact, :meth:`~zrm_pin.arm.Arm.exact`), its motor axis z
at the base point O. **Module 2** is the same design scaled by ``s`` (:func:`scaled_module`): a copy of every
part, so lengths and CM distances scale by ``s``, masses by ``s^3`` (same materials) and inertias by ``s^5``;
Eq. (10) is homogeneous in that scaling (``A`` scales as the masses, ``r`` as mass times length), so the copy
is exact too and its own CM stays at its base point O2 in every configuration.

**The mount.** O2 is the point of module 1's link 9 at ``mount`` [m] from S towards E (W is ``-l3``, S is 0, E
is ``l9``), at the height :attr:`SpatialDesign.mount_height` along z. Module 2's motor axis is the unit vector
``u`` (``axis``), fixed in link 9's frame (x along link 9 from E towards S, z module 1's axis); its angles are
measured from ``x2``, the part of z perpendicular to ``u`` (:func:`mount_rotation`). An axis along z is refused:
module 2 would then move in planes parallel to module 1's and the tip could not leave a plane.

**Force.** For linear momentum module 2 is a point mass ``M2`` at O2, a point of link 9. Module 1 is re-balanced
for it as for a payload (:func:`~zrm_pin.rebalancing.rebalance`), so the CM of all 18 links stays at O.
:data:`PLACEMENTS` says where the counter-masses go: ``"least-mass"`` (default, :func:`least_mass_placement`,
placed freely) or ``"fixed"`` (the fixed places of :func:`~zrm_pin.rebalancing.rebalance`).

**Layers.** Each module's links sit on their layer heights, balanced (:mod:`zrm_pin.spatial.layers`): module 1's
with M2 at O2's height, module 2's about O2, each height origin at its module's CM, so the system CM is at O
and module 2's at O2 in three dimensions.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import finite, params_error, shown, vector
from ..errors import ParamsError
from ..model.hardware import Payload
from ..model.parameters import Params
from .layers import balance_layers, centred, cm_coefficients, layer_moments, nominal_heights, point_on_link9

if TYPE_CHECKING:
    from ..arm import Arm
    from ..rebalancing import Rebalanced

__all__ = ["DEFAULT_AXIS", "DEFAULT_MOUNT", "DEFAULT_SCALE", "MOUNT_HEIGHT", "PLACEMENTS", "SCALE_RANGE",
           "SpatialDesign", "design_spatial", "least_mass_placement", "mount_rotation", "scaled_module"]

#: Module 2's axis in link 9's frame, the mount on link 9 [m from S towards E] and module 2's scale: the design
#: the search of :mod:`zrm_pin.spatial.search` ranks first (its tests check that it still does).
DEFAULT_AXIS = (1.0, 0.0, 0.0)
DEFAULT_MOUNT = 0.0
DEFAULT_SCALE = 0.4

#: O2's nominal height above module 1's nominal middle layer [m]: a post clearing module 1's stack (top layer 0.04).
MOUNT_HEIGHT = 0.06

#: The scales of module 2 taken (a copy from a twentieth of the size to full size).
SCALE_RANGE = (0.05, 1.0)

#: The links that may carry a counter-mass, and where: anywhere on the link's line within its length of the
#: point its ``lc`` is measured from (:func:`~zrm_pin.model.design.counter_mass_reach`).
COUNTER_MASS_LINKS = (1, 2, 3, 5, 9)

#: Smallest angle between module 2's axis and module 1's [rad] (about 5 degrees).
MIN_AXIS_ANGLE = 0.0875


def scaled_module(p: Params, s: float) -> Params:
    """Return a copy of the links scaled by ``s``: lengths and ``lc`` x s, masses x s^3, inertias x s^5."""
    return replace(p, l=tuple(v * s for v in p.l), m=tuple(v * s**3 for v in p.m), I=tuple(v * s**5 for v in p.I),
                   lc=tuple(v * s for v in p.lc))


def least_mass_placement(arm: Arm) -> Rebalanced:
    """Re-balance a loaded arm by counter-masses of least added mass, each placed anywhere on its link's line within
    the link's length (:func:`~zrm_pin.rebalancing.rebalance` with ``objective="least-mass"``: the exact linear
    programme in the masses and first moments) on :data:`COUNTER_MASS_LINKS`."""
    from ..rebalancing import rebalance

    return rebalance(arm, objective="least-mass", counter_mass_links=COUNTER_MASS_LINKS)


def _fixed_placement(arm: Arm) -> Rebalanced:
    from ..rebalancing import rebalance

    return rebalance(arm)


#: How module 1's counter-masses are placed: name -> the re-balancing it runs on the loaded arm.
PLACEMENTS: dict[str, Callable[[Arm], Rebalanced]] = {"least-mass": least_mass_placement, "fixed": _fixed_placement}


def mount_rotation(axis: ArrayLike) -> NDArray[np.float64]:
    """Return module 2's base frame in link 9's frame (3 x 3, columns ``x2, y2, u``): ``x2`` the part of z
    perpendicular to the unit axis ``u``, ``y2 = u x x2``."""
    u = np.asarray(axis, dtype=float)
    x2 = np.array([0.0, 0.0, 1.0]) - u[2] * u
    x2 /= np.linalg.norm(x2)
    return np.column_stack([x2, np.cross(u, x2), u])


def _axis(axis: object) -> NDArray[np.float64]:
    u = vector(axis, "axis", "-", params_error("axis", axis), size=3, bound=None, what="component")
    n = float(np.linalg.norm(u))
    if not n > 1e-9:
        raise ParamsError("axis", axis, f"axis = {shown(axis)} has zero length; give module 2's motor axis as a "
                          "direction UX UY UZ in link 9's frame, e.g. 1 0 0")
    u = u / n
    if math.hypot(u[0], u[1]) < math.sin(MIN_AXIS_ANGLE):
        raise ParamsError("axis", axis, f"axis = {shown(axis)} lies along module 1's axis z (within "
                          f"{math.degrees(MIN_AXIS_ANGLE):.0f} deg): module 2 would move in planes parallel to "
                          "module 1's and the tip could not leave one; give an axis with a part across z, e.g. 1 0 0")
    return u


def _mount(mount: object, p: Params) -> float:
    s = finite(mount, "mount", params_error("mount", mount))
    w, e = -p.l[2], p.l[8]
    if not w <= s <= e:
        raise ParamsError("mount", mount, f"mount = {shown(mount)} m is off link 9, which runs from W ({w:g} m) "
                          f"through S (0) to E ({e:g} m), measured from S towards E; give a mount within it")
    return s


def _scale(scale: object) -> float:
    s = finite(scale, "module2 scale", params_error("scale", scale))
    lo, hi = SCALE_RANGE
    if not lo <= s <= hi:
        raise ParamsError("scale", scale, f"module-2 scale = {shown(scale)} is outside [{lo:g}, {hi:g}]; give a "
                          "scale of the paper's arm within it")
    return s


@dataclass(frozen=True, eq=False)
class SpatialDesign:
    """The two-module arm (see the module): its two link sets, the mount, the layers and the re-balancing.

    Attributes:
        module1: Module 1's links re-balanced for M2 at O2 (counter-masses lumped; the paper's exact design
            before) [SI].
        module2: Module 2's links, the exact design scaled by :attr:`scale`.
        scale: Module 2's scale [-].
        mount: O2 on link 9, from S towards E [m].
        axis: Module 2's unit motor axis in link 9's frame.
        placement: The name of the counter-mass placement (:data:`PLACEMENTS`).
        rebalanced: Module 1 loaded with M2 and re-balanced (the counter-masses, their masses and the residuals).
        heights1: Module 1's link CM heights along z, from O (the system CM) [m].
        heights2: Module 2's link CM heights along ``u``, from O2 (module 2's CM) [m].
        mount_height: O2's height along z from O [m].
        nominal1: Module 1's nominal stack, in the same origin as :attr:`heights1` [m].
        nominal2: Module 2's nominal stack, in the same origin as :attr:`heights2` [m].
    """

    module1: Params
    module2: Params
    scale: float
    mount: float
    axis: NDArray[np.float64]
    placement: str
    rebalanced: Rebalanced
    heights1: NDArray[np.float64]
    heights2: NDArray[np.float64]
    mount_height: float
    nominal1: NDArray[np.float64]
    nominal2: NDArray[np.float64]

    @property
    def mass2(self) -> float:
        """Module 2's mass M2 [kg]."""
        return float(sum(self.module2.m))

    @property
    def added_mass(self) -> float:
        """The counter-masses module 1 carries for module 2 [kg]."""
        return self.rebalanced.added_mass

    @property
    def total_mass(self) -> float:
        """The mass of the 18 links, counter-masses included [kg]."""
        return float(sum(self.module1.m)) + self.mass2

    @functools.cached_property
    def rotation(self) -> NDArray[np.float64]:
        """Module 2's base frame in link 9's frame (:func:`mount_rotation`; computed once, read-only)."""
        R = mount_rotation(self.axis)
        R.flags.writeable = False
        return R

    @functools.cached_property
    def arm1(self) -> Arm:
        """Module 1 as a planar :class:`~zrm_pin.arm.Arm` carrying M2 at O2 as a point payload."""
        return self.rebalanced.arm

    @functools.cached_property
    def arm2(self) -> Arm:
        """Module 2 as a planar :class:`~zrm_pin.arm.Arm`."""
        from ..arm import Arm

        return Arm(self.module2, name=f"module 2 (scale {self.scale:g})")

    @property
    def h1(self) -> NDArray[np.float64]:
        """Module 1's angular momentum about z per unit motor rate, M2 at O2 included [kg m^2]."""
        return np.asarray(self.arm1.momentum_row, dtype=float)

    @property
    def h2(self) -> NDArray[np.float64]:
        """Module 2's angular momentum about ``u`` per unit motor rate, relative to link 9 [kg m^2]."""
        return np.asarray(self.arm2.momentum_row, dtype=float)

    def layer_moments(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return each module's ``G_k`` (3,) [kg m^2] at the balanced heights (M2 at O2 with module 1)."""
        c1 = np.vstack([cm_coefficients(self.module1), point_on_link9(self.module1, self.mount)])
        g1 = layer_moments([*self.module1.m, self.mass2], [*self.heights1, self.mount_height], c1)
        return g1, layer_moments(self.module2.m, self.heights2, cm_coefficients(self.module2))

    def penalty(self) -> dict[str, Any]:
        """Return what carrying module 2 costs module 1 (JSON-ready, SI).

        Returns:
            ``module2_mass``, ``added_mass`` [kg], ``added_per_module2_mass`` [-], ``total_mass`` [kg] (18 links
            and counter-masses), ``paper_arm_mass`` [kg], ``h1_before``, ``h1_after`` (module 1's ``h_ii``
            without and with M2 and the counter-masses [kg m^2]), ``h_sum_ratio``, ``counter_masses`` (``link``,
            ``position`` [m] measured like its ``lc``, ``mass`` [kg]), ``height_change`` (the largest change of a
            layer height from the nominal stack, per module [m]).
        """
        from ..arm import Arm

        bare = Arm(self.rebalanced.original.params).momentum_row
        r = self.rebalanced
        shift1 = self.heights1 - self.nominal1
        shift2 = self.heights2 - self.nominal2
        return {"module2_mass": self.mass2, "added_mass": self.added_mass,
                "added_per_module2_mass": self.added_mass / self.mass2, "total_mass": self.total_mass,
                "paper_arm_mass": float(sum(r.original.params.m)), "h1_before": [float(v) for v in bare],
                "h1_after": self.h1.tolist(), "h_sum_ratio": float(self.h1.sum() / np.sum(bare)),
                "counter_masses": [{"link": c.link, "position": c.position, "mass": m}
                                   for c, m in zip(r.counter_masses, r.masses, strict=True) if m > 0.0],
                "height_change": [float(np.max(np.abs(shift1))), float(np.max(np.abs(shift2)))]}


def design_spatial(axis: Sequence[float] = DEFAULT_AXIS, mount: float = DEFAULT_MOUNT, scale: float = DEFAULT_SCALE,
                   placement: str = "least-mass") -> SpatialDesign:
    """Design the two-module arm (see the module): module 2 scaled, module 1 re-balanced for it, layers balanced.

    Args:
        axis: Module 2's motor axis in link 9's frame (any length > 0, not along z).
        mount: O2 on link 9 [m], from S towards E, within ``[-l3, l9]`` (W to E).
        scale: Module 2's scale, within :data:`SCALE_RANGE`.
        placement: Where module 1's counter-masses go (:data:`PLACEMENTS`).

    Raises:
        ParamsError: An axis of zero length or along z, a mount off link 9, a scale out of range, an unknown
            placement, or no re-balancing (the message says which condition of Eq. (10) stays unmet).
    """
    from ..arm import Arm
    from ..model.design import solve_balance
    from ..model.parameters import TABLE_I

    if placement not in PLACEMENTS:
        raise ParamsError("placement", placement, f"placement {shown(placement)} is not one of "
                          f"{', '.join(PLACEMENTS)}; choose one")
    u = _axis(axis)
    exact = solve_balance(TABLE_I, near=TABLE_I.lc)
    s_mount = _mount(mount, exact)
    s = _scale(scale)
    p2 = scaled_module(exact, s)
    m2 = float(sum(p2.m))
    loaded = Arm(exact, name="module 1", payload=Payload(m2, 0.0, (exact.l[8] - s_mount, 0.0)))
    r = PLACEMENTS[placement](loaded)
    p1 = r.params
    nominal1 = nominal_heights(1.0)
    z1 = balance_layers(p1, nominal1, [(m2, MOUNT_HEIGHT, point_on_link9(p1, s_mount))])
    shift1 = centred([*p1.m, m2], [*z1, MOUNT_HEIGHT])
    nominal2 = nominal_heights(s)
    z2 = balance_layers(p2, nominal2)
    shift2 = centred(p2.m, z2)
    return SpatialDesign(p1, p2, s, s_mount, u, placement, r, z1 - shift1, z2 - shift2, MOUNT_HEIGHT - shift1,
                         nominal1 - shift1, nominal2 - shift2)
