"""What the tests of zrm_pin.show share: process and socket inspection through /proc, a meshcat window
that records instead of sending, and headless Chromium screenshots."""

from __future__ import annotations

import base64
import contextlib
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import meshcat
import numpy as np
import pinocchio as pin
import pytest

from zrm_pin.model.urdf import SET_COLOURS

CHROMIUM = "/usr/bin/chromium"

#: Two configurations of the paper's arm that the motions of the viewer tests run between [rad].
Q_A = np.array([1.75, 2.95, 3.90])
Q_B = np.array([1.55, 3.30, 4.20])

#: Duration of the shared test motion from q_A to q_B [s] (the ``motion`` fixture of conftest).
DURATION = 1.5

# -- processes and sockets ------------------------------------------------------


def _stat_fields(pid: int | str) -> list[str] | None:
    """Return the fields of /proc/<pid>/stat after the command name (state first), or None if it is gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def group_pids(pgid: int) -> set[int]:
    """Return the live (non-zombie) processes of process group ``pgid``."""
    pids = set()
    for entry in os.listdir("/proc"):
        fields = _stat_fields(entry) if entry.isdigit() else None
        if fields is not None and int(fields[2]) == pgid and fields[0] != "Z":
            pids.add(int(entry))
    return pids


def alive(pid: int) -> bool:
    """Return whether process ``pid`` exists and is not a zombie."""
    fields = _stat_fields(pid)
    return fields is not None and fields[0] != "Z"


def children() -> set[int]:
    """Return our live child processes, but for multiprocessing's resource tracker (started once by any test that
    ran a local Dask cluster in this process, it lives as long as the process)."""
    me = str(os.getpid())
    kids = set()
    for entry in os.listdir("/proc"):
        fields = _stat_fields(entry) if entry.isdigit() else None
        if fields is not None and fields[1] == me and fields[0] != "Z" and not _is_resource_tracker(entry):
            kids.add(int(entry))
    return kids


def _is_resource_tracker(pid: str) -> bool:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return b"multiprocessing.resource_tracker" in f.read()
    except OSError:
        return False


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


def listening(pids: set[int]) -> list[tuple[str, int]]:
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


def listener_pid(port: int) -> int | None:
    """Return the pid of the process listening on TCP ``port``, if any."""
    for entry in os.listdir("/proc"):
        if entry.isdigit() and any(p == port for _, p in listening({int(entry)})):
            return int(entry)
    return None


def kill_group(proc: subprocess.Popen) -> None:
    """Kill ``proc``'s process group (started with ``start_new_session=True``) and reap it."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)


# -- a meshcat window that records ----------------------------------------------


class RecordingWindow:
    """A meshcat window that keeps the lowered commands it is sent instead of talking to a server."""

    def __init__(self) -> None:
        self.commands: list[dict[str, Any]] = []

    def send(self, command: Any) -> None:
        self.commands.append(command.lower())

    def last(self, kind: str, path: str, prop: str | None = None) -> dict[str, Any]:
        """Return the last command of type ``kind`` on ``path`` (and property ``prop``)."""
        for c in reversed(self.commands):
            if c["type"] == kind and c["path"] == path and (prop is None or c.get("property") == prop):
                return c
        raise AssertionError(f"no {kind} on {path} {prop or ''}")

    def paths(self, kind: str) -> set[str]:
        """Return every path a command of type ``kind`` went to."""
        return {c["path"] for c in self.commands if c["type"] == kind}


def recording_visualizer() -> tuple[meshcat.Visualizer, RecordingWindow]:
    """Return a meshcat visualizer on a :class:`RecordingWindow`, and the window."""
    window = RecordingWindow()
    return meshcat.Visualizer(window=window), window


def matrix(command: dict[str, Any]) -> np.ndarray:
    """Return the 4x4 matrix of a lowered ``set_transform`` (meshcat sends it column by column)."""
    return np.array(command["matrix"], dtype=float).reshape(4, 4).T


# -- headless Chromium ------------------------------------------------------------


def _chromium() -> str:
    if not (os.path.exists(CHROMIUM) and os.access(CHROMIUM, os.X_OK)):
        pytest.fail(f"{CHROMIUM} is missing; install it with: apt-get install chromium chromium-driver")
    return CHROMIUM


def _chromium_run(url: str, folder: Path, budget_ms: int, *mode: str) -> tuple[int, bytes, bytes]:
    """Run headless Chromium (800 x 600, a fresh profile in ``folder``) on ``url`` for ``budget_ms`` of virtual
    time with the ``mode`` flags; return its status, stdout and stderr (a run over 60 s fails the test)."""
    profile = tempfile.mkdtemp(prefix="chromium-", dir=folder)
    args = [_chromium(), "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--no-first-run", f"--user-data-dir={profile}", "--window-size=800,600",
            f"--virtual-time-budget={budget_ms}", *mode, url]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail(f"chromium took over 60 s on {url}")
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    return proc.returncode, out, err


