"""Tests of zrm_pin.cluster: the Dask engine, in this process, on a local cluster and on a separate one.

The separate cluster is a scheduler and a worker started with Dask's own commands (`dask scheduler`,
`dask worker`, from the venv's bin) on loopback. The functions the workers run are zrm_pin's own (the worker
processes import them by name), or this module's, which spawned local workers import too.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import psutil
import pytest

import zrm_pin
from zrm_pin import Arm
from zrm_pin.cases import build_case
from zrm_pin.cluster import MAX_WORKERS, ClusterError, Engine, Failed, local_cores, run_batch, split
from zrm_pin.robustness import robustness

BIN = Path(sys.executable).parent


def _square(shared: float, x: int) -> float:
    """An item's work: a float that depends on the item and the shared value alone (raises on 5)."""
    if x == 5:
        raise ValueError("five is refused")
    return math.sin(x) * shared + x * x


def _pid(shared: object, x: int) -> int:
    return os.getpid()


def _blas_threads(shared: object, x: int) -> int:
    """The most threads any BLAS or OpenMP library loaded in the process running the item would use."""
    from threadpoolctl import threadpool_info

    return max((int(info["num_threads"]) for info in threadpool_info()), default=1)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture(scope="module")
def local_engine():
    """A local cluster of two worker processes, open for the module's tests."""
    with Engine(workers=2) as engine:
        yield engine


def test_the_results_are_in_order_and_the_same_in_this_process_and_on_two_workers(local_engine):
    """map gives f(shared, item) for each item in the items' order, bit for bit the same on two worker processes
    as in this process, whatever the batch size; the raising item is a Failed with its message, not the end."""
    items = list(range(23))
    here = Engine(workers=1).map(_square, 1.5, items, batch=4)
    expected = [f if i == 5 else _square(1.5, i) for i, f in enumerate(here)]
    assert here == expected
    assert isinstance(here[5], Failed) and here[5].index == 5 and here[5].error == "ValueError"
    assert here[5].reason == "ValueError: five is refused"
    for batch in (1, 3, 23):
        assert local_engine.map(_square, 1.5, items, batch=batch) == here


@pytest.mark.parametrize("n", [0, 1, 5, 31, 32, 33, 400])
@pytest.mark.parametrize("size", [1, 2, 7, 32])
@pytest.mark.parametrize("workers", [1, 2, 3])
def test_the_batches_cover_the_items_once_and_taper_to_single_items_at_the_end(n, size, workers):
    """split's sizes add up to the items, none above the batch size; tapered, none grows towards the end, each is
    at most the items left over twice the workers, and the last one is a single item; untapered, all but the last
    are the batch size."""
    for taper in (False, True):
        sizes = split(n, size, workers, taper)
        assert sum(sizes) == n and all(1 <= k <= size for k in sizes)
        if not taper:
            assert all(k == size for k in sizes[:-1])
            continue
        assert all(later <= k for k, later in zip(sizes, sizes[1:], strict=False))
        left = n
        for k in sizes:
            assert k <= max(1, math.ceil(left / (2 * workers)))
            left -= k
        assert not sizes or sizes[-1] == 1


def test_a_tapered_map_gives_the_same_results_and_its_times_add_up(local_engine):
    """A map with tapered batches returns the untapered map's results, and its times count every item and task
    with CPU and busy time that are not negative and a busy time within the workers' wall time."""
    items = list(range(30))
    for engine in (Engine(workers=1), local_engine):
        plain = engine.map(_square, 0.5, items, batch=4)
        tapered = engine.map(_square, 0.5, items, batch=4, taper=True)
        assert tapered == plain
        times = engine.times
        assert times.items == 30 and times.tasks == len(split(30, 4, engine.workers, True))
        assert sum(n for _, n in times.per_worker.values()) == 30
        figures = times.as_dict()
        assert figures["cpu_s"] >= 0 and 0 <= figures["busy_s"] <= engine.workers * figures["wall_s"] + 1e-9
        assert figures["idle_s"] == pytest.approx(max(0.0, engine.workers * figures["wall_s"] - figures["busy_s"]))


