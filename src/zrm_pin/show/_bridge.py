"""The meshcat server process of :class:`zrm_pin.show.server.LoopbackServer`: meshcat's bridge on loopback only.

Run by path (not ``-m``, so the ``zrm_pin`` package is not imported in the child), with the HTTP port
(0 for a free one) and the host, which must be 127.0.0.1::

    python -u src/zrm_pin/show/_bridge.py PORT 127.0.0.1

It binds the HTTP/websocket socket itself with ``tornado.netutil.bind_sockets(port, "127.0.0.1")`` and hands
it to meshcat's ``ZMQWebSocketBridge``, whose own ``app.listen`` would bind every interface; the ZMQ socket is
``tcp://127.0.0.1:<free port>``. A busy port is reported, never replaced by another one. It prints one
``key=value`` line per fact on stdout, then stays quiet:

* ``error=port <port> on <host>: <reason>`` and exit status 3 if the port cannot be bound,
  ``error=host <host> is not 127.0.0.1`` and exit status 2 for any other host;
* ``zmq_url=tcp://127.0.0.1:<port>`` then ``web_url=http://127.0.0.1:<port>/static/`` once serving.

Its page (``/static/`` and ``/static/index.html``) is meshcat's with :data:`TIME_BAR` added: the animation's
time control, shown at once (not inside meshcat's closed "Open Controls" menu) with the current time in seconds.

Every request on the ZMQ socket gets an answer. meshcat's bridge never answers a request it chokes on
(a frame that is not UTF-8, a capture request of the wrong length, ...), and its REP socket then takes no
other request ever again: one such frame from any local program wedged the viewer for good. Here such a
request is answered ``error: <reason>`` (see :func:`_refusal`), and so is any request whose handling
raises, so the next client is served.

It exits as soon as its stdin reaches end of file: the parent holds the other end of that pipe, so the
server cannot outlive it (the parent also kills the whole process group when it closes the server).
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from collections.abc import Sequence
from typing import Any

#: The only address the server binds.
HOST = "127.0.0.1"

#: Exit status when the port cannot be bound (busy, privileged, ...).
EXIT_PORT = 3

#: Exit status for bad arguments (a host other than :data:`HOST`, a port that is not a number).
EXIT_USAGE = 2

#: The time bar a page gets before its ``</body>`` (the live page here, the static pages in
#: :mod:`zrm_pin.show.viewer`): across the bottom of the window, a play/pause button, a slider over the
#: animation's duration and the time it shows, ``t = 0.75 s of 1.50 s``, kept in step with meshcat's animator
#: (``viewer.animator``: its ``time``, ``duration``, ``play``, ``pause``, ``seek``) on every frame.
TIME_BAR = """
<div id="zrm-time-bar" style="position: fixed; left: 8px; right: 8px; bottom: 8px; z-index: 10; display: flex;
 align-items: center; gap: 8px; padding: 4px 8px; background: rgba(255, 255, 255, 0.9); color: #222;
 font: 13px/1.4 sans-serif; border-radius: 4px">
<button id="zrm-play" type="button" style="min-width: 4.5em">play</button>
<input id="zrm-time" type="range" min="0" max="0" step="any" value="0" aria-label="time [s]"
 style="flex: 1; accent-color: #555">
