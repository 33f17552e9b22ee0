"""One design of a sweep, measured: its balance, its penalty, its reactionless workspace and its motion time.

:func:`evaluate` takes one design's values (a row of :meth:`~zrm_pin.sweep.space.Space.designs`) and returns
its row of the sweep's table (:data:`COLUMNS`, plain numbers and text), in four steps, each with the project's
own functions:

1. **The balanced design** (Eq. 10): with the space's objective ``"nearest"``, the CMs nearest the design's
   own (the base design's, link 9 with its payload lumped in) that solve Eq. (10),
   ``solve_balance(p, near=p.lc)``, which is how ``zrm design`` makes Table I exact; with an objective of
   :data:`zrm_pin.model.design.OBJECTIVES`, :func:`zrm_pin.model.design.balance` (moved CMs, or counter-masses
   on the space's links). ``residual`` is the largest ``|A lc - r|`` of the result [kg m].
2. **The balancing penalty** (:func:`zrm_pin.model.design.balancing_penalty`): the added mass [kg], the sum of
   ``h_ii`` of the balanced design and of the *unbalanced baseline* (the same links with every CM at the middle
   of its link, no counter-mass: :func:`zrm_pin.model.design.uniform_links`) [kg m^2], their ratio, and
   ``added_inertia``, their difference [kg m^2]: the inertia the balance adds over uniform bars. With moved CMs
   (the paper's way, no added mass) it can be negative, the balanced arm then being easier to drive than uniform
   bars: the CMs Eq. (10) asks for may sit nearer the joints than the baseline's mid-link CMs (Table I's do);
   with counter-masses, which sit on the baseline's uniform bars, it is positive. ``inertia_sum`` is the
   inertia the motors see.
3. **The reactionless workspace area** (:func:`zrm_pin.planning.workspace.workspace`, the converged area at
   the space's mesh step, :data:`~zrm_pin.planning.workspace.AREA_TOLERANCE`) [m^2], or, with ``area="bounds"``,
   bounds of it from the workspace's raster alone (:func:`area_bounds`, about 15 ms instead of 0.2 s; a sweep
   converges the area only where it can move a front: :mod:`zrm_pin.sweep.shortcut`). On a balanced design the
   workspace of the plane ``b + db`` is the workspace of ``b`` turned about O by ``db / (1 + lambda2 +
   lambda3)`` (Eq. 18: ``q1`` shifts by that for every pose), so its area does not depend on the plane: every
   plane is a best plane. It is computed on the reference motion's plane (and the tests check the invariance).
4. **The reference motion** (:func:`zrm_pin.motion.plan` with ``timing="toppra"``): the straight joint line
   from the space's start to its goal on its plane (given, or chosen per design as ``zrm plan`` chooses it),
   timed time-optimally under the space's motor torque limits (one set for every design: the same motors);
   ``duration`` [s], ``peak_torque_1..3`` [N m], ``peak_base_moment`` [N m] and the Pinocchio check of the
   balance along it (``cm_offset`` [m], ``off_diagonal`` [kg m^2], from the reactionless verdict).
5. Optionally **the robustness p95** (:func:`zrm_pin.robustness.robustness` on the space's tolerances, linear
   map off, in the worker itself) [N m].

A design that cannot be balanced, mapped or planned (or whose motion is not reactionless) is a row whose
``feasible`` is false and whose ``reason`` says which step failed and why, in one line; the figures of the
steps that ran are kept, the others are NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ZrmError
from .space import BALANCE_NEAREST, Space, SweepError

__all__ = ["AREAS", "BOUND_CELLS", "COLUMNS", "Job", "area_bounds", "evaluate", "evaluate_item", "failed_row", "job",
           "reference_tau_max", "refine_item"]

#: How a row's area is found: the converged area (at the space's mesh step, or at twice it) or the raster's bounds.
AREAS = ("converged", "coarse", "bounds")

#: Raster cells across the arm's reach ``l1 + l5 + l9`` of :func:`area_bounds` (cells of 1 % of the reach).
BOUND_CELLS = 100

#: The figures of a row after the index and the variables, with their units ("" for flags and text); the README's
#: table of the sweep's columns says what each one is.
COLUMNS: dict[str, str] = {
    "feasible": "",
    "reason": "",
    "residual": "kg m",
    "added_mass": "kg",
    "inertia_sum": "kg m^2",
    "baseline_inertia_sum": "kg m^2",
    "inertia_ratio": "-",
    "added_inertia": "kg m^2",
    "area": "m^2",
    "area_error": "m^2",
    "area_mesh": "rad",
    "pieces": "-",
    "b": "rad",
    "duration": "s",
    "peak_torque_1": "N m",
    "peak_torque_2": "N m",
    "peak_torque_3": "N m",
    "peak_base_moment": "N m",
    "reactionless": "",
    "cm_offset": "m",
    "off_diagonal": "kg m^2",
    "robustness_p95": "N m",
}


@dataclass(frozen=True)
class Job:
    """What every design of a sweep needs (sent once to the workers): the space and the motors' limits.

    Attributes:
        space: The design space.
        tau_max: The motor torque limits of the reference motion [N m] (the space's, or the base design's
            quintic peaks: :func:`reference_tau_max`).
    """

    space: Space
    tau_max: tuple[float, float, float]


def _arm(space: Space, params: Any) -> Any:
    from ..arm import Arm

    return Arm(params, space.limits, "design", motors=space.motors, friction=space.friction)


def _balanced(space: Space, values: Any) -> tuple[Any, Any]:
    """Return the design's parameter set as given (payload lumped into link 9) and its balanced one."""
    from ..model import design
    from ..model.parameters import loaded_params

    given, payload = space.params_of(values)
    given = loaded_params(given, payload)
    if space.objective == BALANCE_NEAREST:
        return given, design.solve_balance(given, near=given.lc)
    return given, design.balance(given, space.objective, counter_mass_links=space.counter_mass_links).params


