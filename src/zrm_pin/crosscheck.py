"""MuJoCo against zrm_pin: the MJCF export replays zrm_pin's own torques, and the two models' matrices compared.

:func:`crosscheck` takes an arm and

* **replays** the paper's motions (the Fig. 5 cases of :mod:`zrm_pin.cases`, :data:`FIG5_CASES`): zrm_pin
  simulates each in closed loop (:func:`zrm_pin.simulate`, computed torque at 1 ms) and MuJoCo runs the
  export (:func:`zrm_pin.mjcf.mjcf_string`) **open loop** from the same start under the same motor
  torques, each held over its control period. Compared: the motor angles over the run, the largest closure gap
  MuJoCo reaches, and the base moment.
* compares the **models** at random admissible configurations: MuJoCo's mass matrix (``mj_fullM``) reduced to
  the three motor coordinates through the closure map (:func:`~zrm_pin.mjcf.qpos_map`, ``M_q = P^T M P``)
  against ``robot.mass_matrix(q)``; MuJoCo's generalized gravity (``qfrc_bias`` at rest) reduced the same way
  against ``robot.gravity(q)``; MuJoCo's angular momentum about O per unit motor rate (``mj_subtreeVel`` on the
  base, the rotors' ``J N`` included) against ``robot.momentum_row(q)``; and the held pose: how far MuJoCo's motor
  angles move in :data:`HOLD_TIME` from rest with the motors applying ``robot.gravity(q)``.

The base moment in MuJoCo. ``base_link`` is a massless body welded to the world at O that carries the arm (and
the rotors); after ``mj_rnePostConstraint`` its ``cfrc_int`` is the wrench the world passes through it to the
mechanism (computed by MuJoCo from its own body accelerations and gravity), about ``subtree_com``. Moved to O
and negated it is the wrench of the manipulator on its base; its z component, the moment about the motor
axis, is compared with zrm_pin's ``SimulationResult.wrench[:, 5]`` (from Pinocchio's momentum rate).

Friction is left out of the comparison (MuJoCo's dry friction is another law than zrm_pin's smooth sign): an
arm with friction is checked without it, and the result says so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._checks import choice, count, positive, shown
from .arm import Arm, an_arm
from .cases import CASES, CONTROL_PERIOD, PAPER_DURATION, POINT_A, POINT_B, build_case, case_plane
from .errors import PlanningError, SimulationError, TimingError
from .limits import angles_from_relative
from .mjcf import JOINTS, load_mujoco, qpos_map
from .model.urdf import closures
from .reaction import DEFAULT_TOLERANCE
from .simulation import MIN_CONTROL_STEPS

__all__ = ["ANGLE_TOLERANCE", "FIG5_CASES", "MATRIX_TOLERANCE", "MOMENT_ATOL", "MOMENT_RTOL",
           "CrossCheck", "Replay", "crosscheck", "model_errors", "replay"]

#: The paper's Fig. 5 motions: (a) the Cartesian line, (b) the joint line, (c) the reactionless line.
FIG5_CASES = ("cartesian", "joint", "reactionless")

#: Largest motor angle difference over a replay called agreement [rad].
ANGLE_TOLERANCE = 1e-3

#: Largest relative difference of the peak base moment called agreement [-] (1 %).
MOMENT_RTOL = 0.01

#: The relative test's absolute floor [N m]: base moments that differ by no more than the reactionless tolerance
#: agree whatever their ratio (both models then call a motion reactionless alike; a reactionless peak is at
#: rounding level, where a ratio such as 3.2e-15 / 2.6e-15 N m means nothing).
MOMENT_ATOL = DEFAULT_TOLERANCE

#: Largest difference of the reduced mass matrix [kg m^2], the gravity torques [N m] and the momentum row
#: [kg m^2] called agreement.
MATRIX_TOLERANCE = 1e-9

#: How long a pose is held under zrm_pin's gravity torque in MuJoCo [s].
HOLD_TIME = 0.5

#: Random configurations :func:`crosscheck` compares the models at, by default, and the most it takes.
CONFIGURATIONS = 20
MAX_CONFIGURATIONS = 100_000


@dataclass(frozen=True)
class Replay:
    """One motion run by zrm_pin in closed loop and replayed by MuJoCo open loop under the same torques.

    Attributes:
        case: The case name; description: how its path was made.
        t: Control instants [s], (N,).
        q, mujoco_q: Motor angles [rad], zrm_pin's and MuJoCo's, (N, 3).
        moment, mujoco_moment: The manipulator's moment on its base about the motor axis [N m], (N,).
        closure_gap: MuJoCo's largest loop-closure gap at each instant [m], (N,).
        tau: The motor torques both ran under [N m], (N, 3).
    """

    case: str
    description: str
    t: NDArray[np.float64]
    q: NDArray[np.float64]
    mujoco_q: NDArray[np.float64]
    moment: NDArray[np.float64]
    mujoco_moment: NDArray[np.float64]
    closure_gap: NDArray[np.float64]
    tau: NDArray[np.float64]

    @property
    def angle_error(self) -> float:
        """The largest motor angle difference over the run [rad]."""
        return float(np.abs(self.mujoco_q - self.q).max())

    @property
    def peak_moment(self) -> float:
        """zrm_pin's peak base moment [N m]."""
        return float(np.abs(self.moment).max())

    @property
    def mujoco_peak_moment(self) -> float:
        """MuJoCo's peak base moment [N m]."""
        return float(np.abs(self.mujoco_moment).max())

    @property
    def peak_moment_error(self) -> float:
        """The relative difference of the peak base moments [-] (inf when zrm_pin's peak is zero)."""
        diff = abs(self.mujoco_peak_moment - self.peak_moment)
        return diff / self.peak_moment if self.peak_moment > 0 else (0.0 if diff == 0 else float("inf"))

    @property
    def moment_error(self) -> float:
        """The largest difference of the base moments over the run [N m]."""
        return float(np.abs(self.mujoco_moment - self.moment).max())

    @property
    def max_closure_gap(self) -> float:
        """MuJoCo's largest loop-closure gap over the run [m]."""
        return float(self.closure_gap.max())

    @property
    def torque_scale(self) -> float:
        """The largest moment the motors together put on the base over the run, ``max |tau1 + tau2 + tau3|`` [N m]."""
        return float(np.abs(self.tau.sum(axis=1)).max())

    @property
    def agrees(self) -> bool:
        """Angles within :data:`ANGLE_TOLERANCE`, and the peak moment within :data:`MOMENT_RTOL` of zrm_pin's.

        A reactionless motion's peak is at rounding level, where a relative figure means nothing: there the
        moments must agree within :attr:`moment_floor`, the larger of :data:`MOMENT_ATOL` and :data:`MOMENT_RTOL`
        of :attr:`torque_scale` (MuJoCo's soft constraints let through a part of ``1 - dmax = 1e-4`` of the
        unconstrained accelerations until their springs load).
        """
        moment_ok = self.peak_moment_error <= MOMENT_RTOL or self.moment_error <= self.moment_floor
        return self.angle_error <= ANGLE_TOLERANCE and moment_ok

    @property
    def moment_floor(self) -> float:
        """The difference of the base moments under which they agree whatever their ratio [N m]."""
        return max(MOMENT_ATOL, MOMENT_RTOL * self.torque_scale)

    def summary(self) -> dict[str, Any]:
        """Return the figures of the replay (JSON-ready)."""
        return {"description": self.description, "duration": float(self.t[-1]),
                "max_angle_difference": self.angle_error, "peak_base_moment": self.peak_moment,
                "mujoco_peak_base_moment": self.mujoco_peak_moment,
                "peak_base_moment_difference": self.peak_moment_error,
                "max_base_moment_difference": self.moment_error, "torque_scale": self.torque_scale,
                "moment_floor": self.moment_floor,
                "max_closure_gap": self.max_closure_gap,
                "agrees": self.agrees}


