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

The fronts (:meth:`SweepResult.fronts`), over the feasible designs: the workspace area (maximised) against
the added inertia (minimised: the balanced design's ``sum h_ii`` over the unbalanced baseline's), and the area
against the reference motion's TOPPRA duration (minimised). The *best* designs (:meth:`SweepResult.best`) are
those no feasible design beats on the three figures together, largest area first.

:meth:`SweepResult.write` writes a folder, all or nothing (:func:`zrm_pin.files.atomic_folder`):
``designs.parquet`` and ``designs.csv`` (the table), ``summary.json`` (:meth:`SweepResult.summary`),
``pareto.png`` (the fronts, Table I marked) and, when asked, ``design-<index>.toml``, the best designs' balanced
parameter files (every command takes them with ``--params``; a payload is lumped into link 9).
"""

from __future__ import annotations

import math
import os
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from .._checks import choice, count
from ..cluster import CONNECT_TIMEOUT, Engine, Failed
from . import shortcut
from .evaluate import COLUMNS, Job, evaluate_item, failed_row, job, plane_of, refine_item
from .pareto import dominated_by, pareto_front
from .space import MAX_DESIGNS, MAX_SEED, Space, SweepError

__all__ = ["AREAS", "FRONTS", "MAX_WRITE_BEST", "SweepResult", "sweep", "sweep_files"]

#: How a sweep finds its designs' areas: converged where they can move a front, or converged for every design.
AREAS = ("front", "all")

#: The fronts: name -> (the column maximised, the column minimised).
FRONTS: dict[str, tuple[str, str]] = {
    "area_vs_added_inertia": ("area", "added_inertia"),
    "area_vs_duration": ("area", "duration"),
}

#: Most best designs written as parameter files.
MAX_WRITE_BEST = 100

#: Tasks per worker the designs are split into (several, so that a slow batch does not hold the others up at the
#: end: a task costs a few milliseconds, a design about 0.1 s).
_TASKS_PER_WORKER = 8

#: Most designs per task.
_MAX_BATCH = 32

#: Tasks per worker left to evaluate when a sweep starts sending areas ahead of their round (they run after the
#: evaluations sent before them), and most areas sent ahead per worker at a time.
AHEAD = 2

_FIXED_FILES = ("designs.parquet", "designs.csv", "summary.json", "pareto.png")
_DESIGN_FILE = re.compile(r"^design-\d{1,6}\.toml$")

#: A number in a message (grouping the reasons of failure).
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


class _SweepFiles:
    """The names a sweep folder holds (an older sweep there may be replaced): a collection for
    :func:`~zrm_pin.files.atomic_folder`."""

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and (name in _FIXED_FILES or _DESIGN_FILE.match(name) is not None)

    def __iter__(self) -> Any:
        return iter(_FIXED_FILES)

    def __len__(self) -> int:
        return len(_FIXED_FILES)


def sweep_files() -> _SweepFiles:
    """Return the collection of the names a sweep folder holds (``design-<index>.toml`` for any index)."""
    return _SweepFiles()


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A sweep's designs and their figures.

    Attributes:
        space: The design space.
        seed: The seed of the draws.
        values: Each design's values, (n, d) [SI] (columns ``space.variables``).
        rows: Each design's row (:data:`~zrm_pin.sweep.evaluate.COLUMNS`), in the designs' order.
        tau_max: The motors' torque limits of the reference motion [N m].
        wall_s: Wall time of the evaluation [s].
        workers: Worker processes (or threads of a cluster) it ran on.
        engine: Where it ran (one line).
        areas: How the areas were found (:data:`AREAS`).
        levels: Each design's area level (:data:`zrm_pin.sweep.shortcut.LEVELS`).
        stages: ``evaluate``, then each round of refinements ``refine-1``, ... (``converge-all`` when a converged
            area left its bounds): its ``designs`` (with ``ahead``, those computed before the round began) and
            ``wall_s`` [s]; then ``engine``: where the time went on the workers
            (:meth:`zrm_pin.cluster.MapTimes.as_dict`: the tasks, the CPU time, the time the workers ran batches
            and sat idle [s]; ``ahead`` and ``unused``, the areas computed ahead and those no round asked for).
    """

    space: Space
    seed: int
    values: NDArray[np.float64] = field(repr=False)
    rows: list[dict[str, Any]] = field(repr=False)
    tau_max: tuple[float, float, float]
    wall_s: float
    workers: int
    engine: str
    areas: str = "all"
    levels: tuple[str, ...] = ()
    stages: dict[str, dict[str, float]] = field(default_factory=dict)

    #: The fronts the designs are ranked on (:data:`FRONTS`): name -> (the column maximised, the column minimised).
    front_columns: ClassVar[dict[str, tuple[str, str]]] = FRONTS

    @property
    def n(self) -> int:
        """Designs evaluated."""
        return len(self.rows)

    @property
    def columns(self) -> list[str]:
        """The table's columns: ``index``, the variables, then :data:`~zrm_pin.sweep.evaluate.COLUMNS`."""
        return ["index", *self.space.variables, *COLUMNS]

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Which designs were balanced, mapped and planned reactionless, (n,)."""
        return np.array([bool(r["feasible"]) for r in self.rows], dtype=bool)

    def column(self, name: str) -> NDArray[Any]:
        """Return one column of the table as an array (n,)."""
        if name not in self.columns:
            raise SweepError(f"no column {name!r}; the columns are {', '.join(self.columns)}")
        return np.array([r[name] for r in self.rows])

    def costs(self, names: tuple[str, ...]) -> NDArray[np.float64]:
        """Return the costs (minimised) of the columns ``names`` (``area`` negated), NaN for infeasible designs."""
        c = np.column_stack([-self.column(k).astype(float) if k == "area" else self.column(k).astype(float)
                             for k in names])
        c[~self.feasible] = np.nan
        return c

    def fronts(self) -> dict[str, list[int]]:
        """Return the indices of the designs on each front of :data:`FRONTS`, ascending."""
        return {name: pareto_front(self.costs(cols)).tolist() for name, cols in FRONTS.items()}

    def best(self, k: int | None = None) -> list[int]:
        """Return the designs no feasible design beats on area, added inertia and duration together, largest
        area first (the first ``k`` of them)."""
        front = pareto_front(self.costs(("area", "added_inertia", "duration")))
        area = self.column("area").astype(float)
        order = sorted(front.tolist(), key=lambda i: (-area[i], i))
        return order if k is None else order[:k]

    def base_position(self) -> dict[str, Any]:
        """Return where design 0 (the base design, Table I made exact by default) lies against each front.

        Per front: whether design 0 is on it, how many designs dominate it, and the dominating design of the
        largest area with its gains: the area's relative gain, and the change of the other figure (and its relative
        change when design 0's figure is positive; the added inertia can be negative).
        """
        out: dict[str, Any] = {"feasible": bool(self.rows[0]["feasible"])}
        for name, (_, other) in FRONTS.items():
            costs = self.costs(("area", other))
            beaters = dominated_by(costs, 0).tolist() if out["feasible"] else []
            entry: dict[str, Any] = {"on_front": out["feasible"] and not beaters, "dominated_by": len(beaters)}
            if beaters:
                area = self.column("area").astype(float)
                top = max(beaters, key=lambda i: (area[i], -i))
                base_other, top_other = float(self.rows[0][other]), float(self.rows[top][other])
                entry.update({"best": top, "area_gain": area[top] / area[0] - 1.0,
                              f"{other}_change": top_other - base_other,
                              f"{other}_relative_change": (top_other / base_other - 1.0) if base_other > 0 else None})
            out[name] = entry
        return out

    def table(self) -> Any:
        """Return the table as a :class:`pyarrow.Table` (one row per design, :attr:`columns`)."""
        import pyarrow as pa

        kinds = {"index": pa.int64(), "feasible": pa.bool_(), "reason": pa.string(), "reactionless": pa.bool_(),
                 "pieces": pa.int64()}
        arrays = [pa.array([r[c] for r in self.rows], type=kinds.get(c, pa.float64())) for c in self.columns]
        units = {"index": "", **{v: _unit(v) for v in self.space.variables}, **COLUMNS}
        schema = pa.schema([pa.field(c, a.type, metadata={"unit": units[c]}) for c, a in
                            zip(self.columns, arrays, strict=True)])
        return pa.Table.from_arrays(arrays, schema=schema)

    def csv(self) -> str:
        """Return the table as CSV text (floats written exactly, ``repr``; NaN empty; flags true/false).

        Each header is ``name [unit]`` (the Parquet file's unit, ``-`` for a count, a ratio, a flag or text).
        """
        import csv
        import io

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        units = {"index": "", **{v: _unit(v) for v in self.space.variables}, **COLUMNS}
        w.writerow([f"{c} [{units[c] or '-'}]" for c in self.columns])
        for r in self.rows:
            w.writerow([_cell(r[c]) for c in self.columns])
        return buf.getvalue()

    def summary(self) -> dict[str, Any]:
        """Return the JSON summary: ``n``, ``feasible`` (a count), ``pareto`` (each front's design indices),
        ``wall_s``, ``workers``, and the space, the base design's position and the best designs."""
        feasible = self.feasible
        return {
            "n": self.n,
            "feasible": int(feasible.sum()),
            "pareto": self.fronts(),
            "wall_s": self.wall_s,
            "workers": self.workers,
            "designs_per_s": self.n / self.wall_s if self.wall_s > 0 else None,
            "engine": self.engine,
            "seed": self.seed,
            "space": self.space.name,
            "variables": {v: list(self.space.ranges[v]) for v in self.space.variables},
            "balance": self.space.objective,
            "motion": {"start": list(self.space.motion.start), "goal": list(self.space.motion.goal),
                       "b": self.space.motion.b, "tau_max": list(self.tau_max)},
            "best": self.best(),
            "base": {"index": 0, **{k: _plain(self.rows[0][k]) for k in ("area", "added_inertia", "duration",
                                                                           "inertia_ratio", "added_mass")},
                     **self.base_position(), "reason": self.rows[0]["reason"] or None},
            "reasons": _reasons(self.rows),
            "areas": {"found": self.areas, **{lv: sum(1 for x in self.levels if x == lv) for lv in shortcut.LEVELS}},
        }

    def text(self) -> str:
        """Return the summary as a person reads it."""
        s = self.summary()
        base = s["base"]
        lines = [f"sweep of {self.n} designs of {self.space.name} ({', '.join(self.space.variables)}), seed "
                 f"{self.seed}, on {self.engine}: {s['feasible']} feasible, {self.wall_s:.4g} s "
                 f"({s['designs_per_s'] or 0:.4g} designs/s)"]
        if self.areas == "front":
            a = s["areas"]
            lines.append(f"  areas converged for {a['converged']} design{'s' if a['converged'] != 1 else ''} (those "
                         "that can reach a front or decide design 0's place); the others bounded: "
                         f"{a['coarse']} at twice the mesh step, {a['bounds']} by the raster")
        for name, idx in s["pareto"].items():
            lines.append(f"  front {name.replace('_', ' ')}: {len(idx)} design{'s' if len(idx) != 1 else ''}"
                         + (": " if idx else "") + ", ".join(str(i) for i in idx[:12])
                         + (" ..." if len(idx) > 12 else ""))
        figures = (f"area {_figure(base['area'], 'm^2')}, added inertia {_figure(base['added_inertia'], 'kg m^2')} "
                   f"(sum h_ii over uniform bars'; < 0: easier to drive), duration {_figure(base['duration'], 's')}")
        lines.append(f"  design 0 (the base design): {figures}" if base["feasible"] else
                     f"  design 0 (the base design): infeasible ({figures}): {base['reason']}")
        for name in FRONTS:
            e = base[name]
            where = ("on the front" if e["on_front"] else
                     f"dominated by {e['dominated_by']} design{'s' if e['dominated_by'] > 1 else ''}; the one of the "
                     f"largest area, design {e['best']}, has "
                     f"{100 * e['area_gain']:+.3g} % area" if e.get("best") is not None else "infeasible")
            lines.append(f"    against {name.replace('_', ' ')}: {where}")
        first: dict[str, tuple[int, str]] = {}  # each kind of failure's first design, its reason in full
        for r in self.rows:
            if r["reason"]:
                first.setdefault(_NUMBER.sub("#", r["reason"]), (r["index"], r["reason"]))
        for kind, k in list(s["reasons"].items())[:5]:
            index, reason = first[kind]
            lines.append(f"  {k} design{'s' if k > 1 else ''} infeasible, e.g. design {index}: "
                         + ("the base design, its reason above" if index == 0 else reason))
        return "\n".join(lines)

    def params_of(self, index: int) -> Any:
        """Return the balanced parameter set of design ``index`` (a payload lumped into link 9).

        Raises:
            SweepError: No such design. ZrmError: it cannot be balanced.
        """
        from .evaluate import _balanced

        i = count(index, "index", 0, SweepError, maximum=self.n - 1)
        return _balanced(self.space, self.values[i])[1]

    def write(self, out: str | os.PathLike[str], write_best: int = 0) -> list[str]:
        """Write the sweep's folder (see the module docstring), all or nothing; return the file names.

        Raises:
            InputFileError: The folder may not be written (it holds other files, its parent is missing).
            SweepError: ``write_best`` is not from 0 to :data:`MAX_WRITE_BEST`.
        """
        from ..files import atomic_folder

        k = count(write_best, "write_best", 0, SweepError, maximum=MAX_WRITE_BEST, what="parameter files")
        with atomic_folder(out, sweep_files(), what="sweep") as build:
            return self.write_into(build, k)

    def write_into(self, folder: str | os.PathLike[str], write_best: int = 0) -> list[str]:
        """Write the sweep's files into an existing folder (the build folder of :meth:`write`)."""
        import pyarrow.parquet as pq

        from ..files import json_text, write_atomic
        from ..model.parameter_file import save_params
        from ..show.figures import plot_pareto, save_png

        names = []
        path = os.path.join(os.fspath(folder), "designs.parquet")
        pq.write_table(self.table(), path)
        names.append("designs.parquet")
        write_atomic(os.path.join(folder, "designs.csv"), self.csv())
        names.append("designs.csv")
        summary = self.summary()
        best = self.best(write_best) if write_best else []
        summary["written"] = [f"design-{i}.toml" for i in best]
        write_atomic(os.path.join(folder, "summary.json"), json_text(summary))
        names.append("summary.json")
        save_png(plot_pareto(self), os.path.join(folder, "pareto.png"))
        names.append("pareto.png")
        for i in best:
            save_params(self.params_of(i), os.path.join(folder, f"design-{i}.toml"),
                        motors=self.space.motors, friction=self.space.friction)
            names.append(f"design-{i}.toml")
        return names


def _unit(variable: str) -> str:
    return {"l": "m", "m": "kg", "I": "kg m^2"}.get(variable[0], "kg") if variable != "payload" else "kg"


def _cell(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def _plain(value: Any) -> Any:
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _figure(value: float | None, unit: str) -> str:
    """Return a figure of the summary with its unit, or ``"none"`` where the design has none (infeasible)."""
    return "none" if value is None else f"{value:.4g} {unit}"


def _reasons(rows: list[dict[str, Any]]) -> dict[str, int]:
    """Return how many designs each kind of failure stopped (the reasons with their numbers written ``#``)."""
    out: dict[str, int] = {}
    for r in rows:
        if r["reason"]:
            key = _NUMBER.sub("#", r["reason"])
            out[key] = out.get(key, 0) + 1
    return dict(sorted(out.items(), key=lambda kv: -kv[1]))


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
