"""What a worker runs: a batch of items (each failure its :class:`Failed`), timed (:class:`MapTimes` adds the
batches up), the batch sizes (:func:`split`), and the process made ready for it: the modules it needs imported
once, its BLAS and OpenMP libraries held to one thread (a worker is one core's). See :mod:`zrm_pin.cluster`."""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = ["WARM_MODULES", "Failed", "MapTimes", "local_cores", "one_line", "one_thread", "run_batch", "split",
           "timed_batch", "warm", "warm_here"]


def local_cores() -> int:
    """Return the CPU cores this process may run on (its affinity where the system has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


@dataclass(frozen=True)
class Failed:
    """An item whose function raised (or whose worker died): a result of :meth:`Engine.map`.

    Attributes:
        index: The item's index.
        error: The exception's class name (``"PlanningError"``, ``"KilledWorker"``).
        message: Its message, on one line.
    """

    index: int
    error: str
    message: str

    @property
    def reason(self) -> str:
        """One line: ``"PlanningError: ..."``."""
        return f"{self.error}: {self.message}"


def one_line(exc: BaseException) -> str:
    """Return an exception's message on one line, at most 500 characters."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 500 else text[:497] + "..."


def run_batch(func: Callable[[Any, Any], Any], shared: Any, batch: Sequence[tuple[int, Any]]) -> list[tuple[int, Any]]:
    """Run ``func(shared, item)`` on each ``(index, item)`` of a batch; return ``(index, result or Failed)``.

    An exception of an item (any :class:`Exception`) is its :class:`Failed`; the next items still run.
    """
    out: list[tuple[int, Any]] = []
    for index, item in batch:
        try:
            out.append((index, func(shared, item)))
        except Exception as exc:  # noqa: BLE001 - recorded with the item: one bad design does not end a sweep
            out.append((index, Failed(index, type(exc).__name__, one_line(exc))))
    return out


def timed_batch(func: Callable[[Any, Any], Any], shared: Any,
                 batch: Sequence[tuple[int, Any]]) -> tuple[list[tuple[int, Any]], float, float, int]:
    """Return :func:`run_batch` of a batch with the CPU time [s] and the wall time [s] the process running it spent
    on it, and that process's id (what :class:`MapTimes` adds up)."""
    c0, t0 = time.process_time(), time.perf_counter()
    out = run_batch(func, shared, batch)
    return out, time.process_time() - c0, time.perf_counter() - t0, os.getpid()


@dataclass
class MapTimes:
    """Where the time of one :meth:`Engine.map` went (:attr:`Engine.times` after it).

    Attributes:
        items: Items mapped.
        tasks: Tasks (batches) they ran in.
        workers: Worker processes of the engine.
        wall_s: Wall time of the map in the caller, from the first task sent to the last result in [s].
        cpu_s: CPU time the processes running the batches spent on them, all batches [s].
        busy_s: Wall time the batches ran for on their workers, all batches [s]; ``workers * wall_s - busy_s``
            is the time the workers sat idle: waiting for the scheduler, for the transfers, and at the end.
        per_worker: Each worker process's (by its process id) CPU time [s] and items.
    """

    items: int = 0
    tasks: int = 0
    workers: int = 1
    wall_s: float = 0.0
    cpu_s: float = 0.0
    busy_s: float = 0.0
    per_worker: dict[int, tuple[float, int]] = field(default_factory=dict)

    def add(self, items: int, cpu_s: float, busy_s: float, pid: int) -> None:
        """Add one batch of ``items`` items that took ``cpu_s`` [s] of CPU time and ``busy_s`` [s] on worker ``pid``."""
        self.tasks += 1
        self.cpu_s += cpu_s
        self.busy_s += busy_s
        cpu, n = self.per_worker.get(pid, (0.0, 0))
        self.per_worker[pid] = (cpu + cpu_s, n + items)

    def as_dict(self) -> dict[str, float]:
        """The figures as plain numbers: ``tasks``, ``wall_s``, ``cpu_s``, ``busy_s``, ``idle_s`` (the workers'
        idle time), ``cpu_s_per_item`` [s] and ``worker_cpu_s_per_item_max`` (the busiest worker's) [s]."""
        per_item = [cpu / n for cpu, n in self.per_worker.values() if n]
        return {"tasks": float(self.tasks), "wall_s": self.wall_s, "cpu_s": self.cpu_s, "busy_s": self.busy_s,
                "idle_s": max(0.0, self.workers * self.wall_s - self.busy_s),
                "cpu_s_per_item": self.cpu_s / self.items if self.items else 0.0,
                "worker_cpu_s_per_item_max": max(per_item, default=0.0)}


def split(n: int, size: int, workers: int = 1, taper: bool = False) -> list[int]:
    """Return the sizes of the batches ``n`` items are sent in: ``size`` each (the last one the rest), or, with
    ``taper``, ``size`` while there are many left and then smaller, each at most the items left over twice the
    workers (down to one), so that the workers run out of work together instead of one waiting for the
    other's last large batch."""
    sizes: list[int] = []
    left = n
    while left > 0:
        k = min(size, left) if not taper else max(1, min(size, left, -(-left // (2 * max(1, workers)))))
        sizes.append(k)
        left -= k
    return sizes


#: The modules a worker imports when it joins (:meth:`Engine.open`), so that the first batch is not slowed by them.
WARM_MODULES = ("zrm_pin.arm", "zrm_pin.motion", "zrm_pin.planning.workspace", "zrm_pin.simulation")


def warm() -> None:
    """Import :data:`WARM_MODULES` (on a worker, from :meth:`Engine.open`; one that fails is left to its task), then
    hold numpy's and scipy's BLAS and OpenMP libraries to one thread in this process (:func:`one_thread`)."""
    warm_here()
    one_thread().__enter__()  # for the worker's life


_WARMED: list[bool] = []


def warm_here() -> None:
    """Import :data:`WARM_MODULES` in this process once (the libraries they load are then held to one thread)."""
    if not _WARMED:
        import importlib

        for name in WARM_MODULES:
            with contextlib.suppress(Exception):
                importlib.import_module(name)
        _WARMED.append(True)


def one_thread() -> contextlib.AbstractContextManager[Any]:
    """Return a context in which the BLAS and OpenMP libraries this process has loaded use one thread each.

    A worker is one core's: a library's own threads would compete with the other workers for the cores (and,
    in a process held to one core, with each other), spending CPU time for no gain. Dask starts its worker
    processes with ``OMP_NUM_THREADS=1`` and the like, but a library loaded in this process before, or a worker
    started otherwise, may have more.
    """
    from threadpoolctl import ThreadpoolController  # type: ignore[import-untyped]

    out: contextlib.AbstractContextManager[Any] = ThreadpoolController().limit(limits=1)
    return out