<span id="zrm-clock" style="min-width: 11em; text-align: right; font-variant-numeric: tabular-nums">t = 0.00 s</span>
</div>
<script>
(function () {
    var slider = document.getElementById("zrm-time"), clock = document.getElementById("zrm-clock"),
        button = document.getElementById("zrm-play"), dragging = false;
    function animator() {
        return (typeof viewer !== "undefined" && viewer && viewer.animator) ? viewer.animator : null;
    }
    function show(a) {
        var d = a ? a.duration : 0, t = a ? Math.max(0, Math.min(a.time, d)) : 0;
        slider.max = String(d);
        if (!dragging) { slider.value = String(t); }
        slider.disabled = button.disabled = !(d > 0);
        clock.textContent = "t = " + t.toFixed(2) + " s" + (d > 0 ? " of " + d.toFixed(2) + " s" : "");
        clock.setAttribute("data-time", String(t));
        button.textContent = a && a.playing ? "pause" : "play";
    }
    function seek() {
        var a = animator(), t = parseFloat(slider.value);
        if (!a || !isFinite(t)) { return; }
        a.pause(); a.seek(t); a.display_progress(t); show(a);
    }
    slider.addEventListener("pointerdown", function () { dragging = true; });
    slider.addEventListener("pointerup", function () { dragging = false; });
    slider.addEventListener("input", seek);
    slider.addEventListener("change", function () { dragging = false; seek(); });
    button.addEventListener("click", function () {
        var a = animator();
        if (!a) { return; }
        if (a.playing) { a.pause(); } else {
            if (a.time >= a.duration - 1e-9) { a.reset(); } else { a.seek(a.time); }
            a.play();
        }
        show(a);
    });
    (function tick() { show(animator()); window.requestAnimationFrame(tick); })();
})();
</script>
"""


def with_time_bar(page: str) -> str:
    """Return an HTML page with :data:`TIME_BAR` before its last ``</body>`` (at its end if it has none)."""
    at = page.rfind("</body>")
    return page + TIME_BAR if at < 0 else page[:at] + TIME_BAR + page[at:]


def _watch_stdin() -> None:
    """Block until stdin reaches end of file (the parent died or closed the pipe), then end the process."""
    try:
        while sys.stdin.buffer.read(4096):
            pass
    finally:
        os._exit(0)


def _refusal(frames: Sequence[bytes]) -> bytes | None:
    """Return the answer ``error: <reason>`` to a request meshcat's bridge would choke on, or None to serve it.

    A request is one to four frames: a command (UTF-8 text); for a scene command (``set_object``,
    ``set_transform``, ``delete``, ``set_property``, ``set_animation``) and ``capture_image``, a path
    (UTF-8 text) and the command's data; a scene command's data must be the msgpack of a map of that type.
    """
    import umsgpack
    from meshcat.servers.zmqserver import MESHCAT_COMMANDS

    try:
        command = bytes(frames[0]).decode("utf-8")
    except (IndexError, UnicodeDecodeError):
        return b"error: the command is not UTF-8 text"
    if command not in (*MESHCAT_COMMANDS, "capture_image"):
        return None  # meshcat answers url, wait, get_scene and unknown commands
    if len(frames) != 3:
        return b"error: expected 3 frames"
    try:
        bytes(frames[1]).decode("utf-8")
    except UnicodeDecodeError:
        return b"error: the path is not UTF-8 text"
    if command in MESHCAT_COMMANDS:
        try:
            data = umsgpack.unpackb(bytes(frames[2]))
        except Exception:  # umsgpack raises many types (and RecursionError on deep nesting)
            data = None
        if not (isinstance(data, dict) and data.get("type") == command):
            return f"error: the data is not a msgpack {command} command".encode()
    return None


def _bridge(sockets: list[Any]) -> Any:
    """Return meshcat's ``ZMQWebSocketBridge`` serving HTTP on ``sockets`` and ZMQ on a free loopback port."""
    import tornado.httpserver
    import tornado.web
    import zmq
    from meshcat.servers import zmqserver
    from tornado.routing import PathMatches, Rule

    class Page(tornado.web.RequestHandler):
        """meshcat's page with the time bar (see :data:`TIME_BAR`), never cached."""

        def get(self) -> None:
            with open(os.path.join(zmqserver.VIEWER_ROOT, zmqserver.VIEWER_HTML), encoding="utf-8") as f:
                page = f.read()
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.set_header("Cache-Control", "no-store")
            self.write(with_time_bar(page))

    class Bridge(zmqserver.ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            app.wildcard_router.rules.insert(0, Rule(PathMatches(r"/static/(?:index\.html)?$"), Page))

            def listen(port: int, address: str | None = None, **kwargs: Any) -> Any:
                # the bridge calls app.listen(port), which would bind every interface: serve our sockets instead
                server = tornado.httpserver.HTTPServer(app, **kwargs)
                server.add_sockets(sockets)
                return server

            app.listen = listen
            return app

        def handle_zmq(self, frames: list[Any]) -> None:
            """Serve one request; answer one meshcat would choke on (or that fails) with an error."""
            refusal = _refusal([bytes(f) for f in frames])
            if refusal is not None:
                self.zmq_socket.send(refusal)
                return
            try:
                super().handle_zmq(frames)
            except Exception as exc:
                # not answered yet (meshcat answers last), so answer now; if it was, the socket refuses a second one
                with contextlib.suppress(zmq.ZMQError):
                    self.zmq_socket.send(f"error: {type(exc).__name__}".encode())

    port = sockets[0].getsockname()[1]
    bridge = Bridge(zmq_url=f"tcp://{HOST}:*", host=HOST, port=port)
    bridge.zmq_url = bridge.zmq_socket.getsockopt_string(zmq.LAST_ENDPOINT)
    return bridge


def main(argv: Sequence[str] | None = None) -> int:
    """Serve until stdin closes or SIGTERM; return the exit status (see the module docstring).

    Args:
        argv: ``[PORT, HOST]``; default ``sys.argv[1:]``.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) != 2 or not args[0].isdigit():
        print("error=usage: _bridge.py PORT 127.0.0.1", flush=True)
        return EXIT_USAGE
    port, host = int(args[0]), args[1]
    if host != HOST:
        print(f"error=host {host} is not {HOST}", flush=True)
        return EXIT_USAGE
    import tornado.netutil

    try:
        sockets = tornado.netutil.bind_sockets(port, host)
    except OSError as exc:
        print(f"error=port {port} on {host}: {exc}", flush=True)
        return EXIT_PORT
    bridge = _bridge(sockets)
    threading.Thread(target=_watch_stdin, daemon=True).start()
    print("zmq_url=" + bridge.zmq_url, flush=True)
    print("web_url=" + bridge.web_url, flush=True)
    # meshcat prints on every connection; nobody reads it
    with open(os.devnull, "w") as sink, contextlib.redirect_stdout(sink), contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


if __name__ == "__main__":
    # Run by path, Python put this file's folder first on sys.path: drop it, so that no module of
    # zrm_pin.show (server, viewer, ...) can shadow a top-level module that tornado, zmq or meshcat import.
    if sys.path and os.path.abspath(sys.path[0] or ".") == os.path.dirname(os.path.abspath(__file__)):
        del sys.path[0]
    sys.exit(main())
