"""Tests of zrm_pin.files: what may be written, atomic writes, all-or-nothing outputs, folder swaps, JSON."""

from __future__ import annotations

import contextlib
import errno
import json
import math
import multiprocessing
import os
import signal
import socket
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from zrm_pin.errors import InputFileError
from zrm_pin.files import (
    atomic_folder,
    check_interrupt,
    check_outputs,
    check_writable,
    clear_interrupt,
    interrupt,
    json_text,
    output_batch,
    read_bounded,
    write_atomic,
)

FAST = settings(max_examples=40, deadline=None, derandomize=True)


def names(folder: Path) -> list[str]:
    """Every entry of a folder, hidden ones included."""
    return sorted(os.listdir(folder))


def one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text and text.strip() == text and text, text
    return text


def _device(folder: Path, name: str, minor: int) -> Path:
    """A character device: a private node of /dev/null (minor 3) or /dev/full (minor 7) when root, else the real one.

    A private node means a bug that renames over the device replaces only the test's node.
    """
    if os.geteuid() == 0:
        node = folder / name
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, minor))
        return node
    return Path("/dev/null" if minor == 3 else "/dev/full")


@pytest.fixture
def null_device(tmp_path):
    return _device(tmp_path, "null", 3)


@pytest.fixture
def full_device(tmp_path):
    return _device(tmp_path, "full", 7)


# --------------------------------------------------------------------------- atomic replacement

@FAST
@given(old=st.binary(max_size=2000), new=st.binary(max_size=5000) | st.text(max_size=2000))
def test_write_replaces_the_target_by_a_rename(old, new):
    """A write puts a new file in place by a rename: a reader of the old file still reads the old bytes, no temp."""
    with tempfile.TemporaryDirectory() as d:
        target = Path(d) / "out.csv"
        target.write_bytes(old)
        with open(target, "rb") as reader:  # opened before the write: it must keep the old inode
            assert write_atomic(target, new) == target
            assert reader.read() == old
        assert target.read_bytes() == (new.encode() if isinstance(new, str) else new)
        assert names(Path(d)) == ["out.csv"]


def test_new_file_takes_the_umask_and_a_replaced_one_keeps_its_mode(tmp_path):
    """A new file gets 0666 less the umask (not mkstemp's 0600); a replaced file keeps its permission bits."""
    mask = os.umask(0o027)
    try:
        write_atomic(tmp_path / "new", "x")
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "new").stat().st_mode) == 0o640
    kept = tmp_path / "kept"
    kept.write_text("old")
    kept.chmod(0o604)
    write_atomic(kept, "new")
    assert stat.S_IMODE(kept.stat().st_mode) == 0o604 and kept.read_text() == "new"


def _fail(errno_: int):
    def raiser(*args, **kwargs):
        raise OSError(errno_, os.strerror(errno_))
    return raiser


class _FailingFile:
    """A file whose writes fail with an OS error (a disk that fills up during the write)."""

    def __init__(self, fh, code: int) -> None:
        self.fh, self.write = fh, _fail(code)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.fh.close()

    def fileno(self) -> int:
        return self.fh.fileno()

    def flush(self) -> None:
        self.fh.flush()


@pytest.mark.parametrize(("where", "code", "needle"), [
    ("fsync", errno.ENOSPC, "no space left on device"),
    ("replace", errno.EIO, "input/output error"),
    ("fchmod", errno.EPERM, "not permitted"),
    ("write", errno.EDQUOT, "quota"),
])
def test_failed_write_keeps_the_old_content_and_leaves_no_temporary_file(tmp_path, monkeypatch, where, code, needle):
    """Whatever step fails, the old file is intact, no temporary file is left, and the error is one line."""
    target = tmp_path / "report.md"
    target.write_bytes(b"old content")
    if where == "write":
        real_fdopen = os.fdopen
        monkeypatch.setattr(os, "fdopen", lambda fd, *a, **kw: _FailingFile(real_fdopen(fd, *a, **kw), code))
    else:
        monkeypatch.setattr(os, where, _fail(code))
    with pytest.raises(InputFileError) as info:
        write_atomic(target, b"new content, longer than the old")
    assert needle in one_line(info.value) and str(target) in str(info.value)
    monkeypatch.undo()
    assert target.read_bytes() == b"old content"
    assert names(tmp_path) == ["report.md"]


