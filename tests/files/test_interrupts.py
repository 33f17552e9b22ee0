"""Tests of zrm_pin.files.interrupts: a signal during a write, a rename or a batch, and one caught and ignored."""

from __future__ import annotations

import contextlib
import os

import pytest

from zrm_pin.files import atomic_folder, check_interrupt, clear_interrupt, interrupt, output_batch, write_atomic

from ._shared import names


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
