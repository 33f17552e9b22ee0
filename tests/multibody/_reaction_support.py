"""What the reaction tests share: MuJoCo's own reading of a URDF, and a URDF with its fixed links merged by hand.

MuJoCo is the independent reference: its URDF parser (the meshes stripped, static bodies kept apart), its mass
matrix, its inverse dynamics and its quaternion, integrated here by ``solve_ivp`` in the path parameter.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
from lxml import etree
from scipy.integrate import solve_ivp


def _stripped(text: bytes) -> etree._Element:
    root = etree.fromstring(text)
    for tag in ("visual", "collision"):
        for e in list(root.iter(tag)):
            e.getparent().remove(e)
    return root


def mujoco_model(urdf: Path | bytes, free: bool, gravity: bool = True) -> mujoco.MjModel:
    """MuJoCo's model of a URDF (meshes stripped, static bodies not fused), its root on a free joint if ``free``."""
    root = _stripped(urdf if isinstance(urdf, bytes) else Path(urdf).read_bytes())
    mj = etree.SubElement(root, "mujoco")
    etree.SubElement(mj, "compiler", fusestatic="false", discardvisual="true")
    spec = mujoco.MjSpec.from_string(etree.tostring(root, encoding="unicode"))
    if free:
        spec.worldbody.first_body().add_freejoint()
    m = spec.compile()
    if not gravity:
        m.opt.gravity[:] = 0.0
    return m


def _addresses(m: mujoco.MjModel, joints: list[str]) -> tuple[list[int], list[int]]:
    return [int(m.joint(j).qposadr[0]) for j in joints], [int(m.joint(j).dofadr[0]) for j in joints]


def mujoco_final_pose(m: mujoco.MjModel, joints: list[str], q0: np.ndarray, q1: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
    """The free base's final position [m] and rotation vector [rad] after the joint line ``q0 -> q1`` at zero
    momentum, from MuJoCo's mass matrix: ``M_bb v_b + M_b,arm qd = 0``, integrated by DOP853 in the path parameter
    (MuJoCo's free joint: world linear velocity, body angular velocity, quaternion ``w x y z``)."""
    d = mujoco.MjData(m)
    qadr, vadr = _addresses(m, joints)
    dq = q1 - q0
    M = np.zeros((m.nv, m.nv))

    def rate(s: float, y: np.ndarray) -> np.ndarray:
        d.qpos[:] = 0.0
        d.qpos[:7] = y
        d.qpos[3:7] /= np.linalg.norm(y[3:7])
        d.qpos[qadr] = q0 + s * dq
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, M)
        qd = np.zeros(m.nv)
        qd[vadr] = dq
        vb = -np.linalg.solve(M[:6, :6], M[:6, :] @ qd)
        w, x, yy, z = d.qpos[3:7]
        o = vb[3:]
        quat = 0.5 * np.array([-x * o[0] - yy * o[1] - z * o[2], w * o[0] + yy * o[2] - z * o[1],
                               w * o[1] + z * o[0] - x * o[2], w * o[2] + x * o[1] - yy * o[0]])
        return np.concatenate([vb[:3], quat])

    sol = solve_ivp(rate, (0.0, 1.0), np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), method="DOP853", rtol=1e-12,
                    atol=1e-13)
    y = sol.y[:, -1]
    quat = y[3:] / np.linalg.norm(y[3:])
    return y[:3], pin.log3(pin.Quaternion(*quat).toRotationMatrix())


def mujoco_base_wrench(m: mujoco.MjModel, root: str, joints: list[str], qm: np.ndarray, vm: np.ndarray,
                       am: np.ndarray) -> np.ndarray:
    """The wrench the arm puts on its base held at the identity [N, N m], from MuJoCo's inverse dynamics: minus
    the free joint's generalised force (world force, moment about the base origin) beyond the base's own weight."""
    d = mujoco.MjData(m)
    qadr, vadr = _addresses(m, joints)
    rid = m.body(root).id
    base = [i for i in range(1, m.nbody) if m.body_weldid[i] == m.body_weldid[rid]]
    d.qpos[:] = 0.0
    d.qpos[3] = 1.0
    d.qpos[qadr], d.qvel[vadr], d.qacc[vadr] = qm, vm, am
    mujoco.mj_inverse(m, d)
    mujoco.mj_kinematics(m, d)
    own = np.zeros(6)
    for i in base:
        f = -m.body_mass[i] * m.opt.gravity
        own += np.r_[f, np.cross(d.xipos[i], f)]
    return -(d.qfrc_inverse[:6] - own)


def _origin(e: etree._Element | None) -> pin.SE3:
    if e is None:
        return pin.SE3.Identity()
    xyz = np.array([float(v) for v in (e.get("xyz") or "0 0 0").split()])
    rpy = np.array([float(v) for v in (e.get("rpy") or "0 0 0").split()])
    return pin.SE3(pin.rpy.rpyToMatrix(rpy), xyz)


def _set_origin(joint: etree._Element, M: pin.SE3) -> None:
    e = joint.find("origin")
    if e is None:
        e = etree.SubElement(joint, "origin")
    e.set("xyz", " ".join(repr(float(v)) for v in M.translation))
    e.set("rpy", " ".join(repr(float(v)) for v in pin.rpy.matrixToRpy(M.rotation)))


def _inertia(link: etree._Element) -> pin.Inertia:
    e = link.find("inertial")
    if e is None:
        return pin.Inertia.Zero()
    m = float(e.find("mass").get("value"))
    i = e.find("inertia")
    g = {k: float(i.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                        [g["ixz"], g["iyz"], g["izz"]]])
    return _origin(e.find("origin")).act(pin.Inertia(m, np.zeros(3), inertia))


def _set_inertia(link: etree._Element, inertia: pin.Inertia) -> None:
    for e in link.findall("inertial"):
        link.remove(e)
    e = etree.SubElement(link, "inertial")
    etree.SubElement(e, "origin", xyz=" ".join(repr(float(v)) for v in inertia.lever), rpy="0 0 0")
    etree.SubElement(e, "mass", value=repr(float(inertia.mass)))
    Ic = inertia.inertia
    etree.SubElement(e, "inertia", ixx=repr(float(Ic[0, 0])), ixy=repr(float(Ic[0, 1])), ixz=repr(float(Ic[0, 2])),
                     iyy=repr(float(Ic[1, 1])), iyz=repr(float(Ic[1, 2])), izz=repr(float(Ic[2, 2])))


def merged_fixed_links(urdf: Path) -> bytes:
    """The same URDF with every link on a fixed joint merged into its parent by hand: its inertial moved into the
    parent's frame and added (parallel axes), its child joints re-attached to the parent through the fixed
    joint's origin."""
    root = _stripped(Path(urdf).read_bytes())
    links = {e.get("name"): e for e in root.findall("link")}
    while True:
        fixed = [j for j in root.findall("joint") if j.get("type") == "fixed"]
        if not fixed:
            break
        j = fixed[0]
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        place = _origin(j.find("origin"))
        _set_inertia(links[parent], _inertia(links[parent]) + place.act(_inertia(links[child])))
        for k in root.findall("joint"):
            if k.find("parent").get("link") == child:
                k.find("parent").set("link", parent)
                _set_origin(k, place * _origin(k.find("origin")))
        root.remove(j)
        root.remove(links.pop(child))
    return etree.tostring(root)
