"""The engine itself: :class:`Engine`, its three places (this process, a local Dask cluster, a remote one), the
scheduler address checks and the signals and logs around a cluster (see :mod:`zrm_pin.cluster`)."""

from __future__ import annotations

import contextlib
import ipaddress
import logging
import os
import re
import signal
import time
import uuid
from collections.abc import Callable, Generator, Iterator, Sequence
from typing import Any

from .._checks import count, finite, shown
from ..errors import ClusterError
from ..files import check_interrupt, uninterrupted
from .batches import Failed, MapTimes, local_cores, one_line, one_thread, split, timed_batch, warm, warm_here

__all__ = ["CONNECT_TIMEOUT", "MAX_BATCH", "MAX_TIMEOUT", "MAX_WORKERS", "Engine", "dask_setup"]

#: Most worker processes of a local cluster.
MAX_WORKERS = 256

#: Most items in one task.
MAX_BATCH = 10_000

#: Seconds to wait for a scheduler to answer (and for its first worker) by default [s].
CONNECT_TIMEOUT = 5.0

#: Longest wait for a scheduler taken [s].
MAX_TIMEOUT = 600.0

#: A scheduler address: ``tcp://HOST:PORT`` (or ``tls://``); HOST a name, an IPv4 address or ``[IPv6]``.
_ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")

#: The loggers of Dask quieted while an engine is open (their warnings would outlive a one-line error).
_LOGGERS = ("distributed", "dask")

#: The level Dask's loggers are set to while an engine is open: above CRITICAL, so that nothing is printed (a
#: scheduler that outlives its client for a moment at an interruption logs CRITICAL with a traceback).
_SILENT = logging.CRITICAL + 10

#: A host name: dot-separated labels of letters, digits, hyphens and underscores, none starting or ending with a
#: hyphen, at most 253 characters.
_HOST_LABEL = re.compile(r"^(?!-)[A-Za-z0-9_-]{1,63}(?<!-)$")


def dask_setup(worker: Any = None) -> None:
    """Start a worker process of a local cluster (Dask's preload hook): Ctrl-C is the parent's to handle,
    SIGTERM and SIGHUP end the worker without a traceback, and Dask's logs stay quiet (a worker outliving its
    scheduler for a moment at shut-down is no news; an item's error comes back as its :class:`Failed`)."""
    for name in _LOGGERS:
        logging.getLogger(name).setLevel(_SILENT)
    with contextlib.suppress(ValueError, OSError):  # not the main thread: leave the handlers alone
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        for sig in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_DFL)


def _address(value: object) -> str:
    """Return a scheduler address checked for its form (``tcp://HOST:PORT``, HOST an IP address or a name)."""
    if not isinstance(value, str):
        raise ClusterError(f"scheduler = {shown(value)} is not an address; give tcp://HOST:PORT (the address a "
                           "`dask scheduler` prints)")
    text = value.strip()
    match = _ADDRESS.match(text)
    if match is None or not 1 <= int(match.group(3)) <= 65535:
        raise ClusterError(f"scheduler = {shown(value)} is not an address; give tcp://HOST:PORT with a port from 1 "
                           "to 65535 (the address a `dask scheduler` prints)")
    problem = _host_problem(match.group(2))
    if problem:
        raise ClusterError(f"scheduler = {shown(value)} is not an address: {problem}; give tcp://HOST:PORT (the "
                           "address a `dask scheduler` prints)")
    return text


def _host_problem(host: str) -> str:
    """Return what is wrong with the HOST of an address (``""``: nothing): an IP address or a host name."""
    if host.startswith("["):
        try:
            ipaddress.IPv6Address(host[1:-1])
        except ValueError:
            return f"{host} is not an IPv6 address"
        return ""
    if re.fullmatch(r"[0-9.]+", host):  # all digits and dots: an IPv4 address or nothing
        try:
            ipaddress.IPv4Address(host)
        except ValueError:
            return f"{host} is not an IPv4 address (four numbers from 0 to 255)"
        return ""
    name = host[:-1] if host.endswith(".") else host
    if len(name) > 253 or not all(_HOST_LABEL.match(label) for label in name.split(".")):
        return f"{shown(host)} is not a host name (labels of letters, digits and hyphens, 1 to 63 characters each)"
    return ""


