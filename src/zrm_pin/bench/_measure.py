"""The timer and the measurement statistics of ``zrm bench``, and the one core it runs on.

A figure is timed several times (:func:`_timed`, after untimed warm-up calls) and reported by its median and
spread (:func:`_stats`: interquartile range, min, max); :func:`_cpu_clock` and :func:`_load` measure the CPU
time this run's processes and the machine as a whole spent during a measurement; :func:`_one_core_run` pins the
process to one core (and later-loaded libraries to one thread) for the run; :func:`machine_info` names the
machine and the versions the figures were measured with.
"""

from __future__ import annotations

import contextlib
import os
import platform
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _one_core() -> set[int] | None:
    """Pin this process to one core (returning the old affinity) and ask later-loaded libraries for one thread."""
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")
    if not hasattr(os, "sched_setaffinity"):
        return None
    try:
        old = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(old)})
    except OSError:
        return None
    return old


@contextlib.contextmanager
def _one_core_run() -> Iterator[set[int] | None]:
    """Run the block pinned to one core (:func:`_one_core`), yielding the affinity the process had (None where the
    system has none); restore it and the thread variables afterwards."""
    saved_env = {var: os.environ.get(var) for var in _THREAD_VARS}
    saved = _one_core()
    try:
        yield saved
    finally:
        if saved is not None:
            os.sched_setaffinity(0, saved)
        for var, value in saved_env.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value


def _stats(values: list[float]) -> dict[str, float]:
    """Return the median, quartiles ``q1`` and ``q3``, ``min``, ``max`` and count ``n`` of measured values."""
    arr = np.asarray(values, dtype=float)
    q1, med, q3 = np.percentile(arr, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "min": float(arr.min()), "max": float(arr.max()),
            "n": int(arr.size)}


def _timed(fn: Callable[[], Any], repeats: int, warmup: int = 1) -> tuple[list[float], Any]:
    """Call ``fn`` ``warmup`` times untimed, then ``repeats`` times timed; return the wall times [s] and its last
    result."""
    out = None
    for _ in range(warmup):
        out = fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def _cpu_clock() -> tuple[float, float, float] | None:
    """Return (wall [s], CPU time of this process and its children [s], busy CPU time of the whole machine [s]),
    or None where psutil cannot tell."""
    try:
        import psutil  # type: ignore[import-untyped,unused-ignore]
    except ImportError:  # pragma: no cover - distributed brings it
        return None
    try:
        me = psutil.Process()
        own = 0.0
        for proc in (me, *me.children(recursive=True)):
            with contextlib.suppress(psutil.Error):
                t = proc.cpu_times()
                own += t.user + t.system
        m = psutil.cpu_times()
        busy = sum(m) - m.idle - getattr(m, "iowait", 0.0)
    except (psutil.Error, OSError):  # pragma: no cover - /proc unreadable
        return None
    return time.perf_counter(), own, float(busy)


def _load(before: tuple[float, float, float] | None, after: tuple[float, float, float] | None,
          items: int) -> dict[str, float] | None:
    """Return what the CPU clocks measured over a timed run of ``items`` items: its wall time [s], the CPU time
    of this run's processes [s] and per item [s], and the cores busy on average in this run's processes and in
    the machine's other programs."""
    if before is None or after is None:
        return None
    wall, own, busy = (a - b for a, b in zip(after, before, strict=True))
    if wall <= 0:
        return None
    return {"wall_s": wall, "cpu_s": own, "cpu_s_per_item": own / max(items, 1), "own_cores": own / wall,
            "other_cores": max(busy - own, 0.0) / wall}


def machine_info() -> dict[str, Any]:
    """Return the machine and the versions the figures were measured with."""
    import pinocchio
    import scipy

    model = None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    from importlib import metadata

    try:
        toppra_version: str | None = metadata.version("toppra")
    except metadata.PackageNotFoundError:  # pragma: no cover - a dependency
        toppra_version = None
    return {
        "cpu_model": model or platform.processor() or platform.machine(),
        "processor": platform.processor(),
        "machine": platform.machine(),
        "cpu_count": os.cpu_count(),
        "cores_used": 1,
        "platform": platform.platform(),
        "python": platform.python_version(),
        "pinocchio": pinocchio.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "toppra": toppra_version,
    }
