"""Tests of zrm_pin.files.folders: folders built beside their target and swapped in whole."""

from __future__ import annotations

import multiprocessing
import os
import stat
from pathlib import Path

import pytest

from zrm_pin.errors import InputFileError
from zrm_pin.files import atomic_folder, write_atomic

from ._shared import names, one_line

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
