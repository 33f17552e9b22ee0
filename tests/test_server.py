"""Tests of zrm_pin.server: the meshcat server listens on loopback only and leaves no process."""

from __future__ import annotations

import os
import socket
import urllib.request
from pathlib import Path

import pytest
from zrm_pin.server import LoopbackServer

from zrm_pin.errors import ViewerError


def _group_pids(pgid: int) -> set[int]:
    """Return the live (non-zombie) processes of process group ``pgid``."""
    pids = set()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[2]) == pgid and fields[0] != "Z":
            pids.add(int(entry))
    return pids


def _alive(pid: int) -> bool:
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return False
    return fields[0] != "Z"


def _socket_inodes(pids: set[int]) -> set[str]:
    inodes = set()
    for pid in pids:
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                link = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(link[8:-1])
    return inodes


def _hex_addr(text: str) -> tuple[str, int]:
    """Decode a /proc/net/tcp{,6} local address ``HEXIP:HEXPORT``."""
    ip_hex, port_hex = text.split(":")
    raw = bytes.fromhex(ip_hex)
    if len(raw) == 4:
        ip = socket.inet_ntop(socket.AF_INET, raw[::-1])
    else:  # four little-endian 32-bit words
        ip = socket.inet_ntop(socket.AF_INET6, b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4)))
    return ip, int(port_hex, 16)


def _listening(pids: set[int]) -> list[tuple[str, int]]:
    """Return (address, port) of every TCP socket in LISTEN state held by ``pids``."""
    inodes = _socket_inodes(pids)
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            cols = line.split()
            if cols[3] == "0A" and cols[9] in inodes:  # 0A = TCP_LISTEN
                found.append(_hex_addr(cols[1]))
    return found


def _listener_pid(port: int) -> int | None:
    """Return the pid of the process listening on TCP ``port``, if any."""
    for entry in os.listdir("/proc"):
        if entry.isdigit() and (_listening({int(entry)}) and any(p == port for _, p in _listening({int(entry)}))):
            return int(entry)
    return None


# -- the server ---------------------------------------------------------------


def test_server_listens_on_loopback_only():
    """Every listening socket of the server's process group is bound to 127.0.0.1, and the page is served there."""
    with LoopbackServer() as server:
        assert server.web_url.startswith("http://127.0.0.1:") and server.zmq_url.startswith("tcp://127.0.0.1:")
        sockets = _listening(_group_pids(server.pid))
        ports = {p for _, p in sockets}
        zmq_port = int(server.zmq_url.rsplit(":", 1)[1])
        assert {server.port, zmq_port} <= ports, sockets
        assert all(addr == "127.0.0.1" for addr, _ in sockets), sockets
        with urllib.request.urlopen(server.web_url, timeout=10) as reply:
            assert reply.status == 200 and b"<html" in reply.read().lower()


@pytest.mark.parametrize("address", ["127.0.0.1", "0.0.0.0"])
def test_busy_port_is_an_error(address):
    """A port another program listens on raises ViewerError saying it is busy and how to choose another."""
    with socket.socket() as blocker:
        blocker.bind((address, 0))
        blocker.listen()
        port = blocker.getsockname()[1]
        before = _children()
        with pytest.raises(ViewerError, match=rf"port {port} .*busy.*choose another port.*port=None"):
            LoopbackServer(port)
        assert _children() <= before


def test_given_free_port_is_used():
    """A free port given explicitly is the one served."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with LoopbackServer(port) as server:
        assert server.port == port and server.web_url == f"http://127.0.0.1:{port}/static/"


def _children() -> set[int]:
    """Return our live child processes."""
    me = str(os.getpid())
    kids = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = Path(f"/proc/{entry}/stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if fields[1] == me and fields[0] != "Z":
                kids.add(int(entry))
    return kids


def test_close_leaves_no_process():
    """After close() (also via an exception in the with block) no process of the server is left and its port is shut."""
    server = LoopbackServer()
    pid, port = server.pid, server.port
    assert _alive(pid) and pid in _children()
    server.close()
    server.close()  # idempotent
    assert not _group_pids(pid) and not _alive(pid)
    with pytest.raises(OSError), socket.create_connection(("127.0.0.1", port), timeout=2):
        pass
    with pytest.raises(RuntimeError, match="boom"), LoopbackServer() as other:
        pid = other.pid
        raise RuntimeError("boom")
    assert not _group_pids(pid) and not _alive(pid)
