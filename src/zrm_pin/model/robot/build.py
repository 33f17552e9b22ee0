"""Building the Robot (:func:`load_robot`) from a parameter set or a URDF file, with its hardware, its closures checked.

What a real arm adds (:mod:`zrm_pin.model.hardware`) is part of the model itself, so that CRBA, RNEA, the
constraint dynamics the simulation integrates and the momentum the base wrench comes from all carry it:

* a :class:`~zrm_pin.model.hardware.Payload` is a body on link 9's joint (``appendBodyToJoint``): its mass
  and inertia (a thin disc about z) at the end-effector point plus the offset, in link 9's frame;
* a motor's rotor (inertia ``J``, gear ratio ``N``) spins relative to the base at ``N qd``: its kinetic energy
  is ``J N^2 qd^2 / 2`` and its angular momentum about the base axis ``J N qd``. The model carries it as a
  massless disc of inertia ``J N`` about the axis on the motor's link (it turns at ``qd``: momentum
  ``J N qd``) plus ``model.armature = J N (N - 1)`` on the motor joint (joint-space inertia only, no
  momentum), so that the joint sees ``J N^2`` and the momentum ``J N qd``, both exactly, with the tree's
  nine joints unchanged (``nq = nv = 9``, the same ``S``). Why not the literal model, a rotor body on the
  base on a ``JointModelMimic`` of the motor with ratio N: Pinocchio 4.1 takes mimic joints in CRBA, RNEA
  and the centroidal algorithms but ``constraintDynamics`` refuses them ("This algorithm does not support
  Joint Mimic type in the model"); ``armature`` alone gives the reflected inertia but no momentum, and
  ``model.rotorInertia`` / ``rotorGearRatio`` are ignored by every algorithm. The tests check the split model
  against the literal mimic model and against Appendix A with the rotor terms written out by hand.
"""

from __future__ import annotations

import os

import numpy as np
import pinocchio as pin

from ..._checks import shown
from ...errors import UrdfError
from ..hardware import Motors, Payload, hardware_of
from ..parameters import Params, checked_value
from ..urdf import Mechanism, default_urdf_path, parse_mechanism, read_mechanism, urdf_string
from .dynamics import Robot

#: A generic configuration [rad] at which declared closures are checked
#: (no parallelogram is flat there).
REFERENCE_Q = (0.9, 2.3, 3.6)


#: The configurations [rad] at which declared closures must close. A closure's gap is ``sum_k R(q_k) v_k``
#: (one constant vector v_k per link set); at these three the map from (v1, v2, v3) to the gaps is invertible
#: (its singular values are all near sqrt(3)), so a closure that closes at all three closes everywhere.
CLOSURE_CHECK_QS = (REFERENCE_Q, (-0.1, -2.89, 0.51), (1.4, 0.71, -0.09))


#: Largest closure gap accepted [m], plus :data:`CLOSURE_RTOL` times the mechanism's size.
CLOSURE_TOL = 1e-9


#: The rounding allowance of a closure gap per metre of the mechanism's size (its joint offsets and closure
#: points added up): about 50 units in the last place, as large arms round in larger steps.
CLOSURE_RTOL = 1e-14


#: The name errors give a URDF generated from a parameter set.
GENERATED = "the URDF of the parameter set"


def _disc(mass: float, inertia: float) -> pin.Inertia:
    """Return a thin disc in the plane at its CM: ``inertia`` [kg m^2] about z, half of it about x and y."""
    return pin.Inertia(mass, np.zeros(3), np.diag([inertia / 2, inertia / 2, inertia]))


def _add_hardware(model: pin.Model, mech: Mechanism, payload: Payload | None, motors: Motors | None) -> None:
    """Put the payload and the rotors into the model (see the module notes)."""
    if payload is not None:
        link, point = mech.end_effector
        at = np.array(point, dtype=float) + np.array([*payload.offset, 0.0])
        model.appendBodyToJoint(model.getJointId(mech.parents[link][0]), _disc(payload.mass, payload.inertia),
                                pin.SE3(np.eye(3), at))
    if motors is not None:
        armature = np.array(model.armature, dtype=float)
        for joint, J, N in zip(mech.motors, motors.rotor_inertia, motors.gear_ratio, strict=True):
            jid = model.getJointId(joint)
            model.appendBodyToJoint(jid, _disc(0.0, J * N), pin.SE3.Identity())
            armature[model.idx_vs[jid]] += J * N * (N - 1.0)
        model.armature = armature