@pytest.fixture
def interrupts():
    """Forget, after the test, the interruptions it recorded (as the command line does after each command)."""
    clear_interrupt()
    yield
    clear_interrupt()


def _interrupting(monkeypatch, module, name):
    """Make ``module.name`` call :func:`interrupt` (what the CLI's handler does when SIGTERM arrives) first."""
    real = getattr(module, name)

    def hooked(*args, **kwargs):
        monkeypatch.setattr(module, name, real)
        interrupt(KeyboardInterrupt())
        return real(*args, **kwargs)
    monkeypatch.setattr(module, name, hooked)


def test_an_interrupt_before_the_rename_writes_nothing_and_one_during_it_lets_it_finish(tmp_path, monkeypatch,
                                                                                      interrupts):
    """A signal while the temporary file is written leaves the old content and no temporary file; one during the
    rename lets the rename finish (the file is whole) and is raised after it."""
    target = tmp_path / "x.urdf"
    target.write_text("old")
    _interrupting(monkeypatch, os, "fsync")
    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, "whole")
    assert target.read_text() == "old" and names(tmp_path) == ["x.urdf"]
    clear_interrupt()
    _interrupting(monkeypatch, os, "replace")
    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, "whole")
    assert target.read_text() == "whole" and names(tmp_path) == ["x.urdf"]
    with pytest.raises(KeyboardInterrupt):  # outside a write, the interrupt is raised at once
        interrupt(KeyboardInterrupt())


def test_once_an_interrupt_came_nothing_is_written_until_it_is_cleared(tmp_path, interrupts):
    """An interrupt whose exception was caught and ignored still stops every later write, batch and folder swap
    (the check point raises it again), with nothing written and no temporary file or folder left."""
    old = tmp_path / "old.txt"
    old.write_text("old")
    with contextlib.suppress(KeyboardInterrupt):  # a callback that swallowed it
        interrupt(KeyboardInterrupt())
    with pytest.raises(KeyboardInterrupt):
        check_interrupt()
    with pytest.raises(KeyboardInterrupt):
        write_atomic(old, "new")
    with pytest.raises(KeyboardInterrupt), output_batch():
        write_atomic(tmp_path / "a.csv", "a")
    with pytest.raises(KeyboardInterrupt), atomic_folder(tmp_path / "report", {"f"}) as build:
        (build / "f").write_text("x")
    assert names(tmp_path) == ["old.txt"] and old.read_text() == "old"
    clear_interrupt()
    check_interrupt()
    write_atomic(old, "new")
    assert old.read_text() == "new"


def test_an_interrupt_during_the_renames_of_a_batch_undoes_those_done(tmp_path, monkeypatch, interrupts):
    """A signal after the first rename of a batch: the first file is put back as it was, the second never
    written, no temporary file is left."""
    (tmp_path / "a.csv").write_text("old a")
    real = os.replace
    calls = []

    def replace(src, dst):
        calls.append(dst)
        real(src, dst)
        if len(calls) == 1:
            interrupt(KeyboardInterrupt())
    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(KeyboardInterrupt), output_batch():
        write_atomic(tmp_path / "a.csv", "new a")
        write_atomic(tmp_path / "b.csv", "new b")
    monkeypatch.undo()
    assert names(tmp_path) == ["a.csv"] and (tmp_path / "a.csv").read_text() == "old a"


# --------------------------------------------------------------------------- what may be written

def _fifo(p: Path) -> None:
    os.mkfifo(p)


def _socket(p: Path) -> None:
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(p))
    s.close()


def _block(p: Path) -> None:
    if os.geteuid() != 0:
        pytest.skip("making a block device node needs root")
    os.mknod(p, stat.S_IFBLK | 0o600, os.makedev(240, 0))  # a local-use major number: no driver, no disk


@pytest.mark.parametrize(("make", "kind"), [(_fifo, "pipe"), (_socket, "socket"), (_block, "block device"),
                                            (Path.mkdir, "directory")])
