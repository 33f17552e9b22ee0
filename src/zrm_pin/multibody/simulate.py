"""Closed-loop simulation of any arm read from its URDF: computed torque on its moving joints, on a held or free base.

Two entry points, one loop. :func:`simulate_reference` runs the arm of a :class:`~zrm_pin.multibody.body.Multibody`
along any reference of its moving joints given as samples on the control grid ``t_k = k dt`` (values, rates and
accelerations: a planned path, read as it is, with no interpolation); :func:`simulate_motion` runs the joint line
``qm(t) = q0 + (q1 - q0) s(t / T)`` (:class:`~zrm_pin.multibody.motion.JointMotion`: the quintic ``s``, at rest at
both ends, or the linear one, at constant rate), sampled on that grid. Both return a :class:`MotionSimulation`:

* **The plant** (:class:`~zrm_pin.multibody.plant.Plant`). On a *fixed* base the root free-flyer is locked at the
  identity: the arm's own model. On a *floating* base the whole model moves (gravity must be off: no external
  wrench), starting at zero total momentum (:meth:`~zrm_pin.multibody.body.Multibody.base_velocity`). An open arm
  moves by ``pin.aba``; a closed chain by ``pin.constraintDynamics`` with its closures (Baumgarte-stabilised). Each
  control period ``dt`` is one classical RK4 step (:func:`zrm_pin._integrate.rk4_motion_step`), the configuration
  advanced by ``pin.integrate``, the torque held over it.
* **The law.** Computed torque on the moving joints: the commanded acceleration ``w = am_ref + Kd (vm_ref - vm) +
  Kp (qm_ref - qm)`` and the torque the rigid model reduced to the moving joints needs for it
  (:meth:`~zrm_pin.multibody.plant.Reduced.effort`; on a free base the base moves as the reduced dynamics say). With
  the exact model the error obeys ``e'' + Kd e' + Kp e = 0`` up to the torque being held over a period. A sampled
  reference may bring its own law (``command``): a function that turns ``w`` into the acceleration the torque is
  computed for, given the state and the reduced model (its velocity map and metric), e.g. a projection onto the
  motions that load no base.
* **What is reported** (:meth:`MotionSimulation.summary`): the tracking error; on a fixed base the wrench the arm
  puts on its held base along the simulated states (:meth:`~zrm_pin.multibody.body.Multibody.base_wrench`: at the
  base frame origin, in the base frame, its momentum and gravity parts); on a floating base the base pose (the
  rotation vector ``log R(t)`` and the base frame origin's displacement, both in the initial base frame, which is
  the inertial frame) and how well the integration kept the total momentum at zero; on a closed chain the largest
  closure gap.

This module stands below the planar arm: it imports none of ``arm``, ``model``, ``simulation`` or the CLI. Units:
SI (rad or m for joints, s, N m or N for joint efforts, kg).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import finite, shown, state_rows
from .._integrate import rk4_motion_step
from ..errors import SimulationError
from ..files import csv_text
from .body import EFFORT_UNITS, Multibody, Wrench
from .figures import frames, gross_momentum, momentum_drift, pose_figures, wrench_peaks
from .motion import DEFAULT_DURATION, PROFILES, a_multibody, free_flight, joint_motion, moving_values, within_limits
from .plant import Plant, Reduced
from .pose import rotation_vector

__all__ = ["BAUMGARTE", "DEFAULT_DURATION", "DEFAULT_DT", "GAINS", "MAX_STEPS", "MIN_STEPS", "PROFILES", "Command",
           "MotionSimulation", "control_steps", "simulate_motion", "simulate_reference"]

#: Control period and RK4 step when none is given [s].
DEFAULT_DT = 1e-3

#: The computed-torque gains ``(Kp [1/s^2], Kd [1/s])``: critically damped at 20 rad/s.
GAINS = (400.0, 40.0)

#: Closure stabilisation gains of a closed chain ``(Kp [1/s^2], Kd [1/s])``.
BAUMGARTE = (2500.0, 100.0)

#: Fewest control periods a motion takes (fewer would sample it a few times only).
MIN_STEPS = 10

#: Most control periods in one run (the samples are kept in memory).
MAX_STEPS = 1_000_000

#: Control periods taken [s].
_DT_RANGE = (1e-5, 0.05)

#: A law on top of computed torque (:func:`simulate_reference`'s ``command``): ``(k, q, v, w, reduced) -> a``, the
#: sample index, the full configuration and velocity, the computed-torque command [rad/s^2 or m/s^2] and the rigid
#: model reduced to the moving joints, to the moving acceleration the torque is computed for.
Command = Callable[[int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], Reduced], NDArray[np.float64]]


@dataclass
class MotionSimulation:
    """A simulated motion of a :class:`~zrm_pin.multibody.body.Multibody` (see the module).

    Attributes:
        body: The arm (its base, joints, model).
        profile: ``"quintic"`` or ``"linear"`` (a joint line), ``"sampled"`` (a reference given as samples).
        duration: The motion's travel time [s] (a sampled reference's: its last sample's time).
        dt: The control period and step [s].
        t: The sample times ``k dt`` [s], (N,).
        qm, vm: The moving joints' simulated values and rates [rad or m, per s], (N, nm).
        qm_ref, vm_ref, am_ref: The reference's values, rates and accelerations, (N, nm).
        tau: The moving joints' torques (forces for prismatic joints), held from each sample over one period
            [N m or N], (N, nm).
        q, v, a: The full configurations, velocities and accelerations of the model (``q[:7]`` the base pose,
            ``v[:6]`` its velocity in its own frame; zero on a fixed base), (N, nq) and (N, nv).
        wrench: On a fixed base, the wrench the arm puts on its base at each sample (rows ``[f; n]`` at the base
            frame origin, base frame [N, N m]; see :class:`~zrm_pin.multibody.body.Wrench`); None on a floating base.
        momentum: The total momentum at the system CM, world frame ``[p (kg m/s); L (kg m^2/s)]``, (N, 6).
        gross_momentum: The bodies' momenta added in magnitude (linear [kg m/s], angular about the system CM
            [kg m^2/s]), the scale of the drift, (N, 2).
        closure_gap: On a closed chain, the largest closure gap at each sample [m], (N,); else None.
    """

    body: Multibody
    profile: str
    duration: float
    dt: float
    t: NDArray[np.float64]
    qm: NDArray[np.float64]
    vm: NDArray[np.float64]
    qm_ref: NDArray[np.float64]
    vm_ref: NDArray[np.float64]
    am_ref: NDArray[np.float64]
    tau: NDArray[np.float64]
    q: NDArray[np.float64] = field(repr=False)
    v: NDArray[np.float64] = field(repr=False)
    a: NDArray[np.float64] = field(repr=False)
    wrench: Wrench | None = field(repr=False)
    momentum: NDArray[np.float64] = field(repr=False)
    gross_momentum: NDArray[np.float64] = field(repr=False)
    closure_gap: NDArray[np.float64] | None = field(repr=False)

    @property
    def base_rotation(self) -> NDArray[np.float64]:
        """The base's rotation vector ``log R(t)`` in the initial base frame [rad], (N, 3) (zero on a fixed base)."""
        return np.array([rotation_vector(x[3:7]) for x in self.q])

    @property
    def base_position(self) -> NDArray[np.float64]:
        """The base frame origin's displacement from its start, in the initial base frame [m], (N, 3)."""
        R0 = pin.Quaternion(np.asarray(self.q[0, 3:7], dtype=np.float64)).toRotationMatrix()
        return np.asarray((self.q[:, :3] - self.q[0, :3]) @ R0, dtype=np.float64)

    def csv(self, extra: Sequence[tuple[str, ArrayLike]] = ()) -> str:
        """The run per sample as CSV, each header ``name [unit]``: t, each moving joint's value, reference and
        effort; on a fixed base the base wrench ``fx fy fz [N] nx ny nz [N m]``; on a floating base the base
        frame origin's displacement ``x y z [m]`` and rotation vector ``rx ry rz [rad]`` (initial base frame);
        on a closed chain the closure gap [m]; then the ``extra`` columns, ``(header, values (N,))`` each."""
        unit = self.body.units
        effort = [EFFORT_UNITS[u] for u in unit]
        head = ["t [s]"]
        for what, units in (("q", unit), ("q_ref", unit), ("tau", effort)):
            head += [f"{what}_{n} [{u}]" for n, u in zip(self.body.joints, units, strict=True)]
        columns: list[ArrayLike] = [self.t, self.qm, self.qm_ref, self.tau]
        if self.wrench is not None:
            head += [f"{f} [N]" for f in ("fx", "fy", "fz")] + [f"{n} [N m]" for n in ("nx", "ny", "nz")]
            columns.append(self.wrench.total)
        else:
            head += [f"base_{c} [m]" for c in "xyz"] + [f"base_r{c} [rad]" for c in "xyz"]
            columns += [self.base_position, self.base_rotation]
        if self.closure_gap is not None:
            head.append("closure_gap [m]")
            columns.append(self.closure_gap)
        head += [h for h, _ in extra]
        columns += [c for _, c in extra]
        return csv_text(head, columns)

    def summary(self) -> dict[str, Any]:
        """The run's figures, SI units (None where one does not apply to this base).

        ``max_tracking_error`` is the largest ``|qm - qm_ref|`` over the run and the moving joints [rad or m],
        ``final_tracking_error`` the same at the end; ``peak_torque`` each moving joint's largest ``|tau|``.
        Fixed base: ``peak_base_force`` [N] and ``peak_base_moment`` [N m] are the largest norms of the base
        wrench's force and moment, and ``peak_momentum_*`` / ``peak_gravity_*`` those of its two parts. Floating
        base: ``base_rotation_final`` (``log R(T)``, rad), ``base_attitude_final`` (its norm), ``base_attitude_peak``
        (the largest norm over the run), ``base_position_final`` (m); ``linear_momentum_drift`` [kg m/s] and
        ``angular_momentum_drift`` [kg m^2/s] are the largest changes of the total momentum from its start, and
        ``momentum_drift`` the larger of each over the peak of the bodies' momenta added in magnitude
        (:attr:`gross_momentum`; :func:`~zrm_pin.multibody.figures.momentum_drift`) [-]. ``max_closure_gap`` [m]
        on a closed chain. ``frames`` states the conventions (:func:`~zrm_pin.multibody.figures.frames`).
        """
        body = self.body
        err = np.abs(self.qm - self.qm_ref)
        out: dict[str, Any] = {
            "base": body.base, "joints": list(body.joints), "profile": self.profile, "duration": self.duration,
            "dt": self.dt, "q_from": self.qm_ref[0].tolist(), "q_to": self.qm_ref[-1].tolist(),
            "max_tracking_error": float(err.max()), "final_tracking_error": float(err[-1].max()),
            "peak_torque": np.abs(self.tau).max(axis=0).tolist(),
            "max_closure_gap": None if self.closure_gap is None else float(self.closure_gap.max()),
        }
        out |= dict.fromkeys(("peak_base_force", "peak_base_moment", "peak_momentum_force", "peak_momentum_moment",
                              "peak_gravity_force", "peak_gravity_moment"))
        out |= dict.fromkeys(("base_rotation_final", "base_attitude_final", "base_attitude_peak",
                              "base_position_final", "momentum_drift", "linear_momentum_drift",
                              "angular_momentum_drift"))
        if self.wrench is not None:
            out |= wrench_peaks(self.wrench.total, self.wrench.momentum, self.wrench.gravity)
        else:
            drift, lin, ang = momentum_drift(self.momentum, self.gross_momentum)
            out |= pose_figures(self.base_rotation, self.base_position)
            out |= {"momentum_drift": drift, "linear_momentum_drift": lin, "angular_momentum_drift": ang}
        out["frames"] = frames(body.base)
        return out


