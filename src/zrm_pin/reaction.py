"""The reactionless verdict: whether a motion puts (almost) no moment on the base, and why not.

One law for plans (:func:`zrm_pin.motion.plan`) and simulated runs (:func:`zrm_pin.simulation.simulate`).
A motion is *reactionless* when its peak base moment ``max |n_z|`` about the motor axis O is at most a
tolerance (default :data:`DEFAULT_TOLERANCE` = 1e-6 N m). The moment about O is minus the sum of the
motor torques, ``n_z = -1^T (H qdd + V + G)``, and splits into four shares whose peaks bound it,
``|n_z| <= gravity + off-plane + feedback + coupling``:

* **gravity**: the static part ``-1^T G``, the weight acting on the CM's offset from O (the robot's
  ``static_wrench``);
* **off-plane**: ``-h11 lambda . qdd_ref = -h11 b''``, the constant diagonal of H turning the planned
  (reference) motion off its plane ``lambda . q = b`` (Eq. 14);
* **feedback** (simulation only): ``-h11 lambda . (qdd - qdd_ref)``, the same for the run's deviation
  from its reference (tracking error: capped motors, a controller's model that is not the plant's, joint
  friction the controller does not cancel). Friction is internal to the arm but at the three motor joints,
  whose bearings hold the links on the base, and the moment about O is the rate of the arm's angular
  momentum whatever the torques that cause it: friction adds no share of its own but, left
  uncompensated, drives the run off its reference and off its plane, and that shows here (with the
  computed-torque law on the exact design, ``n_z`` is the base joints' friction seen through the
  high-pass ``s^2 / (s^2 + Kd s + Kp)``: its changes reach the base, its steady part the feedback absorbs);
* **coupling**: the rest of the dynamic part, ``-1^T ((H - diag H) qdd + V)``: the off-diagonal terms
  of H and their centripetal terms, which only a design that misses Eq. (10) has.

Rounding. The moment is a sum of terms as large as the motors' torques, so double precision leaves a few
``eps`` (2.2e-16) of them in ``n_z`` even on an exact design: about 1e-15 of the motion's momentum-change scale
``max_t sum_i |k_i qdd_i|`` [N m] (``k`` the momentum row), measured up to 2.1e-15 on the exact design with and
without rotors, from 1.5 s down to 1e-6 s quintics. A peak within :data:`ROUNDING_RTOL` of that scale (the
*rounding floor*) is rounding, not a coupling: the verdict calls the motion reactionless when the peak is within
the larger of the tolerance and the floor, and says which. At ordinary speeds the floor is far below the
tolerance (1.2e-13 N m for the paper's 1.5 s motion); it matters when the torques are huge (a 1e-5 s motion
needs 1e10 N m, and its rounding alone is 2e-5 N m), where a real coupling, a part of the torques of order
Eq. (10)'s residual, still stands far above it (Table I as printed: about 3e-5 of them).

When the peak exceeds the tolerance and the floor, each share of at least :data:`REASON_SHARE` of the peak is a reason
(at least one is, since the four bound the peak), named and worded with its figures and units.

The design. Eq. (10)'s residual ``A lc - r`` [kg m] has three CM rows (the first mass moments ``k_i``
of the link sets: the CM offset) and three coupling rows (``c12 / l1``, ``c13 / l1``, ``c23 / l5``: the
off-diagonal H); :func:`~zrm_pin.model.design.balance_residual` computes it from the parameter set, so
it is known when the verdict is given an :class:`~zrm_pin.arm.Arm`. A
:class:`~zrm_pin.model.robot.Robot` does not carry its parameters: then the residual is None, and the
design shows by what Pinocchio measures along the motion, the largest off-diagonal H [kg m^2] and CM
offset [m] (both given in every case), and the plane normal comes from the robot's constant mass-matrix
diagonal, ``lambda = diag(H) / h11``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import MAX_RATE, ErrorClass, finite, flag, shown, state_rows
from .arm import Arm
from .errors import ParamsError, PlanningError, SimulationError
from .model.design import balance_residual
from .model.parameters import loaded_params
from .model.robot import Robot

__all__ = ["DEFAULT_TOLERANCE", "REASON_SHARE", "ROUNDING_RTOL", "Reason", "ReactionVerdict", "check_tolerance",
           "reaction_verdict"]

#: Peak base moment [N m] up to which a motion is called reactionless (plan(..., tolerance=...)).
DEFAULT_TOLERANCE = 1e-6

#: The rounding floor's share of the motion's momentum-change scale ``max_t sum_i |k_i qdd_i|`` [-]: about 450
#: ``eps``, 50 times the largest rounding measured (see the module docstring).
ROUNDING_RTOL = 1e-13

#: A share of the moment is a reason when its peak is at least this fraction of the peak base moment.
REASON_SHARE = 0.01

#: Largest magnitude of a wrench sample taken [N, N m]: far beyond any arm's, it keeps the shares' sums finite.
#: Angles [rad] are at most :data:`~zrm_pin._checks.MAX_INPUT` = 1e6, accelerations [rad/s^2]
#: :data:`~zrm_pin._checks.MAX_RATE` = 1e30.
MAX_WRENCH = 1e100

#: Configurations along a motion at which the design's off-diagonal H and CM offset are measured.
DESIGN_SAMPLES = 201


class Reason(NamedTuple):
    """Why a motion is not reactionless.

    Attributes:
        cause: ``"gravity"``, ``"off-plane"``, ``"feedback"`` or ``"coupling"``.
        moment: The peak of this share of the base moment [N m].
        text: One sentence with the figures and their units.
    """

    cause: str
    moment: float
    text: str


@dataclass(frozen=True)
class ReactionVerdict:
    """Whether a motion is reactionless, its moment shares and the figures behind them.

    Attributes:
        reactionless: ``peak_base_moment <= tolerance``.
        tolerance: The tolerance [N m].
        peak_base_moment: ``max |n_z|`` about O [N m].
        gravity_moment: Peak of the static share (the weight on the CM offset) [N m].
        dynamic_moment: Peak of the dynamic part, ``n_z`` minus the static share [N m].
        off_plane_moment: Peak of ``h11 |lambda . qdd_ref|`` [N m].
        feedback_moment: Peak of ``h11 |lambda . (qdd - qdd_ref)|`` [N m] (0 for a plan).
        coupling_moment: Peak of the rest of the dynamic part [N m].
        balance_residual: Largest ``|A lc - r|`` of Eq. (10) [kg m], None if the parameters are unknown.
        cm_residual: Largest of its three CM rows [kg m], or None.
        coupling_residual: Largest of its three coupling rows [kg m], or None.
        off_diagonal_inertia: Largest ``|h_ij|``, i != j, along the motion [kg m^2].
        cm_offset: Largest distance of the system CM from O along the motion [m].
        gravity: Gravity magnitude [m/s^2].
        off_plane: Largest ``|b(q) - b(q_start)|`` of the planned (reference) motion [rad].
        plane_change: ``b(q_end) - b(q_start)`` of the planned motion [rad] (non-zero: ends on another plane).
        run_off_plane: Largest ``|b(q) - b(q_start)|`` of the simulated run [rad], None for a plan.
        tracking_error: Largest ``|q - q_ref|`` [rad], None for a plan.
        saturated: Whether the motors were capped below what the controller asked.
        friction_mismatch: Peak of the joint friction the motors feel that the controller's compensation
            does not cancel, ``|S^T tau_f - nominal|`` [N m] (0 for a plan or without friction).
        joint_friction: Peak of the joint friction the motors feel, ``|S^T tau_f|`` [N m] (0 for a plan or
            without friction).
        reasons: The shares that make it not reactionless, largest first (empty when reactionless).
        floating: Whether the motion ran on a floating base: the moment is then about the base's CM, and the
            rest of the dynamic part (``coupling_moment``) holds the base's own motion too.
        moment_scale: The motion's momentum-change scale ``max_t sum_i |k_i qdd_i|`` [N m].
        rounding_floor: :data:`ROUNDING_RTOL` of it [N m]: a peak within it is rounding.
    """

    reactionless: bool
    tolerance: float
    peak_base_moment: float
    gravity_moment: float
    dynamic_moment: float
    off_plane_moment: float
    feedback_moment: float
    coupling_moment: float
    balance_residual: float | None
    cm_residual: float | None
    coupling_residual: float | None
    off_diagonal_inertia: float
    cm_offset: float
    gravity: float
    off_plane: float
    plane_change: float
    run_off_plane: float | None
    tracking_error: float | None
    saturated: bool
    reasons: tuple[Reason, ...]
    friction_mismatch: float = 0.0
    joint_friction: float = 0.0
    floating: bool = False
    moment_scale: float = 0.0
    rounding_floor: float = 0.0

    @property
    def text(self) -> str:
        """One line: the verdict, the peak against the tolerance (and the rounding floor) and the reasons."""
        head = f"peak base moment {_n(self.peak_base_moment, 'N m')}"
        floor = (f"the rounding floor {_n(self.rounding_floor, 'N m')} ({ROUNDING_RTOL:g} of the motion's "
                 f"momentum-change scale {_n(self.moment_scale, 'N m')}, max sum |k_i qdd_i|)")
        if self.reactionless and self.peak_base_moment > self.tolerance:
            return (f"reactionless to rounding: {head} is above the tolerance {_n(self.tolerance, 'N m')} but within "
                    f"{floor}: double precision resolves no smaller moment at these torques")
        if self.reactionless:
            return f"reactionless: {head}, within the tolerance {_n(self.tolerance, 'N m')}"
        also = f" and {floor}" if self.rounding_floor > self.tolerance else ""
        return (f"not reactionless: {head} is above the tolerance {_n(self.tolerance, 'N m')}{also}: "
                + "; ".join(r.text for r in self.reasons))

    def figures(self) -> dict[str, Any]:
        """Return the figures behind the verdict (SI units: N m, kg m, kg m^2, m, m/s^2, rad)."""
        names = ("gravity_moment", "dynamic_moment", "off_plane_moment", "feedback_moment", "coupling_moment",
                 "balance_residual", "cm_residual", "coupling_residual", "off_diagonal_inertia", "cm_offset",
                 "gravity", "off_plane", "plane_change", "run_off_plane", "tracking_error", "saturated",
                 "friction_mismatch", "joint_friction", "moment_scale", "rounding_floor")
        return {name: getattr(self, name) for name in names}

    def summary(self) -> dict[str, Any]:
        """Return the keys every plan and run summary carries.

        ``reactionless`` (bool), ``reactionless_tolerance`` [N m], ``reactionless_rounding_floor`` [N m] (the
        verdict takes the larger of the two), ``reactionless_reasons`` (a list of ``{"cause", "moment" [N m],
        "text"}``, empty when reactionless) and ``reaction_causes`` (:meth:`figures`).
        """
        return {"reactionless": self.reactionless, "reactionless_tolerance": self.tolerance,
                "reactionless_rounding_floor": self.rounding_floor,
                "reactionless_reasons": [r._asdict() for r in self.reasons], "reaction_causes": self.figures()}


def check_tolerance(value: object, error: ErrorClass) -> float:
    """Return a reactionless tolerance [N m] as a finite float >= 0, or raise ``error`` saying what to give."""
    tol = finite(value, "tolerance", error, bound=None)
    if tol < 0:
        raise error(f"tolerance = {shown(value)} N m is negative; give a peak base moment >= 0 [N m] "
                    f"({DEFAULT_TOLERANCE:g} is the default)")
    return tol


def reaction_verdict(design: Arm | Robot, q: ArrayLike, qdd: ArrayLike, wrench: ArrayLike,
                     static_wrench: ArrayLike, tolerance: float = DEFAULT_TOLERANCE, *,
                     q_ref: ArrayLike | None = None, qdd_ref: ArrayLike | None = None,
                     saturated: bool = False, friction_mismatch: float = 0.0,
                     joint_friction: float = 0.0) -> ReactionVerdict:
    """Judge a sampled motion: reactionless or not, and why not.

    Args:
        design: The arm (its parameters give Eq. (10)'s residual) or its robot (see the module docstring).
        q, qdd: The motion's angles [rad] and accelerations [rad/s^2], (N, 3).
        wrench: Its base wrench about O [N, N m], (N, 6) (``Robot.tree_wrenches``).
        static_wrench: The static part of it, (N, 6).
        tolerance: Largest peak base moment called reactionless [N m], >= 0.
        q_ref, qdd_ref: A simulated run's reference [rad, rad/s^2], (N, 3); None for a plan (the motion
            is its own reference).
        saturated: Whether the motors were capped below what the controller asked.
        friction_mismatch: Peak joint friction at the motors the controller did not cancel [N m], >= 0.
        joint_friction: Peak joint friction at the motors [N m], >= 0. ``simulate`` gives both; the feedback
            reason names the friction not cancelled when it is more than :data:`REASON_SHARE` of the joint
            friction (not, or not fully, compensated; or compensated where there is none), else, if there is
            friction, that it was compensated at the control instants only.

    Raises:
        PlanningError: For a plan (no ``q_ref``): a design that is not an arm or a robot, samples that are not
            finite real arrays of one length N >= 1 and of the shapes above (angles at most 1e6 rad,
            accelerations 1e30 rad/s^2, wrenches :data:`MAX_WRENCH`), a tolerance that is not a finite
            number >= 0 (:func:`plan` checks it first), ``saturated`` not true or false, or friction figures
            that are not finite numbers >= 0.
        SimulationError: The same for a run (``q_ref`` given); also ``q_ref`` without ``qdd_ref`` or the reverse.
    """
    simulated = q_ref is not None or qdd_ref is not None
    error: ErrorClass = SimulationError if simulated else PlanningError
    if simulated and (q_ref is None or qdd_ref is None):
        given, missing = ("q_ref", "qdd_ref") if qdd_ref is None else ("qdd_ref", "q_ref")
        raise SimulationError(f"{given} is given without {missing}; give both for a run (the reference's angles "
                              "and accelerations), or neither for a plan")
    if not isinstance(design, (Arm, Robot)):
        raise error(f"design is a {type(design).__name__}, not an Arm or a Robot; give zrm_pin.Arm.exact() "
                    "(or another Arm) or its .robot")
    saturated = flag(saturated, "saturated", error, "the motors were capped")
    mismatch, felt = (_torque(x, name, error) for x, name in ((friction_mismatch, "friction_mismatch"),
                                                               (joint_friction, "joint_friction")))
    tol = check_tolerance(tolerance, error)
    q = state_rows(q, "q", "rad", error)
    n = len(q)
    qdd = state_rows(qdd, "qdd", "rad/s^2", error, rows=n, bound=MAX_RATE)
    nz = state_rows(wrench, "wrench", "N, N m", error, width=6, rows=n, bound=MAX_WRENCH)[:, 5]
    static = state_rows(static_wrench, "static_wrench", "N, N m", error, width=6, rows=n, bound=MAX_WRENCH)[:, 5]
    qr = q if q_ref is None else state_rows(q_ref, "q_ref", "rad", error, rows=n)
    ar = qdd if qdd_ref is None else state_rows(qdd_ref, "qdd_ref", "rad/s^2", error, rows=n, bound=MAX_RATE)
    robot, lam, h11, residual = _design(design, q[0])
    dynamic = nz - static
    plane_ref, plane_dev = h11 * (ar @ lam), h11 * ((qdd - ar) @ lam)
    coupling = dynamic + plane_ref + plane_dev
    b_ref = qr @ lam
    b_run = q @ lam
    off_diagonal, cm_offset = _design_effects(robot, q)
    peak = float(np.abs(nz).max())
    scale = float((np.abs(qdd) @ np.abs(h11 * lam)).max())  # k = h11 lambda, the momentum row
    floor = ROUNDING_RTOL * scale
    v = ReactionVerdict(
        reactionless=bool(peak <= max(tol, floor)), tolerance=tol, peak_base_moment=peak,
        gravity_moment=_peak(static), dynamic_moment=_peak(dynamic), off_plane_moment=_peak(plane_ref),
        feedback_moment=_peak(plane_dev), coupling_moment=_peak(coupling),
        balance_residual=None if residual is None else float(np.abs(residual).max()),
        cm_residual=None if residual is None else float(np.abs(residual[:3]).max()),
        coupling_residual=None if residual is None else float(np.abs(residual[3:]).max()),
        off_diagonal_inertia=off_diagonal, cm_offset=cm_offset,
        gravity=float(np.linalg.norm(robot.model.gravity.linear)),
        off_plane=_peak(b_ref - b_ref[0]), plane_change=float(b_ref[-1] - b_ref[0]),
        run_off_plane=_peak(b_run - b_run[0]) if simulated else None,
        tracking_error=_peak(q - qr) if simulated else None, saturated=bool(saturated), reasons=(),
        friction_mismatch=mismatch, joint_friction=felt,
        floating=isinstance(design, Arm) and design.base is not None, moment_scale=scale, rounding_floor=floor)
    return v if v.reactionless else replace(v, reasons=_reasons(v))


def _design(design: Arm | Robot, q0: NDArray[np.float64]) -> tuple[Robot, NDArray[np.float64], float,
                                                                      NDArray[np.float64] | None]:
    """Return the robot, the plane normal [-], the first entry of the momentum row k1 [kg m^2] and Eq. (10)'s
    residual [kg m] of the loaded links (None for a robot).

    The momentum row ``k`` (angular momentum about the base axis per unit joint rate) includes the payload and
    the rotors; on the paper's arm ``k = diag(H)``. The residual is that of the links with the payload lumped
    into link 9 (``rebalance.loaded_params``); a payload off link 9's line cannot be lumped, and then the
    residual is the bare links'.
    """
    if isinstance(design, Arm):
        try:
            links = loaded_params(design.params, design.payload)
        except ParamsError:
            links = design.params
        return design.robot, np.asarray(design.lam), float(design.momentum_row[0]), balance_residual(links)
    k = design.mean_momentum_row()
    return design, k / k[0], float(k[0]), None


def _design_effects(robot: Robot, q: NDArray[np.float64]) -> tuple[float, float]:
    """Return the largest off-diagonal ``|h_ij|`` [kg m^2] and CM offset [m] at up to :data:`DESIGN_SAMPLES` points."""
    picks = np.unique(np.linspace(0, len(q) - 1, min(len(q), DESIGN_SAMPLES)).round().astype(int))
    H = robot.mass_matrices(q[picks])
    off = np.abs(H * (1.0 - np.eye(3))).max(initial=0.0)
    cm = np.hypot(*robot.centers_of_mass(q[picks])[:, :2].T).max(initial=0.0)
    return float(off), float(cm)


def _reasons(v: ReactionVerdict) -> tuple[Reason, ...]:
    """Return the shares of at least :data:`REASON_SHARE` of the peak, largest first, each worded."""
    def residual(value: float | None, rows: str) -> str:
        if value is None:
            return "Eq. (10) residual unknown: a robot carries no parameters; give the Arm, not its robot, to see it"
        return f"the design misses Eq. (10)'s {rows} rows by {_n(value, 'kg m')}"

    causes = ["motors capped"] if v.saturated else []
    if v.friction_mismatch > REASON_SHARE * v.joint_friction:
        causes.append(f"joint friction at the motors not cancelled, up to {_n(v.friction_mismatch, 'N m')}")
    elif v.joint_friction > 0:
        causes.append(f"joint friction up to {_n(v.joint_friction, 'N m')} at the motors compensated at the control "
                      "instants only")
    why = f" ({', '.join(causes)})" if causes else ""
    texts = {
        "gravity": (v.gravity_moment,
                    f"gravity ({_n(v.gravity, 'm/s^2')}) acts on a CM up to {_n(v.cm_offset, 'm')} from O "
                    f"({residual(v.cm_residual, 'CM')}): {_n(v.gravity_moment, 'N m')} static moment "
                    f"(the dynamic part peaks at {_n(v.dynamic_moment, 'N m')})"),
        "off-plane": (v.off_plane_moment,
                      f"the {'reference' if v.tracking_error is not None else 'motion'} leaves its plane "
                      f"lambda . q = b by up to {_n(v.off_plane, 'rad')} and ends "
                      f"{_n(v.plane_change, 'rad')} from it: {_n(v.off_plane_moment, 'N m')} through h11 b''"),
        "feedback": (v.feedback_moment,
                     f"feedback: the run strays up to {_n(v.tracking_error or 0.0, 'rad')} from its reference"
                     f"{why} and up to {_n(v.run_off_plane or 0.0, 'rad')} "
                     f"off the plane: {_n(v.feedback_moment, 'N m')}"),
        "coupling": (v.coupling_moment,
                     (f"{_n(v.coupling_moment, 'N m')} through the base's own motion (on a floating base the "
                      "links' accelerations carry the base's) and the couplings of H, whose off-diagonal terms reach "
                      f"{_n(v.off_diagonal_inertia, 'kg m^2')}" if v.floating else
                      f"H has off-diagonal terms up to {_n(v.off_diagonal_inertia, 'kg m^2')} "
                      f"({residual(v.coupling_residual, 'coupling')}): {_n(v.coupling_moment, 'N m')} "
                      "through the couplings")),
    }
    floor = REASON_SHARE * v.peak_base_moment
    found = [Reason(cause, moment, text) for cause, (moment, text) in texts.items() if moment >= floor]
    return tuple(sorted(found, key=lambda r: -r.moment))


def _torque(value: object, name: str, error: ErrorClass) -> float:
    """Return a peak torque [N m] as a finite float >= 0, or raise ``error`` saying what to give."""
    v = finite(value, name, error, bound=None)
    if v < 0:
        raise error(f"{name} = {shown(value)} N m is negative; give a peak torque >= 0 [N m]")
    return v


def _peak(x: NDArray[np.float64]) -> float:
    """Return ``max |x|``."""
    return float(np.abs(x).max())


def _n(value: float, unit: str) -> str:
    """Return a figure with three significant digits and its unit."""
    return f"{value:.3g} {unit}"
