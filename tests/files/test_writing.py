"""Tests of zrm_pin.files.writing: what may be written, atomic writes, all-or-nothing outputs."""

from __future__ import annotations

import errno
import os
import socket
import stat
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from zrm_pin.errors import InputFileError
from zrm_pin.files import check_outputs, check_writable, output_batch, read_bounded, write_atomic

from ._shared import FAST, names, one_line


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