@dataclass(frozen=True)
class CrossCheck:
    """The comparison of an arm's MuJoCo export with zrm_pin (:func:`crosscheck`).

    Attributes:
        design: The arm's name.
        replays: One :class:`Replay` per motion.
        configurations: How many random configurations the models were compared at.
        mass_matrix_error: Largest ``|P^T M_mujoco P - robot.mass_matrix(q)|`` [kg m^2].
        gravity_error: Largest ``|P^T qfrc_bias - robot.gravity(q)|`` at rest [N m].
        momentum_error: Largest difference of the angular momentum about O per unit motor rate [kg m^2].
        held_drift: How far MuJoCo's motor angles move in :data:`HOLD_TIME` from rest under
            ``robot.gravity(q)`` [rad] (the held pose).
        friction_left_out: Whether the arm had friction, left out of the comparison.
        notes: What was not compared and why (a motion that cannot be planned on this design).
    """

    design: str
    replays: tuple[Replay, ...]
    configurations: int
    mass_matrix_error: float
    gravity_error: float
    momentum_error: float
    held_drift: float
    friction_left_out: bool = False
    notes: tuple[str, ...] = field(default=())

    @property
    def models_agree(self) -> bool:
        """The mass matrix, gravity torques and momentum row within :data:`MATRIX_TOLERANCE`, and the held pose
        within :data:`ANGLE_TOLERANCE`."""
        worst = max(self.mass_matrix_error, self.gravity_error, self.momentum_error)
        return worst <= MATRIX_TOLERANCE and self.held_drift <= ANGLE_TOLERANCE

    @property
    def agrees(self) -> bool:
        """Every replay agrees and the models agree."""
        return self.models_agree and all(r.agrees for r in self.replays)

    @property
    def warnings(self) -> tuple[str, ...]:
        """One line per figure beyond its tolerance, and the notes."""
        out = [f"{r.case}: MuJoCo's motor angles differ by {r.angle_error:.3g} rad (more than "
               f"{ANGLE_TOLERANCE:g})" for r in self.replays if r.angle_error > ANGLE_TOLERANCE]
        out += [f"{r.case}: MuJoCo's peak base moment {r.mujoco_peak_moment:.4g} N m differs from zrm_pin's "
                f"{r.peak_moment:.4g} N m by {100 * r.peak_moment_error:.3g} % (more than {100 * MOMENT_RTOL:g} %), "
                f"and the moments by {r.moment_error:.3g} N m (more than the floor {r.moment_floor:.3g} N m)"
                for r in self.replays if not r.agrees and r.angle_error <= ANGLE_TOLERANCE]
        if self.held_drift > ANGLE_TOLERANCE:
            out.append(f"the held pose moves by {self.held_drift:.3g} rad in {HOLD_TIME:g} s in MuJoCo under zrm_pin's "
                       "gravity torque")
        for name, value, unit in (("reduced mass matrices", self.mass_matrix_error, "kg m^2"),
                                  ("gravity torques", self.gravity_error, "N m"),
                                  ("momentum rows", self.momentum_error, "kg m^2")):
            if value > MATRIX_TOLERANCE:
                out.append(f"the {name} differ by {value:.3g} {unit} (more than {MATRIX_TOLERANCE:g})")
        return (*out, *self.notes)

    def summary(self) -> dict[str, Any]:
        """Return the comparison as one JSON-ready dict (the replays under ``replays``, by case)."""
        return {"design": self.design, "agrees": self.agrees, "configurations": self.configurations,
                "max_mass_matrix_difference": self.mass_matrix_error, "max_gravity_difference": self.gravity_error,
                "max_momentum_difference": self.momentum_error, "max_held_drift": self.held_drift,
                "hold_time": HOLD_TIME,
                "angle_tolerance": ANGLE_TOLERANCE, "moment_rtol": MOMENT_RTOL, "moment_atol": MOMENT_ATOL,
                "matrix_tolerance": MATRIX_TOLERANCE,
                "friction_left_out": self.friction_left_out, "notes": list(self.notes),
                "replays": {r.case: r.summary() for r in self.replays}}

    def text(self) -> str:
        """Return the comparison as a person reads it: 4 significant digits, units."""
        lines = [f"MuJoCo against zrm_pin, design {self.design}: {'agree' if self.agrees else 'DISAGREE'}",
                 f"  models at {self.configurations} random configurations:",
                 f"    reduced mass matrix       {self.mass_matrix_error:.4g} kg m^2 (tolerance {MATRIX_TOLERANCE:g})",
                 f"    gravity torques           {self.gravity_error:.4g} N m",
                 f"    momentum row about O      {self.momentum_error:.4g} kg m^2",
                 f"    held pose, MuJoCo's motors move by {self.held_drift:.4g} rad in {HOLD_TIME:g} s under "
                 "zrm_pin's gravity torque",
                 "  replays (zrm_pin closed loop, MuJoCo open loop under the same torques):"]
        for r in self.replays:
            lines += [f"    {r.case} ({r.description})",
                      f"      motor angles differ by    {r.angle_error:.4g} rad over {r.t[-1]:.4g} s "
                      f"(tolerance {ANGLE_TOLERANCE:g})",
                      f"      peak base moment          {r.peak_moment:.4g} N m, MuJoCo {r.mujoco_peak_moment:.4g} N m "
                      + (f"({100 * r.peak_moment_error:.3g} %)" if r.peak_moment_error <= MOMENT_RTOL else
                         f"(a reactionless peak: the moments compared within {r.moment_floor:.3g} N m, the larger "
                         f"of {MOMENT_ATOL:g} N m and {100 * MOMENT_RTOL:g} % of the motors' {r.torque_scale:.4g} "
                         "N m)"),
                      f"      base moment differs by    {r.moment_error:.4g} N m at most",
                      f"      MuJoCo's closure gap      {r.max_closure_gap:.4g} m at most"]
        if self.friction_left_out:
            lines.append("  the arm's friction is left out of both (MuJoCo's dry friction is another law)")
        lines += [f"  {note}" for note in self.notes]
        return "\n".join(lines)


