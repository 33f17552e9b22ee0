"""The meshcat server, bound to 127.0.0.1 only.

meshcat's own ``meshcat-server`` binds its HTTP/websocket port to every
network interface, so anyone on the network could watch and drive the scene.
:class:`LoopbackServer` instead runs :mod:`zrm_pin.show._bridge` in a child
process of ours: meshcat's ``ZMQWebSocketBridge`` whose HTTP socket is bound by
the child to 127.0.0.1 (``tornado.netutil.bind_sockets(port, "127.0.0.1")``) and
whose ZMQ socket is ``tcp://127.0.0.1:<free port>``. A busy port is an error
(:class:`ViewerError`), never silently replaced by another one. The child is
killed with its process group by :meth:`LoopbackServer.close` (also on
exceptions, Ctrl-C, garbage collection and interpreter exit), and exits by
itself when our end of its stdin pipe closes, so it cannot outlive us.

Its clients (:meth:`LoopbackServer.visualizer`) never hang and never raise a raw ``zmq`` error: each
request waits at most :data:`REQUEST_TIMEOUT_MS`, ends at once if the server process exits, and the
socket takes requests again after a timeout; the server answers every request, even a malformed one
from another program (see :mod:`zrm_pin.show._bridge`). The ids in the scene, and so in a static
page, come from what is drawn (:mod:`zrm_pin.show._ids`), not from this host's MAC address and the time.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
import weakref
from pathlib import Path
from typing import Any

import meshcat
import meshcat.visualizer
import umsgpack
import zmq

from .._checks import shown
from ..errors import ViewerError
from ._bridge import HOST
from ._ids import stable_ids

__all__ = ["HOST", "LoopbackServer"]

#: Seconds to wait for the server process to start and print its URLs.
START_TIMEOUT = 20.0

#: Milliseconds to wait for the server to answer one ZMQ request.
REQUEST_TIMEOUT_MS = 30_000

#: Milliseconds between two checks, while a request waits, that the server process is still alive.
_POLL_MS = 100

#: The child process's program (run by path, see :mod:`zrm_pin.show._bridge`).
_BRIDGE = Path(__file__).with_name("_bridge.py")


class _Window(meshcat.visualizer.ViewerWindow):
    """A meshcat client window that never hangs and sends no host identity.

    * Every request waits at most :data:`REQUEST_TIMEOUT_MS` for the server, and fails at once
      (:class:`ViewerError`) when the server process has exited; a ZMQ failure is a
      :class:`ViewerError` too, never a raw ``zmq`` exception.
    * After a request that timed out the socket takes new requests (``REQ_RELAXED``), and a late
      answer to the old one is dropped (``REQ_CORRELATE``): the window works again as soon as the
      server answers again.
    * Every command goes out with :func:`~zrm_pin.show._ids.stable_ids`: the scene (and a static page
      of it) holds ids made from what is drawn, not meshcat's ``uuid1`` of this host's MAC address and
      the time.

    Args:
        zmq_url: The server's ZMQ endpoint.
        server: The server process (its exit ends a wait at once).
    """

    def __init__(self, zmq_url: str, server: subprocess.Popen) -> None:
        self._server = server
        super().__init__(zmq_url, start_server=False, server_args=[])

    def connect_zmq(self) -> None:
        """Connect a new REQ socket (closing the one before: meshcat connects twice and drops the first)."""
        old = getattr(self, "zmq_socket", None)
        if old is not None:
            old.close(linger=0)
        sock = self.context.socket(zmq.REQ)
        for option, value in ((zmq.LINGER, 0), (zmq.REQ_RELAXED, 1), (zmq.REQ_CORRELATE, 1)):
            sock.setsockopt(option, value)
        sock.connect(self.zmq_url)
        self.zmq_socket = sock

    def _ask(self, frames: list[bytes], doing: str) -> bytes:
        """Send one request and return the server's answer, within :data:`REQUEST_TIMEOUT_MS`.

        Args:
            frames: The request's frames.
            doing: What the server failed to do if it does not answer, for the error (e.g. "send the scene").

        Raises:
            ViewerError: The server exited, did not answer in time, or the socket failed.
        """
        sock = self.zmq_socket
        deadline = time.monotonic() + REQUEST_TIMEOUT_MS / 1000
        try:
            for event in (zmq.POLLOUT, zmq.POLLIN):
                while not sock.poll(_POLL_MS, event):
                    if self._server.poll() is not None:
                        raise ViewerError(f"the meshcat server (pid {self._server.pid}) has exited "
                                          f"(status {self._server.returncode}); start a new LoopbackServer")
                    if time.monotonic() >= deadline:
                        raise ViewerError(f"the meshcat server at {self.zmq_url} did not {doing} within "
                                          f"{REQUEST_TIMEOUT_MS / 1000:g} s (another program may hold it); "
                                          "close it and start a new LoopbackServer")
                if event == zmq.POLLOUT:
                    sock.send_multipart(frames, flags=zmq.NOBLOCK)
            return bytes(sock.recv(flags=zmq.NOBLOCK))
        except zmq.ZMQError as exc:
            raise ViewerError(f"the connection to the meshcat server at {self.zmq_url} failed ({exc}); "
                              "close it and start a new LoopbackServer") from None

    def request_web_url(self) -> str:
        return self._ask([b"url"], "give its URL").decode("utf-8", "replace")

    def wait(self) -> str:
        """Wait until a browser shows the scene (at most :data:`REQUEST_TIMEOUT_MS`)."""
        return self._ask([b"wait"], f"see a browser open {self.web_url}").decode("utf-8", "replace")

    def send(self, command: Any) -> None:
        """Send one meshcat command (with :func:`~zrm_pin.show._ids.stable_ids`) and check the server took it."""
        data = stable_ids(command.lower())
        kind, path = str(data["type"]), str(data.get("path", ""))
        reply = self._ask([kind.encode("utf-8"), path.encode("utf-8"), umsgpack.packb(data)], f"take a {kind}")
        if reply != b"ok":
            said = reply.decode("utf-8", "replace").removeprefix("error:").strip()[:120]
            raise ViewerError(f"the meshcat server refused a {kind} on {path or 'the scene'} ({said}); "
                              "report it: zrm_pin sent a command meshcat does not take")

    def get_scene(self) -> str:
        return self._ask([b"get_scene"], "send the scene").decode("utf-8")

    def get_image(self) -> Any:
        """Return the browser's picture of the scene (a PIL image; a browser must show it)."""
        from PIL import Image

        data = umsgpack.packb({"type": "capture_image"})
        reply = self._ask([b"capture_image", b"", data], f"get a picture from a browser at {self.web_url}")
        return Image.open(io.BytesIO(reply))

    def close(self) -> None:
        """Close the ZMQ socket."""
        self.zmq_socket.close(linger=0)


