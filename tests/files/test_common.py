"""Tests of zrm_pin.files._common: temporary names that fit the file system, and the leftovers of killed runs."""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from zrm_pin.files import atomic_folder, write_atomic

from ._shared import FAST, names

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

    from zrm_pin.files._common import _host_tag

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