class _Model:
    """The compiled export of an arm with the indices the comparisons read."""

    def __init__(self, arm: Arm) -> None:
        import mujoco

        self.mujoco = mujoco
        self.model = load_mujoco(arm)
        self.data = mujoco.MjData(self.model)
        self.P = qpos_map(arm)
        if self.model.nq != len(self.P):
            raise SimulationError(f"the MuJoCo export has {self.model.nq} joints, the closure map {len(self.P)}")
        jid = [mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in JOINTS]
        if [int(self.model.jnt_qposadr[j]) for j in jid] != list(range(len(JOINTS))):
            raise SimulationError("the MuJoCo export's joints are not in the order of zrm_pin.mjcf.JOINTS")
        self.motor = np.array([JOINTS.index(j) for j in ("j1", "j2", "j3")])
        self.base = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "base_link")
        self.sites = [(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, f"{n}_{a}"),
                       mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, f"{n}_{b}"))
                      for n, a, _, b, _ in closures(arm.params)]

    def set_state(self, q: NDArray[np.float64], qd: NDArray[np.float64]) -> None:
        self.data.qpos[:] = self.P @ q
        self.data.qvel[:] = self.P @ qd

    def gap(self) -> float:
        x = self.data.site_xpos
        return max(float(np.linalg.norm(x[a] - x[b])) for a, b in self.sites)

    def base_moment(self) -> float:
        """The manipulator's moment on its base about the motor axis [N m] (after mj_forward)."""
        self.mujoco.mj_rnePostConstraint(self.model, self.data)
        f = self.data.cfrc_int[self.base]
        c = self.data.subtree_com[self.base]
        return float(-(f[2] + c[0] * f[4] - c[1] * f[3]))