def test_special_files_are_refused_and_left_as_they_are(tmp_path, make, kind):
    """A FIFO, a socket, a block device or a folder as output is refused by name and never renamed over."""
    target = tmp_path / "out"
    make(target)
    before = stat.S_IFMT(os.lstat(target).st_mode)
    for attempt in (check_writable, lambda p: write_atomic(p, "data"), lambda p: check_outputs({"--csv": p})):
        with pytest.raises(InputFileError) as info:
            attempt(target)
        assert kind in one_line(info.value)
    with pytest.raises(InputFileError), output_batch():
        write_atomic(target, "data")
    assert stat.S_IFMT(os.lstat(target).st_mode) == before
    assert names(tmp_path) == ["out"]


def test_a_character_device_is_written_in_place(tmp_path, null_device):
    """A character device (a /dev/null node) is written to, not replaced: it is still that device afterwards."""
    before = os.stat(null_device)
    write_atomic(null_device, "t,q1\n0,1\n")
    with output_batch():
        write_atomic(null_device, "a")
        write_atomic(null_device, "b")  # a device may take several outputs: it is a stream, nothing is overwritten
    after = os.stat(null_device)
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino
    assert names(tmp_path) == (["null"] if null_device.parent == tmp_path else [])


def test_a_full_device_fails_with_no_space_left(full_device):
    """Writing to a full device (a /dev/full node) is one error line saying no space is left; the device stays."""
    with pytest.raises(InputFileError) as info:
        write_atomic(full_device, "data")
    assert "no space left on device" in one_line(info.value)
    assert stat.S_ISCHR(os.stat(full_device).st_mode)


def test_a_link_to_a_file_is_followed_and_kept(tmp_path):
    """An output that is a symbolic link replaces the file it names; the link stays a link."""
    real = tmp_path / "real.csv"
    real.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(real)
    write_atomic(link, "new")
    assert link.is_symlink() and real.read_text() == "new" and names(tmp_path) == ["link.csv", "real.csv"]


@pytest.mark.parametrize(("path", "needle"), [("", "empty path"), ("missing/x.csv", "does not exist"),
                                              ("file.txt/x.csv", "does not exist"), ("a\0b", "NUL")])
def test_paths_that_cannot_be_written_are_one_line_errors(tmp_path, monkeypatch, path, needle):
    """An empty path, a missing folder, a path through a file or a NUL byte is refused with one line."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file.txt").write_text("keep")
    with pytest.raises(InputFileError) as info:
        write_atomic(path, "x")
    assert needle in one_line(info.value)
    assert names(tmp_path) == ["file.txt"]


def test_a_read_only_file_is_not_replaced(tmp_path, monkeypatch):
    """A file the user may not write (as the system reports it) is refused and stays as it was."""
    target = tmp_path / "locked.csv"
    target.write_text("keep")
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if Path(p) == target else real_access(p, mode))
    with pytest.raises(InputFileError) as info:
        write_atomic(target, "new")
    assert "read-only" in one_line(info.value)
    monkeypatch.undo()
    assert target.read_text() == "keep" and names(tmp_path) == ["locked.csv"]


# --------------------------------------------------------------------------- long names

_NAME_CHARS = st.sampled_from(["a", "Z", "7", "-", "_", "é", "ü", "€"])


@FAST
@given(chars=st.lists(_NAME_CHARS, min_size=1, max_size=255))
def test_every_name_the_file_system_takes_can_be_written(chars):
    """A name of up to 255 bytes (multibyte letters too) is written; its temporary name fits the limit as well."""
    name = "".join(chars)
    while len(name.encode()) > 255:
        name = name[:-1]
    with tempfile.TemporaryDirectory() as d, tempfile.TemporaryDirectory() as e:
        write_atomic(Path(d) / name, "data")
        assert names(Path(d)) == [name]
        with atomic_folder(Path(e) / name, {"f"}, what="build") as build:
            (build / "f").write_text("x")
        assert names(Path(e)) == [name] and (Path(e) / name / "f").read_text() == "x"


def test_the_longest_legal_name_works_and_one_byte_more_is_refused(tmp_path):
    """250 and 255 bytes are written (the temporary name does not push them over); 256 bytes is one clear error."""
    for size in (250, 255):
        write_atomic(tmp_path / ("n" * size), "x")
    assert sorted(len(n) for n in names(tmp_path)) == [250, 255]
    with pytest.raises(InputFileError) as info:
        check_outputs({"--png": tmp_path / ("n" * 256)})
    assert "256 bytes" in one_line(info.value) and "255" in str(info.value)
    with pytest.raises(InputFileError, match="too long"):
        read_bounded(tmp_path / ("n" * 256), 100)
    assert len(names(tmp_path)) == 2


# --------------------------------------------------------------------------- several outputs

def test_the_same_file_twice_is_refused_after_resolving_it(tmp_path, monkeypatch, null_device):
    """Two outputs naming one file (as given, via '.', '..' or a link) are refused; a device twice is fine."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "out")
    for other in ("out", "./out", "sub/../out", str(tmp_path / "out"), "link"):
        with pytest.raises(InputFileError) as info:
            check_outputs({"--csv": "out", "--png": other})
        assert "--csv and --png" in one_line(info.value)
    assert check_outputs({"--csv": "out", "--png": "out2", "--html": None}) == {"--csv": Path("out"),
                                                                                  "--png": Path("out2")}
    assert set(check_outputs({"--csv": null_device, "--png": null_device})) == {"--csv", "--png"}
    assert names(tmp_path) == sorted(["sub", "link", *(["null"] if null_device.parent == tmp_path else [])])


