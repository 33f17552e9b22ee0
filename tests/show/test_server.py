"""Tests of zrm_pin.show.server: the meshcat server listens on loopback only and leaves no process."""

from __future__ import annotations

import gc
import socket
import urllib.request
from pathlib import Path

import pytest

from zrm_pin.errors import ViewerError
from zrm_pin.show import server as server_module
from zrm_pin.show.server import HOST, LoopbackServer

from .support import alive, children, group_pids, listening


def test_server_listens_on_loopback_only():
    """Every listening socket of the server's process group is bound to 127.0.0.1, and the page is served there."""
    with LoopbackServer() as server:
        assert server.web_url.startswith("http://127.0.0.1:") and server.zmq_url.startswith("tcp://127.0.0.1:")
        sockets = listening(group_pids(server.pid))
        ports = {p for _, p in sockets}
        zmq_port = int(server.zmq_url.rsplit(":", 1)[1])
        assert {server.port, zmq_port} <= ports, sockets
        assert all(addr == "127.0.0.1" for addr, _ in sockets), sockets
        with urllib.request.urlopen(server.web_url, timeout=10) as reply:
            assert reply.status == 200 and b"<html" in reply.read().lower()


def test_server_runs_the_bridge_module_by_path():
    """The child process runs zrm_pin/show/_bridge.py (a module ruff and mypy check), with port and 127.0.0.1."""
    assert HOST == "127.0.0.1"
    with LoopbackServer() as server:
        argv = Path(f"/proc/{server.pid}/cmdline").read_bytes().split(b"\0")[:-1]
    bridge = Path(server_module.__file__).with_name("_bridge.py")
    assert bridge.is_file()
    assert [a.decode() for a in argv[-3:]] == [str(bridge), "0", "127.0.0.1"]


@pytest.mark.parametrize("address", ["127.0.0.1", "0.0.0.0"])
def test_busy_port_is_an_error(address):
    """A port another program listens on raises ViewerError saying it is busy and how to choose another."""
    with socket.socket() as blocker:
        blocker.bind((address, 0))
        blocker.listen()
        port = blocker.getsockname()[1]
        before = children()
        with pytest.raises(ViewerError, match=rf"port {port} .*busy.*choose another port, or give no port"):
            LoopbackServer(port)
        assert children() <= before


@pytest.mark.parametrize("port", [0, 70000, -1, 8.5, True, "7000"])
def test_invalid_port_is_an_error_before_any_process(port):
    """A port that is not an integer in 1..65535 raises a one-line ViewerError and starts no process."""
    before = children()
    with pytest.raises(ViewerError, match=r"port .* is not valid; give an integer in 1\.\.65535") as info:
        LoopbackServer(port)
    assert "\n" not in str(info.value)
    assert children() <= before


def test_given_free_port_is_used():
    """A free port given explicitly is the one served."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with LoopbackServer(port) as server:
        assert server.port == port and server.web_url == f"http://127.0.0.1:{port}/static/"


def test_close_leaves_no_process():
    """After close() (also via an exception in the with block) no process of the server is left and its port is shut."""
    server = LoopbackServer()
    pid, port = server.pid, server.port
    assert alive(pid) and pid in children()
    server.close()
    server.close()  # idempotent
    assert not group_pids(pid) and not alive(pid)
    with pytest.raises(OSError), socket.create_connection(("127.0.0.1", port), timeout=2):
        pass
    with pytest.raises(RuntimeError, match="boom"), LoopbackServer() as other:
        pid = other.pid
        raise RuntimeError("boom")
    assert not group_pids(pid) and not alive(pid)


def test_forgotten_server_is_stopped_when_collected():
    """A server dropped without close() is stopped when it is garbage collected."""
    server = LoopbackServer()
    pid = server.pid
    server.visualizer()
    del server
    gc.collect()
    assert not group_pids(pid) and not alive(pid)


def test_closed_server_gives_no_visualizer():
    """Asking a closed server for a visualizer raises a ViewerError that says to start a new one."""
    server = LoopbackServer()
    server.close()
    with pytest.raises(ViewerError, match="not running; start a new LoopbackServer"):
        server.visualizer()


def _hold(url: str):
    """Another local program's REQ socket sending ``wait``: meshcat's bridge answers nobody until a browser connects."""
    import zmq

    sock = zmq.Context.instance().socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, 20_000)
    sock.connect(url)
    sock.send(b"wait")
    return sock


def _browser(port: int) -> None:
    """Open and close a websocket to the server, as a browser showing the page does (releases a ``wait``)."""
    import asyncio

    from tornado.websocket import websocket_connect

    async def visit() -> None:
        ws = await websocket_connect(f"ws://127.0.0.1:{port}/")
        await asyncio.sleep(0.3)
        ws.close()

    asyncio.run(visit())


def test_a_frame_that_is_not_utf8_does_not_wedge_the_viewer():
    """Another program's non-UTF-8 frame on the command socket gets an error answer, and the viewer still draws."""
    import zmq

    with LoopbackServer() as server:
        sock = zmq.Context.instance().socket(zmq.REQ)
        sock.setsockopt(zmq.LINGER, 0)
        sock.setsockopt(zmq.RCVTIMEO, 20_000)
        sock.connect(server.zmq_url)
        sock.send(b"\xff\xfe\x80")
        assert sock.recv().startswith(b"error: ")
        sock.close()
        vis = server.visualizer()
        vis["probe"].set_transform()
        assert "MeshCat.Viewer" in vis.static_html()


def test_a_held_server_gives_one_clear_line_and_the_window_recovers(monkeypatch):
    """While another program holds the server a request fails in one ViewerError line; once freed, the window works."""
    monkeypatch.setattr(server_module, "REQUEST_TIMEOUT_MS", 300)
    with LoopbackServer() as server:
        vis = server.visualizer()
        holder = _hold(server.zmq_url)
        try:
            for _ in range(100):  # until the server has taken the hold (requests before it are served)
                try:
                    vis["probe"].set_transform()
                except ViewerError:
                    break
            for call in (server.visualizer, lambda: vis["probe"].set_transform(), vis.static_html):
                with pytest.raises(ViewerError, match=r"^the meshcat server at tcp://127\.0\.0\.1:\d+ did not .* "
                                                      r"within 0\.3 s .*start a new LoopbackServer$") as info:
                    call()
                assert "\n" not in str(info.value) and not isinstance(info.value.__cause__, Exception)
            _browser(server.port)
            assert holder.recv() == b"ok"
        finally:
            holder.close()
        vis["probe"].set_transform()  # the timed-out socket takes requests again
        assert "MeshCat.Viewer" in vis.static_html() and "MeshCat.Viewer" in server.visualizer().static_html()


def test_a_dead_server_fails_at_once_with_its_pid(monkeypatch):
    """A request to a server whose process died fails saying so (not after the long timeout, not a zmq error)."""
    import os
    import signal

    monkeypatch.setattr(server_module, "REQUEST_TIMEOUT_MS", 60_000)  # only the exit check ends the wait soon
    with LoopbackServer() as server:
        vis = server.visualizer()
        os.killpg(server.pid, signal.SIGKILL)
        with pytest.raises(ViewerError, match=rf"^the meshcat server \(pid {server.pid}\) has exited .*"
                                              r"start a new LoopbackServer$"):
            for _ in range(100):  # the first may still be queued before the kill is seen
                vis["probe"].set_transform()
