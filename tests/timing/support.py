"""Paths, dynamics and parameter sets shared by the timing tests."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from zrm_pin.model.analytic import inverse_dynamics
from zrm_pin.model.design import solve_balance
from zrm_pin.model.parameters import TABLE_I, Params
from zrm_pin.planning import LinePath

#: Dense samples used by the tests themselves (not the count time_optimal checks with).
N_TEST = 4999


def exact_design(p: Params) -> Params:
    """Return ``p`` with the lc of Eq. (10) nearest to its own lc."""
    return solve_balance(p, near=p.lc)


def idyn(p: Params):
    """Return the analytic inverse dynamics of ``p`` as a (q, qd, qdd) -> tau callable."""
    return functools.partial(inverse_dynamics, p)


#: Table I with link 1's CM moved to its joint: motor 1 must hold about 15 N m against gravity.
UNBALANCED = dataclasses.replace(TABLE_I, lc=(0.0,) + TABLE_I.lc[1:])


class WavyPath:
    """A curved test path: a line plus a sine bump, q = q0 + s d + a sin(w s)."""

    dof = 3
    path_interval = np.array([0.0, 1.0])

    def __init__(self, q0, q1, a, w):
        self.q0 = np.asarray(q0, float)
        self.d = np.asarray(q1, float) - self.q0
        self.a = np.asarray(a, float)
        self.w = float(w)

    def __call__(self, s, order=0):
        s = np.atleast_1d(np.asarray(s, float))[:, None]
        if order == 0:
            return self.q0 + s * self.d + self.a * np.sin(self.w * s)
        if order == 1:
            return self.d + self.a * self.w * np.cos(self.w * s)
        return -self.a * self.w**2 * np.sin(self.w * s)


def random_lines(seed: int, count: int):
    """Yield ``count`` random lines and torque limits [N m] from a seeded generator."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q0 = rng.uniform(-np.pi, np.pi, 3)
        yield LinePath(q0, q0 + rng.uniform(-1.5, 1.5, 3)), rng.uniform(0.5, 3.0, 3)


#: Python reprs that a message a user reads must not show.
REPRS = ("np.", "array(", "dtype", "Traceback", "float64", "<class", "0x")


def assert_clean_error(error: BaseException, *names: str) -> None:
    """Assert a bad-input error is a ZrmError subclass with one line that names ``names`` and gives a fix.

    One line, no Python reprs (``np.float64(...)``, ``array(...)``), the problem and the fix joined by ``;``.
    """
    from zrm_pin.errors import ZrmError

    text = str(error)
    assert isinstance(error, ZrmError) and type(error) is not ZrmError, f"{type(error).__name__}: {text}"
    assert "\n" not in text and text.strip() == text and text, text
    assert not any(r in text for r in REPRS), text
    assert "; " in text, text  # "<problem>; <fix>"
    for name in names:
        assert name in text, (name, text)