def replay(arm: Arm, name: str, result: Any, description: str = "") -> Replay:
    """Replay a zrm_pin run in MuJoCo open loop: same start, the run's torques held over each period.

    Args:
        arm: The arm the run simulated (its export is loaded).
        name: The motion's name, for the record; description: how it was made.
        result: The :class:`~zrm_pin.simulation.result.SimulationResult` of ``zrm_pin.simulate(arm, ...)``, its
            control period a whole number of the export's steps.

    Raises:
        SimulationError: The run's period is not a whole number of MuJoCo steps.
    """
    an_arm(arm, "replay")
    if len(result.t) < 2:
        raise SimulationError(f"the run of {name} has {len(result.t)} control instant(s); replay a run of at least "
                              "two (a motion longer than one control period)")
    mj = _Model(arm)
    dt = float(result.t[1] - result.t[0])
    step = float(mj.model.opt.timestep)
    sub = int(round(dt / step))
    if sub < 1 or abs(sub * step - dt) > 1e-9 * dt:
        raise SimulationError(f"the run's control period {dt:g} s is not a whole number of MuJoCo steps of {step:g} "
                              "s; simulate at a multiple of it")
    n = len(result.t)
    qs, moment, gap = np.zeros((n, 3)), np.zeros(n), np.zeros(n)
    mj.set_state(result.q[0], result.qd[0])
    m, d, mujoco = mj.model, mj.data, mj.mujoco
    for k in range(n):
        d.ctrl[:] = result.tau[k]
        mujoco.mj_forward(m, d)
        qs[k] = d.qpos[mj.motor]
        moment[k] = mj.base_moment()
        gap[k] = mj.gap()
        if k < n - 1:
            for _ in range(sub):
                mujoco.mj_step(m, d)
        if not np.all(np.isfinite(d.qpos)):
            raise SimulationError(f"MuJoCo's replay of {name} diverged at t = {result.t[k]:.4g} s")
    return Replay(name, description, np.asarray(result.t, dtype=float), np.asarray(result.q, dtype=float), qs,
                  np.asarray(result.wrench[:, 5], dtype=float), moment, gap, np.asarray(result.tau, dtype=float))


