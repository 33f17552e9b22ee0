"""Tests of zrm_pin.show._bridge: the server process binds 127.0.0.1 only, reports, and dies with its parent."""

from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

import pytest

from zrm_pin.show import _bridge

from .support import group_pids, kill_group, listening

BRIDGE = Path(_bridge.__file__)


def _start(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-u", str(BRIDGE), *args], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)


def _lines(proc: subprocess.Popen, count: int) -> list[str]:
    """Read ``count`` stdout lines of the bridge (fewer if it ends first)."""
    assert proc.stdout is not None
    out = []
    for _ in range(count):
        line = proc.stdout.readline().decode().strip()
        if not line:
            break
        out.append(line)
    return out


def test_bridge_reports_its_loopback_urls_and_binds_nothing_else():
    """Started on port 0, it prints zmq_url then web_url on 127.0.0.1, and listens on those two ports only."""
    proc = _start("0", "127.0.0.1")
    try:
        zmq_line, web_line = _lines(proc, 2)
        assert zmq_line.startswith("zmq_url=tcp://127.0.0.1:") and web_line.startswith("web_url=http://127.0.0.1:")
        zmq_port = int(zmq_line.rsplit(":", 1)[1])
        web_port = int(web_line.rsplit(":", 1)[1].split("/", 1)[0])
        assert sorted(listening(group_pids(proc.pid))) == sorted([("127.0.0.1", zmq_port), ("127.0.0.1", web_port)])
    finally:
        kill_group(proc)


def test_bridge_exits_when_its_stdin_closes():
    """Closing the other end of its stdin (what the parent's death does) ends the bridge with status 0."""
    proc = _start("0", "127.0.0.1")
    try:
        assert len(_lines(proc, 2)) == 2
        assert proc.stdin is not None
        proc.stdin.close()
        assert proc.wait(timeout=20) == 0
        assert not group_pids(proc.pid)
    finally:
        kill_group(proc)


@pytest.mark.parametrize("address", ["127.0.0.1", "0.0.0.0"])
def test_busy_port_is_reported_not_replaced(address):
    """A port in use gives one error line naming the port and exit status 3, and no other port is bound."""
    with socket.socket() as blocker:
        blocker.bind((address, 0))
        blocker.listen()
        port = blocker.getsockname()[1]
        proc = _start(str(port), "127.0.0.1")
        try:
            out, _ = proc.communicate(timeout=20)
        finally:
            kill_group(proc)
    lines = out.decode().splitlines()
    assert proc.returncode == _bridge.EXIT_PORT
    assert len(lines) == 1 and lines[0].startswith(f"error=port {port} on 127.0.0.1:") and "in use" in lines[0]


@pytest.mark.parametrize("args", [("0", "0.0.0.0"), ("0", "::"), ("0", "localhost"), ("x", "127.0.0.1"), ("0",)])
def test_other_hosts_and_bad_arguments_are_refused(args):
    """Any host but 127.0.0.1, a port that is not a number or a missing argument: one error line, status 2."""
    proc = _start(*args)
    try:
        out, _ = proc.communicate(timeout=20)
    finally:
        kill_group(proc)
    lines = out.decode().splitlines()
    assert proc.returncode == _bridge.EXIT_USAGE and len(lines) == 1 and lines[0].startswith("error=")


def test_bridge_drops_its_own_folder_from_sys_path(tmp_path):
    """Run as a script, the bridge takes its folder (zrm_pin/show) off sys.path, so no module there shadows another."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import runpy, sys\n"
        f"sys.argv = [{str(BRIDGE)!r}, '0', '0.0.0.0']\n"
        f"sys.path.insert(0, {str(BRIDGE.parent)!r})  # what running a script by path does\n"
        "try:\n"
        f"    runpy.run_path({str(BRIDGE)!r}, run_name='__main__')\n"
        "except SystemExit:\n"
        "    pass\n"
        f"print('folder' if {str(BRIDGE.parent)!r} in sys.path else 'clean')\n")
    out = subprocess.run([sys.executable, str(probe)], capture_output=True, text=True, timeout=60).stdout
    assert out.splitlines()[-1] == "clean"


#: Requests meshcat's bridge chokes on (it then never answers, and its REP socket serves nobody again).
HOSTILE = {
    "command not UTF-8": [b"\xff\xfe"],
    "four frames not UTF-8": [b"\xff", b"\xfe", b"\xfd", b"\xfc"],
    "path not UTF-8": [b"set_transform", b"/meshcat/\xff", b"x"],
    "two frames": [b"set_object", b"/meshcat/a"],
    "capture of one frame": [b"capture_image"],
    "data not msgpack": [b"set_object", b"/meshcat/a", b"\xc1garbage"],
    "data not a map": [b"set_property", b"/meshcat/a", b"\x92\x01\x02"],
    "data of another type": [b"delete", b"/meshcat/a", b"\x81\xa4type\xaaset_object"],
    "data nested too deep": [b"set_object", b"/meshcat/a", b"\x91" * 100_000 + b"\xc0"],
}


def _request(url: str, frames: list[bytes]) -> bytes:
    """Send one request from a fresh REQ socket (another local program) and return the answer (20 s hang guard)."""
    import zmq

    sock = zmq.Context.instance().socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    sock.setsockopt(zmq.RCVTIMEO, 20_000)
    try:
        sock.connect(url)
        sock.send_multipart(frames)
        return bytes(sock.recv())
    finally:
        sock.close()


@pytest.mark.parametrize("frames", list(HOSTILE.values()), ids=list(HOSTILE))
def test_a_request_meshcat_chokes_on_is_answered_and_the_next_one_served(frames):
    """A malformed request gets an "error:" answer; the bridge then still serves the URL and takes a scene command."""
    import umsgpack

    proc = _start("0", "127.0.0.1")
    try:
        zmq_line, web_line = _lines(proc, 2)
        url = zmq_line.split("=", 1)[1]
        assert _request(url, frames).startswith(b"error: ")
        assert _request(url, [b"url"]).decode() == web_line.split("=", 1)[1]
        command = {"type": "set_transform", "path": "/meshcat/probe", "matrix": [float(i == j) for i in range(4)
                                                                                 for j in range(4)]}
        assert _request(url, [b"set_transform", b"/meshcat/probe", umsgpack.packb(command)]) == b"ok"
        assert proc.poll() is None
    finally:
        kill_group(proc)


def test_the_refusals_match_what_meshcat_takes():
    """_refusal passes every well-formed request our client sends and names each hostile one's fault in one line."""
    import umsgpack

    good = [[b"url"], [b"wait"], [b"get_scene"], [b"no_such_command"],
            [b"delete", b"/meshcat/zrm", umsgpack.packb({"type": "delete", "path": "/meshcat/zrm"})],
            [b"capture_image", b"", umsgpack.packb({"type": "capture_image"})]]
    assert all(_bridge._refusal(f) is None for f in good)
    for frames in HOSTILE.values():
        answer = _bridge._refusal(frames)
        assert answer is not None and answer.startswith(b"error: ") and b"\n" not in answer


def test_the_live_page_is_meshcats_with_the_time_bar():
    """The bridge serves /static/ and /static/index.html as meshcat's page with the time bar before its end, and
    meshcat's other files (its viewer script) as they are."""
    import urllib.request

    proc = _start("0", "127.0.0.1")
    try:
        web_url = _lines(proc, 2)[1].removeprefix("web_url=")
        from meshcat.servers.zmqserver import VIEWER_HTML, VIEWER_ROOT

        original = (Path(VIEWER_ROOT) / VIEWER_HTML).read_text(encoding="utf-8")
        for url in (web_url, web_url + "index.html"):
            with urllib.request.urlopen(url, timeout=10) as reply:
                page = reply.read().decode("utf-8")
            assert page == _bridge.with_time_bar(original) and page.count('id="zrm-time-bar"') == 1
            assert page.index('id="zrm-time-bar"') > page.index("new MeshCat.Viewer") and page.rstrip().endswith(
                "</html>")
        with urllib.request.urlopen(web_url + "main.min.js", timeout=10) as reply:
            assert reply.read() == (Path(VIEWER_ROOT) / "main.min.js").read_bytes()
    finally:
        kill_group(proc)