def test_items_added_while_a_map_runs_are_computed_and_none_ends_it(local_engine):
    """Items that ``more`` returns join the map, indexed after the others, and are computed like them; ``more``
    hears of every result once, with the tasks still pending; None ends the map with what has not run left None."""
    for engine in (Engine(workers=1), local_engine):
        heard: list[int] = []

        def more(out, pending, heard=heard):
            assert pending >= 0
            heard.extend(index for index, _ in out)
            return [100 + index for index, _ in out if index < 6]  # each first item adds one

        out = engine.map(_square, 2.0, list(range(6)), batch=2, more=more)
        assert out[:6] == Engine(workers=1).map(_square, 2.0, list(range(6)), batch=2)
        assert len(out) == 12 and sorted(heard) == list(range(12))
        assert sorted(out[6:]) == sorted(_square(2.0, 100 + k) for k in range(6))
        assert engine.times.items == 12
        ended = engine.map(_square, 2.0, list(range(6)), batch=1, more=lambda out, pending: None)
        assert len(ended) == 6 and sum(v is None for v in ended) == 5


def test_every_item_runs_with_one_blas_thread_here_and_on_the_workers(local_engine):
    """In this process (one worker) and on the cluster's worker processes, the BLAS and OpenMP libraries run an
    item with one thread each."""
    assert set(Engine(workers=1).map(_blas_threads, None, list(range(3)), batch=1)) == {1}
    assert set(local_engine.map(_blas_threads, None, list(range(6)), batch=1)) == {1}


def test_the_items_run_on_worker_processes_other_than_this_one(local_engine):
    """On a local cluster the items run in worker processes (not here), on as many as asked."""
    pids = set(local_engine.map(_pid, None, list(range(40)), batch=1))
    assert os.getpid() not in pids and 1 <= len(pids) <= 2
    assert local_engine.workers == 2 and not local_engine.local


def test_the_local_cluster_listens_on_loopback_only_and_serves_no_dashboard(local_engine):
    """Every socket the scheduler (here) and the worker processes listen on is bound to 127.0.0.1, and the
    scheduler's HTTP server answers health checks but serves no dashboard page."""
    client = local_engine._client
    assert local_engine._cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    pids = [os.getpid(), *client.run(os.getpid).values()]
    listening = [c.laddr.ip for pid in pids for c in psutil.Process(pid).net_connections(kind="inet")
                 if c.status == psutil.CONN_LISTEN]
    assert len(listening) >= 3 and set(listening) == {"127.0.0.1"}
    port = client.scheduler_info()["services"]["dashboard"]
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/health", timeout=10) as reply:
        assert reply.read() == b"ok"
    with pytest.raises(urllib.error.HTTPError) as info:
        urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=10)
    assert info.value.code == 404


def test_progress_rises_to_the_total_and_stop_on_failure_leaves_the_rest(local_engine):
    """progress(done, total) rises batch by batch to the total; with stop_on_failure the run stops at the
    batch holding the failure (later items left None in this process, where batches run in order)."""
    seen: list[tuple[int, int]] = []
    Engine(workers=1).map(_square, 1.0, list(range(10)), batch=3, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(3, 10), (6, 10), (9, 10), (10, 10)]
    out = Engine(workers=1).map(_square, 1.0, list(range(10)), batch=3, stop_on_failure=True)
    assert isinstance(out[5], Failed) and out[6:] == [None] * 4 and out[:5] == [_square(1.0, i) for i in range(5)]
    seen.clear()
    local_engine.map(_square, 1.0, list(range(10)), batch=3, progress=lambda d, t: seen.append((d, t)))
    assert [d for d, _ in seen] == sorted(d for d, _ in seen) and seen[-1] == (10, 10)


_CRITICAL = """
import logging
from zrm_pin.cluster import Engine
with Engine(workers=2) as engine:
    for name in ("distributed", "distributed.scheduler", "distributed.worker", "dask"):
        logging.getLogger(name).critical("Closed comm while trying to write (a test's stand-in)")
"""


