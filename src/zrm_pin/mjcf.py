"""The arm as a MuJoCo model (MJCF): the nine-link tree, its three loop closures, the motors and gravity.

:func:`mjcf_string` writes the model of an :class:`~zrm_pin.arm.Arm` (any parameter set, with its payload and
motors) that MuJoCo loads as it is (``mujoco.MjModel.from_xml_string``); :func:`write_mjcf` writes it to a
file, :func:`load_mujoco` compiles it. What the file holds, and the conventions chosen:

* **The tree** is the URDF's (:mod:`zrm_pin.model.urdf`, :func:`~zrm_pin.model.urdf.link_layout`): a static
  ``base_link`` (welded to the world, its frame at the motor axis O) and the nine links ``link1`` .. ``link9``
  on hinges ``j1`` .. ``j9`` about z, each link's frame at its joint with x along it, each inertia at its CM
  (``diaginertia`` as the URDF's: ``0.01 I, I, I``). qpos 0 is the flat pose with every link along x (the
  closures hold there); the keyframe ``home`` is a configuration away from every flat parallelogram.
  :data:`JOINTS` is the order of qpos (MuJoCo numbers joints in the file's body order) and :func:`qpos_map`
  the linear map ``qpos = map @ q`` from the three absolute angles.
* **The closures** are ``<equality><connect site1 site2>`` at the points the URDF declares (sites
  ``R_link4`` / ``R_link5``, ``U_link6`` / ``U_link7``, ``W_link8`` / ``W_link9``). MuJoCo's constraints are
  soft: :data:`SOLREF` and :data:`SOLIMP` make them stiff (a time constant of two steps, the impedance
  MuJoCo's largest, 0.9999) and the solver (Newton, :data:`TOLERANCE`) converges each step. Measured on the
  paper's Cartesian motion replayed open loop (:mod:`zrm_pin.crosscheck` measures it on every run): with
  MuJoCo's defaults (solref 0.02, solimp 0.9 0.95, Euler) the loops open by about 8e-5 m and the motor angles
  leave zrm_pin's by about 9e-4 rad; with solref 0.002 alone, 8e-7 m; with these settings, about 7e-10 m and
  7e-9 rad. The integrator is RK4 at :data:`TIMESTEP`, the step of zrm_pin's own loop: MuJoCo's Euler or
  implicitfast at 1 ms leave the same gap but drift by about 6e-4 rad (first order in the step).
* **The motors** are ``<motor>`` actuators ``motor1`` .. ``motor3`` on ``j1`` .. ``j3``, gear 1, no control
  limit: ``ctrl`` is the joint torque zrm_pin computes (:meth:`~zrm_pin.model.robot.Robot.inverse_dynamics`,
  the simulation's ``tau``), rotors' reflected inertia included.
* **Rotors with gears** are explicit bodies ``rotor1`` .. ``rotor3`` on the base (at O, inertia ``J`` about
  the axis, the negligible mass :data:`ROTOR_MASS` on the axis) on hinges ``r1`` .. ``r3``, coupled to the
  motor joints by ``<equality><joint joint1="ri" joint2="ji" polycoef="0 N 0 0 0">`` (the rotor turns ``N``
  times the joint). Chosen over an ``armature`` because an armature gives the joint the reflected inertia
  ``J N^2`` but carries no angular momentum, while the rotor's momentum ``J N qd`` about the base axis is
  what moves the reactionless plane (:mod:`zrm_pin.arm`): with bodies, MuJoCo's own momentum and base
  reaction carry it, and a user sees the rotors spin. (zrm_pin's Pinocchio model gets the same two numbers
  another way, a ``J N`` disc on the link plus an armature ``J N (N - 1)``; the tests check that the two
  agree.) The price: the coupling is a soft constraint too, and the base moment MuJoCo reports carries its
  error, about 1e-5 N m in the first step from rest and 1e-6 N m along a motion for rotors of 1e-5 to
  3e-5 kg m^2 geared 30 to 80 (a millionth of a non-reactionless motion's peak). Only motors whose rotor has
  inertia get a body; an arm without motors has none.
* **The payload** is a jointless body ``payload`` on ``link9`` at the end effector plus its offset (a thin
  disc: its inertia about z, half of it about x and y, as in :mod:`zrm_pin.model.robot`).
* **Gravity** is along -y, the arm's plane, with the arm's magnitude (``0 0 0`` for an arm in space), not
  MuJoCo's default -z (the hinge axes, along which the arm would feel none).
* **Friction** (when the arm has it): the viscous coefficient as the joint's ``damping`` and the Coulomb torque
  as its ``frictionloss`` (MuJoCo's dry-friction constraint, not zrm_pin's smooth sign ``tanh(qd / eps)``: the
  two differ near rest).
* **Contacts** are off (``<flag contact="disable"/>`` and geoms that collide with nothing): the nine links
  overlap in the plane by design; the geoms are boxes for the eye, on three layers, and carry no mass.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .arm import an_arm
from .errors import ParamsError
from .model.urdf import SET_COLOURS, closures, link_layout

if TYPE_CHECKING:
    from .arm import Arm

__all__ = ["HOME_Q", "JOINTS", "SOLIMP", "SOLREF", "TIMESTEP", "TOLERANCE", "load_mujoco", "mjcf_string",
           "qpos_map", "write_mjcf"]

#: The simulation step of the export [s]: zrm_pin's control period (a torque held over a period is one step).
TIMESTEP = 1e-3

#: The equality constraints' solref (time constant [s], damping ratio) and solimp (MuJoCo's stiffest).
SOLREF = (2 * TIMESTEP, 1.0)
SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)

#: The constraint solver's tolerance and iterations.
TOLERANCE = 1e-12
ITERATIONS = 200

#: The configuration of the ``home`` keyframe [rad]: alpha1 = 1.1, alpha2 = 1.1 rad, inside the default limits
#: with every parallelogram far from flat.
HOME_Q = (0.9, 2.0, -0.04)

#: The nine tree joints in the order of the link tree as written (MuJoCo's qpos order; rotors follow).
JOINTS = ("j1", "j5", "j9", "j7", "j8", "j2", "j4", "j3", "j6")

#: A rotor body's mass [kg]: MuJoCo refuses a massless moving body; the rotor's CM is on the axis at O, so its
#: mass changes no torque and no moment, only the base's static force (by 1e-8 N).
ROTOR_MASS = 1e-9

#: Rotor joints, in the order of the motors.
ROTOR_JOINTS = ("r1", "r2", "r3")


def _rotors(arm: Arm) -> list[int]:
    """Return the motors (0, 1, 2) whose rotor has inertia: each is a body (a rotor of none changes nothing)."""
    return [] if arm.motors is None else [i for i, J in enumerate(arm.motors.rotor_inertia) if J > 0.0]


def _friction(arm: Arm, i: int) -> str:
    """Return the joint attributes of the arm's friction at tree joint ``j{i+1}`` (none without friction)."""
    fr = arm.friction
    if fr is None:
        return ""
    return f' damping="{_f(fr.viscous[i])}" frictionloss="{_f(fr.coulomb[i])}"'


