"""A design sweep run: the designs evaluated on the Dask engine, the table, the fronts, the files.

:func:`sweep` draws ``n`` designs of a :class:`~zrm_pin.sweep.space.Space` (design 0 the base design, then the
seeded Sobol points), evaluates each (:func:`zrm_pin.sweep.evaluate.evaluate`) on an
:class:`~zrm_pin.cluster.Engine` (this process, a local Dask cluster of ``workers`` processes, or the cluster of
``scheduler``), in batches, and returns a :class:`SweepResult`: one row per design in the designs' order, so
that the table is bit-identical whatever runs it.

With ``areas="front"`` (the default) a design's workspace area is converged only where it can move a front or
design 0's place against one (:mod:`zrm_pin.sweep.shortcut`): the other designs keep bounds of it from the raster
(``area_mesh`` empty) or its area at twice the mesh step; the fronts, the best designs, design 0's place and every
figure of the designs on them are those of ``areas="all"``, which converges every design's area. The
evaluation and the rounds of refinements are one map of the engine (:class:`_Rounds`): while the last designs are
being evaluated, a worker that would sit idle computes the areas the first round will ask for, as far as the rows
so far tell; the table is the same as with the rounds run one after the other.

The result, its fronts and the folder it writes: :mod:`zrm_pin.sweep.result`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._checks import choice, count
from ..cluster import CONNECT_TIMEOUT, Engine, Failed
from . import shortcut
from .evaluate import Job, evaluate_item, failed_row, job, plane_of, refine_item
from .result import SweepResult
from .space import MAX_DESIGNS, MAX_SEED, Space, SweepError

__all__ = ["AHEAD", "AREAS", "sweep"]

#: How a sweep finds its designs' areas: converged where they can move a front, or converged for every design.
AREAS = ("front", "all")

#: Tasks per worker the designs are split into (several, so that a slow batch does not hold the others up at the
#: end: a task costs a few milliseconds, a design about 0.1 s).
_TASKS_PER_WORKER = 8

#: Most designs per task.
_MAX_BATCH = 32

#: Tasks per worker left to evaluate when a sweep starts sending areas ahead of their round (they run after the
#: evaluations sent before them), and most areas sent ahead per worker at a time.
AHEAD = 2

def _batch(n: int, workers: int) -> int:
    """Return the designs per task: a few tasks per worker, at most :data:`_MAX_BATCH` designs each."""
    return max(1, min(_MAX_BATCH, math.ceil(n / (_TASKS_PER_WORKER * max(1, workers)))))


def sweep(space: Space, n: int, *, seed: int = 0, workers: int | None = None, scheduler: str | None = None,
          engine: Engine | None = None, progress: Callable[[int, int], None] | None = None,
          timeout: float = CONNECT_TIMEOUT, areas: str = "front") -> SweepResult:
    """Evaluate ``n`` designs of a space (see the module docstring).

    Args:
        space: The design space (:func:`~zrm_pin.sweep.space.load_space`).
        n: Designs, 1 to :data:`~zrm_pin.sweep.space.MAX_DESIGNS` (design 0 is the base design).
        seed: Seed of the Sobol draws, 0 to :data:`~zrm_pin.sweep.space.MAX_SEED`.
        workers: Worker processes of a local Dask cluster (1: this process); default the local cores.
        scheduler: The address of an existing Dask scheduler (``tcp://HOST:PORT``) to run on instead.
        engine: An open :class:`~zrm_pin.cluster.Engine` to run on (instead of ``workers`` / ``scheduler``).
        progress: Called as ``progress(designs_done, n)`` after each batch.
        timeout: Seconds to wait for the scheduler.
        areas: ``"front"``: converge a design's area only where it can move a front or design 0's place
            (:mod:`~zrm_pin.sweep.shortcut`); ``"all"``: converge every design's area.

    Returns:
        The :class:`SweepResult` (the same table whatever runs it).

    Raises:
        SweepError: Bad ``n`` or ``seed``, or not a Space.
        ChoiceError: ``areas`` is not one of :data:`AREAS`.
        ClusterError: Bad workers or address, an unreachable scheduler.
        ZrmError: The base design cannot be balanced or its reference motion planned (its torque limits are
            the sweep's motors; give ``motion.tau_max``).
    """
    if not isinstance(space, Space):
        raise SweepError(f"space is a {type(space).__name__}, not a Space; give zrm_pin.sweep.load_space(path)")
    n = count(n, "n", 1, SweepError, maximum=MAX_DESIGNS, what="designs")
    seed = count(seed, "seed", 0, SweepError, maximum=MAX_SEED)
    how = choice(areas, "areas", AREAS)
    values = space.designs(n, seed)
    own = engine is None
    eng = Engine(workers, scheduler, timeout=timeout) if engine is None else engine
    try:
        eng.open()  # an unreachable scheduler is refused before any work
        the_job: Job = job(space)
        start = time.perf_counter()
        run = _Run(eng, the_job, values, progress)
        if how == "all":
            run.evaluate(["converged"] * n)
        else:
            run.stream()
        if progress is not None:
            progress(n, n)
        wall = time.perf_counter() - start
        where, workers_used = eng.describe(), eng.workers
    finally:
        if own:
            eng.close()
    return SweepResult(space, seed, values, run.rows, the_job.tau_max, wall, workers_used, where, how,
                       tuple(run.levels), run.stages)


def _item(the_job: Job, item: tuple[Any, ...]) -> dict[str, Any]:
    """Return the row of a ``("design", index, values, level)`` item (:func:`evaluate_item`) or the area figures
    of an ``("area", index, values, b, how)`` item (:func:`refine_item`): the function a sweep's one map runs."""
    if item[0] == "design":
        return evaluate_item(the_job, item[1:])
    return refine_item(the_job, item[1:])


class _Run:
    """The map of one sweep on an open engine: every design evaluated, then some areas refined, in rounds."""

    def __init__(self, eng: Engine, the_job: Job, values: NDArray[np.float64],
                 progress: Callable[[int, int], None] | None) -> None:
        self.eng, self.job, self.values, self.progress = eng, the_job, values, progress
        self.n = len(values)
        self.rows: list[dict[str, Any]] = []
        self.levels: list[str] = []
        self.earlier: list[list[tuple[float, float]]] = [[] for _ in range(self.n)]
        self.stages: dict[str, dict[str, float]] = {}
        self.coarse = False

    def _report(self, done: int, _total: int) -> None:
        if self.progress is not None:  # the last call is the sweep's own, once every area is found
            self.progress(min(done, self.n - 1), self.n)

    def evaluate(self, levels: list[str]) -> None:
        """Evaluate every design, its area found at ``levels``."""
        from ..planning.workspace import MAX_MESH

        t0 = time.perf_counter()
        items = [(i, self.values[i], levels[i]) for i in range(self.n)]
        batch = 1 if self.eng.local else _batch(self.n, self.eng.workers)  # in this process a batch costs nothing
        out = self.eng.map(evaluate_item, self.job, items, batch=batch, progress=self._report, taper=True)
        self.rows = [failed_row(self.job.space, i, self.values[i], f"error: {r.reason}") if isinstance(r, Failed)
                     else r for i, r in enumerate(out)]
        self.levels = list(levels)
        self.coarse = 2.0 * self.job.space.mesh <= MAX_MESH
        wall = time.perf_counter() - t0
        self.stages["evaluate"] = {"wall_s": wall, "designs": float(self.n)}
        self.stages["engine"] = {**self.eng.times.as_dict(), "wall_s": wall, "designs": float(self.n)}

    def stream(self) -> None:
        """Evaluate every design (design 0's area converged, the others' bounded), then move areas up
        (:func:`~zrm_pin.sweep.shortcut.refinements`) round after round until nothing is open, as
        :class:`_Rounds` says, in one map of the engine."""
        from ..planning.workspace import MAX_MESH

        t0 = time.perf_counter()
        levels = ["converged"] + ["bounds"] * (self.n - 1)  # design 0's place needs its own area
        self.levels = list(levels)
        self.coarse = 2.0 * self.job.space.mesh <= MAX_MESH
        rounds = _Rounds(self, t0)
        items = [("design", i, self.values[i], levels[i]) for i in range(self.n)]
        batch = 1 if self.eng.local else _batch(self.n, self.eng.workers)
        self.eng.map(_item, self.job, items, batch=batch, taper=True, more=rounds.more)
        assert rounds.finished, "the sweep's map ended before its last round"
        self.rows = [r for r in rounds.rows if r is not None]
        self.stages["engine"] = {**self.eng.times.as_dict(), "wall_s": time.perf_counter() - t0,
                                 "designs": float(self.n), "ahead": float(rounds.ahead),
                                 "unused": float(len(rounds.cache) - rounds.used)}


class _Rounds:
    """The rounds of a sweep's refinements, driven by the results of its one map (:meth:`more`).

    Every design is evaluated; once every row is in, each round asks for the areas
    :func:`~zrm_pin.sweep.shortcut.refinements` names, and, once they are all in, applies them in the order of the
    designs (the converged ones first) and checks each converged one against its design's earlier bounds
    (:func:`~zrm_pin.sweep.shortcut.within`); the next round follows from the rows so updated, until nothing is
    open. A converged area out of its bounds ends the rounds with one that converges every area left. Each area
    is a pure function of its design, plane and level, so an area computed ahead is the one its round would have
    asked for: on a cluster, once no more than :data:`AHEAD` tasks per worker are left to evaluate, the areas the
    first round would converge on the rows so far (a design beaten on them is beaten on all of them) are sent
    ahead, to run after those evaluations, so that the workers go on to them without waiting for the last row. An area
    sent ahead that no round asks for is left out; the table is that of the rounds run one after the other.
    """

    def __init__(self, run: _Run, t0: float) -> None:
        self.run, self.t = run, t0
        self.rows: list[dict[str, Any] | None] = [None] * run.n
        self.keys: list[tuple[Any, ...]] = [("design", i) for i in range(run.n)]
        self.cache: dict[tuple[Any, ...], Any] = {}
        self.sent: set[tuple[Any, ...]] = set()
        self.evaluated = 0
        self.round: tuple[dict[int, str], str, float] | None = None
        self.k = 0
        self.finished = False
        self.ahead = 0  # areas a round found computed already
        self.used = 0

    def _key(self, i: int, how: str) -> tuple[Any, ...]:
        row = self.rows[i]
        assert row is not None
        return ("area", i, how, plane_of(self.run.job.space, row))

    def _ask(self, todo: dict[int, str], new: list[tuple[Any, ...]], limit: int | None = None) -> None:
        """Ask for the areas of ``todo`` not asked for yet, the costliest first, at most ``limit`` of them."""
        for i in sorted(todo, key=lambda i: (todo[i] != "converged", i)):
            key = self._key(i, todo[i])
            if key in self.sent:
                continue
            if limit is not None and len(new) >= limit:
                return
            self.sent.add(key)
            self.keys.append(key)
            new.append(("area", i, self.run.values[i], key[3], todo[i]))

    def more(self, out: list[tuple[int, Any]], pending: int) -> list[tuple[Any, ...]] | None:
        """Take a batch's results; return the items to send next, or None once the last round is applied."""
        run = self.run
        for index, value in out:
            key = self.keys[index]
            if key[0] == "design":
                i = key[1]
                self.rows[i] = (failed_row(run.job.space, i, run.values[i], f"error: {value.reason}")
                                if isinstance(value, Failed) else value)
                self.evaluated += 1
            else:
                self.cache[key] = value
        new: list[tuple[Any, ...]] = []
        if self.evaluated < run.n:
            run._report(self.evaluated, run.n)
            if not run.eng.local and pending <= AHEAD * run.eng.workers:  # workers about to run out: send ahead
                partial = [r if r is not None else failed_row(run.job.space, i, run.values[i], "pending")
                           for i, r in enumerate(self.rows)]  # the rows so far; the others not yet feasible
                ahead = {i: lv for i, lv in shortcut.refinements(partial, run.levels, run.coarse).items()
                         if lv == "converged"}
                self._ask(ahead, new, AHEAD * run.eng.workers)
            return new
        if not run.rows:  # every row is in: the rounds begin
            run.rows = [r for r in self.rows if r is not None]
            now = time.perf_counter()
            run.stages["evaluate"] = {"wall_s": now - self.t, "designs": float(run.n)}
            self.t = now
        self._advance(new)
        return None if self.finished else new

    def _advance(self, new: list[tuple[Any, ...]]) -> None:
        """Apply every round whose areas are all in and start the next, until one waits or none is left."""
        run = self.run
        while not self.finished:
            if self.round is not None:
                todo, stage, t0 = self.round
                if not all(self._key(i, lv) in self.cache for i, lv in todo.items()):
                    return
                held = self._apply(todo, stage, t0)
                self.round = None
                if stage == "converge-all":
                    self.finished = True
                elif not held:  # a design whose area failed fails again: left out
                    rest = {i: "converged" for i, lv in enumerate(run.levels)
                            if lv != "converged" and math.isfinite(float(run.rows[i]["area"]))}
                    if rest:
                        self._start(rest, "converge-all", new)
                    else:
                        self.finished = True
                continue
            todo = shortcut.refinements(run.rows, run.levels, run.coarse)  # each round moves a design up
            if not todo:
                self.finished = True
                return
            self.k += 1
            self._start(todo, f"refine-{self.k}", new)

    def _start(self, todo: dict[int, str], stage: str, new: list[tuple[Any, ...]]) -> None:
        ahead = sum(self._key(i, lv) in self.sent for i, lv in todo.items())
        self.ahead += ahead
        self.round = (todo, stage, time.perf_counter())
        self.run.stages[stage] = {"wall_s": 0.0, "designs": float(len(todo)), "ahead": float(ahead)}
        self._ask(todo, new)

    def _apply(self, todo: dict[int, str], stage: str, t0: float) -> bool:
        """Apply a round's areas (index -> level); return False when a converged one left its bounds."""
        run = self.run
        space = run.job.space
        held = True
        for i in sorted(todo, key=lambda i: (todo[i] != "converged", i)):
            figures = self.cache[self._key(i, todo[i])]
            self.used += 1
            row = run.rows[i]
            run.earlier[i].append(shortcut.bounds(row, run.levels[i]))
            if isinstance(figures, Failed):
                run.rows[i] = failed_row(space, i, run.values[i], f"error: {figures.reason}")
            elif "reason" in figures:
                row["reason"] = "; ".join(r for r in (row["reason"], figures["reason"]) if r)
                row["feasible"] = False
                row.update({key: math.nan for key in ("area", "area_error", "area_mesh")})
            else:
                row.update(figures)
                if todo[i] == "converged":
                    held &= shortcut.within(float(row["area"]), run.earlier[i])
            run.levels[i] = todo[i]
        run.stages[stage]["wall_s"] = time.perf_counter() - t0
        return held