def test_hard_links_of_one_file_are_one_output(tmp_path):
    """Two outputs that are hard links of one file are refused as one file (a rename would split them); two
    files of the same content are two outputs."""
    (tmp_path / "x.out").write_text("a")
    os.link(tmp_path / "x.out", tmp_path / "y.out")
    with pytest.raises(InputFileError) as info:
        check_outputs({"--csv": tmp_path / "x.out", "--png": tmp_path / "y.out"})
    assert "--csv and --png" in one_line(info.value) and "hard links" in str(info.value)
    assert os.stat(tmp_path / "x.out").st_nlink == 2 and (tmp_path / "y.out").read_text() == "a"
    (tmp_path / "z.out").write_text("a")
    assert set(check_outputs({"--csv": tmp_path / "x.out", "--png": tmp_path / "z.out"})) == {"--csv", "--png"}


def test_a_batch_writes_all_or_nothing(tmp_path):
    """In a batch no file appears before the end; an error in the block leaves none of them and no temp."""
    a, b = tmp_path / "a.csv", tmp_path / "b.png"
    a.write_text("old a")
    with pytest.raises(InputFileError), output_batch():
        write_atomic(a, "new a")
        assert a.read_text() == "old a"
        write_atomic(tmp_path / "missing" / "b.png", "b")
    assert a.read_text() == "old a" and names(tmp_path) == ["a.csv"]
    with pytest.raises(InputFileError, match="twice"), output_batch():
        write_atomic(b, "1")
        write_atomic(tmp_path / "." / "b.png", "2")
    assert names(tmp_path) == ["a.csv"]
    with output_batch():
        write_atomic(a, "new a")
        write_atomic(b, "b")
        assert a.read_text() == "old a" and not b.exists()
    assert a.read_text() == "new a" and b.read_text() == "b" and names(tmp_path) == ["a.csv", "b.png"]


def test_a_failed_rename_in_a_batch_undoes_the_renames_before_it(tmp_path, monkeypatch):
    """When the last rename of a batch fails, the earlier outputs go back to their old content (or away)."""
    old, new = tmp_path / "old.csv", tmp_path / "new.csv"
    old.write_text("old")
    real_replace, calls = os.replace, []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        real_replace(src, dst)
    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(InputFileError, match="no space left"), output_batch():
        write_atomic(old, "replaced")
        write_atomic(new, "created")
        write_atomic(tmp_path / "last.png", "fails")
    monkeypatch.undo()
    assert old.read_text() == "old" and names(tmp_path) == ["old.csv"]


# --------------------------------------------------------------------------- folders

def _fill(folder: Path, tag: str, count: int = 5) -> None:
    for i in range(count):
        write_atomic(folder / f"f{i}.txt", f"{tag}:{i}")


