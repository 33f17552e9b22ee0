"""Tests of zrm_pin.progress: the progress bars on stderr, drawn on a terminal or when asked."""

from __future__ import annotations

import pytest

from zrm_pin.progress import progress_bar, step_bar


def test_the_progress_bar_draws_only_when_asked_or_on_a_terminal(capsys):
    """Off a terminal the bar writes nothing; forced on, it writes to stderr."""
    with progress_bar("zrm test", "item") as progress:
        progress(1, 2)
        progress(2, 2)
    assert capsys.readouterr().err == ""
    with progress_bar("zrm test", "item", enabled=True) as progress:
        progress(2, 2)
    assert "zrm test" in capsys.readouterr().err


def test_a_step_bar_draws_its_steps_only_when_asked_and_ends_its_line_off_a_terminal(capsys):
    """Off a terminal the step bar writes nothing; forced on, it shows its label and last step and ends its line."""
    with step_bar("zrm test", "step", 2) as step:
        step("first")
        step("second")
    assert capsys.readouterr().err == ""
    with step_bar("zrm test", "step", 2, enabled=True) as step:
        step("first")
        step("second")
    err = capsys.readouterr().err
    assert "zrm test" in err and "second" in err and err.endswith("\n"), repr(err)


def test_a_forced_bar_off_a_terminal_ends_its_line_even_on_an_error(capsys):
    """A bar forced on off a terminal that an error ends still ends its line, so the next text starts a line."""
    with pytest.raises(RuntimeError, match="stop"), progress_bar("zrm test", "item", enabled=True) as progress:
        progress(1, 2)
        raise RuntimeError("stop")
    err = capsys.readouterr().err
    assert "zrm test" in err and err.endswith("\n"), repr(err)