def _random_configurations(arm: Arm, n: int, seed: int) -> NDArray[np.float64]:
    """Return ``n`` configurations admitted by the arm's limits, drawn uniformly in q1 and the relative angles."""
    rng = np.random.default_rng(seed)
    lim = arm.limits
    out: list[NDArray[np.float64]] = []
    while len(out) < n:
        a1 = rng.uniform(*lim.alpha1, 4 * n)
        a2 = rng.uniform(*lim.alpha2, 4 * n)
        q = angles_from_relative(rng.uniform(-np.pi, np.pi, 4 * n), a1, a2)
        out.extend(q[np.asarray(lim.admits(q), dtype=bool)])
    return np.array(out[:n])


def model_errors(arm: Arm, configurations: int = CONFIGURATIONS, seed: int = 0) -> dict[str, float]:
    """Compare the export's model with zrm_pin's at random admissible configurations (see the module notes).

    Returns:
        ``mass_matrix`` [kg m^2], ``gravity`` [N m], ``momentum`` [kg m^2]: the largest differences;
        ``held_drift``: how far MuJoCo's motor angles move in :data:`HOLD_TIME` from rest under
        ``robot.gravity(q)`` [rad].

    Raises:
        PlanningError: ``arm`` is not an Arm.
        SimulationError: ``configurations`` is not an integer in 1..100000 or ``seed`` not one >= 0.
    """
    an_arm(arm, "model_errors")
    n = count(configurations, "configurations", 1, SimulationError, maximum=MAX_CONFIGURATIONS,
              what="random configurations")
    seed = count(seed, "seed", 0, SimulationError)
    mj = _Model(arm)
    m, d, mujoco = mj.model, mj.data, mj.mujoco
    robot = arm.robot
    total = float(m.body_subtreemass[mj.base])
    mass = grav = mom = held = 0.0
    hold_steps = int(round(HOLD_TIME / float(m.opt.timestep)))
    full = np.zeros((m.nv, m.nv))
    for q in _random_configurations(arm, n, seed):
        mj.set_state(q, np.zeros(3))
        d.ctrl[:] = 0.0
        mujoco.mj_forward(m, d)
        mujoco.mj_fullM(m, d, full)
        mass = max(mass, float(np.abs(mj.P.T @ full @ mj.P - robot.mass_matrix(q)).max()))
        g = robot.gravity(q)
        grav = max(grav, float(np.abs(mj.P.T @ d.qfrc_bias - g).max()))
        d.ctrl[:] = g
        for _ in range(hold_steps):
            mujoco.mj_step(m, d)
        held = max(held, float(np.abs(d.qpos[mj.motor] - q).max()))
        row = np.zeros(3)
        for i in range(3):
            mj.set_state(q, np.eye(3)[i])
            mujoco.mj_forward(m, d)
            mujoco.mj_subtreeVel(m, d)
            c, v = d.subtree_com[mj.base], d.subtree_linvel[mj.base]
            row[i] = d.subtree_angmom[mj.base][2] + total * (c[0] * v[1] - c[1] * v[0])
        mom = max(mom, float(np.abs(row - robot.momentum_row(q)).max()))
    return {"mass_matrix": mass, "gravity": grav, "momentum": mom, "held_drift": held}


