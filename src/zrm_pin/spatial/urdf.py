"""The spatial arm as one URDF tree of its 18 links, with its six loop closures declared.

Each module is the planar arm's tree (:func:`~zrm_pin.model.urdf_writer.link_layout`: link frames at the joint
with the parent, x along the link, joints about the frame's z), its names prefixed ``m1_`` or ``m2_``: module 1
under ``base_link`` (``m1_link1`` .. ``m1_link9`` on ``m1_j1`` .. ``m1_j9``), module 2 under ``m2_base_link``,
which a fixed joint ``m2_mount`` puts on ``m1_link9`` at O2, its z axis along module 2's axis ``u``.

Every link frame lies in its module's plane (height 0), so the closures are the planar ones
(:func:`~zrm_pin.model.urdf_writer.closures`, 3-D points at height 0, each joint's axis through them); each
link's inertia sits at its CM, at its layer height along the module's axis (:mod:`zrm_pin.spatial.layers`), as a
bar along x: ``0.01 I, I, I`` about its CM (as the planar URDF), ``I`` the link's inertia about the axis.

What standard tools do not read: ``<zrm_loop_closure>`` and Drake's ``<drake:ball_constraint>`` (the six
closures), ``<zrm_assembly>`` (the tree's angles at :attr:`~zrm_pin.spatial.home.Home.q`, away from every flat
parallelogram), ``<zrm_end_effector>`` (the tip on ``m2_link9``), ``<zrm_gravity direction="0 0 -1"/>`` (gravity
along -z, module 1's axis; the arm's CM stays at O, so its weight loads no joint). The six motors
``m1_j1..m1_j3, m2_j1..m2_j3`` carry ``<transmission>`` elements, which the general layer
(:meth:`~zrm_pin.multibody.Multibody.from_urdf`) reads as its moving joints.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model.urdf_writer import (
    DRAKE_NAMESPACE,
    MECHANISM,
    SET_COLOURS,
    LinkLayout,
    closures,
    link_layout,
    transmissions,
)

if TYPE_CHECKING:
    from .design import SpatialDesign

__all__ = ["MODULES", "MOTORS", "joint_angles", "link_names", "module_closures", "rpy", "spatial_urdf_string", "tree"]

#: The prefixes of the two modules' names.
MODULES = ("m1_", "m2_")

#: The six motors, module 1's then module 2's (their angles are ``q`` of :mod:`zrm_pin.spatial.kinematics`).
MOTORS = ("m1_j1", "m1_j2", "m1_j3", "m2_j1", "m2_j2", "m2_j3")

#: The fixed joint that puts module 2's base on module 1's link 9.
MOUNT_JOINT = "m2_mount"


def _f(x: float) -> str:
    return repr(float(x))


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def tree(d: SpatialDesign) -> list[tuple[str, LinkLayout, float]]:
    """Return the 18 links as ``(prefix, layout, height [m])``, module 1's then module 2's, in link order."""
    out = []
    for prefix, p, z in ((MODULES[0], d.module1, d.heights1), (MODULES[1], d.module2, d.heights2)):
        out += [(prefix, link, float(h)) for link, h in zip(link_layout(p), z, strict=True)]
    return out


def link_names() -> tuple[str, ...]:
    """Return the 18 link names, module 1's then module 2's."""
    return tuple(f"{m}link{i}" for m in MODULES for i in range(1, 10))


def joint_angles(q: ArrayLike) -> dict[str, float]:
    """Return every tree joint's angle [rad] at motor angles ``q`` (6): ``q[set] - q[parent's set]`` per module."""
    q = np.asarray(q, dtype=float)
    out = {}
    for k, prefix in enumerate(MODULES):
        qm = q[3 * k:3 * k + 3]
        for joint, parent, group in MECHANISM.values():
            base = 0.0 if parent is None else qm[MECHANISM[parent][2] - 1]
            out[prefix + joint] = float(qm[group - 1] - base)
    return out


def rpy(R: NDArray[np.float64]) -> tuple[float, float, float]:
    """Return URDF roll, pitch, yaw of a rotation matrix (``R = Rz(yaw) Ry(pitch) Rx(roll)``)."""
    pitch = math.asin(max(-1.0, min(1.0, -float(R[2, 0]))))
    if abs(math.cos(pitch)) > 1e-9:
        return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])
    return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0


def _link_lines(name: str, link: LinkLayout, z: float, group: int) -> list[str]:
    lo, hi = link.span
    I = link.inertia
    rgba = _v(*SET_COLOURS[group])
    return [f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="{_v(link.cm, 0.0, z)}" rpy="0 0 0"/>',
            f'      <mass value="{_f(link.mass)}"/>',
            f'      <inertia ixx="{_f(0.01 * I)}" ixy="0" ixz="0" iyy="{_f(I)}" iyz="0" izz="{_f(I)}"/>',
            "    </inertial>",
            "    <visual>",
            f'      <origin xyz="{_v((lo + hi) / 2, 0.0, z)}" rpy="0 0 0"/>',
            f'      <geometry><box size="{_v(hi - lo, 0.02, 0.006)}"/></geometry>',
            f'      <material name="set{group}"><color rgba="{rgba}"/></material>',
            "    </visual>",
            "  </link>"]


def module_closures(d: SpatialDesign) -> list[tuple[str, str, tuple[float, ...], str, tuple[float, ...]]]:
    """Return the six closures (name, link1, point1 [m], link2, point2 [m]), module 1's then module 2's."""
    out: list[tuple[str, str, tuple[float, ...], str, tuple[float, ...]]] = []
    for prefix, p in ((MODULES[0], d.module1), (MODULES[1], d.module2)):
        out += [(prefix + name, prefix + a, pa, prefix + b, pb) for name, a, pa, b, pb in closures(p)]
    return out


def spatial_urdf_string(d: SpatialDesign, home: ArrayLike) -> str:
    """Return the URDF text of the spatial arm (see the module), assembled at motor angles ``home`` (6) [rad]."""
    loops = module_closures(d)
    out = ['<?xml version="1.0"?>',
           "<!-- the spatial zero-reaction arm (two modules of Papadopoulos and Abu-Abed's kind), written by zrm_pin;",
           "     SI units. READ BEFORE USE: a closed chain written as a tree. The 18 revolute joints m1_j1..m1_j9,",
           "     m2_j1..m2_j9 form a tree; six more revolute joints close its loops (<zrm_loop_closure>, and again",
           "     as Drake's <drake:ball_constraint>); a tool that reads neither simulates an open chain that is not",
           "     this arm. Only m1_j1..m1_j3 and m2_j1..m2_j3 are motors (<transmission>). Gravity is along -z. -->",
           f'<robot name="zrm_spatial" xmlns:drake="{DRAKE_NAMESPACE}">',
           '  <link name="base_link">',
           '    <visual><geometry><cylinder radius="0.03" length="0.1"/></geometry>',
           '      <material name="motor_axis"><color rgba="0.2 0.2 0.2 1"/></material></visual>',
           "  </link>",
           f'  <link name="{MODULES[1]}base_link">',
           f'    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="{_f(0.03 * d.scale)}" '
           f'length="{_f(0.1 * d.scale)}"/></geometry>',
           '      <material name="motor_axis"><color rgba="0.2 0.2 0.2 1"/></material></visual>',
           "  </link>"]
    for prefix, link, z in tree(d):
        out += _link_lines(prefix + link.name, link, z, link.group)
    for prefix, link, _ in tree(d):
        parent = "base_link" if (prefix, link.parent) == (MODULES[0], "base_link") else prefix + link.parent
        out += [f'  <joint name="{prefix}{link.joint}" type="revolute">',
                f'    <parent link="{parent}"/>',
                f'    <child link="{prefix}{link.name}"/>',
                f'    <origin xyz="{_v(link.origin, 0.0, 0.0)}" rpy="0 0 0"/>',
                '    <axis xyz="0 0 1"/>',
                '    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>',
                "  </joint>"]
    out += [f'  <joint name="{MOUNT_JOINT}" type="fixed">',
            f'    <parent link="{MODULES[0]}link9"/>',
            f'    <child link="{MODULES[1]}base_link"/>',
            f'    <origin xyz="{_v(-d.mount, 0.0, d.mount_height)}" rpy="{_v(*rpy(d.rotation))}"/>',
            "  </joint>"]
    for prefix in MODULES:
        for group in (1, 2, 3):
            links = " ".join(prefix + link.name for link in link_layout(d.module1) if link.group == group)
            out.append(f'  <zrm_link_set set="{group}" links="{links}"/>')
    for name, a, pa, b, pb in loops:
        out.append(f'  <zrm_loop_closure name="{name}" link1="{a}" xyz1="{_v(*pa)}" link2="{b}" xyz2="{_v(*pb)}"/>')
    angles = joint_angles(home)
    out.append(f'  <zrm_assembly joints="{" ".join(angles)}" values="{" ".join(repr(v) for v in angles.values())}"/>')
    out.append(f'  <zrm_end_effector link="{MODULES[1]}link9" xyz="{_v(-d.module2.l[8], 0.0, 0.0)}"/>')
    out.append('  <zrm_gravity direction="0 0 -1"/>')
    out += transmissions(MOTORS)
    for name, a, pa, b, pb in loops:
        out += [f"  <drake:ball_constraint>  <!-- closure {name} -->",
                f'    <drake:ball_constraint_body_A name="{a}"/>',
                f'    <drake:ball_constraint_p_AP value="{_v(*pa)}"/>',
                f'    <drake:ball_constraint_body_B name="{b}"/>',
                f'    <drake:ball_constraint_p_BQ value="{_v(*pb)}"/>',
                "  </drake:ball_constraint>"]
    out.append("</robot>")
    return "\n".join(out) + "\n"