def _f(x: float) -> str:
    return repr(float(x))


def _v(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


def _tree_lines(arm: Arm) -> list[str]:
    """Return the nested <body> elements of the nine links, with their sites and the payload."""
    layout = {link.name: link for link in link_layout(arm.params)}
    children: dict[str, list[str]] = {}
    for link in layout.values():
        children.setdefault(link.parent, []).append(link.name)
    sites: dict[str, list[tuple[str, tuple[float, float, float]]]] = {}
    for name, a, pa, b, pb in closures(arm.params):
        sites.setdefault(a, []).append((f"{name}_{a}", pa))
        sites.setdefault(b, []).append((f"{name}_{b}", pb))
    tip_x = -arm.params.l[8]
    lines: list[str] = []

    def body(name: str, depth: int) -> None:
        link = layout[name]
        pad = "  " * depth
        lo, hi = link.span
        I = link.inertia
        rgba = _v(*SET_COLOURS[link.group])
        lines.append(f'{pad}<body name="{name}" pos="{_v(link.origin, 0.0, 0.0)}">')
        lines.append(f'{pad}  <joint name="{link.joint}"{_friction(arm, int(link.joint[1:]) - 1)}/>')
        lines.append(f'{pad}  <inertial pos="{_v(link.cm, 0.0, 0.0)}" mass="{_f(link.mass)}" '
                     f'diaginertia="{_v(0.01 * I, I, I)}"/>')
        lines.append(f'{pad}  <geom type="box" pos="{_v((lo + hi) / 2, 0.0, 0.012 * (link.group - 2))}" '
                     f'size="{_v((hi - lo) / 2, 0.01, 0.004)}" rgba="{rgba}"/>')
        for site, at in sites.get(name, []):
            lines.append(f'{pad}  <site name="{site}" pos="{_v(*at)}"/>')
        if name == "link9":
            lines.append(f'{pad}  <site name="end_effector" pos="{_v(tip_x, 0.0, 0.0)}"/>')
            if arm.payload is not None:
                pl = arm.payload
                at = (tip_x + pl.offset[0], pl.offset[1], 0.0)
                lines.append(f'{pad}  <body name="payload" pos="{_v(*at)}">')
                lines.append(f'{pad}    <inertial pos="0 0 0" mass="{_f(pl.mass)}" '
                             f'diaginertia="{_v(pl.inertia / 2, pl.inertia / 2, pl.inertia)}"/>')
                lines.append(f'{pad}  </body>')
        for child in children.get(name, []):
            body(child, depth + 1)
        lines.append(f"{pad}</body>")

    for top in children["base_link"]:
        body(top, 3)
    return lines


def qpos_map(arm: Arm) -> NDArray[np.float64]:
    """Return the map from the absolute angles ``q`` [rad] to the export's qpos [rad], ``qpos = map @ q``.

    Rows in :data:`JOINTS` order (a tree joint's angle is the difference of its link's and its parent's absolute
    angles), then one row per rotor (``N_i q_i``) when the arm has motors. Shape (9, 3) or (12, 3).
    """
    an_arm(arm, "qpos_map")
    layout = {link.joint: link for link in link_layout(arm.params)}
    rows = []
    for joint in JOINTS:
        row = np.zeros(3)
        row[layout[joint].group - 1] += 1.0
        if layout[joint].parent_group:
            row[layout[joint].parent_group - 1] -= 1.0
        rows.append(row)
    for i in _rotors(arm):
        row = np.zeros(3)
        row[i] = arm.motors.gear_ratio[i]  # type: ignore[union-attr]
        rows.append(row)
    return np.array(rows)


def mjcf_string(arm: Arm) -> str:
    """Return the MuJoCo model (MJCF text) of an arm: tree, closures, motors, rotors, payload, gravity.

    See the module notes for the conventions. SI units, angles in radians.

    Raises:
        PlanningError: ``arm`` is not an :class:`~zrm_pin.arm.Arm`.
        ParamsError: The arm is on a floating base (the export models the fixed base only).
    """
    an_arm(arm, "mjcf_string")
    base = getattr(arm, "base", None)
    if base is not None:
        raise ParamsError("base", base, "the MuJoCo export models the arm on a fixed base, not a floating one; "
                          "export arm.with_base(None)")
    p = arm.params
    motors = arm.motors
    solref, solimp = _v(*SOLREF), _v(*SOLIMP)
    out = ['<mujoco model="zrm">',
           "  <!-- zero-reaction manipulator (Papadopoulos and Abu-Abed), written by zrm_pin; SI units, radians.",
           "       The nine-joint tree of urdf/zrm.urdf closed by three <connect> constraints (R, U, W); motors on",
           "       j1..j3 (ctrl = joint torque [N m]); gravity along -y, the arm's plane; contacts off. -->",
           '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
           f'  <option timestep="{_f(TIMESTEP)}" gravity="{_v(0.0, -p.g, 0.0)}" integrator="RK4" solver="Newton" '
           f'iterations="{ITERATIONS}" tolerance="{_f(TOLERANCE)}">',
           '    <flag contact="disable"/>',
           "  </option>",
           "  <default>",
           '    <joint type="hinge" axis="0 0 1" limited="false" damping="0" armature="0" frictionloss="0"/>',
           '    <geom contype="0" conaffinity="0" density="0"/>',
           f'    <equality solref="{solref}" solimp="{solimp}"/>',
           "  </default>",
           "  <worldbody>",
           '    <body name="base_link" pos="0 0 0">',
           '      <geom type="cylinder" size="0.03 0.04" rgba="0.2 0.2 0.2 1"/>',
           *_tree_lines(arm)]
    for i in _rotors(arm):
        J = motors.rotor_inertia[i]  # type: ignore[union-attr]
        out += [f'      <body name="rotor{i + 1}" pos="0 0 0">',
                f'        <joint name="{ROTOR_JOINTS[i]}"/>',
                f'        <inertial pos="0 0 0" mass="{_f(ROTOR_MASS)}" diaginertia="{_v(J / 2, J / 2, J)}"/>',
                "      </body>"]
    out += ["    </body>", "  </worldbody>", "  <equality>"]
    for name, a, _, b, _ in closures(p):
        out.append(f'    <connect name="{name}" site1="{name}_{a}" site2="{name}_{b}"/>')
    for i in _rotors(arm):
        n = motors.gear_ratio[i]  # type: ignore[union-attr]
        out.append(f'    <joint name="gear{i + 1}" joint1="{ROTOR_JOINTS[i]}" joint2="j{i + 1}" '
                   f'polycoef="{_v(0.0, n, 0.0, 0.0, 0.0)}"/>')
    out += ["  </equality>", "  <actuator>"]
    for i in range(3):
        out.append(f'    <motor name="motor{i + 1}" joint="j{i + 1}" gear="1" ctrllimited="false"/>')
    home = qpos_map(arm) @ np.array(HOME_Q)
    out += ["  </actuator>", "  <keyframe>", f'    <key name="home" qpos="{_v(*home)}"/>', "  </keyframe>",
            "</mujoco>"]
    return "\n".join(out) + "\n"


def write_mjcf(arm: Arm, path: str | os.PathLike[str]) -> Path:
    """Write :func:`mjcf_string` of ``arm`` to ``path`` (whole, through a temporary file); return the path.

    Raises:
        PlanningError: ``arm`` is not an Arm.
        InputFileError: The path cannot be written.
    """
    from .files import write_atomic

    return write_atomic(path, mjcf_string(arm))


def load_mujoco(arm: Arm) -> Any:
    """Return the compiled ``mujoco.MjModel`` of :func:`mjcf_string` (needs the ``mujoco`` package)."""
    import mujoco

    return mujoco.MjModel.from_xml_string(mjcf_string(arm))