def _build(mech: Mechanism, gravity: float, path: str, payload: Payload | None = None,
           motors: Motors | None = None) -> Robot:
    try:
        model = pin.buildModelFromXML(mech.xml)
    except (ValueError, RuntimeError) as exc:
        raise UrdfError(path, f"{path}: Pinocchio cannot build a model from it ({exc})") from None
    _add_hardware(model, mech, payload, motors)
    model.gravity.linear = np.array([0.0, -gravity, 0.0])
    data = model.createData()
    S = np.zeros((model.nq, 3))
    for child, (joint, parent) in mech.parents.items():
        jid = model.getJointId(joint)
        col_child = mech.link_sets[child] - 1
        S[model.idx_qs[jid], col_child] += 1.0
        if parent in mech.link_sets:
            S[model.idx_qs[jid], mech.link_sets[parent] - 1] -= 1.0
    # Pinocchio's own vectors: passing Python lists costs a conversion (about 30 us) per call
    cms, cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    for c in mech.closures:
        j1 = model.getJointId(mech.parents[c.link1][0])
        j2 = model.getJointId(mech.parents[c.link2][0])
        cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, j1, pin.SE3(np.eye(3), np.array(c.point1)),
                                      j2, pin.SE3(np.eye(3), np.array(c.point2)), pin.ReferenceFrame.LOCAL)
        cm.name = c.name
        cms.append(cm)
        cds.append(cm.createData())
    robot = Robot(model, data, cms, cds, S, mech, payload, motors)
    size = sum(float(np.linalg.norm(placement.translation)) for placement in model.jointPlacements)
    size += max(float(np.linalg.norm(p)) for c in mech.closures for p in (c.point1, c.point2))
    tol = CLOSURE_TOL + CLOSURE_RTOL * size
    for q in CLOSURE_CHECK_QS:
        gaps = robot.closure_gaps(robot.tree_q(q))
        for c, gap in zip(mech.closures, gaps, strict=True):
            if not gap <= tol:
                raise UrdfError(path, f"{path}: loop closure {shown(c.name)} ({c.link1}-{c.link2}) is open by "
                                f"{gap:.3g} m at q = {shown(list(q))} rad; fix its points or the link lengths",
                                c.name)
    return robot


def load_robot(source: Params | str | os.PathLike[str] | None = None, gravity: float | None = None, *,
               payload: Payload | None = None, motors: Motors | None = None) -> Robot:
    """Build the robot from a parameter set or a URDF file.

    Args:
        source: A :class:`Params` (its URDF is generated), a URDF path, or
            None for the packaged Table I URDF.
        gravity: Gravity magnitude [m/s^2] along -y. Default: ``params.g`` for
            a parameter set, 9.81 for a file.
        payload: A payload on link 9 (see the module notes), or None.
        motors: The rotors and gears of the motors, or None (direct drive).

    Raises:
        UrdfError: The file is not the mechanism (see :func:`~zrm_pin.model.urdf.parse_mechanism`) or its
            closures do not close at every configuration; ``source`` is neither.
        InputFileError: The file cannot be read.
        ParamsError: ``gravity`` is not a number in [0, 1e6] m/s^2; ``payload`` is not a Payload or
            ``motors`` not a Motors.
    """
    g = None if gravity is None else checked_value("gravity", gravity, "gravity")
    payload, motors = hardware_of(payload, motors)
    if isinstance(source, Params):
        mech = parse_mechanism(urdf_string(source), GENERATED)
        return _build(mech, source.g if g is None else g, GENERATED, payload, motors)
    if source is not None and (isinstance(source, bool) or not isinstance(source, (str, os.PathLike))):
        raise UrdfError("source", f"source = {shown(source)} is neither a Params nor a path; give a Params, "
                        "the path of a URDF file, or nothing for the packaged Table I")
    if source is not None and not os.fspath(source):
        raise UrdfError("", "the URDF path is empty; give the path of a URDF file")
    path = default_urdf_path() if source is None else source
    mech = read_mechanism(path)
    return _build(mech, 9.81 if g is None else g, str(path), payload, motors)
