"""The spatial arm's straight tip line in closed loop, on a held base or on a floating spacecraft.

:func:`simulate_spatial` plans the line (:func:`~zrm_pin.spatial.plan.plan_spatial`, sampled on the control grid
``t_k = k dt``: ``T / dt + 1`` samples, so the loop reads the plan as it is, with no interpolation) and runs it
through the general layer (:func:`~zrm_pin.multibody.simulate.simulate_reference`) on the arm's 18-link URDF: the
six motors under computed torque, the twelve passive joints following the six closures by Pinocchio's constraint
dynamics, one RK4 step per control period.

**The base.** *Fixed*: held at the identity; the run records the 6-D wrench the arm puts on it at O (the base
frame origin), its motion's part and its weight's (:meth:`~zrm_pin.multibody.Multibody.base_wrench` at the
simulated states and accelerations). *Floating*: the general layer's free-flyer base, a spacecraft of
``base_mass`` (default :data:`DEFAULT_BASE_MASS`) with its CM at O and the diagonal inertia ``base_inertia`` about
it (default :data:`DEFAULT_BASE_INERTIA`), gravity off, zero total momentum at the start; the run records its
pose (rotation vector and displacement, in the initial base frame, the inertial one).

**The laws** (``controller``). ``"computed-torque"``: the torque the rigid model needs for
``w = qdd_ref + Kd (qd_ref - qd) + Kp (q_ref - q)``. ``"reaction-free"`` (:class:`ReactionFree`): the planar
arm's reaction-free feedback (:mod:`zrm_pin.simulation.reaction_free`) with three momentum rows, the commanded
motor acceleration the one nearest to ``w`` in the metric ``H`` of the reduced mass matrix (the moving joints'
mass matrix, on a floating base with the base free to move) among those that change no angular momentum about O.

*The formulation chosen.* The three momentum rows in motor coordinates ``K(q)`` (``L = K qd``) lose rank where
``I2_vz`` changes sign (``docs/spatial.md``): a projection onto ``K a + d = 0`` would then divide by a vanishing
pivot. The balanced, layer-balanced arm's momentum is ``L = A(q) C qd`` with the constant, full-rank structural
rows ``C`` (:func:`~zrm_pin.spatial.kinematics.reaction_rows`: ``qd3 = 0``, ``h1 . qd1 = 0``, ``h2 . pd = 0``) and
``A = [|h1| z, I2(p) z, |h2| u]``, the matrix that becomes singular. The law therefore projects with ``C``:

    minimise (a - w)^T H (a - w)  subject to  C a = 0
    =>  a = w - H^-1 C^T (C H^-1 C^T)^-1 C w,

well conditioned everywhere (``C H^-1 C^T`` is 3 x 3 and positive definite whatever ``A`` does). It keeps
``C qd`` where it is: zero on a start at rest, so ``L = A C qd`` stays zero and no moment reaches the base, also
where ``K`` loses rank. It does not drive back a ``C qd`` the plant has leaked (that would need a moment). What
it removes is reported at every sample, in the general layer's own terms: the moment the plain command ``w``
would have put on a held base (minus the momentum rate ``K w + d`` it would give, ``d`` the rate at zero motor
acceleration; by RNEA on the URDF, :meth:`~zrm_pin.multibody.Multibody.base_wrench`: :attr:`ReactionFree.removed`)
and the one the commanded acceleration puts (:attr:`ReactionFree.commanded`, zero to rounding on the set).

*The reference carried onto the run's flat* (:class:`Retarget`, as the planar law carries it onto the run's
plane). A start off the reaction-free flat (``initial_offset``, a plant error: the arm is not where the plan
starts) leaves a part of the error, ``C (q_ref - q)`` [rad], that no reaction-free motion corrects. The law
therefore commands the reference's tip on the flat the run is on: the tip converges to the line and the goal
while that part stays as it started (reported, ``peak_flat_offset``), and the base stays unloaded. Plain computed
torque corrects the whole error and puts a moment on the base. Without the retargeting (``retarget=False``) the
law projects the plain command: the base stays unloaded and the arm follows the line's flat through its own
start, the tip off the line by what the uncorrected part moves it. The reference of ``min-norm`` is not
reaction-free, so the reaction-free law would remove its motion: it is refused there.

Units: SI (rad, m, s, N, N m, kg, kg m^2).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import choice, reals, shown
from ..errors import SimulationError
from ..model.hardware import EXAMPLE_BASE
from ..multibody.plant import Reduced
from ..multibody.rns import ATTITUDE_TOLERANCE, MOMENT_TOLERANCE
from ..multibody.simulate import DEFAULT_DT, GAINS, MotionSimulation, control_steps, simulate_reference
from .kinematics import (
    conditioning,
    flat_margin,
    limit_slack,
    reaction_free_basis,
    reaction_rows,
    tip,
    tip_jacobian,
    tip_jacobian_rate,
)
from .plan import DEFAULT_DURATION, FORCE_TOLERANCE, METHODS, SpatialPlan, plan_spatial
from .urdf import MODULES

if TYPE_CHECKING:
    from ..multibody import Multibody
    from .arm import SpatialArm
    from .design import SpatialDesign

__all__ = ["BASES", "CONTROLLERS", "DEFAULT_BASE_INERTIA", "DEFAULT_BASE_MASS", "RETARGET_STEPS", "RETARGET_TOL",
           "ReactionFree", "Retarget", "SpatialSimulation", "simulate_spatial"]

#: The closed-loop laws: the reaction-free projection, or plain computed torque.
CONTROLLERS = ("reaction-free", "computed-torque")

#: The bases: held at rest, or a free spacecraft.
BASES = ("fixed", "floating")

#: The floating spacecraft's mass when none is given [kg]: the planar examples' small spacecraft's.
DEFAULT_BASE_MASS = EXAMPLE_BASE.mass

#: Its diagonal inertia about its CM (at O) when none is given [kg m^2]: that spacecraft's about its axis, about
#: each axis.
DEFAULT_BASE_INERTIA = (EXAMPLE_BASE.inertia,) * 3

#: How far the control grid may miss the duration [-] (relative): ``T / dt`` must be a whole number.
GRID_TOL = 1e-9


#: Newton steps that carry the reference's tip onto the run's flat at a sample, and the tip residual that ends
#: them [m].
RETARGET_STEPS = 8
RETARGET_TOL = 1e-13


class Retarget:
    """The reference carried onto the run's own reaction-free flat: the computed-torque command the reaction-free
    law projects (see the module).

    At sample ``k`` the run is at motor angles ``q`` on the flat ``q + N x`` (:func:`~zrm_pin.spatial.kinematics.
    reaction_free_basis`); ``q*`` is its point with the reference's tip, ``tip(q*) = tip(q_ref)`` (Newton from
    ``x = N^T (q_ref - q)``), with the rate and acceleration that keep it there,
    ``(J N) y = xd_ref``, ``qd* = N y`` and ``(J N) z = xdd_ref - Jdot qd*``, ``qdd* = N z``
    (``xd_ref = J qd_ref``, ``xdd_ref = J qdd_ref + Jdot qd_ref``; ``Jdot v`` by
    :func:`~zrm_pin.spatial.kinematics.tip_jacobian_rate`), and the command is
    ``w = qdd* + Kd (qd* - qd) + Kp (q* - q)``.
    On the reference's own flat ``q* = q_ref``: the plain command. What no reaction-free motion corrects,
    ``C (q_ref - q)`` [rad], is kept in :attr:`offsets`.

    Args:
        d: The arm's design (its kinematics).
        q, qd, qdd: The reference's motor angles, rates and accelerations (N, 6) [rad, rad/s, rad/s^2].
        gains: ``(Kp [1/s^2], Kd [1/s])``.
    """

    def __init__(self, d: SpatialDesign, q: NDArray[np.float64], qd: NDArray[np.float64],
                 qdd: NDArray[np.float64], gains: tuple[float, float]) -> None:
        self.d, self.N, self.C = d, reaction_free_basis(d), reaction_rows(d)
        self.q_ref = np.asarray(q, dtype=np.float64)
        J = tip_jacobian(d, self.q_ref)
        self.p = tip(d, self.q_ref)
        self.pd = np.einsum("kij,kj->ki", J, qd)
        self.pdd = np.einsum("kij,kj->ki", J, qdd) + tip_jacobian_rate(d, self.q_ref, qd)
        self.kp, self.kd = (float(g) for g in gains)
        self.offsets: list[NDArray[np.float64]] = []

    def __call__(self, k: int, q: NDArray[np.float64], qd: NDArray[np.float64]) -> NDArray[np.float64]:
        """The command [rad/s^2] at sample ``k`` for the run's motor angles ``q`` [rad] and rates ``qd`` [rad/s]."""
        N, target = self.N, self.p[k]
        x = N.T @ (self.q_ref[k] - q)
        for _ in range(RETARGET_STEPS):
            r = target - tip(self.d, q + N @ x)
            if np.linalg.norm(r) <= RETARGET_TOL:
                break
            x = x + np.linalg.solve(tip_jacobian(self.d, q + N @ x) @ N, r)
        else:
            if not np.linalg.norm(target - tip(self.d, q + N @ x)) <= 1e3 * RETARGET_TOL:
                raise SimulationError(f"the reference's tip at t-sample {k} has no point on the run's reaction-free "
                                      "flat near it: the run left the line too far; start it nearer the plan")
        qs = q + N @ x
        A = tip_jacobian(self.d, qs) @ N
        qds = N @ np.linalg.solve(A, self.pd[k])
        qdds = N @ np.linalg.solve(A, self.pdd[k] - tip_jacobian_rate(self.d, qs, qds))
        self.offsets.append(self.C @ (self.q_ref[k] - q))
        return np.asarray(qdds + self.kd * (qds - qd) + self.kp * (qs - q), dtype=np.float64)


