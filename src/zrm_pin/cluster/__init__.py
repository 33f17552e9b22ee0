"""The engine design sweeps and the robustness analysis run on: Dask (``dask.distributed``), embedded or remote.

An :class:`Engine` runs one function on many independent items, in batches (one task evaluates many items:
one item takes milliseconds to a second and a Dask task costs about a millisecond), in one of three places:

* ``workers=1`` (and no scheduler): this process, one batch after the other, with no Dask at all;
* ``workers=K > 1``: a :class:`distributed.LocalCluster` of ``K`` worker processes on this machine, one thread
  each, every socket bound to 127.0.0.1 only, with no dashboard (the scheduler's HTTP server answers health
  checks only, on a free loopback port); it is shut down when the engine closes, also on Ctrl-C;
* ``scheduler="tcp://HOST:PORT"``: an existing Dask cluster (a scheduler and workers started with Dask's own
  ``dask scheduler`` / ``dask worker`` commands); an address that is not one (an IPv4 address with a number
  above 255, a malformed name) or whose host name does not resolve is a one-line :class:`ClusterError` at
  once, and one that does not answer within ``timeout`` seconds is one too, not a hang.

Whatever the place, :meth:`Engine.map` returns one result per item in the items' order, each computed by the
same function from the same inputs alone, so that the results are bit-identical for one worker, ``K`` workers
and a separate cluster (the workers run one thread each, and every batch, in this process or on a worker, runs
with one thread in each BLAS and OpenMP library: a worker is one core's). :attr:`Engine.times` says where the
last map's time went (:class:`MapTimes`: its tasks, the CPU time and the busy time of the processes that ran
them, and so the workers' idle time); ``taper=True`` makes the last batches smaller (:func:`split`), so that the
workers run out of work together. An item whose function raises becomes a :class:`Failed` (its index, the
error's class and its one line), not the end of the run; a worker process that dies takes its batch with it,
which is recorded the same way.

Worker processes of a local cluster ignore Ctrl-C (the terminal sends it to the whole process group): the
parent handles it, cancels what has not run and shuts the cluster down. Signals: a local cluster starts and
shuts down whole (an interruption waits for the end of either, :func:`zrm_pin.files.uninterrupted`, so that
Dask's exit hook never finds a cluster half made), multiprocessing's resource tracker is started with
SIGHUP blocked (a terminal's hang-up, sent to the whole process group, would end it, and the tracker started
again in its place would print a KeyError for each semaphore it never saw), Dask's logs stay silent, even at
CRITICAL, while an engine is open, and :meth:`Engine.map` stops between batches once a signal has arrived
(:func:`zrm_pin.files.check_interrupt`), even one whose exception a callback swallowed.
"""

from __future__ import annotations

from ..errors import ClusterError
from ..progress import progress_bar
from .batches import WARM_MODULES, Failed, MapTimes, local_cores, run_batch, split
from .engine import CONNECT_TIMEOUT, MAX_BATCH, MAX_TIMEOUT, MAX_WORKERS, Engine, dask_setup

__all__ = ["CONNECT_TIMEOUT", "MAX_BATCH", "MAX_TIMEOUT", "MAX_WORKERS", "WARM_MODULES", "ClusterError", "Engine",
           "Failed", "MapTimes", "dask_setup", "local_cores", "progress_bar", "run_batch", "split"]
