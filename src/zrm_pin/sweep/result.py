"""A design sweep's result: its table, fronts, best designs and summary, and the folder it writes.

:class:`SweepResult` holds one row per design in the designs' order (:func:`zrm_pin.sweep.run.sweep` makes it).
The fronts (:meth:`SweepResult.fronts`), over the feasible designs: the workspace area (maximised) against the
added inertia (minimised: the balanced design's ``sum h_ii`` over the unbalanced baseline's), and the area against
the reference motion's TOPPRA duration (minimised). The *best* designs (:meth:`SweepResult.best`) are those no
feasible design beats on the three figures together, largest area first.

:meth:`SweepResult.write` writes a folder, all or nothing (:func:`zrm_pin.files.atomic_folder`):
``designs.parquet`` and ``designs.csv`` (the table), ``summary.json`` (:meth:`SweepResult.summary`),
``pareto.png`` (the fronts, Table I marked) and, when asked, ``design-<index>.toml``, the best designs' balanced
parameter files (every command takes them with ``--params``; a payload is lumped into link 9).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from .._checks import count
from . import shortcut
from .evaluate import COLUMNS
from .pareto import dominated_by, pareto_front
from .space import Space, SweepError

__all__ = ["FRONTS", "MAX_WRITE_BEST", "SweepResult", "sweep_files"]

#: The fronts: name -> (the column maximised, the column minimised).
FRONTS: dict[str, tuple[str, str]] = {
    "area_vs_added_inertia": ("area", "added_inertia"),
    "area_vs_duration": ("area", "duration"),
}

#: Most best designs written as parameter files.
MAX_WRITE_BEST = 100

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
