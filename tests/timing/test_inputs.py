"""Tests of zrm_pin.timing._inputs: timing's checks of sample times, paths and dynamics callables."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.errors import TimingError
from zrm_pin.planning import LinePath
from zrm_pin.timing import quintic, time_optimal

from .support import WavyPath


class _Path(WavyPath):
    """A wavy path whose protocol attributes or outputs a test breaks."""

    def __init__(self, dof=3, interval=(0.0, 1.0), shape=None, value=None):
        super().__init__([0, 1, 2], [1, 0, 2.5], [0.2, -0.1, 0.3], 5.0)
        self.dof = dof
        self.path_interval = np.array(interval)
        self.shape = shape
        self.value = value

    def __call__(self, s, order=0):
        out = super().__call__(s, order)
        if self.shape is not None:
            out = out[:, : self.shape]
        if self.value is not None:
            out = np.full_like(out, self.value)
        return out


@pytest.mark.parametrize(
    ("path", "match"),
    [
        ("a path", "callable"),
        (_Path(dof=2), "path.dof is 2"),
        (_Path(interval=(0.0, 2.0)), r"path_interval is \[0, 2\]"),
        (_Path(shape=2), r"path\(s, 0\) has shape 11 x 2"),
        (_Path(value=np.nan), r"path\(s, 0\)\[0, 0\] = nan is not finite"),
    ],
)
def test_bad_paths_are_refused(path, match):
    """A path that is not callable, not 3-DOF, not over [0, 1], of the wrong shape or not finite raises TimingError."""
    with pytest.raises(TimingError, match=match):
        quintic(path, 1.0)


def test_sample_times_must_be_finite():
    """Sampling a trajectory at a non-finite time raises TimingError."""
    traj = quintic(LinePath([0, 1, 2], [1, 0, 2]), 1.0)
    with pytest.raises(TimingError, match="finite"):
        traj.sample([0.5, np.nan])


@pytest.mark.parametrize(
    ("inverse_dynamics", "match"),
    [
        (lambda q, qd, qdd: 1 / 0, r"failed \(division by zero\)"),
        (lambda q, qd, qdd: np.zeros(2), "returned an array that has shape 2"),
    ],
)
def test_bad_dynamics_are_refused(inverse_dynamics, match):
    """Dynamics that fail on a state or return other than three torques raise TimingError."""
    with pytest.raises(TimingError, match=match):
        time_optimal(LinePath([0, 1, 2], [1, 0, 2]), 1.0, inverse_dynamics)


def test_timing_errors_of_the_dynamics_pass_through():
    """A TimingError raised by the dynamics themselves reaches the caller unchanged."""

    def refusing(q, qd, qdd):
        raise TimingError("no dynamics here; give others")

    with pytest.raises(TimingError, match="^no dynamics here; give others$"):
        time_optimal(LinePath([0, 1, 2], [1, 0, 2]), 1.0, refusing)