def test_dask_logs_nothing_while_an_engine_is_open_not_even_critical():
    """While an engine is open Dask's loggers print nothing, not even CRITICAL (what its scheduler logs, with a
    traceback, when its client goes away under an interruption)."""
    res = subprocess.run([sys.executable, "-c", _CRITICAL], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and res.stderr == "", res.stderr


def test_run_batch_records_every_failure_with_its_index():
    """run_batch keeps going after an item raises, and returns (index, result or Failed) for each item."""
    out = run_batch(_square, 2.0, [(7, 4), (8, 5), (9, 6)])
    assert [i for i, _ in out] == [7, 8, 9]
    assert out[0][1] == _square(2.0, 4) and isinstance(out[1][1], Failed) and out[2][1] == _square(2.0, 6)


def test_closing_the_engine_ends_its_worker_processes():
    """When the engine closes, the local cluster's worker processes are gone."""
    with Engine(workers=2) as engine:
        pids = set(engine._client.run(os.getpid).values())
        assert len(pids) == 2
    deadline = time.monotonic() + 10
    while any(psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE for p in pids):
        assert time.monotonic() < deadline, "worker processes still alive"
        time.sleep(0.1)


@pytest.mark.parametrize(("kwargs", "needle"), [
    ({"workers": 0}, "workers"), ({"workers": MAX_WORKERS + 1}, "workers"), ({"workers": 2.5}, "workers"),
    ({"workers": True}, "workers"), ({"scheduler": "localhost:8786"}, "tcp://HOST:PORT"),
    ({"scheduler": "tcp://127.0.0.1:99999"}, "port"), ({"scheduler": 8786}, "not an address"),
    ({"scheduler": "tcp://127.0.0.1:8786", "workers": 2}, "both given"), ({"timeout": 0}, "timeout"),
    ({"timeout": float("nan")}, "timeout"), ({"scheduler": "tcp://999.1.1.1:1"}, "not an IPv4 address"),
    ({"scheduler": "tcp://10.0.0:8786"}, "not an IPv4 address"), ({"scheduler": "tcp://[1::2::3]:8786"}, "IPv6"),
    ({"scheduler": "tcp://node..lan:8786"}, "not a host name"), ({"scheduler": "tcp://-node:8786"}, "host name"),
])
def test_bad_engine_arguments_are_one_line_errors(kwargs, needle):
    """Bad worker counts, addresses and timeouts are refused by one ClusterError line naming them."""
    with pytest.raises(ClusterError) as info:
        Engine(**kwargs)
    assert needle in str(info.value) and "\n" not in str(info.value)


def test_a_bad_batch_or_callback_is_refused():
    """A batch size out of range or a progress that is not callable is one ClusterError line."""
    with pytest.raises(ClusterError, match="batch"):
        Engine(workers=1).map(_square, 1.0, [1], batch=0)
    with pytest.raises(ClusterError, match="progress"):
        Engine(workers=1).map(_square, 1.0, [1], progress=3)


def test_an_unreachable_scheduler_is_one_line_within_its_timeout():
    """A scheduler address nobody listens on is refused by one line within the timeout (not a hang)."""
    start = time.monotonic()
    with pytest.raises(ClusterError) as info:
        Engine(scheduler=f"tcp://127.0.0.1:{_free_port()}", timeout=1.0).open()
    assert time.monotonic() - start < 4.0
    assert "cannot reach the Dask scheduler" in str(info.value) and "\n" not in str(info.value)


def test_a_host_name_that_does_not_resolve_is_one_line_at_once():
    """A scheduler host whose name does not resolve (``.invalid`` never does) is refused by a line saying so,
    before any connection is tried (not after the connection timeout); a valid address is taken as given."""
    with pytest.raises(ClusterError) as info:
        Engine(scheduler="tcp://no-such-host.invalid:8786", timeout=60.0).open()
    text = str(info.value)
    assert "does not resolve" in text and "no-such-host.invalid" in text and "\n" not in text
    for address in ("tcp://127.0.0.1:8786", "tcp://[::1]:8786", "tcp://localhost:8786", "tls://node-1.lan.:8786"):
        assert Engine(scheduler=address).scheduler == address


def test_a_separate_cluster_started_with_dask_s_commands_gives_the_same_results():
    """A scheduler alone is refused (no worker joins it in time); with a worker of `dask worker` it runs the
    items and returns what this process computes, bit for bit, and so does the robustness analysis."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    # the worker imports this module, and the zrm_pin this test imports (an installed one, or a checkout's src)
    root, package = Path(__file__).parent.parent, Path(zrm_pin.__file__).resolve().parent.parent
    env = os.environ | {"PYTHONPATH": os.pathsep.join([str(root), str(package)])}
    scheduler = subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = None
    try:
        _wait_for_port(port)
        with pytest.raises(ClusterError, match="no worker joined"):
            Engine(scheduler=address, timeout=1.0).open()
        worker = subprocess.Popen([str(BIN / "dask"), "worker", address, "--nworkers", "1", "--nthreads", "1",
                                   "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        with Engine(scheduler=address, timeout=30.0) as engine:
            assert engine.workers == 1 and address in engine.describe()
            out = engine.map(_square, 1.5, list(range(12)), batch=5)
        assert out == Engine(workers=1).map(_square, 1.5, list(range(12)), batch=5)
        # the robustness analysis on the same code path: --scheduler gives the peaks of one local worker
        arm = Arm.exact()
        reference = build_case("reactionless", arm).trajectory
        kwargs = {"sigma_lc": 1e-3, "n": 6, "seed": 4, "linear": False}
        remote = robustness(arm, reference, scheduler=address, **kwargs)
        assert remote.peaks.tolist() == robustness(arm, reference, workers=1, **kwargs).peaks.tolist()
    finally:
        for proc in (worker, scheduler):
            if proc is not None:
                proc.terminate()
                proc.wait(timeout=20)


def _wait_for_port(port: int, seconds: float = 30.0) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise AssertionError(f"nothing listens on port {port}")


def _session(sid: int) -> list[psutil.Process]:
    """The processes of session ``sid`` (a command started in a session of its own, its workers and helpers)."""
    out = []
    for proc in psutil.process_iter():
        with contextlib.suppress(psutil.Error, OSError, ValueError):
            stat = Path(f"/proc/{proc.pid}/stat").read_text()
            if int(stat.rsplit(")", 1)[1].split()[3]) == sid and proc.status() != psutil.STATUS_ZOMBIE:
                out.append(proc)
    return out


#: The commands interrupted on a local cluster: a sweep of a small space.
_ON_CLUSTER = {
    "sweep": ["sweep", "--space", "{space}", "--n", "400", "--out", "{out}", "--workers", "2"],
}


@pytest.mark.parametrize(("command", "signame", "to_group", "when"), [
    ("sweep", "SIGINT", False, "starting"), ("sweep", "SIGTERM", False, "starting"),
    ("sweep", "SIGINT", True, "starting"), ("sweep", "SIGINT", False, "running"), ("sweep", "SIGINT", True, "running"),
    ("sweep", "SIGHUP", True, "running"),
], ids=lambda v: {False: "to-zrm", True: "to-its-process-group"}.get(v, v) if isinstance(v, bool) else v)
def test_a_signal_ends_a_command_on_a_local_cluster_and_its_workers(tmp_path, command, signame, to_group, when):
    """A signal while the local cluster of `zrm sweep` or `zrm robustness --workers 2` starts (its worker processes
    coming up) or runs, sent to zrm or (as a terminal's Ctrl-C or hang-up) to its whole process group, ends it with
    the one line alone on stderr (no traceback of Dask's exit hook, of a worker or of the resource tracker, no
    log line) and status 128 + signum; nothing is written, and no process of the command is left."""
    space = tmp_path / "space.toml"
    space.write_text("[vary]\nl1 = [0.45, 0.55]\n[workspace]\nmesh = 0.08\n")
    argv = [a.format(space=space, out=tmp_path / "out") for a in _ON_CLUSTER[command]]
    proc = subprocess.Popen([str(BIN / "zrm"), *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        parent = psutil.Process(proc.pid)
        deadline = time.monotonic() + 60
        while not any("spawn_main" in " ".join(c.cmdline()) for c in parent.children()):  # a worker is starting
            assert time.monotonic() < deadline and proc.poll() is None, "no worker process started"
            time.sleep(0.05)
        if when == "running":
            while len(parent.children()) < 3:  # the two worker processes and the resource tracker
                assert time.monotonic() < deadline and proc.poll() is None, "the worker processes did not start"
                time.sleep(0.1)
            time.sleep(2.0)  # the cluster is up and items are under way
        sig = getattr(signal, signame)
        if to_group:
            os.killpg(proc.pid, sig)
        else:
            proc.send_signal(sig)
        out, err = proc.communicate(timeout=120)
        deadline = time.monotonic() + 30
        while _session(proc.pid) and time.monotonic() < deadline:  # what is left ends, or the test fails
            time.sleep(0.1)
        left = [" ".join(p.cmdline())[:80] for p in _session(proc.pid)]
    finally:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert proc.returncode == 128 + sig and err == f"zrm: interrupted ({signame})\n" and out == "", err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["space.toml"]
    assert not left, left


def test_local_cores_is_this_process_s_affinity():
    """local_cores counts the CPUs this process may run on."""
    expected = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert local_cores() == expected
