"""The dynamics a closed-loop run integrates, and the computed torque on its moving joints.

:class:`Plant` is a :class:`~zrm_pin.multibody.body.Multibody` as the closed loop of
:mod:`zrm_pin.multibody.simulate` sees it:

* **The state.** On a *fixed* base the root free-flyer is locked at the identity (``pin.buildReducedModel``): the
  arm's own model, ``x = q_full[7:]``, ``v = v_full[6:]``. On a *floating* base the whole model moves (gravity must
  be off: no external wrench), ``x = q_full``, ``v = v_full`` (:meth:`Plant.full` gives the full pair either way).
* **The motion** (:meth:`Plant.acceleration`): an open arm by ``pin.aba``; a closed chain by
  ``pin.constraintDynamics`` with its closures (3-D points, Baumgarte-stabilised, proximal settings
  :data:`PROXIMAL`), under the efforts of the moving joints alone.
* **The rigid model reduced to the moving joints** (:meth:`Plant.reduced`, a :class:`Reduced`): the arm's
  velocities follow the moving ones through the closures (``v_arm = S vm``, ``a_arm = S am + c``), so the model
  is ``Mr = T^T M T``, ``br = T^T (M o + h)`` with ``T = S`` on a held base and ``T = diag(1_6, S)`` on a free one
  (``o = [0; c]``, ``h`` the nonlinear effects). The computed torque for a moving acceleration ``a``
  (:meth:`Reduced.effort`) is ``Mr a + br`` on a held base; on a free base the base's acceleration is the one the
  reduced dynamics give (it is not actuated), ``ab = -Mr_bb^-1 (Mr_bm a + br_b)``, and the torque the moving rows.
  The effort is affine in ``a``; its slope is :meth:`Reduced.metric`, the moving joints' mass matrix (on a free
  base the Schur complement ``Mr_mm - Mr_mb Mr_bb^-1 Mr_bm``: the base free to move), the metric a law that
  changes the commanded acceleration measures the change of torque in.

This module stands below the planar arm: it imports none of ``arm``, ``model``, ``simulation`` or the CLI. Units:
SI (rad or m for joints, s, N m or N for joint efforts, kg).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..errors import SimulationError
from .body import Multibody

__all__ = ["PROXIMAL", "Plant", "Reduced"]

#: Proximal settings of the constraint dynamics (accuracy, mu, iterations): a planar point closure has a
#: redundant row, which mu > 0 handles.
PROXIMAL = (1e-12, 1e-12, 20)


@dataclass(frozen=True)
class Reduced:
    """The rigid model at one state reduced to the moving joints (see the module).

    Attributes:
        S: The velocity map ``v_arm = S vm`` (``nv - 6`` x ``nm``).
        c: The arm's joint accelerations at zero moving acceleration (``nv - 6``) [rad/s^2 or m/s^2].
        M: The reduced mass matrix ``T^T M T`` (``nb + nm`` square; base rows first on a free base).
        b: The reduced bias ``T^T (M o + h)`` (``nb + nm``) [N m or N].
        nb: The base's velocities in it: 6 on a free base, 0 on a held one.
    """

    S: NDArray[np.float64]
    c: NDArray[np.float64]
    M: NDArray[np.float64]
    b: NDArray[np.float64]
    nb: int

    def effort(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The moving joints' efforts [N m or N] for their acceleration ``a`` [rad/s^2 or m/s^2] (computed torque)."""
        Mr, br, nb = self.M, self.b, self.nb
        if nb:
            ab = -np.linalg.solve(Mr[:nb, :nb], Mr[:nb, nb:] @ a + br[:nb])
            return np.asarray(Mr[nb:, :nb] @ ab + Mr[nb:, nb:] @ a + br[nb:], dtype=np.float64)
        return np.asarray(Mr @ a + br, dtype=np.float64)

    def metric(self) -> NDArray[np.float64]:
        """The slope of :meth:`effort`: the moving joints' mass matrix (``nm`` square) [kg m^2, or kg], the base free
        to move on a free base (the Schur complement, see the module)."""
        Mr, nb = self.M, self.nb
        if nb:
            H = Mr[nb:, nb:] - Mr[nb:, :nb] @ np.linalg.solve(Mr[:nb, :nb], Mr[:nb, nb:])
            return np.asarray(0.5 * (H + H.T), dtype=np.float64)
        return np.asarray(Mr, dtype=np.float64)


