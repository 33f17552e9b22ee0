"""Any arm from its URDF as one Pinocchio model on a base that is held (fixed) or free (floating).

:class:`Multibody` owns the model and what is derived from it. How the file becomes a model:

* **The base body** is the root link and every link fixed to it. The model always has a free-flyer root joint
  carrying it (``q[:7]`` its pose, position then unit quaternion ``x y z w``; ``v[:6]`` its velocity in its own
  frame, linear then angular), so one model serves both bases: a *fixed* base is that joint held at the identity
  at rest, a *floating* base lets it move. ``base_mass`` and ``base_inertia`` replace (not add to) the base body's
  inertial: mass M with its CM at the root link's frame origin and that diagonal inertia about it.
* **Moving joints** are the ones named (default: the joints the file's ``<transmission>`` elements name, else every
  movable joint outside a loop). **Passive joints** are the unnamed joints on a loop closure's cycle: they follow
  the moving ones (the closures are solved). Every other movable joint is **locked** at 0 (rigid, its mass kept:
  Pinocchio's ``buildReducedModel`` merges it into its parent).
* **Closures** (:mod:`zrm_pin.multibody.urdf`) become two frames each (``<name>_1`` on ``link1``, ``<name>_2`` on
  ``link2``) and a 3-D point constraint (``pin.RigidConstraintModel``, ``CONTACT_3D``, ``LOCAL``).
* **Gravity** is ``g`` [m/s^2] along the file's direction (``-z`` by default), or zero when off.

Coordinates: ``qm`` are the moving joints' values [rad or m] in the order of :attr:`Multibody.joints`; the full
configuration ``q`` (``model.nq``) and velocity ``v`` (``model.nv``) are Pinocchio's. The arm's joint
velocities follow the moving ones through the closures, ``v[6:] = S(q) vm`` (:meth:`Multibody.velocity_map`),
and accelerations ``a[6:] = S am + c(q, v)`` (:meth:`Multibody.passive_bias`).

The base wrench (:meth:`Multibody.base_wrench`) is what the arm puts on its held base, at the base frame's
origin, in the base frame: ``[force (N), moment (N m)]``, minus the wrench the base must supply to move the arm.
It splits exactly into a momentum part (the rate of the arm's momentum; gravity off) and a gravity part (the arm's
weight; the configuration alone). Units: SI throughout.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import finite, params_error, positive, shown
from ..errors import ParamsError, PlanningError, UrdfError
from .urdf import Closure, UrdfFile, parse_urdf, read_urdf

__all__ = ["BASE_KINDS", "EFFORT_UNITS", "Multibody", "Wrench"]

#: The base types: held at rest, or free (zero momentum at the start, no external wrench).
BASE_KINDS = ("fixed", "floating")

#: Standard gravity [m/s^2] used when gravity is on.
G0 = 9.81

#: Closure residual a solved configuration keeps [m].
CLOSURE_TOL = 1e-12

#: Largest change of a moving joint [rad or m] between two closure solves when a configuration is followed
#: from an assembled one (so the passive joints keep its assembly).
CLOSURE_STRIDE = 0.05

#: Newton steps allowed to close the loops.
CLOSURE_STEPS = 50

#: A joint's effort unit by its own: torque for a revolute joint, force for a prismatic one.
EFFORT_UNITS = {"rad": "N m", "m": "N"}


@dataclass(frozen=True)
class Wrench:
    """A wrench the arm puts on its base, at the base frame's origin, in the base frame.

    Attributes:
        total: ``[fx, fy, fz, nx, ny, nz]`` [N, N m].
        momentum: The part from the arm's motion (the rate of its momentum).
        gravity: The part from the arm's weight.
    """

    total: NDArray[np.float64]
    momentum: NDArray[np.float64]
    gravity: NDArray[np.float64]


@dataclass
class Multibody:
    """An arm read from a URDF, as one Pinocchio model on a fixed or floating base (see the module).

    Build one with :meth:`from_urdf` or :meth:`from_string`.

    Attributes:
        urdf: What the file says beyond its tree.
        model: The Pinocchio model (free-flyer root, locked joints removed, closure frames added).
        data: Its data.
        base: ``"fixed"`` or ``"floating"``.
        joints: The moving joints, in the order of ``qm``.
        passive: The passive joints (on a loop, not named).
        locked: The joints locked at 0.
        closures: The loop closures.
        constraint_models: The closures as ``pin.RigidConstraintModel`` (3-D points, ``LOCAL``).
        gravity_on: Whether gravity acts.
        reference: An assembled full configuration (base at the identity) that closed chains are followed from:
            the file's ``<zrm_assembly>`` (else all joints at 0), its closures solved.
    """

    urdf: UrdfFile
    model: pin.Model
    data: pin.Data
    base: str
    joints: tuple[str, ...]
    passive: tuple[str, ...]
    locked: tuple[str, ...]
    closures: tuple[Closure, ...]
    constraint_models: pin.StdVec_RigidConstraintModel
    gravity_on: bool
    reference: NDArray[np.float64] = field(repr=False)
    _mv: NDArray[np.intp] = field(repr=False)
    _pv: NDArray[np.intp] = field(repr=False)
    _frames: tuple[tuple[int, int], ...] = field(repr=False)

    # ------------------------------------------------------------------ building
    @classmethod
    def from_urdf(cls, path: str | os.PathLike[str], joints: Sequence[str] | None = None, base: str = "fixed",
                  base_mass: float | None = None, base_inertia: ArrayLike | None = None,
                  gravity: bool = True, g: float = G0) -> Multibody:
        """Read a URDF file and build the arm (see the module for each argument's rule).

        Args:
            path: The URDF file.
            joints: The moving joints' names (default: the actuated ones, else every movable joint off a loop).
            base: ``"fixed"`` or ``"floating"``.
            base_mass: Replaces the base body's mass [kg] (its CM at the root link's origin).
            base_inertia: ``(Ixx, Iyy, Izz)`` about the root link's origin [kg m^2]; needs ``base_mass``.
            gravity: Whether gravity acts.
            g: Its magnitude [m/s^2].

        Raises:
            UrdfError: The file is not a URDF Pinocchio can build, a joint name is missing or not movable, or
                the closures do not close at the joints' zeros.
            ParamsError: A base mass or inertia that is not positive, an inertia without a mass.
        """
        return cls._build(read_urdf(path), joints, base, base_mass, base_inertia, gravity, g)

    @classmethod
    def from_string(cls, text: str | bytes, joints: Sequence[str] | None = None, base: str = "fixed",
                    base_mass: float | None = None, base_inertia: ArrayLike | None = None,
                    gravity: bool = True, g: float = G0) -> Multibody:
        """The same as :meth:`from_urdf`, from URDF text."""
        return cls._build(parse_urdf(text), joints, base, base_mass, base_inertia, gravity, g)

    @classmethod
    def _build(cls, urdf: UrdfFile, joints: Sequence[str] | None, base: str, base_mass: float | None,
               base_inertia: ArrayLike | None, gravity: bool, g: float) -> Multibody:
        if base not in BASE_KINDS:
            raise ParamsError("base", base, f"base {base!r} is not one of {', '.join(BASE_KINDS)}; choose one")
        try:
            full = pin.buildModelFromXML(urdf.xml, pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError) as exc:
            reason = " ".join(str(exc).split())[:200]
            raise UrdfError(urdf.path, f"{urdf.path}: Pinocchio cannot build a model from it ({reason}); "
                            f"give a valid URDF tree") from None
        movable = [full.names[j] for j in range(2, full.njoints) if full.joints[j].nv > 0]
        for name in movable:
            if full.joints[full.getJointId(name)].nv != 1:
                raise UrdfError(urdf.path, f"{urdf.path}: joint {name!r} has {full.joints[full.getJointId(name)].nv} "
                                f"degrees of freedom; the arm's joints must be revolute, continuous or prismatic",
                                name)
        loop = _loop_joints(full, urdf)
        chosen = _moving(urdf, movable, loop, joints)
        passive = tuple(n for n in movable if n in loop and n not in chosen)
        locked = tuple(n for n in movable if n not in chosen and n not in passive)
        model = pin.buildReducedModel(full, [full.getJointId(n) for n in locked], pin.neutral(full)) \
            if locked else full
        _set_base(model, base, base_mass, base_inertia)
        model.gravity = pin.Motion(np.r_[float(finite(g, "g", params_error("g"))) * np.array(urdf.gravity_direction),
                                         np.zeros(3)]) if gravity else pin.Motion.Zero()
        frames, constraints = _closure_frames(model, urdf.closures)
        mv = np.array([model.joints[model.getJointId(n)].idx_v for n in chosen], dtype=np.intp)
        pv = np.array([model.joints[model.getJointId(n)].idx_v for n in passive], dtype=np.intp)
        reference = pin.neutral(model)
        for name, value in urdf.assembly:
            if not model.existJointName(name) or name in locked:
                raise UrdfError(urdf.path, f"{urdf.path}: <zrm_assembly> names joint {name!r}, which is not a moving "
                                f"or passive joint of this arm; name those only", name)
            _set_joint(model, reference, name, value)
        body = cls(urdf, model, model.createData(), base, chosen, passive, locked, urdf.closures, constraints,
                   bool(gravity), reference, mv, pv, frames)
        if body.closed:
            try:
                body.reference = body._close(reference)
            except PlanningError as exc:
                raise UrdfError(urdf.path, f"{urdf.path}: the closures do not close at the assembly the file gives "
                                f"(<zrm_assembly>, else all joints at 0): {exc}; give an assembled configuration")\
                    from None
        return body

    # ------------------------------------------------------------------ sizes and names
    @property
    def nm(self) -> int:
        """The number of moving joints."""
        return len(self.joints)

    @property
    def mass(self) -> float:
        """The arm's mass, base body excluded [kg]."""
        return float(sum(self.model.inertias[j].mass for j in range(2, self.model.njoints)))

    @property
    def base_inertia(self) -> pin.Inertia:
        """The base body's inertia (Pinocchio's, about its CM, expressed in the base frame)."""
        return self.model.inertias[1]

    def unit(self, joint: str) -> str:
        """A joint's unit: ``"m"`` for a prismatic joint, ``"rad"`` for a revolute or continuous one."""
        kind = self.model.joints[self.model.getJointId(joint)].shortname()
        return "m" if kind.startswith("JointModelP") else "rad"  # JointModelPX, PY, PZ, PrismaticUnaligned

    @property
    def units(self) -> tuple[str, ...]:
        """Each moving joint's unit, in :attr:`joints`'s order (its effort's: :data:`EFFORT_UNITS`)."""
        return tuple(self.unit(j) for j in self.joints)

    def frame_id(self, name: str) -> int:
        """The id of a frame (a link's name is its frame's), refused in one line when missing."""
        if not self.model.existFrame(name):
            raise ParamsError("frame", name, f"the arm has no link or frame {name!r}; name one of its links "
                              f"({', '.join(self.urdf.links[:8])}{', ...' if len(self.urdf.links) > 8 else ''})")
        return int(self.model.getFrameId(name))

    # ------------------------------------------------------------------ configurations and velocities
    def configuration(self, qm: ArrayLike, guess: NDArray[np.float64] | None = None,
                      base_pose: ArrayLike | None = None) -> NDArray[np.float64]:
        """The full configuration for moving-joint values ``qm``, the passive joints solving the closures.

        A closed chain can close in several ways (a parallelogram also closes crossed), so the solution is
        followed continuously from an assembled configuration: ``guess`` when given, else :attr:`reference`
        (the file's ``<zrm_assembly>``, or all joints at 0). The moving joints go there in steps of at most
        :data:`CLOSURE_STRIDE`, each predicted along the closures' tangent and corrected by Newton.

        Args:
            qm: The moving joints' values [rad or m], in :attr:`joints`'s order.
            guess: A nearby assembled full configuration (the previous sample of a motion).
            base_pose: The base pose ``(x, y, z, qx, qy, qz, qw)`` (default: the guess's, else the identity).

        Raises:
            PlanningError: The closures have no solution on the way (the moving joints leave the chain's reach).
        """
        qm = np.asarray(qm, dtype=np.float64).reshape(-1)
        if qm.shape != (self.nm,):
            raise PlanningError(f"qm has {qm.size} values; give one per moving joint ({self.nm}: "
                                f"{', '.join(self.joints)})")
        q = np.array(self.reference if guess is None else guess, dtype=np.float64)
        if base_pose is not None:
            q[:7] = np.asarray(base_pose, dtype=np.float64)
        if not self.closed:
            for name, value in zip(self.joints, qm, strict=True):
                _set_joint(self.model, q, name, float(value))
            return q
        start = self.moving_values(q)
        steps = max(1, math.ceil(float(np.max(np.abs(qm - start), initial=0.0)) / CLOSURE_STRIDE))
        for k in range(1, steps + 1):
            dq = (qm - start) / steps
            step = np.zeros(self.model.nv)
            step[6:] = self._tangent(q) @ dq
            q = pin.integrate(self.model, q, step)
            for name, value in zip(self.joints, start + (qm - start) * (k / steps), strict=True):
                _set_joint(self.model, q, name, float(value))
            q = self._close(q)
        return q

    @property
    def closed(self) -> bool:
        """Whether the arm has passive joints held by loop closures."""
        return len(self._pv) > 0 and bool(self._frames)

    def _tangent(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The velocity map, least squares where the chain is singular (a predictor only)."""
        S = np.zeros((self.model.nv - 6, self.nm))
        S[self._mv - 6, np.arange(self.nm)] = 1.0
        _, Jp, Jm = self._closure_terms(q)
        S[self._pv - 6] = -np.linalg.lstsq(Jp, Jm, rcond=1e-9)[0]
        return S

    def _close(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Newton on the passive joints until the closures hold to :data:`CLOSURE_TOL`."""
        for _ in range(CLOSURE_STEPS):
            r, Jp, _ = self._closure_terms(q)
            if float(np.max(np.abs(r))) <= CLOSURE_TOL:
                return q
            step = np.zeros(self.model.nv)
            step[self._pv] = -np.linalg.lstsq(Jp, r, rcond=1e-12)[0]
            q = pin.integrate(self.model, q, step)
        r, _, _ = self._closure_terms(q)
        if float(np.max(np.abs(r))) <= 1e3 * CLOSURE_TOL:
            return q
        raise PlanningError(f"the loop closures do not close (residual {float(np.max(np.abs(r))):.3g} m after "
                            f"{CLOSURE_STEPS} Newton steps) at moving joints {shown(self.moving_values(q))}; "
                            f"choose values the closed chain can reach")

    def _closure_terms(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                               NDArray[np.float64]]:
        """Closure residuals (3 per closure) [m] and their Jacobians on the passive and moving velocities."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        r, J = [], []
        for f1, f2 in self._frames:
            r.append(data.oMf[f1].translation - data.oMf[f2].translation)
            J.append(pin.getFrameJacobian(model, data, f1, pin.LOCAL_WORLD_ALIGNED)[:3]
                     - pin.getFrameJacobian(model, data, f2, pin.LOCAL_WORLD_ALIGNED)[:3])
        Jc = np.vstack(J)
        return np.concatenate(r), Jc[:, self._pv], Jc[:, self._mv]

    def closure_gap(self, q: NDArray[np.float64]) -> float:
        """The largest distance between the two points of a closure at the full configuration ``q`` [m] (0 when
        the arm has no closure)."""
        if not self._frames:
            return 0.0
        r = self._closure_terms(q)[0].reshape(-1, 3)
        return float(np.linalg.norm(r, axis=1).max())

    def moving_values(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The moving joints' values in a full configuration [rad or m]."""
        return np.array([_get_joint(self.model, q, n) for n in self.joints])

    def velocity_map(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """``S`` (``nv - 6`` x ``nm``): the arm's joint velocities ``v[6:] = S vm`` that keep the closures.

        Raises:
            PlanningError: The closures do not fix the passive joints here (a singular closed chain).
        """
        S = np.zeros((self.model.nv - 6, self.nm))
        S[self._mv - 6, np.arange(self.nm)] = 1.0
        if not self.closed:
            return S
        _, Jp, Jm = self._closure_terms(q)
        sv = np.linalg.svd(Jp, compute_uv=False)
        if sv.size < len(self._pv) or sv[len(self._pv) - 1] <= 1e-9 * max(sv[0], 1e-300):
            raise PlanningError(f"the closed chain is singular at moving joints {shown(self.moving_values(q))}: "
                                f"the closures do not fix the passive joints {', '.join(self.passive)}; "
                                f"keep the motion away from this configuration")
        S[self._pv - 6] = -np.linalg.lstsq(Jp, Jm, rcond=None)[0]
        return S

    def passive_bias(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """``c`` (``nv - 6``): the arm's joint accelerations at zero moving acceleration, ``a[6:] = S am + c``."""
        c = np.zeros(self.model.nv - 6)
        if not self.closed:
            return c
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
        pin.updateFramePlacements(model, data)
        jdv = np.concatenate([
            pin.getFrameClassicalAcceleration(model, data, f1, pin.LOCAL_WORLD_ALIGNED).linear
            - pin.getFrameClassicalAcceleration(model, data, f2, pin.LOCAL_WORLD_ALIGNED).linear
            for f1, f2 in self._frames])
        _, Jp, _ = self._closure_terms(q)
        c[self._pv - 6] = -np.linalg.lstsq(Jp, jdv, rcond=None)[0]
        return c

    def state(self, qm: ArrayLike, vm: ArrayLike, am: ArrayLike | None = None,
              guess: NDArray[np.float64] | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                                                  NDArray[np.float64]]:
        """The full ``(q, v, a)`` of the arm on its base held at rest, from the moving joints' ``(qm, vm, am)``."""
        q = self.configuration(qm, guess)
        v = np.zeros(self.model.nv)
        v[6:] = self.velocity_map(q) @ np.asarray(vm, dtype=np.float64)
        a = np.zeros(self.model.nv)
        if am is not None:
            a[6:] = self.velocity_map(q) @ np.asarray(am, dtype=np.float64) + self.passive_bias(q, v)
        return q, v, a

    # ------------------------------------------------------------------ the base
    def base_wrench(self, q: NDArray[np.float64], v: NDArray[np.float64], a: NDArray[np.float64]) -> Wrench:
        """The wrench the arm puts on its base held at the identity, at rest (see :class:`Wrench`).

        Args:
            q, v, a: The full configuration, velocity and acceleration (``v[:6] = a[:6] = 0``; from :meth:`state`).
        """
        model, data = self.model, self.data
        held = np.zeros(model.nv)
        v = np.r_[np.zeros(6), v[6:]]
        a = np.r_[np.zeros(6), a[6:]]
        gravity = model.gravity.copy()
        weight = np.zeros(6)
        try:
            model.gravity = pin.Motion.Zero()
            momentum = -pin.rnea(model, data, q, v, a)[:6].copy()
            if self.gravity_on:
                model.gravity = gravity
                base_weight = (model.inertias[1] * (-gravity)).vector
                weight = -(pin.rnea(model, data, q, held, held)[:6] - base_weight)
        finally:
            model.gravity = gravity
        return Wrench(momentum + weight, momentum, weight)

    def base_velocity(self, q: NDArray[np.float64], vm: ArrayLike) -> NDArray[np.float64]:
        """The free base's velocity (``v[:6]``, in its frame) that keeps the total momentum zero."""
        Ag = pin.computeCentroidalMap(self.model, self.data, q)
        arm = Ag[:, 6:] @ (self.velocity_map(q) @ np.asarray(vm, dtype=np.float64))
        return -np.linalg.solve(Ag[:, :6], arm)

    def momentum(self, q: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
        """The total momentum at the system CM, world frame ``[linear (kg m/s), angular (kg m^2/s)]``."""
        return pin.computeCentroidalMomentum(self.model, self.data, q, v).vector.copy()

    def frame_position(self, q: NDArray[np.float64], frame: str | int) -> NDArray[np.float64]:
        """A frame's origin in the world (inertial) frame [m]."""
        fid = self.frame_id(frame) if isinstance(frame, str) else frame
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[fid].translation.copy()


def _loop_joints(model: pin.Model, urdf: UrdfFile) -> set[str]:
    """The joints on the cycle each closure closes (between its two links, up to their common ancestor)."""
    out: set[str] = set()
    for c in urdf.closures:
        chains = []
        for link in (c.link1, c.link2):
            if not model.existFrame(link, pin.FrameType.BODY):
                raise UrdfError(urdf.path, f"{urdf.path}: closure {c.name} names link {link!r}, which is not in the "
                                f"tree; name a link of the tree", c.name)
            j, chain = model.frames[model.getFrameId(link, pin.FrameType.BODY)].parentJoint, []
            while j > 1:
                chain.append(j)
                j = model.parents[j]
            chains.append(chain)
        common = set(chains[0]) & set(chains[1])
        out |= {model.names[j] for j in chains[0] + chains[1] if j not in common}
    return out


def _moving(urdf: UrdfFile, movable: list[str], loop: set[str], joints: Sequence[str] | None) -> tuple[str, ...]:
    if joints is None:
        named = [n for n in urdf.actuated if n in movable] or [n for n in movable if n not in loop]
        if not named:
            raise UrdfError(urdf.path, f"{urdf.path}: no movable joint to move; name the moving joints")
        return tuple(named)
    names = tuple(str(n) for n in joints)
    if not names:
        raise UrdfError(urdf.path, "no moving joint named; name at least one (e.g. --joints "
                        f"{','.join(movable[:3])})")
    for n in names:
        if n not in movable:
            why = "is fixed" if n in urdf.joint_names else "is not in the file"
            raise UrdfError(urdf.path, f"{urdf.path}: joint {n!r} {why}; name movable joints "
                            f"({', '.join(movable[:10])}{', ...' if len(movable) > 10 else ''})", n)
    if len(set(names)) != len(names):
        raise UrdfError(urdf.path, f"{urdf.path}: a joint is named twice in {', '.join(names)}; name each once")
    return names


def _set_base(model: pin.Model, base: str, mass: float | None, inertia: ArrayLike | None) -> None:
    if inertia is not None and mass is None:
        raise ParamsError("base_inertia", inertia, "a base inertia needs a base mass too; give --base-mass")
    if mass is not None:
        m = positive(mass, "base mass", "kg", params_error("base_mass"))
        diag = np.zeros(3) if inertia is None else np.asarray(inertia, dtype=np.float64).reshape(-1)
        if diag.shape != (3,) or not np.all(np.isfinite(diag)) or (inertia is not None and np.any(diag <= 0)):
            raise ParamsError("base_inertia", inertia, f"base inertia {shown(inertia)} must be three positive "
                              f"numbers IXX IYY IZZ [kg m^2]")
        model.inertias[1] = pin.Inertia(m, np.zeros(3), np.diag(diag))
    if base == "floating" and not model.inertias[1].mass > 0:
        raise ParamsError("base_mass", model.inertias[1].mass, "the base body (the root link and the links fixed "
                          "to it) has no mass, so it cannot float; give --base-mass M")


def _closure_frames(model: pin.Model, closures: tuple[Closure, ...]) -> tuple[
        tuple[tuple[int, int], ...], pin.StdVec_RigidConstraintModel]:
    frames, constraints = [], pin.StdVec_RigidConstraintModel()
    for c in closures:
        ids, places = [], []
        for k, (link, point) in enumerate(((c.link1, c.point1), (c.link2, c.point2)), start=1):
            body = model.frames[model.getFrameId(link, pin.FrameType.BODY)]
            placement = body.placement * pin.SE3(np.eye(3), np.array(point))
            ids.append(model.addFrame(pin.Frame(f"{c.name}_{k}", body.parentJoint, placement,
                                                pin.FrameType.OP_FRAME)))
            places.append((body.parentJoint, placement))
        frames.append((ids[0], ids[1]))
        constraints.append(pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, places[0][0], places[0][1],
                                                    places[1][0], places[1][1], pin.ReferenceFrame.LOCAL))
    return tuple(frames), constraints


def _set_joint(model: pin.Model, q: NDArray[np.float64], name: str, value: float) -> None:
    j = model.joints[model.getJointId(name)]
    if j.nq == 2:  # continuous: (cos, sin)
        q[j.idx_q:j.idx_q + 2] = (math.cos(value), math.sin(value))
    else:
        q[j.idx_q] = value


def _get_joint(model: pin.Model, q: NDArray[np.float64], name: str) -> float:
    j = model.joints[model.getJointId(name)]
    if j.nq == 2:
        return math.atan2(q[j.idx_q + 1], q[j.idx_q])
    return float(q[j.idx_q])
