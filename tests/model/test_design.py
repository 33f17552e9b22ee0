"""Tests of zrm_pin.design (Eq. 10)."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin import TABLE_I, ParamsError, analytic
from zrm_pin.model.design import balance_residual, balance_system, solve_balance

from ..conftest import random_params


def _conditions(p):
    """Return g1, g2, g3 coefficients and h12, h13, h23 coefficients from Appendix A."""
    k = analytic.gravity_coefficients(p)
    c = analytic.coupling_coefficients(p)
    return np.concatenate([k, c])


def test_eq10_rows_are_the_appendix_conditions():
    """A lc - r vanishes exactly where the appendix's g_i and h_ij coefficients vanish (scaled rows)."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        p = random_params(rng)
        A, r = balance_system(p)
        cond = _conditions(p)
        scale = np.array([1, 1, 1, p.l[0], p.l[0], p.l[4]])
        np.testing.assert_allclose((A @ np.array(p.lc) - r) * scale, cond, atol=1e-12)


def test_solution_satisfies_eq10_for_random_designs():
    """The weighted solution satisfies Eq. (10) to rounding for any masses and lengths."""
    rng = np.random.default_rng(4)
    for _ in range(50):
        p = random_params(rng)
        w = rng.uniform(0.1, 10, 9)
        q = solve_balance(p, weights=w)
        assert np.abs(balance_residual(q)).max() < 1e-12
        assert q.l == p.l and q.m == p.m and q.I == p.I


def test_minimum_norm_is_minimal():
    """No other solution of Eq. (10) has a smaller weighted norm (null-space moves only add)."""
    p = solve_balance(TABLE_I)
    A, _ = balance_system(TABLE_I)
    w = np.array(TABLE_I.m)
    base = np.sum(w * np.square(p.lc))
    null = np.linalg.svd(A)[2][6:]
    rng = np.random.default_rng(5)
    for _ in range(100):
        x = np.array(p.lc) + null.T @ rng.normal(scale=0.05, size=3)
        assert np.sum(w * x * x) >= base - 1e-14


def test_table_i_made_exact_is_close_to_print():
    """Table I satisfies Eq. (10) only to its printed digits; the exact design moves lc by < 1e-4 m."""
    res = np.abs(balance_residual(TABLE_I)).max()
    assert 1e-5 < res < 1e-3
    exact = solve_balance(TABLE_I, near=TABLE_I.lc)
    change = np.abs(np.subtract(exact.lc, TABLE_I.lc)).max()
    assert change < 1e-4
    assert np.abs(balance_residual(exact)).max() < 1e-14
    rounded = np.round(exact.lc, 4)
    assert np.abs(rounded - np.array(TABLE_I.lc)).max() <= 1e-4 + 1e-12


def test_bad_weights_are_rejected():
    """Weights that are not nine positive finite numbers are refused."""
    with pytest.raises(ParamsError, match="weights"):
        solve_balance(TABLE_I, weights=[1.0] * 8)
    with pytest.raises(ParamsError, match="weights"):
        solve_balance(TABLE_I, weights=[1.0] * 8 + [0.0])
    with pytest.raises(ParamsError, match="near"):
        solve_balance(TABLE_I, near=[np.nan] * 9)