def control_steps(T: float, dt: float) -> tuple[float, int]:
    """Check a control period [s] and the number of periods a run of ``T`` [s] takes; return both."""
    h = finite(dt, "dt", SimulationError, bound=None)
    if not _DT_RANGE[0] <= h <= _DT_RANGE[1]:
        raise SimulationError(f"dt = {h:g} s must be in [{_DT_RANGE[0]:g}, {_DT_RANGE[1]:g}] s; "
                              f"{DEFAULT_DT:g} is the default")
    steps = round(T / h)
    if steps < MIN_STEPS:
        raise SimulationError(f"duration = {T:g} s is fewer than {MIN_STEPS} control periods of dt = {h:g} s; "
                              "give a longer duration or a smaller dt")
    if steps > MAX_STEPS:
        raise SimulationError(f"duration = {T:g} s at dt = {h:g} s is more than {MAX_STEPS:g} steps; shorten the "
                              "motion or raise dt")
    return h, steps


def _gains(gains: tuple[float, float], baumgarte: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    """Check the law's and the closures' gains (each finite and >= 0); return them as floats."""
    kp, kd = (finite(g, name, SimulationError, bound=None) for g, name in zip(gains, ("gain Kp", "gain Kd"),
                                                                              strict=True))
    bp, bd = (finite(g, name, SimulationError, bound=None) for g, name in zip(
        baumgarte, ("Baumgarte Kp", "Baumgarte Kd"), strict=True))
    if min(kp, kd, bp, bd) < 0:
        raise SimulationError(f"gains {shown(gains)} and Baumgarte gains {shown(baumgarte)} must be >= 0; "
                              "give gains of 0 or more")
    return (kp, kd), (bp, bd)


def _inputs(body: Multibody, q_from: ArrayLike, q_to: ArrayLike, duration: float, profile: str, dt: float,
            gains: tuple[float, float], baumgarte: tuple[float, float]) -> tuple[Any, ...]:
    """Check a joint line's run request; return it as checked values."""
    motion = joint_motion(a_multibody(body, SimulationError), q_from, q_to, duration, profile, error=SimulationError)
    h, steps = control_steps(motion.duration, dt)
    law, closures = _gains(gains, baumgarte)
    free_flight(body, SimulationError)
    return motion, h, steps, law, closures


def simulate_motion(body: Multibody, q_from: ArrayLike, q_to: ArrayLike, duration: float = DEFAULT_DURATION,
                    profile: str = "quintic", dt: float = DEFAULT_DT, gains: tuple[float, float] = GAINS,
                    baumgarte: tuple[float, float] = BAUMGARTE) -> MotionSimulation:
    """Simulate the arm along the joint path from ``q_from`` to ``q_to`` under computed torque (see the module).

    The arm starts on the path, at ``q_from`` with the path's start rate (zero for the quintic), its passive joints
    closing the loops; a floating base starts at the identity with zero total momentum. The run lasts
    ``duration`` in control periods of ``dt``: the path sampled at ``t_k = k dt`` is run as
    :func:`simulate_reference` runs any sampled reference.

    Args:
        body: The arm, on the base it was built with (a floating one needs gravity off).
        q_from: The moving joints' start values [rad or m], in ``body.joints``'s order.
        q_to: Their end values [rad or m].
        duration: The travel time ``T`` [s], at least :data:`MIN_STEPS` control periods.
        profile: ``"quintic"`` (the default) or ``"linear"``.
        dt: The control period and RK4 step [s], 1e-5 to 0.05.
        gains: ``(Kp [1/s^2], Kd [1/s])`` of the computed-torque law, each >= 0.
        baumgarte: ``(Kp [1/s^2], Kd [1/s])`` of a closed chain's closure stabilisation, each >= 0.

    Raises:
        SimulationError: Not a Multibody; joint values not one finite number per moving joint, or outside the
            URDF's position limits; a duration or a
            step out of range; negative gains; gravity on a floating base; a singular configuration on the way.
        ChoiceError: An unknown profile.
        PlanningError: The closed chain cannot close at ``q_from``.
    """
    motion, h, steps, law, closures = _inputs(body, q_from, q_to, duration, profile, dt, gains, baumgarte)
    t = np.arange(steps + 1) * h
    return _run(body, Plant(body, closures), motion.profile, motion.duration, h, t, motion.at(t), motion.q0, law,
                None)


def simulate_reference(body: Multibody, qm: ArrayLike, vm: ArrayLike, am: ArrayLike, dt: float = DEFAULT_DT,
                       gains: tuple[float, float] = GAINS, baumgarte: tuple[float, float] = BAUMGARTE,
                       start: ArrayLike | None = None, command: Command | None = None) -> MotionSimulation:
    """Simulate the arm along a reference given as samples on the control grid ``t_k = k dt`` (see the module).

    The reference is any motion of the moving joints, sampled at every control period: no interpolation is made,
    the law reads sample ``k`` over the period from ``t_k``. The arm starts at ``start`` (default the reference's
    first sample) with the reference's first rate, its passive joints closing the loops; a floating base starts
    at the identity with zero total momentum.

    Args:
        body: The arm, on the base it was built with (a floating one needs gravity off).
        qm, vm, am: The reference's values, rates and accelerations of the moving joints at ``t_k = k dt``, each
            (N, nm) [rad or m, per s, per s^2], N - 1 from :data:`MIN_STEPS` to :data:`MAX_STEPS`.
        dt: The control period and RK4 step [s], 1e-5 to 0.05.
        gains: ``(Kp [1/s^2], Kd [1/s])`` of the computed-torque law, each >= 0.
        baumgarte: ``(Kp [1/s^2], Kd [1/s])`` of a closed chain's closure stabilisation, each >= 0.
        start: The moving joints' values at ``t = 0`` [rad or m] (default ``qm[0]``): a start off the reference.
        command: A law that changes the computed-torque command ``w`` before the torque is computed for it:
            ``command(k, q, v, w, reduced)`` returns the moving acceleration [rad/s^2 or m/s^2] to compute the
            torque for, from the sample index, the full configuration and velocity, ``w`` and the rigid model
            reduced to the moving joints (:class:`~zrm_pin.multibody.plant.Reduced`: its velocity map, its
            metric). Default: ``w`` itself, plain computed torque.

    Raises:
        SimulationError: Not a Multibody; reference arrays that are not finite, not (N, nm) each, too few or too
            many samples, or outside the URDF's position limits; a start not one finite value per moving joint
            or outside the limits; a step out of range; negative gains; gravity on a floating base; a singular
            configuration on the way.
        PlanningError: The closed chain cannot close at the start.
    """
    body = a_multibody(body, SimulationError)
    ref = tuple(state_rows(value, name, "rad or m", SimulationError, width=body.nm, bound=None)
                for value, name in ((qm, "the reference's qm"), (vm, "the reference's vm"), (am, "the reference's am")))
    n = ref[0].shape[0]
    for r, name in zip(ref[1:], ("vm", "am"), strict=True):
        if r.shape[0] != n:
            raise SimulationError(f"the reference's {name} has {r.shape[0]} samples and its qm {n}; give one row "
                                  "per control period in each")
    h, steps = control_steps((n - 1) * finite(dt, "dt", SimulationError, bound=None), dt)
    law, closures = _gains(gains, baumgarte)
    free_flight(body, SimulationError)
    for k in range(n):
        within_limits(body, ref[0][k], f"the reference at t = {k * h:g} s", SimulationError)
    q0 = ref[0][0] if start is None else moving_values(body, start, "the start", SimulationError)
    within_limits(body, q0, "the start", SimulationError)
    t = np.asarray(np.arange(steps + 1) * h, dtype=np.float64)
    return _run(body, Plant(body, closures), "sampled", steps * h, h, t, ref, q0, law, command)


def _run(body: Multibody, plant: Plant, profile: str, T: float, h: float, t: NDArray[np.float64],
         ref: tuple[NDArray[np.float64], ...], q0: NDArray[np.float64], gains: tuple[float, float],
         command: Command | None) -> MotionSimulation:
    """The closed loop from ``q0`` along the reference ``ref = (qm, vm, am)`` sampled at ``t`` (see the module)."""
    kp, kd = gains
    qr, vr, ar = ref
    steps = len(t) - 1
    qf = body.configuration(q0)
    vf = np.zeros(body.model.nv)
    vf[6:] = body.velocity_map(qf) @ vr[0]
    if plant.floating:
        vf[:6] = body.base_velocity(qf, vr[0])
        x, v = qf, vf
    else:
        x, v = qf[7:].copy(), vf[6:].copy()
    xs, vs, accs, taus = [], [], [], []
    for k in range(steps + 1):
        a_cmd = ar[k] + kd * (vr[k] - v[plant.mv]) + kp * (qr[k] - plant.moving(x))
        reduced = plant.reduced(x, v)
        if command is not None:
            a_cmd = command(k, *plant.full(x, v), a_cmd, reduced)
        tau = reduced.effort(a_cmd)
        a0 = plant.acceleration(x, v, tau)
        xs.append(x)
        vs.append(v)
        accs.append(a0)
        taus.append(tau)
        if k == steps:
            break
        x, v = rk4_motion_step(_held(plant, tau), x, v, float(t[k]), h, move=plant.move, a0=a0)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
            raise SimulationError(f"the run diverged at t = {t[k + 1]:g} s; take a smaller dt or a slower motion")
    return _observed(body, plant, profile, T, h, t, (qr[:steps + 1], vr[:steps + 1], ar[:steps + 1]), xs, vs, accs,
                     taus)


def _held(plant: Plant, tau: NDArray[np.float64]) -> Callable[[NDArray[np.float64], NDArray[np.float64], float],
                                                               NDArray[np.float64]]:
    """The plant's acceleration with the efforts ``tau`` held over a step."""
    def acceleration(x: NDArray[np.float64], v: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        return plant.acceleration(x, v, tau)
    return acceleration


def _observed(body: Multibody, plant: Plant, profile: str, T: float, h: float, t: NDArray[np.float64],
              ref: tuple[NDArray[np.float64], ...], xs: list[NDArray[np.float64]], vs: list[NDArray[np.float64]],
              accs: list[NDArray[np.float64]], taus: list[NDArray[np.float64]]) -> MotionSimulation:
    """The result of a run from its samples: full states, the moving joints, the base, the closures."""
    nb = plant.nb
    q = np.array([plant.full(x, v)[0] for x, v in zip(xs, vs, strict=True)])
    v = np.array([plant.full(x, v)[1] for x, v in zip(xs, vs, strict=True)])
    a = np.array([np.r_[np.zeros(6 - nb), acc] for acc in accs])
    qm = np.array([body.moving_values(x) for x in q])
    vm = v[:, plant.mv + 6 - nb]
    momentum = np.array([body.momentum(x, w) for x, w in zip(q, v, strict=True)])
    gross = np.array([gross_momentum(body, x, w) for x, w in zip(q, v, strict=True)])
    wrench = None
    if not plant.floating:
        ws = [body.base_wrench(x, w, b) for x, w, b in zip(q, v, a, strict=True)]
        wrench = Wrench(np.array([w.total for w in ws]), np.array([w.momentum for w in ws]),
                        np.array([w.gravity for w in ws]))
    gaps = np.array([body.closure_gap(x) for x in q]) if body.closed else None
    return MotionSimulation(body, profile, T, h, t, qm, vm, ref[0], ref[1], ref[2], np.array(taus), q, v, a,
                            wrench, momentum, gross, gaps)