def reference_tau_max(space: Space) -> tuple[float, float, float]:
    """Return the motors' torque limits of the sweep [N m]: the space's, or the peaks of the base design's
    quintic over the reference motion (balanced as every design is; what ``zrm plan --timing toppra`` takes).

    Raises:
        SweepError: The base design cannot be balanced or its reference motion planned (give ``motion.tau_max``).
    """
    if space.motion.tau_max is not None:
        return space.motion.tau_max
    from ..motion import plan

    m = space.motion
    try:
        _, balanced = _balanced(space, space.base_values())
        tau = plan(_arm(space, balanced), m.start, m.goal, b=m.b, timing="toppra", duration=m.duration).tau_max
    except ZrmError as exc:
        raise SweepError(f"{space.name}: the base design sizes the motors by its quintic over the reference motion, "
                         f"and it cannot ({' '.join(str(exc).split())}); give the motors' limits, [motion] tau_max = "
                         "[T1, T2, T3] [N m]") from None
    limits = np.asarray(tau, dtype=float)
    return (float(limits[0]), float(limits[1]), float(limits[2]))


def job(space: Space) -> Job:
    """Return the :class:`Job` of a space (its torque limits resolved once)."""
    return Job(space, reference_tau_max(space))


def _nan_row(space: Space, index: int, values: Any) -> dict[str, Any]:
    row: dict[str, Any] = {"index": int(index)}
    row.update({name: float(v) for name, v in zip(space.variables, values, strict=True)})
    row.update({key: math.nan for key in COLUMNS})
    row.update({"feasible": False, "reason": "", "reactionless": False, "pieces": 0})
    return row


def failed_row(space: Space, index: int, values: Any, reason: str) -> dict[str, Any]:
    """Return the row of a design whose evaluation raised outside its steps (a worker's error)."""
    row = _nan_row(space, index, values)
    row["reason"] = reason
    return row


def evaluate(job: Job, index: int, values: Any, area: str = "converged") -> dict[str, Any]:
    """Return the row of design ``index`` of values ``values`` (see the module docstring and :data:`COLUMNS`).

    ``area``: ``"converged"`` (the area at the space's mesh step), ``"coarse"`` (at twice it) or ``"bounds"``
    (:func:`area_bounds`: ``area`` the middle of the bounds, ``area_error`` half their gap, ``area_mesh`` NaN).
    """
    from ..model.design import balance_residual, balancing_penalty
    from ..motion import plan

    space = job.space
    row = _nan_row(space, index, values)
    m = space.motion
    reasons: list[str] = []
    try:
        given, balanced = _balanced(space, values)
    except ZrmError as exc:
        row["reason"] = "balance: " + _line(exc)
        return row
    row["residual"] = float(np.max(np.abs(balance_residual(balanced))))
    pen = balancing_penalty(balanced, given)
    row.update({"added_mass": float(pen.added_mass), "inertia_sum": float(pen.inertia_sum),
                "baseline_inertia_sum": float(pen.baseline_inertia_sum), "inertia_ratio": float(pen.inertia_ratio),
                "added_inertia": float(pen.inertia_sum - pen.baseline_inertia_sum)})
    arm = _arm(space, balanced)
    motion = None
    try:
        motion = plan(arm, m.start, m.goal, b=m.b, timing="toppra", duration=m.duration, tau_max=job.tau_max,
                      vel_max=m.vel_max)
    except ZrmError as exc:
        reasons.append("motion: " + _line(exc))
    if motion is not None:
        s = motion.summary()
        verdict = motion.reaction
        row.update({"b": float(motion.b), "duration": float(motion.trajectory.duration),
                    "peak_torque_1": float(s["peak_torque"][0]), "peak_torque_2": float(s["peak_torque"][1]),
                    "peak_torque_3": float(s["peak_torque"][2]), "peak_base_moment": float(s["peak_base_moment"]),
                    "reactionless": bool(verdict.reactionless), "cm_offset": float(verdict.cm_offset),
                    "off_diagonal": float(verdict.off_diagonal_inertia)})
        if not verdict.reactionless:
            reasons.append("motion: not reactionless: " + " ".join(verdict.text.split()))
    figures = _area(arm, space, plane_of(space, row), area)
    if "reason" in figures:
        reasons.append(figures.pop("reason"))
    row.update(figures)
    if space.robustness is not None and motion is not None:
        from ..robustness import robustness

        try:
            rob = robustness(arm, motion.trajectory, workers=1, linear=False, **space.robustness.kwargs())
            row["robustness_p95"] = float(rob.percentiles["p95"])
        except ZrmError as exc:
            reasons.append("robustness: " + _line(exc))
    row["reason"] = "; ".join(reasons)
    row["feasible"] = not reasons
    return row


