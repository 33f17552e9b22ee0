"""The spatial arm as a MuJoCo model (MJCF): the 18-link tree of its URDF, its six closures, six motors, gravity.

The tree, frames, inertias and closure points are the URDF's (:mod:`zrm_pin.spatial.urdf`): ``base_link``
welded to the world at O, module 1's links on hinges ``m1_j1`` .. ``m1_j9`` about z, a jointless body
``m2_base_link`` on ``m1_link9`` at O2 (oriented by ``xyaxes``: its z along module 2's axis ``u``), module 2's
links on hinges ``m2_j1`` .. ``m2_j9``. The six closures are ``<equality><connect>`` between sites at the URDF's
points (``<closure>_<link>``), with the planar export's stiff settings (:data:`~zrm_pin.mjcf.SOLREF`,
:data:`~zrm_pin.mjcf.SOLIMP`, Newton to :data:`~zrm_pin.mjcf.TOLERANCE`, RK4 at :data:`~zrm_pin.mjcf.TIMESTEP`).
The motors ``motor1`` .. ``motor6`` drive ``m1_j1..m1_j3, m2_j1..m2_j3`` (``ctrl`` the joint torque [N m]).
Gravity is along -z (or off); contacts are off. The keyframe ``home`` is the home the design was assembled at;
:func:`qpos_order` is MuJoCo's joint order (the file's body order).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from numpy.typing import ArrayLike

from ..mjcf import ITERATIONS, SOLIMP, SOLREF, TIMESTEP, TOLERANCE
from ..model.urdf_writer import SET_COLOURS
from .urdf import MODULES, MOTORS, joint_angles, module_closures, tree

if TYPE_CHECKING:
    from .design import SpatialDesign

__all__ = ["qpos_order", "spatial_mjcf_string"]

#: Standard gravity [m/s^2] of the export when gravity is on (the general layer's).
G0 = 9.81


def _f(x: float) -> str:
    return repr(float(x))


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _bodies(d: SpatialDesign) -> tuple[list[str], list[str]]:
    """Return the nested <body> lines of the 18 links and the joints in the order written."""
    links = {(prefix, link.name): (link, z) for prefix, link, z in tree(d)}
    children: dict[tuple[str, str], list[str]] = {}
    for (prefix, name), (link, _) in links.items():
        children.setdefault((prefix, link.parent), []).append(name)
    sites: dict[str, list[tuple[str, tuple[float, ...]]]] = {}
    for name, a, pa, b, pb in module_closures(d):
        sites.setdefault(a, []).append((f"{name}_{a}", pa))
        sites.setdefault(b, []).append((f"{name}_{b}", pb))
    lines: list[str] = []
    order: list[str] = []

    def body(prefix: str, name: str, depth: int) -> None:
        link, z = links[(prefix, name)]
        pad = "  " * depth
        full = prefix + name
        lo, hi = link.span
        I = link.inertia
        order.append(prefix + link.joint)
        lines.append(f'{pad}<body name="{full}" pos="{_v(link.origin, 0.0, 0.0)}">')
        lines.append(f'{pad}  <joint name="{prefix}{link.joint}"/>')
        lines.append(f'{pad}  <inertial pos="{_v(link.cm, 0.0, z)}" mass="{_f(link.mass)}" '
                     f'diaginertia="{_v(0.01 * I, I, I)}"/>')
        lines.append(f'{pad}  <geom type="box" pos="{_v((lo + hi) / 2, 0.0, z)}" '
                     f'size="{_v((hi - lo) / 2, 0.01, 0.003)}" rgba="{_v(*SET_COLOURS[link.group])}"/>')
        for site, at in sites.get(full, []):
            lines.append(f'{pad}  <site name="{site}" pos="{_v(*at)}"/>')
        if full == f"{MODULES[1]}link9":
            lines.append(f'{pad}  <site name="tip" pos="{_v(-d.module2.l[8], 0.0, 0.0)}"/>')
        if full == f"{MODULES[0]}link9":
            R = d.rotation
            lines.append(f'{pad}  <body name="{MODULES[1]}base_link" pos="{_v(-d.mount, 0.0, d.mount_height)}" '
                         f'xyaxes="{_v(*R[:, 0], *R[:, 1])}">')
            for child in children.get((MODULES[1], "base_link"), []):
                body(MODULES[1], child, depth + 2)
            lines.append(f"{pad}  </body>")
        for child in children.get((prefix, name), []):
            body(prefix, child, depth + 1)
        lines.append(f"{pad}</body>")

    for top in children[(MODULES[0], "base_link")]:
        body(MODULES[0], top, 3)
    return lines, order


def qpos_order(d: SpatialDesign) -> tuple[str, ...]:
    """Return the 18 joints in MuJoCo's qpos order (the order of the file's bodies)."""
    return tuple(_bodies(d)[1])


def spatial_mjcf_string(d: SpatialDesign, home: ArrayLike, gravity: bool = False) -> str:
    """Return the MuJoCo model of the spatial arm (see the module), its keyframe at motor angles ``home`` [rad].

    Args:
        d: The design.
        home: The six motor angles of the keyframe ``home`` [rad].
        gravity: Gravity (9.81 m/s^2 along -z) on, or off (space).
    """
    lines, order = _bodies(d)
    angles = joint_angles(home)
    out = ['<mujoco model="zrm_spatial">',
           "  <!-- the spatial zero-reaction arm, written by zrm_pin; SI units, radians. The 18-joint tree of its",
           "       URDF closed by six <connect> constraints; motors on m1_j1..m1_j3, m2_j1..m2_j3 (ctrl = joint",
           "       torque [N m]); gravity along -z; contacts off. -->",
           '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
           f'  <option timestep="{_f(TIMESTEP)}" gravity="{_v(0.0, 0.0, -G0 if gravity else 0.0)}" integrator="RK4" '
           f'solver="Newton" iterations="{ITERATIONS}" tolerance="{_f(TOLERANCE)}">',
           '    <flag contact="disable"/>',
           "  </option>",
           "  <default>",
           '    <joint type="hinge" axis="0 0 1" limited="false" damping="0" armature="0" frictionloss="0"/>',
           '    <geom contype="0" conaffinity="0" density="0"/>',
           f'    <equality solref="{_v(*SOLREF)}" solimp="{_v(*SOLIMP)}"/>',
           "  </default>",
           "  <worldbody>",
           '    <body name="base_link" pos="0 0 0">',
           '      <geom type="cylinder" size="0.03 0.05" rgba="0.2 0.2 0.2 1"/>',
           *lines,
           "    </body>",
           "  </worldbody>",
           "  <equality>"]
    for name, a, _, b, _ in module_closures(d):
        out.append(f'    <connect name="{name}" site1="{name}_{a}" site2="{name}_{b}"/>')
    out += ["  </equality>", "  <actuator>"]
    for i, joint in enumerate(MOTORS):
        out.append(f'    <motor name="motor{i + 1}" joint="{joint}" gear="1" ctrllimited="false"/>')
    out += ["  </actuator>", "  <keyframe>", f'    <key name="home" qpos="{_v(*(angles[j] for j in order))}"/>',
            "  </keyframe>", "</mujoco>"]
    return "\n".join(out) + "\n"
