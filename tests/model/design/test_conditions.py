"""Tests of zrm_pin.model.design.conditions: Eq. (10), its residual and the weighted least-change solution."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from zrm_pin import TABLE_I, ParamsError, analytic
from zrm_pin.model.design import (
    CONDITIONS,
    balance_residual,
    balance_system,
    solve_balance,
)

from ...conftest import random_params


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


@pytest.mark.parametrize("seed", range(5))
def test_near_with_an_imaginary_part_or_of_the_wrong_size_is_refused(seed):
    """near = lc + 0.1j (any imaginary part, on one link or all) and near or weights of other than nine values are
    refused naming the argument, never solved with the real part; the real lc itself is solved."""
    rng = np.random.default_rng(seed)
    lc = np.array(TABLE_I.lc) + rng.normal(0.0, 0.01, 9)
    assert solve_balance(TABLE_I, near=lc).lc is not None
    for near in (lc + 0.1j, lc.astype(complex) + np.where(np.arange(9) == rng.integers(9), 1e-12j, 0.0)):
        with pytest.raises(ParamsError, match=r"^near = .* is complex; give 9 finite values \[m\], one per link"):
            solve_balance(TABLE_I, near=near)
    for size in (8, 10):
        with pytest.raises(ParamsError, match=rf"^near has shape {size}; give 9 values \[m\]"):
            solve_balance(TABLE_I, near=lc[:size] if size < 9 else np.r_[lc, 0.0])
        with pytest.raises(ParamsError, match=rf"^weights has shape {size}; give 9 values"):
            solve_balance(TABLE_I, weights=np.ones(size))


def test_all_links_movable_is_the_default():
    """Naming all nine links movable gives the same design, to the bit, as not naming any."""
    rng = np.random.default_rng(6)
    for p in [TABLE_I] + [random_params(rng) for _ in range(10)]:
        for kw in ({}, {"near": p.lc}):
            assert solve_balance(p, **kw) == solve_balance(p, movable=range(1, 10), **kw)


def test_movable_links_meet_eq10_and_the_others_stay():
    """With six or more movable links of full rank, Eq. (10) is met and the fixed links keep their lc."""
    rng = np.random.default_rng(7)
    A_, _ = balance_system(TABLE_I)
    done = 0
    for cols in itertools.combinations(range(9), 6):
        if np.linalg.matrix_rank(A_[:, cols]) < 6:
            continue
        q = solve_balance(TABLE_I, near=TABLE_I.lc, movable=[c + 1 for c in cols])
        assert np.abs(balance_residual(q)).max() < 1e-14
        fixed = [i for i in range(9) if i not in cols]
        assert np.all(np.array(q.lc)[fixed] == np.array(TABLE_I.lc)[fixed])
        done += 1
    assert done > 10
    # least change: moves in the null space of the movable columns only add
    cols = [0, 1, 2, 4, 7, 8]
    q = solve_balance(TABLE_I, near=TABLE_I.lc, movable=[c + 1 for c in cols])
    d = np.subtract(q.lc, TABLE_I.lc)[cols]
    null = np.linalg.svd(A_[:, cols])[2][np.linalg.matrix_rank(A_[:, cols]):]
    for _ in range(20):
        other = d + null.T @ rng.normal(scale=0.01, size=len(null))
        assert np.sum(other**2) >= np.sum(d**2) - 1e-18


def test_unmet_conditions_are_named_with_the_links_to_allow():
    """Movable links that leave conditions untouched raise one line naming exactly those and the links to add."""
    A_, _ = balance_system(TABLE_I)
    for movable in ([1, 2, 3], [1, 2, 3, 4, 5, 6, 7], [1, 4, 6, 8, 9]):
        cols = [j - 1 for j in movable]
        untouched = [k for k in range(6) if not np.any(A_[k, cols])]
        if not untouched:  # five links touch all six conditions, but cannot meet them all
            with pytest.raises(ParamsError, match="together with the others"):
                solve_balance(TABLE_I, near=TABLE_I.lc, movable=movable)
            continue
        with pytest.raises(ParamsError, match="also let") as exc:
            solve_balance(TABLE_I, near=TABLE_I.lc, movable=movable)
        text = str(exc.value)
        assert "\n" not in text
        named = [name for name, _ in CONDITIONS if f" {name}" in text or f"{name}," in text]
        assert named == [CONDITIONS[k][0] for k in untouched]
        others = sorted({j + 1 for k in untouched for j in np.flatnonzero(A_[k]) if j not in cols})
        assert text.endswith("move") and all(str(j) in text.split("also let")[1] for j in others)


@pytest.mark.parametrize("bad", [[0], [10], [1, 1], [], "123", [True], [1.0], 5])
def test_bad_movable_is_rejected(bad):
    """Movable links that are not distinct link numbers 1..9 are refused in one line."""
    with pytest.raises(ParamsError, match="movable") as exc:
        solve_balance(TABLE_I, near=TABLE_I.lc, movable=bad)
    assert "\n" not in str(exc.value)