class Plant:
    """The dynamics a run integrates: the arm's own model on a held base, the whole model on a free one.

    Args:
        body: The arm, on its base.
        baumgarte: ``(Kp [1/s^2], Kd [1/s])`` of a closed chain's closure stabilisation.
    """

    def __init__(self, body: Multibody, baumgarte: tuple[float, float]) -> None:
        self.body = body
        self.floating = body.base == "floating"
        full = body.model
        if self.floating:
            self.model = full
        else:
            self.model = pin.buildReducedModel(full, [1], pin.neutral(full))
        self.data = self.model.createData()
        self.nb = 6 if self.floating else 0  # base velocities in the plant's v
        self.mv = np.array([self.model.joints[self.model.getJointId(n)].idx_v for n in body.joints], dtype=np.intp)
        self.cms, self.cds = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
        if body.closed:
            for c in body.closures:
                ends = [self.model.frames[self.model.getFrameId(f"{c.name}_{k}")] for k in (1, 2)]
                cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, self.model, ends[0].parentJoint,
                                              ends[0].placement, ends[1].parentJoint, ends[1].placement,
                                              pin.ReferenceFrame.LOCAL)
                cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(*baumgarte))
                self.cms.append(cm)
                self.cds.append(cm.createData())
            pin.initConstraintDynamics(self.model, self.data, self.cms, self.cds)
        self.prox = pin.ProximalSettings(*PROXIMAL)
        self.law_data = self.model.createData()

    def full(self, x: NDArray[np.float64], v: NDArray[np.float64]) -> tuple[NDArray[np.float64],
                                                                             NDArray[np.float64]]:
        """The full model's (q, v) of a plant state (the base at the identity, at rest, on a held base)."""
        if self.floating:
            return x, v
        return np.r_[pin.neutral(self.body.model)[:7], x], np.r_[np.zeros(6), v]

    def acceleration(self, x: NDArray[np.float64], v: NDArray[np.float64],
                     tau_m: NDArray[np.float64]) -> NDArray[np.float64]:
        """The plant's acceleration under the moving joints' efforts ``tau_m`` [N m or N].

        Raises:
            SimulationError: The dynamics returned non-finite accelerations (a singular configuration).
        """
        tau = np.zeros(self.model.nv)
        tau[self.mv] = tau_m
        if self.body.closed:
            a = pin.constraintDynamics(self.model, self.data, x, v, tau, self.cms, self.cds, self.prox)
        else:
            a = pin.aba(self.model, self.data, x, v, tau)
        a = np.array(a)
        if not np.all(np.isfinite(a)):
            raise SimulationError("the dynamics returned non-finite accelerations: the arm reached a singular "
                                  "configuration; keep the motion away from it")
        return a

    def reduced(self, x: NDArray[np.float64], v: NDArray[np.float64]) -> Reduced:
        """The rigid model at the plant state ``(x, v)`` reduced to the moving joints (see the module)."""
        body, nb, nm = self.body, self.nb, self.body.nm
        qf, vf = self.full(x, v)
        S = body.velocity_map(qf)
        c = body.passive_bias(qf, np.r_[np.zeros(6), vf[6:]])  # the closures in the base frame
        n = self.model.nv
        T = np.zeros((n, nb + nm))
        T[:nb, :nb] = np.eye(nb)
        T[nb:, nb:] = S
        offset = np.r_[np.zeros(nb), c]
        M = pin.crba(self.model, self.law_data, x)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(self.model, self.law_data, x, v)
        return Reduced(S, c, T.T @ M @ T, T.T @ (M @ offset + h), nb)

    def torque(self, x: NDArray[np.float64], v: NDArray[np.float64], a_cmd: NDArray[np.float64]) -> NDArray[
            np.float64]:
        """The computed torque: the moving joints' efforts for the moving acceleration ``a_cmd`` (see the module)."""
        return self.reduced(x, v).effort(a_cmd)

    def move(self, x: NDArray[np.float64], dx: NDArray[np.float64]) -> NDArray[np.float64]:
        """The configuration moved by the displacement ``dx`` (Pinocchio's ``integrate``)."""
        return np.asarray(pin.integrate(self.model, x, dx), dtype=np.float64)

    def moving(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The moving joints' values of a plant configuration [rad or m]."""
        return self.body.moving_values(self.full(x, np.zeros(self.model.nv))[0])