def _kill_group(proc: subprocess.Popen, timeout: float = 5.0) -> None:
    """Terminate ``proc`` and every process of its group, then reap it."""
    if proc.poll() is None:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(proc.pid, sig)
            try:
                proc.wait(timeout=timeout)
                break
            except subprocess.TimeoutExpired:
                continue
    else:  # the leader is gone; its group may still hold children
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(proc.pid, signal.SIGKILL)
    for f in (proc.stdin, proc.stdout):
        if f is not None:
            with contextlib.suppress(OSError):
                f.close()


class LoopbackServer:
    """A meshcat server (ZMQ + HTTP/websocket) listening on 127.0.0.1 only.

    The server is a child process in its own process group: meshcat's
    ``ZMQWebSocketBridge`` with its HTTP socket bound to ``127.0.0.1:port`` and
    its ZMQ socket to ``tcp://127.0.0.1:<free port>``. Use it as a context
    manager or call :meth:`close`; it is also closed when it is garbage
    collected and at interpreter exit, and the child exits by itself if this
    process dies.

    Args:
        port: HTTP port; None picks a free one (chosen by the OS). A port that
            is already in use raises :class:`ViewerError`; no other port is
            tried, so a URL you asked for is never silently changed.

    Attributes:
        web_url: The viewer's URL (``http://127.0.0.1:<port>/static/``).
        zmq_url: The ZMQ endpoint (``tcp://127.0.0.1:<port>``).
        port: The HTTP port.
        pid: The server process id.

    Raises:
        ViewerError: The port is busy or invalid, or the server did not start.

    Example::

        with LoopbackServer() as server:
            vis = server.visualizer()
            draw_robot(vis, robot)
            print(server.web_url)
    """

    def __init__(self, port: int | None = None) -> None:
        if port is not None and (isinstance(port, bool) or not isinstance(port, int) or not 1 <= port <= 65535):
            raise ViewerError(f"port {shown(port)} is not valid; give an integer in 1..65535, "
                              "or no port to pick a free one")
        self._windows: list[_Window] = []
        self._stderr = tempfile.TemporaryFile()  # noqa: SIM115 - lives as long as the server
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self._proc = subprocess.Popen(
            [sys.executable, "-u", str(_BRIDGE), str(port or 0), HOST],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr, env=env,
            start_new_session=True, close_fds=True)
        self._finalizer = weakref.finalize(self, _kill_group, self._proc)
        atexit.register(self._finalizer)
        try:
            lines = self._read_urls()
        except BaseException:
            self.close()
            raise
        self.zmq_url = lines["zmq_url"]
        self.web_url = lines["web_url"]
        self.port = int(self.web_url.rsplit(":", 1)[1].split("/", 1)[0])
        self.pid = self._proc.pid

    def _read_urls(self) -> dict[str, str]:
        assert self._proc.stdout is not None
        fd = self._proc.stdout.fileno()
        deadline = time.monotonic() + START_TIMEOUT
        buf = b""
        found: dict[str, str] = {}
        while "web_url" not in found:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ViewerError(f"the meshcat server did not start within {START_TIMEOUT:g} s; "
                                  "check that meshcat is installed (pip install meshcat)")
            ready, _, _ = select.select([fd], [], [], min(left, 0.5))
            chunk = os.read(fd, 4096) if ready else b""
            if ready and not chunk:  # EOF: the process ended
                self._proc.wait(timeout=5)
                break
            buf += chunk
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                if key == "error" and value.startswith("port "):
                    raise ViewerError(self._busy_message(value) if "in use" in value.lower() else
                                      f"the meshcat server cannot bind {value}; choose another port")
                if key == "error":
                    raise ViewerError(f"the meshcat server refused to start ({value}); "
                                      "reinstall zrm_pin (its server program does not match)")
                if key in ("zmq_url", "web_url"):
                    found[key] = value
        if "web_url" not in found:
            self._stderr.seek(0)
            tail = self._stderr.read().decode("utf-8", "replace").strip().splitlines()[-1:] or ["no output"]
            raise ViewerError(f"the meshcat server exited with status {self._proc.returncode} ({tail[0]}); "
                              "check the meshcat installation")
        for key, scheme in (("zmq_url", "tcp"), ("web_url", "http")):
            if not found.get(key, "").startswith(f"{scheme}://{HOST}:"):
                raise ViewerError(f"the meshcat server reported {key} {shown(found.get(key))}, not on {HOST}; "
                                  "reinstall zrm_pin (its server program does not match)")
        return found

    @staticmethod
    def _busy_message(detail: str) -> str:
        port = detail.split()[1] if len(detail.split()) > 1 else "?"
        return (f"port {port} on {HOST} is busy (another program listens on it); "
                "choose another port, or give no port to pick a free one")

    def visualizer(self) -> meshcat.Visualizer:
        """Return a meshcat client connected to this server (closed with the server)."""
        if not self.running:
            raise ViewerError("the meshcat server is not running; start a new LoopbackServer")
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL on connect
            window = _Window(self.zmq_url, self._proc)
        self._windows.append(window)
        return meshcat.Visualizer(window=window)

    @property
    def running(self) -> bool:
        """Whether the server process is alive."""
        return self._proc.poll() is None

    def close(self) -> None:
        """Stop the server process and its children and close the clients (idempotent)."""
        for w in self._windows:
            with contextlib.suppress(Exception):
                w.close()
        self._windows.clear()
        self._finalizer()
        atexit.unregister(self._finalizer)
        with contextlib.suppress(OSError):
            self._stderr.close()

    def __enter__(self) -> LoopbackServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.running else "closed"
        return f"<LoopbackServer {getattr(self, 'web_url', '?')} pid={self._proc.pid} {state}>"