def test_a_folder_is_built_beside_and_swapped_in_whole(tmp_path):
    """A new folder appears only when complete; an older build stays intact until then and is replaced whole."""
    target = tmp_path / "report"
    with atomic_folder(target, {f"f{i}.txt" for i in range(5)}) as build:
        _fill(build, "one")
        assert not target.exists() and build.parent == tmp_path and build.name.startswith(".report.")
    assert names(tmp_path) == ["report"] and names(target) == [f"f{i}.txt" for i in range(5)]
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o777 & ~mask
    with atomic_folder(target, {f"f{i}.txt" for i in range(5)}) as build:
        _fill(build, "two", count=3)
        assert all((target / f"f{i}.txt").read_text() == f"one:{i}" for i in range(5))
    assert names(target) == ["f0.txt", "f1.txt", "f2.txt"] and (target / "f0.txt").read_text() == "two:0"
    assert names(tmp_path) == ["report"]


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt, InputFileError])
def test_a_failed_build_leaves_the_old_folder_and_no_temporary_one(tmp_path, error):
    """An error or an interrupt during the build removes the build; the older folder is byte-for-byte intact."""
    target = tmp_path / "report"
    target.mkdir()
    (target / "summary.json").write_text("old summary")
    with pytest.raises(error), atomic_folder(target, {"summary.json", "fig.png"}) as build:
        (build / "fig.png").write_text("new figure")
        raise error("x") if error is not InputFileError else error("p", "x")
    assert names(tmp_path) == ["report"] and names(target) == ["summary.json"]
    assert (target / "summary.json").read_text() == "old summary"


@pytest.mark.parametrize(("setup", "needle"), [
    (lambda t: (t.mkdir(), (t / "notes.txt").write_text("mine")), "notes.txt"),
    (lambda t: (t.mkdir(), (t / "sub").mkdir()), "sub"),
    (lambda t: t.write_text("a file"), "not a folder"),
])
def test_a_folder_that_is_not_an_older_build_is_refused_before_any_work(tmp_path, setup, needle):
    """A folder holding other files, a subfolder, or a file in the folder's place is refused; nothing changes."""
    target = tmp_path / "report"
    setup(target)
    before = sorted(str(p) for p in tmp_path.rglob("*"))
    ran = []
    with pytest.raises(InputFileError) as info, atomic_folder(target, {"summary.json"}):
        ran.append(True)
    assert needle in one_line(info.value) and not ran
    assert sorted(str(p) for p in tmp_path.rglob("*")) == before


def test_the_current_folder_is_not_replaced(tmp_path, monkeypatch):
    """A build over the current folder (or a folder holding it) is refused: the shell would sit in a deleted one."""
    target = tmp_path / "report"
    (target / "inner").mkdir(parents=True)
    for cwd in (target, target / "inner"):
        monkeypatch.chdir(cwd)
        with pytest.raises(InputFileError, match="current folder"), atomic_folder(target, {"inner"}):
            pass


def test_a_link_to_a_folder_is_followed_and_kept(tmp_path):
    """A build into a symbolic link to a folder replaces the folder it names; the link stays."""
    real = tmp_path / "real"
    real.mkdir()
    (real / "f0.txt").write_text("old")
    link = tmp_path / "link"
    link.symlink_to(real)
    with atomic_folder(link, {"f0.txt"}) as build:
        _fill(build, "new", count=1)
    assert link.is_symlink() and (real / "f0.txt").read_text() == "new:0" and names(tmp_path) == ["link", "real"]


def _race(target: str, tag: str, barrier) -> None:
    barrier.wait()
    with atomic_folder(target, {f"f{i}.txt" for i in range(5)}) as build:
        _fill(build, tag)


