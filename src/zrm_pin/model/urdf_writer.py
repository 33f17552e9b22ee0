"""The URDF of the 9-link manipulator: the mechanism's tree as the files write it, and the URDF text of it.

The mechanism has twelve revolute joints; a URDF can hold only a tree, so the
file keeps nine of them (``j1`` .. ``j9``, each named after its child link)
and declares the other three as loop closures in elements that standard
parsers ignore::

    <zrm_link_set set="1" links="link1 link4 link6"/>
    <zrm_loop_closure name="R" link1="link4" xyz1="0.5 0 0" link2="link5" xyz2="0.18 0 0"/>
    <zrm_end_effector link="link9" xyz="-0.3 0 0"/>

A link set shares one absolute angle (``q1``, ``q2`` or ``q3``); with them a
tree joint's angle is ``q[set(child)] - q[set(parent)]``. A closure says that
the point ``xyz1`` of ``link1`` and the point ``xyz2`` of ``link2`` (in each
link's frame [m]) coincide. Link frames sit at the link's joint with the parent,
x along the link; every link's inertia sits at its CM of
``shared/notes/mechanism.md``. Motion is in the x-y plane, joints about z.

For the standard tools (check_urdf, urdf_parser_py, yourdfpy, Pinocchio, MuJoCo, Drake), which see only the
tree, the file also says what they would miss, where they or their reader look:

* a comment at the top: the file is a closed chain written as a tree, which joints are motors, where gravity
  points;
* ``<transmission>`` elements (ROS ``transmission_interface/SimpleTransmission``, ``EffortJointInterface``) on
  the motors ``j1``, ``j2``, ``j3`` only, ``mechanicalReduction`` the gear ratio (1 for direct drive), with
  Drake's ``drake:rotor_inertia`` and ``drake:gear_ratio`` when the arm has motors;
* ``<zrm_gravity direction="0 -1 0"/>``: gravity along -y, in the plane (its magnitude is the parameter
  set's ``g``, not part of the file); a tool's default -z is along the hinge axes, where the arm feels none;
* the closures a second time as Drake's ``<drake:ball_constraint>`` (namespace :data:`DRAKE_NAMESPACE`),
  which Drake's parser turns into constraints and the other tools ignore.

:func:`link_layout` and :func:`closures` are the tree and the closures the URDF and the MJCF export
(:mod:`zrm_pin.mjcf`) both write; :mod:`zrm_pin.model.urdf` reads the file back and checks it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .hardware import Motors
from .parameters import Params

__all__ = [
    "CLOSED_PAIRS",
    "DRAKE_NAMESPACE",
    "MECHANISM",
    "MOTORS",
    "SET_COLOURS",
    "LinkLayout",
    "closures",
    "link_layout",
    "transmissions",
    "urdf_string",
]

#: The XML namespace of Drake's URDF extensions (``drake:ball_constraint``, ``drake:rotor_inertia``).
DRAKE_NAMESPACE = "http://drake.mit.edu"

#: Colours (RGBA) of the three link sets, used by the URDF and the viewer.
SET_COLOURS = {1: (0.85, 0.33, 0.10, 1.0), 2: (0.13, 0.55, 0.13, 1.0), 3: (0.12, 0.35, 0.80, 1.0)}

#: Link -> (parent link, set of the link, joint origin on the parent's x axis as a function of l).
_TREE = {
    "link1": ("base_link", 1, lambda l: 0.0),
    "link2": ("base_link", 2, lambda l: 0.0),
    "link3": ("base_link", 3, lambda l: 0.0),
    "link4": ("link2", 1, lambda l: l[1]),  # Q = l2 e(q2)
    "link5": ("link1", 2, lambda l: l[0]),  # P = l1 e(q1)
    "link6": ("link3", 1, lambda l: l[2]),  # T = l3 e(q3)
    "link7": ("link1", 3, lambda l: l[0]),  # P
    "link8": ("link7", 2, lambda l: l[2]),  # U = P + l3 e(q3)
    "link9": ("link5", 3, lambda l: -l[4]),  # S = P - l5 e(q2)
}

#: CM of link i on its own x axis [m] = sign_i * lc_i (see the mechanism notes).
_CM_SIGN = (1, 1, 1, 1, -1, 1, 1, -1, -1)


def _span(p: Params, i: int) -> tuple[float, float]:
    """Return the extent of link i+1 along its x axis [m] (joint points and CM)."""
    l = p.l
    points = {
        0: (0.0, l[0]), 1: (0.0, l[1]), 2: (0.0, l[2]), 3: (0.0, l[0]), 4: (-l[4], l[1]),
        5: (0.0, l[0]), 6: (0.0, l[2]), 7: (-l[4], 0.0), 8: (-l[8], l[2]),
    }[i]
    cm = _CM_SIGN[i] * p.lc[i]
    return min(*points, cm), max(*points, cm)


#: The loop closures: name, link1 and the x of its point, link2 and the x of its point (functions of l) [m].
_CLOSURE_POINTS = (
    ("R", "link4", lambda l: l[0], "link5", lambda l: l[1]),
    ("U", "link6", lambda l: l[0], "link7", lambda l: l[2]),
    ("W", "link8", lambda l: -l[4], "link9", lambda l: l[2]),
)


def closures(p: Params) -> list[tuple[str, str, tuple[float, float, float], str, tuple[float, float, float]]]:
    """Return the three loop closures (name, link1, point1, link2, point2) [m]."""
    return [(name, a, (xa(p.l), 0.0, 0.0), b, (xb(p.l), 0.0, 0.0)) for name, a, xa, b, xb in _CLOSURE_POINTS]


@dataclass(frozen=True)
class LinkLayout:
    """One moving link of the tree as the URDF and the MJCF export write it (link frame at its joint, x along it).

    Attributes:
        name: ``link1`` .. ``link9``.
        joint: Its tree joint ``j1`` .. ``j9`` (revolute about z).
        parent: The parent link (``base_link`` for the motor links).
        group: Its link set 1, 2 or 3 (its absolute angle ``q[group - 1]``).
        parent_group: The parent's link set, 0 for the base (the joint's angle is ``q[group-1] - q[parent_group-1]``).
        origin: The joint on the parent's x axis [m].
        cm: The CM on the link's x axis [m].
        mass: [kg].
        inertia: About z at the CM [kg m^2].
        span: The link's extent along its x axis (joint points and CM) [m].
    """

    name: str
    joint: str
    parent: str
    group: int
    parent_group: int
    origin: float
    cm: float
    mass: float
    inertia: float
    span: tuple[float, float]


def link_layout(p: Params) -> tuple[LinkLayout, ...]:
    """Return the nine moving links of a parameter set, link1 .. link9 (see :class:`LinkLayout`)."""
    out = []
    for i in range(9):
        name = f"link{i + 1}"
        parent, group, at = _TREE[name]
        parent_group = 0 if parent == "base_link" else _TREE[parent][1]
        out.append(LinkLayout(name, f"j{i + 1}", parent, group, parent_group, float(at(p.l)),
                              float(_CM_SIGN[i] * p.lc[i]), float(p.m[i]), float(p.I[i]), _span(p, i)))
    return tuple(out)


def _f(x: float) -> str:
    return repr(float(x))


def _header(p: Params) -> list[str]:
    """Return the comment that tells a reader of the file what standard tools do not see in it."""
    loops = [f"         {name}: the point ({_f(pa[0])}, 0, 0) of {a} is the point ({_f(pb[0])}, 0, 0) of {b},"
             for name, a, pa, b, pb in closures(p)]
    return ["<!-- zero-reaction manipulator (Papadopoulos and Abu-Abed), written by zrm_pin; SI units -->",
            "<!-- READ BEFORE USE. This file is a closed chain written as a tree:",
            "     * the nine revolute joints j1..j9 form a tree; the mechanism has three more revolute joints,",
            "       the loop closures (points in each link's frame [m], joints about z):",
            *loops,
            "       declared as <zrm_loop_closure> and as Drake's <drake:ball_constraint>; a tool that reads neither",
            "       simulates an open chain that is not this arm;",
            "     * only j1, j2, j3 (the three motors on the base axis at O) are actuated: see the <transmission>",
            "       elements; j4..j9 are passive;",
            "     * gravity is along -y, in the plane of motion (<zrm_gravity>; its magnitude is the parameter",
            "       set's g), not a tool's usual -z: along z (the hinge axes) the arm feels no gravity at all;",
            "     * the command `zrm export` writes a MuJoCo model (MJCF) with all of this. -->"]


def transmissions(joints: tuple[str, ...], motors: Motors | None = None) -> list[str]:
    """Return the <transmission> lines of motors on ``joints`` (ROS transmission_interface; with ``motors``, one per
    joint, Drake's rotor terms and the gear ratio as the mechanical reduction, else direct drive)."""
    out = []
    for i, joint in enumerate(joints):
        n = 1.0 if motors is None else motors.gear_ratio[i]
        rotor = [] if motors is None else [
            f'      <drake:rotor_inertia value="{_f(motors.rotor_inertia[i])}"/>',
            f'      <drake:gear_ratio value="{_f(n)}"/>']
        out += [f'  <transmission name="transmission{i + 1}">',
                "    <type>transmission_interface/SimpleTransmission</type>",
                f'    <joint name="{joint}">',
                "      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>",
                "    </joint>",
                f'    <actuator name="motor{i + 1}">',
                f"      <mechanicalReduction>{_f(n)}</mechanicalReduction>",
                *rotor,
                "    </actuator>",
                "  </transmission>"]
    return out


def urdf_string(p: Params, *, motors: Motors | None = None) -> str:
    """Return the URDF text of the manipulator for a parameter set.

    Args:
        p: The parameter set.
        motors: The motors' rotors and gears, or None (direct drive): each <transmission>'s
            ``mechanicalReduction`` is the gear ratio (1 without), and Drake's ``drake:rotor_inertia`` and
            ``drake:gear_ratio`` are written when given.
    """
    out = ['<?xml version="1.0"?>',
           *_header(p),
           f'<robot name="zrm" xmlns:drake="{DRAKE_NAMESPACE}">',
           '  <link name="base_link">',
           '    <visual><geometry><cylinder radius="0.03" length="0.08"/></geometry>',
           '      <material name="motor_axis"><color rgba="0.2 0.2 0.2 1"/></material></visual>',
           "  </link>"]
    for i in range(9):
        name = f"link{i + 1}"
        _, group, _ = _TREE[name]
        lo, hi = _span(p, i)
        width = 0.02
        z = 0.012 * (group - 2)  # the three sets on three layers, for the eye only
        cm = _CM_SIGN[i] * p.lc[i]
        rgba = " ".join(_f(c) for c in SET_COLOURS[group])
        I = p.I[i]
        out += [
            f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="{_f(cm)} 0 0" rpy="0 0 0"/>',
            f'      <mass value="{_f(p.m[i])}"/>',
            f'      <inertia ixx="{_f(0.01 * I)}" ixy="0" ixz="0" iyy="{_f(I)}" iyz="0" izz="{_f(I)}"/>',
            "    </inertial>",
            "    <visual>",
            f'      <origin xyz="{_f((lo + hi) / 2)} 0 {_f(z)}" rpy="0 0 0"/>',
            f'      <geometry><box size="{_f(hi - lo)} {_f(width)} 0.008"/></geometry>',
            f'      <material name="set{group}"><color rgba="{rgba}"/></material>',
            "    </visual>",
            "  </link>",
        ]
    for i in range(9):
        child = f"link{i + 1}"
        parent, _, at = _TREE[child]
        out += [
            f'  <joint name="j{i + 1}" type="revolute">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            f'    <origin xyz="{_f(at(p.l))} 0 0" rpy="0 0 0"/>',
            '    <axis xyz="0 0 1"/>',
            '    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>',
            "  </joint>",
        ]
    for group in (1, 2, 3):
        links = " ".join(n for n, (_, s, _) in _TREE.items() if s == group)
        out.append(f'  <zrm_link_set set="{group}" links="{links}"/>')
    for name, a, pa, b, pb in closures(p):
        out.append(
            f'  <zrm_loop_closure name="{name}" link1="{a}" xyz1="{" ".join(_f(v) for v in pa)}" '
            f'link2="{b}" xyz2="{" ".join(_f(v) for v in pb)}"/>'
        )
    out.append(_assembly())
    out.append(f'  <zrm_end_effector link="link9" xyz="{_f(-p.l[8])} 0.0 0.0"/>')
    out.append('  <zrm_gravity direction="0 -1 0"/>')
    out += transmissions(MOTORS, motors)
    for name, a, pa, b, pb in closures(p):
        out += [f"  <drake:ball_constraint>  <!-- closure {name} -->",
                f'    <drake:ball_constraint_body_A name="{a}"/>',
                f'    <drake:ball_constraint_p_AP value="{" ".join(_f(v) for v in pa)}"/>',
                f'    <drake:ball_constraint_body_B name="{b}"/>',
                f'    <drake:ball_constraint_p_BQ value="{" ".join(_f(v) for v in pb)}"/>',
                "  </drake:ball_constraint>"]
    out.append("</robot>")
    return "\n".join(out) + "\n"


#: Where the written file says the closed chain is assembled (motor angles q1, q2, q3 [rad], the link sets 120
#: degrees apart): a configuration away from the closures' singular (flat) ones, such as q = 0, where a
#: parallelogram can also close crossed; a general reader follows the closures from it.
ASSEMBLY_Q = (0.0, 2.0943951023931953, 4.1887902047863905)


def _assembly() -> str:
    """The ``<zrm_assembly>`` line: every tree joint's angle at :data:`ASSEMBLY_Q` (``q[set] - q[parent's set]``)."""
    names, values = [], []
    for child, (parent, group, _) in _TREE.items():
        parent_group = 0 if parent == "base_link" else _TREE[parent][1]
        names.append(f"j{child.removeprefix('link')}")
        values.append(ASSEMBLY_Q[group - 1] - (ASSEMBLY_Q[parent_group - 1] if parent_group else 0.0))
    return f'  <zrm_assembly joints="{" ".join(names)}" values="{" ".join(repr(v) for v in values)}"/>'


#: The nine moving links: link -> (its tree joint, its parent link or None for the base, its link set).
MECHANISM = {child: (f"j{child.removeprefix('link')}", None if parent == "base_link" else parent, group)
             for child, (parent, group, _) in _TREE.items()}

#: The tree joints of the motors, driving q1, q2 and q3 (on the base axis at O).
MOTORS = ("j1", "j2", "j3")

#: The pairs of links each loop closure joins (R, U and W), once each.
CLOSED_PAIRS = tuple(frozenset((a, b)) for _, a, _, b, _ in _CLOSURE_POINTS)