def screenshot(url: str, out: Path, budget_ms: int = 1000) -> np.ndarray:
    """Render ``url`` in headless Chromium (800 x 600) and return the RGB pixels (600, 800, 3)."""
    status, _, err = _chromium_run(url, out.parent, budget_ms, f"--screenshot={out}")
    assert status == 0 and out.exists(), err.decode(errors="replace")[-2000:]
    from PIL import Image

    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def dump_dom(url: str, folder: Path, budget_ms: int = 1500) -> str:
    """Load ``url`` in headless Chromium (800 x 600), run its scripts for ``budget_ms`` of virtual time, and return
    the document as it then is (``--dump-dom``)."""
    status, out, err = _chromium_run(url, folder, budget_ms, "--dump-dom")
    assert status == 0, err.decode(errors="replace")[-2000:]
    return out.decode("utf-8", "replace")


def near_colour(img: np.ndarray, rgb: tuple[float, ...], tol: int = 40) -> np.ndarray:
    """Return the mask of pixels within ``tol`` levels of the colour ``rgb`` (components in 0..1)."""
    return np.abs(img - np.array(rgb[:3]) * 255).max(axis=2) < tol


def changed(a: np.ndarray, b: np.ndarray) -> float:
    """Return the fraction of pixels that differ by more than 40 levels between two pictures."""
    return float((np.abs(a - b).max(axis=2) > 40).mean())


# -- static pages -------------------------------------------------------------------


class _Header(HTMLParser):
    """Collect the text of the element with id zrm-header, and each zrm-motion span's attributes."""

    def __init__(self) -> None:
        super().__init__()
        self.depth = 0
        self.text: list[str] = []
        self.motions: list[tuple[str, float]] = []
        self.title = ""
        self._in_title = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if tag == "title":
            self._in_title = True
        if self.depth or a.get("id") == "zrm-header":
            self.depth += 1
        if a.get("class") == "zrm-motion":
            self.motions.append((a["data-name"] or "", float(a["data-peak-moment"] or "nan")))

    def handle_endtag(self, tag: str) -> None:
        if tag == "title":
            self._in_title = False
        if self.depth:
            self.depth -= 1

    def handle_startendtag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        pass  # <br/>: no depth change

    def handle_data(self, data: str) -> None:
        if self._in_title:
            self.title += data
        if self.depth:
            self.text.append(data)


def _parse(page: str) -> _Header:
    parser = _Header()
    parser.feed(page.replace("<br>", " "))
    return parser


def header_text(page: str) -> str:
    """Return the visible text of a zrm page's top-left header."""
    return " ".join("".join(_parse(page).text).split())


def page_title(page: str) -> str:
    """Return the page's <title>."""
    return _parse(page).title


def page_peaks(page: str) -> list[tuple[str, float]]:
    """Return each (motion name, peak moment [N m]) the header states."""
    return _parse(page).motions


def page_commands(page: str) -> list[dict[str, Any]]:
    """Decode the scene commands a meshcat static page replays (msgpack in base64 data URLs)."""
    import umsgpack

    found = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)', page)
    return [umsgpack.unpackb(base64.b64decode(chunk)) for chunk in found]


_UUID = re.compile(r"\b[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}\b", re.IGNORECASE)


def _strings(node: Any) -> list[str]:
    """Return every string under a decoded command (keys and values)."""
    if isinstance(node, str):
        return [node]
    if isinstance(node, dict):
        return [s for k, v in node.items() for s in _strings(k) + _strings(v)]
    if isinstance(node, (list, tuple)):
        return [s for item in node for s in _strings(item)]
    return []


def page_ids(page: str) -> list[str]:
    """Return every UUID-shaped string in the scene commands of a static page (decoded from msgpack)."""
    return [m for c in page_commands(page) for s in _strings(c) for m in _UUID.findall(s)]


def host_traces(page: str) -> list[str]:
    """Return what in a page tells this host or the time: uuid1 ids (MAC and clock) and this host's MAC in hex."""
    import uuid

    mac = f"{uuid.getnode():012x}"
    found = [i for i in page_ids(page) if uuid.UUID(i).version == 1 or i.lower().endswith(mac)]
    if mac in page.lower():
        found.append(mac)
    return found


def visual_placements(robot, q) -> dict[str, np.ndarray]:
    """Return each visual's placement in the base frame, computed with Pinocchio alone."""
    visuals = pin.buildGeomFromUrdfString(robot.model, robot.mechanism.xml, pin.GeometryType.VISUAL)
    data, gdata = robot.model.createData(), visuals.createData()
    pin.forwardKinematics(robot.model, data, robot.tree_q(q))
    pin.updateGeometryPlacements(robot.model, data, visuals, gdata)
    return {obj.name: gdata.oMg[i].homogeneous for i, obj in enumerate(visuals.geometryObjects)}


def assert_mechanism_drawn(img: np.ndarray, what: str) -> None:
    """Assert that a 800 x 600 picture shows the arm: partly drawn, with each link set's colour."""
    assert img.shape == (600, 800, 3)
    drawn = (np.abs(img - 255).max(axis=2) > 40).mean()
    assert 0.02 < drawn < 0.5, f"{what}: {drawn:.1%} of the picture is drawn (blank or flooded)"
    for group, rgba in SET_COLOURS.items():
        near = near_colour(img, rgba).sum()
        assert near > 800, f"{what}: only {near} pixels of link set {group}'s colour"