def _resolve(address: str) -> None:
    """Raise one line when the host of ``address`` (a checked ``tcp://HOST:PORT``) does not resolve."""
    import socket

    match = _ADDRESS.match(address)
    assert match is not None  # checked by _address
    host = match.group(2).strip("[]")
    try:
        socket.getaddrinfo(host, int(match.group(3)), type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise ClusterError(f"the host {host} of the scheduler address {address} does not resolve "
                           f"({one_line(exc)}); check the name, or give the scheduler's IP address") from None


@contextlib.contextmanager
def _blocked(*signals: signal.Signals) -> Iterator[None]:
    """Block ``signals`` in this thread for the block (where the system can): the threads it starts and the
    processes they start begin with them blocked; one that comes meanwhile is delivered at the end."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, set(signals))
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _start_resource_tracker() -> None:
    """Start multiprocessing's resource tracker (if it does not run yet) with SIGHUP blocked in it.

    The worker processes' semaphores are registered with it. It ignores SIGINT and SIGTERM itself, but a
    terminal's hang-up would end it; the tracker then started in its place would print a KeyError traceback
    for every semaphore the first one registered.
    """
    if os.name != "posix":
        return
    from multiprocessing import resource_tracker

    with _blocked(signal.SIGHUP):
        resource_tracker.ensure_running()


class Engine:
    """Where batches of items run: this process, a local Dask cluster, or an existing Dask scheduler.

    Use it as a context manager (``with Engine(workers=2) as engine: engine.map(...)``); :meth:`open` and
    :meth:`close` do the same by hand. Opening a local cluster takes a second or two (the worker processes
    start and import zrm_pin); the engine can then run many maps.

    Args:
        workers: Worker processes of a local cluster, 1 to :data:`MAX_WORKERS` (1: this process alone, no
            Dask); default all the local cores (:func:`local_cores`). Not with ``scheduler``.
        scheduler: The address of an existing Dask scheduler, ``tcp://HOST:PORT``; its workers run the items.
        timeout: Seconds to wait for the scheduler to answer and for its first worker (default
            :data:`CONNECT_TIMEOUT`).

    Raises:
        ClusterError: A bad worker count, address or timeout, or both ``workers`` and ``scheduler``.
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None, *,
                 timeout: float = CONNECT_TIMEOUT) -> None:
        if scheduler is not None and workers is not None:
            raise ClusterError("workers and scheduler both given: a scheduler's workers are its own; give one of "
                               "them")
        self.scheduler = None if scheduler is None else _address(scheduler)
        self._requested = None if workers is None else count(workers, "workers", 1, ClusterError,
                                                              maximum=MAX_WORKERS, what="worker processes")
        self.timeout = finite(timeout, "timeout", ClusterError, bound=None)
        if not 0.0 < self.timeout <= MAX_TIMEOUT:
            raise ClusterError(f"timeout = {shown(timeout)} s must be > 0 and at most {MAX_TIMEOUT:g} s; give the "
                               "seconds to wait for the scheduler")
        self._client: Any = None
        self._cluster: Any = None
        self._levels: dict[str, int] = {}
        self._workers = 1
        #: Where the time of the last :meth:`map` went.
        self.times = MapTimes()

    # -- what it is ----------------------------------------------------------------------------------------
    @property
    def workers(self) -> int:
        """The worker processes the items run on (after :meth:`open` for a scheduler: its workers then)."""
        if self.scheduler is None:
            return local_cores() if self._requested is None else self._requested
        return self._workers

    @property
    def local(self) -> bool:
        """True when the items run in this process (one worker, no scheduler)."""
        return self.scheduler is None and self.workers == 1

    def describe(self) -> str:
        """One line saying where the items run."""
        if self.scheduler is not None:
            return f"the Dask cluster at {self.scheduler} ({self.workers} worker threads)"
        if self.local:
            return "this process (1 worker)"
        return f"a local Dask cluster of {self.workers} worker processes"

    # -- open and close -------------------------------------------------------------------------------------
    def __enter__(self) -> Engine:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def open(self) -> None:
        """Start the local cluster or connect to the scheduler (nothing for one local worker).

        Raises:
            ClusterError: The scheduler did not answer, or no worker joined it, within ``timeout`` seconds; the
                local cluster could not start.
        """
        if self._client is not None or self.local:
            return
        from distributed import Client

        self._quiet()
        try:
            if self.scheduler is not None:
                _resolve(self.scheduler)
                self._client = self._connect(Client)
                try:
                    self._client.wait_for_workers(1, timeout=self.timeout)
                except (TimeoutError, OSError):
                    raise ClusterError(f"no worker joined the Dask scheduler at {self.scheduler} within "
                                       f"{self.timeout:g} s; start one with `dask worker {self.scheduler}`") from None
                info = self._client.scheduler_info(n_workers=-1)
                self._workers = max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))
            else:
                _start_resource_tracker()
                # whole or not at all (a cluster half made would be closed by Dask's exit hook, with tracebacks),
                # and its threads and worker processes start with Ctrl-C blocked: the terminal sends it to the
                # whole process group, and it is this process's to handle
                with uninterrupted(), _blocked(signal.SIGINT):
                    self._cluster = self._local_cluster()
                    self._client = Client(self._cluster, set_as_default=False)
            self._client.run(warm)
        except BaseException:
            self.close()
            raise

    def _connect(self, client_class: Any) -> Any:
        """Return a client of the scheduler, or raise one line when it does not answer in time."""
        import dask

        seconds = f"{self.timeout:g}s"
        with dask.config.set({"distributed.comm.timeouts.connect": seconds}):
            try:
                return client_class(self.scheduler, timeout=seconds, set_as_default=False)
            except (OSError, TimeoutError):
                raise ClusterError(f"cannot reach the Dask scheduler at {self.scheduler}: no answer within "
                                   f"{self.timeout:g} s; start one with `dask scheduler`, or leave --scheduler out "
                                   "to run on this machine") from None

    def _local_cluster(self) -> Any:
        """Start a local cluster: loopback only, no dashboard, one thread per worker process."""
        from distributed import LocalCluster

        try:
            # the scheduler's HTTP server (health checks) on a free loopback port, its dashboard off
            return LocalCluster(n_workers=self.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                scheduler_port=0, dashboard_address=None, worker_dashboard_address=None,
                                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                                silence_logs=_SILENT, preload=[__name__])
        except (OSError, TimeoutError, RuntimeError) as exc:
            raise ClusterError(f"the local Dask cluster of {self.workers} workers did not start "
                               f"({one_line(exc)}); in a script, put the work under `if __name__ == "
                               "\"__main__\":` (each worker process imports the script again), or run with fewer "
                               "workers or workers=1") from None

    def close(self) -> None:
        """Disconnect from the scheduler, or shut the local cluster down (its worker processes end); a signal
        meanwhile waits for the end (see :func:`zrm_pin.files.uninterrupted`)."""
        client, cluster, self._client, self._cluster = self._client, self._cluster, None, None
        with uninterrupted():
            try:
                if client is not None:
                    with contextlib.suppress(Exception):
                        client.close(timeout=self.timeout)
                if cluster is not None:
                    with contextlib.suppress(Exception):
                        cluster.close(timeout=max(self.timeout, 10.0))
            finally:
                for name, level in self._levels.items():
                    logging.getLogger(name).setLevel(level)
                self._levels = {}

    def _quiet(self) -> None:
        """Quiet Dask's loggers while the engine is open (what goes wrong reaches the caller as a ClusterError or
        a :class:`Failed`)."""
        for name in _LOGGERS:
            log = logging.getLogger(name)
            self._levels.setdefault(name, log.level)
            log.setLevel(_SILENT)

    # -- run ----------------------------------------------------------------------------------------------
    def map(self, func: Callable[[Any, Any], Any], shared: Any, items: Sequence[Any], *, batch: int = 8,
            progress: Callable[[int, int], None] | None = None, stop_on_failure: bool = False,
            taper: bool = False, more: Callable[[list[tuple[int, Any]], int], Sequence[Any] | None] | None = None
            ) -> list[Any]:
        """Return ``[func(shared, item) for item in items]``, in the items' order, computed in batches.

        Args:
            func: A module-level function (worker processes import it by name) of ``(shared, item)``.
            shared: What every item needs (sent once to the workers), picklable.
            items: The items, picklable.
            batch: Items per task, 1 to :data:`MAX_BATCH`.
            progress: Called as ``progress(items_done, items_total)`` after each batch.
            stop_on_failure: Stop at the first :class:`Failed` (the items not run are left as None).
            taper: Smaller batches towards the end (:func:`split`), so that the workers end together.
            more: Called in this process after each batch as ``more(batch_results, tasks_pending)`` (the batch's
                ``(index, result)`` pairs and the tasks sent and not yet back): the items it returns join the map,
                one task each, indexed after the last item so far (and run as soon as a worker is free, while the
                rest is still running); None ends the map at once, what has not run left as None.

        Returns:
            One result per item (the items given, then those ``more`` added): the function's value, a
            :class:`Failed`, or None for an item left out after a failure with ``stop_on_failure`` or by
            ``more``.

        Raises:
            ClusterError: A bad batch size or callback; ``shared`` or an item cannot be sent to the workers.
        """
        size = count(batch, "batch", 1, ClusterError, maximum=MAX_BATCH, what="items per task")
        if progress is not None and not callable(progress):
            raise ClusterError(f"progress = {shown(progress)} is not callable; give a function (done, total) or None")
        indexed = list(enumerate(items))
        batches, start = [], 0
        for k in split(len(indexed), size, self.workers, taper):
            batches.append(indexed[start:start + k])
            start += k
        results: list[Any] = [None] * len(indexed)
        done = 0
        check_interrupt()
        self.times = MapTimes(items=len(indexed), workers=self.workers)
        t0 = time.perf_counter()
        with contextlib.closing(self._batches(func, shared, batches)) as outs:
            for back, out in enumerate(outs, start=1):
                self.times.wall_s = time.perf_counter() - t0
                check_interrupt()  # a signal whose exception was lost on the way (in a callback) stops here
                for index, value in out:
                    results[index] = value
                done += len(out)
                if progress is not None:
                    progress(done, len(results))
                if stop_on_failure and any(isinstance(value, Failed) for _, value in out):
                    break
                if more is not None:
                    extra = more(out, len(batches) - back)
                    if extra is None:
                        break
                    for item in extra:  # _batches sends them when it takes its next result
                        batches.append([(len(results), item)])
                        results.append(None)
                        self.times.items += 1
        return results

    def _batches(self, func: Callable[[Any, Any], Any], shared: Any,
                 batches: list[list[tuple[int, Any]]]) -> Generator[list[tuple[int, Any]], None, None]:
        """Yield each batch's results as it completes (in this process: in order, with one BLAS thread)."""
        if self.local or not batches:
            warm_here()
            with one_thread():
                for chunk in batches:  # the batches map appends meanwhile too
                    out, cpu, busy, pid = timed_batch(func, shared, chunk)
                    self.times.add(len(chunk), cpu, busy, pid)
                    yield out
            return
        import cloudpickle  # type: ignore[import-untyped]

        try:
            cloudpickle.dumps((func, shared, batches[0]))
        except Exception as exc:  # noqa: BLE001 - any pickling failure is the same one-line refusal
            raise ClusterError(f"the work cannot be sent to worker processes ({one_line(exc)}); give workers=1 "
                               "or module-level functions and plain data") from None
        from distributed import as_completed

        self.open()
        client = self._client
        tag = uuid.uuid4().hex[:12]
        futures: list[Any] = []
        try:
            futures.extend(client.scatter([shared], hash=False))
            shared_future = futures[0]
            for k, chunk in enumerate(batches):
                futures.append(client.submit(timed_batch, func, shared_future, chunk,
                                             key=f"zrm-batch-{tag}-{k}", pure=False))
            chunks = dict(zip((f.key for f in futures[1:]), batches, strict=True))
            pending = as_completed(futures[1:], loop=client.loop)
            for future in pending:
                try:
                    out, cpu, busy, pid = future.result()
                    self.times.add(len(out), cpu, busy, pid)
                except Exception as exc:  # noqa: BLE001 - a worker died or could not run the task: its items fail
                    out = [(index, Failed(index, type(exc).__name__, one_line(exc))) for index, _ in
                           chunks[future.key]]
                yield out
                for k in range(len(chunks), len(batches)):  # the batches map appended meanwhile
                    extra = client.submit(timed_batch, func, shared_future, batches[k], key=f"zrm-batch-{tag}-{k}",
                                          pure=False)
                    futures.append(extra)
                    chunks[extra.key] = batches[k]
                    pending.add(extra)
        finally:  # done, an error or Ctrl-C: what has not run is cancelled
            with contextlib.suppress(Exception):
                client.cancel(futures)