class ReactionFree:
    """The reaction-free feedback with the structural rows ``C`` (see the module): a
    :data:`~zrm_pin.multibody.simulate.Command` of the general layer's closed loop that records what it removed.

    Args:
        body: The arm the loop runs (the general layer's, fixed or floating base).
        C: The structural rows (3 x 6, :func:`~zrm_pin.spatial.kinematics.reaction_rows`).
        retarget: The reference carried onto the run's flat (:class:`Retarget`), whose command replaces the plain
            one; None projects the plain command as it is.

    Attributes:
        removed: Per sample, the moment [N m] (3) the command (plain or retargeted) would have put on a held base
            at O.
        commanded: Per sample, the moment [N m] (3) of the commanded acceleration, the same way.
    """

    def __init__(self, body: Multibody, C: NDArray[np.float64], retarget: Retarget | None = None) -> None:
        self.body, self.C, self.retarget = body, np.asarray(C, dtype=np.float64), retarget
        self._mv = np.array([body.model.joints[body.model.getJointId(n)].idx_v for n in body.joints], dtype=np.intp)
        self.removed: list[NDArray[np.float64]] = []
        self.commanded: list[NDArray[np.float64]] = []

    def project(self, w: NDArray[np.float64], H: NDArray[np.float64]) -> NDArray[np.float64]:
        """The acceleration nearest to ``w`` [rad/s^2] in the metric ``H`` (6 x 6) with ``C a = 0``."""
        C = self.C
        HiCt = np.linalg.solve(H, C.T)
        return np.asarray(w - HiCt @ np.linalg.solve(C @ HiCt, C @ w), dtype=np.float64)

    def moment(self, q: NDArray[np.float64], v: NDArray[np.float64], reduced: Reduced,
               a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The moment [N m] at O that the motor acceleration ``a`` puts on a held base at the state ``(q, v)``
        (the general layer's base wrench, its motion's part)."""
        acc = np.zeros(self.body.model.nv)
        acc[6:] = reduced.S @ a + reduced.c
        return np.asarray(self.body.base_wrench(q, v, acc).momentum[3:], dtype=np.float64)

    def __call__(self, k: int, q: NDArray[np.float64], v: NDArray[np.float64], w: NDArray[np.float64],
                 reduced: Reduced) -> NDArray[np.float64]:
        if self.retarget is not None:
            w = self.retarget(k, self.body.moving_values(q), v[self._mv])
        a = self.project(w, reduced.metric())
        self.removed.append(self.moment(q, v, reduced, w))
        self.commanded.append(self.moment(q, v, reduced, a))
        return a


@dataclass(frozen=True)
class SpatialSimulation:
    """A closed-loop run of a spatial tip line (see the module).

    Attributes:
        design: The arm's design (its kinematics).
        plan: The planned line the run follows (its samples on the control grid, its wrench along the reference).
        run: The general layer's run (motor angles, torques, full states, base wrench or pose, closure gaps).
        controller: ``"reaction-free"`` or ``"computed-torque"``.
        base_mass: The spacecraft's mass [kg] (None on a fixed base); base_inertia: its diagonal inertia about its
            CM at O [kg m^2].
        initial_offset: What the run's start adds to the plan's [rad] (6).
        tip: The simulated tip (module 2's end effector) in the inertial frame (N, 3) [m].
        cm: The 18 links' CM distance from O in the base frame (N,) [m].
        removed, commanded: The reaction-free law's moments [N m] (N, 3) (:class:`ReactionFree`); None under
            computed torque.
        flat_offset: The part of the error no reaction-free motion corrects, ``C (q_ref - q)`` (N, 3) [rad]
            (:class:`Retarget`); None when the reference is not retargeted.
    """

    design: SpatialDesign = field(repr=False)
    plan: SpatialPlan
    run: MotionSimulation = field(repr=False)
    controller: str
    base_mass: float | None
    base_inertia: tuple[float, float, float] | None
    initial_offset: NDArray[np.float64]
    tip: NDArray[np.float64] = field(repr=False)
    cm: NDArray[np.float64] = field(repr=False)
    removed: NDArray[np.float64] | None = field(repr=False)
    commanded: NDArray[np.float64] | None = field(repr=False)
    flat_offset: NDArray[np.float64] | None = field(repr=False, default=None)

    @property
    def floating(self) -> bool:
        """Whether the base is the floating spacecraft."""
        return self.run.body.base == "floating"

    def _as_plan(self) -> SpatialPlan:
        """The plan with the simulated motion in place of the planned one (its figures measured on the run)."""
        run, d, n = self.run, self.plan, len(self.run.t)
        zero = np.zeros((n, 6))
        w = run.wrench
        q = run.qm
        sigma = conditioning(self.design, q)[0] if d.method == "rns" else np.asarray(
            np.linalg.svd(tip_jacobian(self.design, q), compute_uv=False)[:, -1], dtype=float)
        return dataclasses.replace(
            d, t=run.t, q=q, qd=run.vm, qdd=run.a[:, self._motors()], tip=self.tip, cm=self.cm,
            wrench=zero if w is None else w.total, momentum_wrench=zero if w is None else w.momentum,
            gravity_wrench=zero if w is None else w.gravity, sigma=sigma, slack=limit_slack(q), flat=flat_margin(q))

    def _motors(self) -> NDArray[np.intp]:
        body = self.run.body
        return np.array([body.model.joints[body.model.getJointId(n)].idx_v for n in body.joints], dtype=np.intp)

    def summary(self) -> dict[str, Any]:
        """Return what ``zrm simulate --arm spatial --json`` prints (SI units; None where a figure does not apply).

        The keys of ``zrm plan --arm spatial`` (:meth:`~zrm_pin.spatial.plan.SpatialPlan.summary`), measured on the
        simulated motion: ``peak_base_force`` [N] and ``peak_base_moment`` [N m] the largest norms of the motion's
        part of the held base's wrench (None on a floating base), ``tip_line_error`` and ``goal_tip_error`` [m] of
        the simulated tip (inertial frame), ``reactionless`` (fixed base: within ``reactionless_tolerance`` [N m]
        and ``force_tolerance`` [N]; floating: the attitude within ``attitude_tolerance`` [rad]). Then the closed
        loop's: ``base``, ``controller``, ``dt`` [s], ``max_tracking_error`` and ``final_tracking_error`` [rad],
        ``peak_torque`` [N m], ``max_closure_gap`` [m]; on a floating base ``base_mass`` [kg], ``base_inertia``
        [kg m^2], ``base_attitude_peak`` / ``base_attitude_final`` [rad], ``base_rotation_final`` [rad],
        ``base_position_final`` [m], ``momentum_drift`` [-] and its parts; under the reaction-free law
        ``peak_removed_moment`` and ``peak_commanded_moment`` [N m] (:class:`ReactionFree`) and
        ``peak_flat_offset`` [rad] (:class:`Retarget`); the plan's own
        ``plan_peak_base_moment`` [N m] along the reference; ``initial_offset`` [rad].
        """
        s = self._as_plan().summary()
        r = self.run.summary()
        if self.floating:
            for key in ("peak_base_force", "peak_base_moment", "peak_gravity_force", "peak_gravity_moment",
                        "peak_total_base_force", "peak_total_base_moment"):
                s[key] = None
            s["reactionless"] = bool(r["base_attitude_peak"] <= ATTITUDE_TOLERANCE)
        s |= {"reactionless_tolerance": None if self.floating else MOMENT_TOLERANCE,
              "force_tolerance": None if self.floating else FORCE_TOLERANCE,
              "attitude_tolerance": ATTITUDE_TOLERANCE if self.floating else None,
              "base": r["base"], "controller": self.controller, "dt": r["dt"],
              "initial_offset": self.initial_offset.tolist(),
              "max_tracking_error": r["max_tracking_error"], "final_tracking_error": r["final_tracking_error"],
              "peak_torque": r["peak_torque"], "max_closure_gap": r["max_closure_gap"],
              "base_mass": self.base_mass, "base_inertia": None if self.base_inertia is None else
              list(self.base_inertia)}
        s |= {key: r[key] for key in ("base_attitude_peak", "base_attitude_final", "base_rotation_final",
                                      "base_position_final", "momentum_drift", "linear_momentum_drift",
                                      "angular_momentum_drift")}
        s["peak_removed_moment"] = None if self.removed is None else _peak(self.removed)
        s["peak_commanded_moment"] = None if self.commanded is None else _peak(self.commanded)
        s["peak_flat_offset"] = None if self.flat_offset is None else _peak(self.flat_offset)
        s["plan_peak_base_moment"] = _peak(self.plan.momentum_wrench[:, 3:])
        s["frames"] = r["frames"]
        return s

    def csv(self) -> str:
        """The run per sample as CSV (:meth:`~zrm_pin.multibody.simulate.MotionSimulation.csv`: t, each motor's
        angle, reference and torque, the base wrench or pose, the closure gap), then the tip ``tip_x tip_y tip_z
        [m]`` (inertial frame) and, under the reaction-free law, the moment it removed ``removed_nx .. nz [N m]``."""
        extra: list[tuple[str, ArrayLike]] = [(f"tip_{c} [m]", self.tip[:, i]) for i, c in enumerate("xyz")]
        if self.removed is not None:
            extra += [(f"removed_n{c} [N m]", self.removed[:, i]) for i, c in enumerate("xyz")]
        return self.run.csv(extra)


def _peak(moments: NDArray[np.float64]) -> float:
    return float(np.linalg.norm(moments, axis=1).max())


def _body(arm: SpatialArm, base: str, gravity: bool, base_mass: float | None,
          base_inertia: ArrayLike | None) -> tuple[Multibody, float | None, tuple[float, float, float] | None]:
    """The general layer's arm on the base asked for, and the spacecraft's mass and inertia (None on a held base)."""
    if base == "fixed":
        if base_mass is not None or base_inertia is not None:
            raise SimulationError("--base-mass and --base-inertia are the floating spacecraft's; add --base floating, "
                                  "or leave them out on the fixed base")
        return arm.multibody(gravity), None, None
    if gravity:
        raise SimulationError("a floating base in gravity is in free fall, which is not modelled; give --gravity "
                              "off (the default on a floating base)")
    from ..multibody import Multibody

    mass = DEFAULT_BASE_MASS if base_mass is None else base_mass
    inertia = DEFAULT_BASE_INERTIA if base_inertia is None else base_inertia
    body = Multibody.from_string(arm.urdf(), base="floating", base_mass=mass, base_inertia=inertia, gravity=False)
    J = np.diag(body.base_inertia.inertia)
    return body, float(body.base_inertia.mass), (float(J[0]), float(J[1]), float(J[2]))


def _grid(duration: float, dt: float) -> int:
    """The samples of a ``duration`` [s] on the control grid of ``dt`` [s]: ``T / dt + 1``, refused when ``T / dt``
    is not a whole number (no interpolation is made)."""
    T, h = float(duration), float(dt)
    if not (np.isfinite(T) and np.isfinite(h) and T > 0 and h > 0):
        raise SimulationError(f"--duration = {shown(duration)} s and --dt = {shown(dt)} s must be finite and > 0; "
                              "give positive times")
    h, steps = control_steps(T, h)  # the period's range and the run's length, before the line is planned
    if abs(steps * h - T) > GRID_TOL * T:
        raise SimulationError(f"--duration = {T:g} s is not a whole number of control periods --dt = {h:g} s "
                              f"({T / h:.6g}); give a duration that is a multiple of dt")
    return int(steps) + 1


def simulate_spatial(arm: SpatialArm, goal: ArrayLike, q_from: ArrayLike | None = None, method: str = "rns",
                     duration: float = DEFAULT_DURATION, gravity: bool = False, base: str = "fixed",
                     base_mass: float | None = None, base_inertia: ArrayLike | None = None,
                     controller: str | None = None, dt: float = DEFAULT_DT,
                     initial_offset: ArrayLike | None = None, retarget: bool = True,
                     gains: tuple[float, float] = GAINS) -> SpatialSimulation:
    """Plan the straight tip line and run it in closed loop on the 18-link URDF (see the module).

    Args:
        arm: The spatial arm.
        goal: The line's end [m] in the base frame (3).
        q_from: The six motor angles at the line's start [rad] (default the arm's home).
        method: ``"rns"`` (reaction-free) or ``"min-norm"`` (least joint-rate norm).
        duration: The quintic's travel time [s], a whole number of control periods.
        gravity: Gravity (9.81 m/s^2 along -z) on a fixed base; off on a floating one.
        base: ``"fixed"`` (held at rest) or ``"floating"`` (a free spacecraft).
        base_mass: The spacecraft's mass [kg] (floating only; default :data:`DEFAULT_BASE_MASS`).
        base_inertia: Its diagonal inertia ``IXX IYY IZZ`` about its CM at O [kg m^2] (floating only; default
            :data:`DEFAULT_BASE_INERTIA`).
        controller: ``"reaction-free"`` or ``"computed-torque"`` (default: reaction-free with ``rns``,
            computed torque with ``min-norm``, whose reference is not reaction-free).
        dt: The control period and RK4 step [s].
        initial_offset: Added to the plan's start where the run starts [rad] (6), a plant error (default none).
        retarget: Under the reaction-free law, carry the reference onto the run's own flat (:class:`Retarget`,
            the default) or project the plain command as it is.
        gains: ``(Kp [1/s^2], Kd [1/s])`` of the computed-torque command.

    Raises:
        PlanningError: The plan's refusals (:func:`~zrm_pin.spatial.plan.plan_spatial`).
        SimulationError: An unknown base or controller (a ChoiceError), the reaction-free law with ``min-norm``,
            spacecraft options on a fixed base, gravity on a floating one, a duration that is not a whole number
            of periods, a bad offset, or the general layer's refusals (:func:`~zrm_pin.multibody.simulate.
            simulate_reference`).
    """
    base = choice(base, "base", BASES)
    method = choice(method, "method", METHODS)
    law = choice(controller, "controller", CONTROLLERS) if controller is not None else (
        "reaction-free" if method == "rns" else "computed-torque")
    if law == "reaction-free" and method != "rns":
        raise SimulationError(f"--controller reaction-free keeps the base unloaded, and the {method} line is not "
                              "reaction-free: the law would remove its motion; use --controller computed-torque")
    offset = np.zeros(6) if initial_offset is None else reals(initial_offset, "initial_offset", SimulationError,
                                                             "rad").reshape(-1)
    if offset.size != 6:
        raise SimulationError(f"initial_offset has {offset.size} values; give six motor angles [rad]")
    body, mass, inertia = _body(arm, base, bool(gravity), base_mass, base_inertia)
    samples = _grid(duration, dt)
    plan = plan_spatial(arm, goal, q_from, method=method, duration=duration, gravity=bool(gravity), samples=samples)
    command = carry = None
    if law == "reaction-free":
        carry = Retarget(arm.design, plan.q, plan.qd, plan.qdd, gains) if retarget else None
        command = ReactionFree(body, reaction_rows(arm.design), carry)
    run = simulate_reference(body, plan.q, plan.qd, plan.qdd, dt=dt, gains=gains, start=plan.q[0] + offset,
                             command=command)
    tip, cm = _observe(arm, body, run)
    return SpatialSimulation(arm.design, plan, run, law, mass, inertia, offset, tip, cm,
                             None if command is None else np.array(command.removed),
                             None if command is None else np.array(command.commanded),
                             None if carry is None else np.array(carry.offsets))


def _observe(arm: SpatialArm, body: Multibody, run: MotionSimulation) -> tuple[NDArray[np.float64],
                                                                                NDArray[np.float64]]:
    """The simulated tip in the inertial frame (N, 3) [m] and the 18 links' CM distance from O in the base frame
    (N,) [m] (Pinocchio on the run's full configurations)."""
    held = arm.multibody(False)  # the same tree, its base massless: its CM is the links'
    frame = body.frame_id(f"{MODULES[1]}link9")
    point = np.array([-arm.design.module2.l[8], 0.0, 0.0])
    identity = pin.neutral(held.model)[:7]
    tips, cms = np.zeros((len(run.q), 3)), np.zeros(len(run.q))
    for k, q in enumerate(run.q):
        pin.framesForwardKinematics(body.model, body.data, q)
        tips[k] = body.data.oMf[frame].act(point)
        cms[k] = float(np.linalg.norm(pin.centerOfMass(held.model, held.data, np.r_[identity, q[7:]])))
    return tips, cms