def crosscheck(arm: Arm, cases: tuple[str, ...] = FIG5_CASES, *, start: tuple[float, float] = POINT_A,
               goal: tuple[float, float] = POINT_B, b: float | None = None, duration: float = PAPER_DURATION,
               configurations: int = CONFIGURATIONS, seed: int = 0) -> CrossCheck:
    """Compare an arm's MuJoCo export with zrm_pin: the motions replayed open loop, and the models.

    Args:
        arm: The arm (any design, with its payload and motors; friction is left out of both).
        cases: The motions, names of :data:`zrm_pin.cases.CASES` (default the three of Fig. 5).
        start, goal: Their end points [m]; b: the plane [rad] (None: :func:`~zrm_pin.cases.case_plane`'s, the
            paper's for its A and B while it joins them on this arm, else the one ``zrm plan`` chooses);
            duration: the quintic travel time [s], at least :data:`MIN_CONTROL_STEPS` control periods
            (:data:`~zrm_pin.cases.CONTROL_PERIOD`).
        configurations: Random admissible configurations the models are compared at; seed: their seed.

    Raises:
        ChoiceError: An unknown case.
        PlanningError, TimingError: A motion that cannot be planned (a point out of reach...).
        SimulationError: A bad count, a duration shorter than :data:`MIN_CONTROL_STEPS` control periods, or a run
            zrm_pin cannot simulate.
    """
    from .simulation import simulate

    an_arm(arm, "crosscheck")
    shortest = MIN_CONTROL_STEPS * CONTROL_PERIOD
    if positive(duration, "duration", "s", SimulationError) < shortest:
        raise SimulationError(f"duration = {shown(duration)} s is shorter than {MIN_CONTROL_STEPS} control periods of "
                              f"{CONTROL_PERIOD:g} s; give a duration of at least {shortest:g} s (the replays sample "
                              "the motion once per period)")
    names = tuple(choice(c, "case", CASES) for c in cases)
    b = case_plane(arm, start, goal, b)[0]
    had_friction = arm.friction is not None
    arm = arm.with_friction(None)
    errors = model_errors(arm, configurations, seed)
    replays, notes = [], []
    for name in names:
        try:
            case = build_case(name, arm, start=start, goal=goal, b=b, duration=duration)
        except (PlanningError, TimingError) as exc:  # a motion this design cannot make: said, the others compared
            notes.append(f"{name}: not compared, it cannot be planned on this design ({exc})")
            continue
        result = simulate(arm, case.trajectory)
        replays.append(replay(arm, name, result, case.description))
    if not replays:
        raise PlanningError(f"none of the motions {', '.join(names)} can be planned on this design; "
                            + "; ".join(notes))
    return CrossCheck(arm.name, tuple(replays), int(configurations), errors["mass_matrix"], errors["gravity"],
                      errors["momentum"], errors["held_drift"], had_friction, tuple(notes))