def plane_of(space: Space, row: dict[str, Any]) -> float:
    """Return the plane a row's area is computed on [rad]: its motion's, or the space's, or the paper's.

    The area is the same on every plane (see the module docstring).
    """
    from ..cases import PAPER_B

    b = row["b"]
    if isinstance(b, float) and math.isfinite(b):
        return b
    return PAPER_B if space.motion.b is None else space.motion.b


def area_bounds(arm: Any, b: float) -> tuple[float, float]:
    """Return a lower and an upper bound of the converged workspace area of the plane ``b`` [m^2], from its raster.

    The raster (:func:`zrm_pin.planning.workspace.workspace`) has cells of 1/:data:`BOUND_CELLS` of the reach
    ``l1 + l5 + l9``, sampled densely enough that the samples of neighbouring grid points of the relative angles
    lie within half a cell of each other. The upper bound is the raster area (every cell a sample fell in, the
    boundary's cells whole); the lower bound counts only the cells whose eight neighbours hold samples too (the
    raster eroded by one cell). On the first 160 designs of ``examples/space.toml`` the bounds were 0.918 to 0.938
    and 1.054 to 1.078 times the converged area; a sweep checks every area it converges against its bounds
    (:mod:`zrm_pin.sweep.shortcut`).

    Args:
        arm: The arm.
        b: The plane [rad].

    Returns:
        ``(lower, upper)`` [m^2].
    """
    from ..planning.workspace import workspace

    reach = float(arm.l1 + arm.l5 + arm.l9)
    cell = reach / BOUND_CELLS
    widest = max(hi - lo for lo, hi in (arm.limits.alpha1, arm.limits.alpha2))
    k = math.ceil(2.0 * widest * BOUND_CELLS) + 1  # grid step times the reach: at most half a cell
    ws = workspace(arm, b, n=k * k, resolution=cell)
    occ = ws.occupancy
    inner = occ[1:-1, 1:-1].copy()
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            inner &= occ[dy:dy + occ.shape[0] - 2, dx:dx + occ.shape[1] - 2]
    return float(inner.sum()) * cell * cell, float(ws.raster_area)


def _area(arm: Any, space: Space, b: float, how: str) -> dict[str, Any]:
    """Return a row's area figures (``area``, ``area_error``, ``area_mesh``, ``pieces``) found ``how``
    (:data:`AREAS`), or the figures that ran and the workspace step's ``reason``."""
    from ..planning.pieces import plane_pieces
    from ..planning.workspace import MAX_MESH, workspace

    try:
        if how == "bounds":
            low, high = area_bounds(arm, b)
            return {"area": 0.5 * (low + high), "area_error": 0.5 * (high - low), "area_mesh": math.nan,
                    "pieces": len(plane_pieces(arm))}
        ws = workspace(arm, b, n=10_000, mesh=min(2.0 * space.mesh, MAX_MESH) if how == "coarse" else space.mesh)
        return {"area": float(ws.area), "area_error": float(ws.area_error), "area_mesh": float(ws.mesh_used),
                "pieces": len(ws.pieces)}
    except ZrmError as exc:
        return {"reason": "workspace: " + _line(exc)}


def refine_item(job: Job, item: tuple[int, Any, float, str]) -> dict[str, Any]:
    """Return the area figures of one ``(index, values, b, how)`` item (the function the engine runs when a sweep
    refines the areas of some designs): :func:`evaluate`'s ``area``, ``area_error``, ``area_mesh`` and ``pieces``
    found ``how`` on the plane ``b`` [rad], or a ``reason`` when the balance or the workspace fails."""
    _, values, b, how = item
    try:
        _, balanced = _balanced(job.space, values)
    except ZrmError as exc:
        return {"reason": "balance: " + _line(exc)}
    return _area(_arm(job.space, balanced), job.space, b, how)


def _line(exc: BaseException) -> str:
    """Return an error's message on one line."""
    return " ".join(str(exc).split())


def evaluate_item(job: Job, item: tuple[int, Any] | tuple[int, Any, str]) -> dict[str, Any]:
    """Return :func:`evaluate` of one ``(index, values)`` or ``(index, values, area)`` item (the function the
    engine runs)."""
    return evaluate(job, *item)