def test_builds_racing_into_one_new_folder_all_succeed(tmp_path):
    """Four processes building into the same new folder at once all succeed; the folder is one build, whole."""
    ctx = multiprocessing.get_context("fork")
    barrier = ctx.Barrier(4)
    target = tmp_path / "report"
    procs = [ctx.Process(target=_race, args=(str(target), f"p{k}", barrier)) for k in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    assert [p.exitcode for p in procs] == [0, 0, 0, 0]
    tags = {(target / f"f{i}.txt").read_text().split(":")[0] for i in range(5)}
    assert len(tags) == 1 and names(tmp_path) == ["report"] and len(names(target)) == 5


#: A process killed (SIGKILL, nothing runs after it) inside a folder build or inside a file's write.
_KILLED_INSIDE = r"""
import os, signal, sys
from zrm_pin.files import atomic_folder, write_atomic
kind, target = sys.argv[1:]
if kind == "folder":
    with atomic_folder(target, {"f"}) as build:
        (build / "f").write_text("partial")
        os.kill(os.getpid(), signal.SIGKILL)
os.fsync = lambda fd: os.kill(os.getpid(), signal.SIGKILL)
write_atomic(target, "partial")
"""


def test_what_a_killed_run_left_is_removed_by_the_next_write_beside_it_and_nothing_else(tmp_path):
    """A SIGKILL inside a folder build leaves its hidden .part folder, and inside a write its .tmp file; the
    next build or write beside the same target removes them, and leaves every entry it cannot prove is such a
    leftover: one of a running process, of another host, of another target, of another kind, or not its name."""
    import psutil

    from zrm_pin.files import _host_tag

    report, table = tmp_path / "report", tmp_path / "x.csv"
    for kind, target in (("folder", report), ("file", table)):
        proc = subprocess.Popen([sys.executable, "-c", _KILLED_INSIDE, kind, str(target)])
        assert proc.wait(timeout=120) == -signal.SIGKILL
    dead = proc.pid
    assert not psutil.pid_exists(dead)
    left = names(tmp_path)
    assert len(left) == 2 and left[0].startswith(".report.") and left[0].endswith(".part"), left
    assert left[1].startswith(".x.csv.") and left[1].endswith(".tmp") and (tmp_path / left[0]).is_dir(), left
    tag, other = _host_tag(), "0" * 6 if _host_tag() != "0" * 6 else "1" * 6
    decoys = {f".report.1.{tag}.abcdefgh.part": "folder",  # pid 1 runs
              f".report.{dead}.{other}.abcdefgh.part": "folder",  # another host's
              f".report.{dead}.{tag}.abcdefgh.tmp.part": "file",  # not a kind
              f".report.{dead}.{tag}.abcdefgh.tmp": "folder",  # a .tmp that is a folder
              f".other.{dead}.{tag}.abcdefgh.part": "folder",  # another target's
              f".report.{dead}.{tag}.abcdefgh.part.keep": "folder",
              "report.part": "folder"}
    for name, kind in decoys.items():
        (tmp_path / name).mkdir() if kind == "folder" else (tmp_path / name).write_text("keep")
    with atomic_folder(report, {"f"}) as build:
        (build / "f").write_text("whole")
    write_atomic(table, "whole")
    assert names(tmp_path) == sorted([*decoys, "report", "x.csv"])
    assert (report / "f").read_text() == "whole" and table.read_text() == "whole"


# --------------------------------------------------------------------------- JSON and reading

_LEAF = (st.floats(allow_nan=True, allow_infinity=True) | st.integers(-10**30, 10**30) | st.booleans()
         | st.none() | st.text(max_size=5)
         | st.floats(allow_nan=True, allow_infinity=True, width=32).map(np.float32)
         | st.floats(allow_nan=True, allow_infinity=True).map(np.float64))
_TREE = st.recursive(_LEAF, lambda kids: st.lists(kids, max_size=4) | st.dictionaries(st.text(max_size=4), kids,
                                                                                         max_size=4), max_leaves=20)


def _expected(x):
    if isinstance(x, dict):
        return {k: _expected(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_expected(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    return x


def _refuse(constant: str):
    raise AssertionError(f"invalid JSON constant {constant}")


@FAST
@given(tree=_TREE)
def test_json_is_always_valid_and_non_finite_numbers_are_null(tree):
    """Any nest of numbers (numpy's too, inf and nan among them) gives strict JSON; non-finite numbers become null."""
    text = json_text(tree)
    assert json.loads(text, parse_constant=_refuse) == _expected(tree)


def test_json_of_arrays_with_non_finite_values():
    """numpy arrays with inf and nan give lists with null in their place."""
    data = {"a": np.array([1.5, np.inf, -np.inf, np.nan]), "b": np.float64("nan"), "c": (np.int64(3), np.bool_(True))}
    assert json.loads(json_text(data), parse_constant=_refuse) == {"a": [1.5, None, None, None], "b": None,
                                                                   "c": [3, True]}


@pytest.mark.parametrize(("path", "needle"), [("", "empty path"), ("n" * 300, "too long")])
def test_reading_an_empty_or_too_long_path_is_one_line(path, needle):
    """read_bounded refuses an empty path and an over-long name with one line that says so."""
    with pytest.raises(InputFileError) as info:
        read_bounded(path, 100)
    assert needle in one_line(info.value)

