"""Tests of zrm_pin.model.design.placement: the counter-mass solver and the reach of a counter-mass."""

from __future__ import annotations

import pytest

from zrm_pin import TABLE_I, ParamsError
from zrm_pin.model.design import counter_mass_reach, solve_balance, within_reach


def test_least_inertia_spends_its_budget_when_eq10s_rows_are_dependent():
    """On links whose Eq. (10) rows are dependent (a loaded arm's 1, 5, 9), least-inertia still leaves the least-mass
    design when more mass lowers sum h_ii: a heavier counter-mass nearer O on link 1 (no parallelogram term)."""
    from zrm_pin.model.design import place_counter_masses
    from zrm_pin.model.hardware import Payload
    from zrm_pin.model.parameters import loaded_params

    loaded = loaded_params(solve_balance(TABLE_I, near=TABLE_I.lc), Payload(0.5))
    lm = place_counter_masses(loaded, "least-mass", (1, 5, 9))
    li = place_counter_masses(loaded, "least-inertia", (1, 5, 9), mass_budget=2 * lm[1])
    mass = {j: m for j, _, m in li[0]}
    assert sum(mass.values()) == pytest.approx(2 * lm[1], rel=1e-9)
    assert mass[1] > {j: m for j, _, m in lm[0]}[1] * 1.5



def test_the_reach_is_the_links_length_either_side_and_is_held():
    """Each link's reach is (-l, l); a place or interval within it is returned, one beyond it or reversed is refused
    in one line naming the bounds."""
    reach = counter_mass_reach(TABLE_I)
    assert reach == tuple((-length, length) for length in TABLE_I.l)
    assert within_reach(TABLE_I, 9, -0.3, 0.3) == (-0.3, 0.3) and within_reach(TABLE_I, 5, -0.18, -0.18) == (-0.18,
                                                                                                             -0.18)
    for lo, hi, words in ((-0.31, 0.0, "give positions from -0.3 to 0.3 m"), (0.1, -0.1, "give lo <= hi"),
                          (0.0, 0.3000001, "beyond its reach |s| <= l9 = 0.3 m")):
        with pytest.raises(ParamsError, match=words.replace("|", "\\|")) as exc:
            within_reach(TABLE_I, 9, lo, hi)
        assert "\n" not in str(exc.value)


def test_least_inertia_never_adds_more_inertia_than_least_mass():
    """On several sets of links, least-inertia's added sum h_ii (Eq. A1 on the lumped links) is at most least-mass's,
    whose design lies within the budget, and its mass within the budget."""
    from zrm_pin.model.analytic import mass_matrix_diagonal
    from zrm_pin.model.design import place_counter_masses
    from zrm_pin.model.hardware import Payload
    from zrm_pin.model.parameters import loaded_params, lump

    loaded = loaded_params(solve_balance(TABLE_I, near=TABLE_I.lc), Payload(0.5))

    def added_h(used):
        return float(mass_matrix_diagonal(lump(loaded, [(j, s, m, 0.0) for j, s, m in used])).sum())

    for links in ((1, 5, 6, 7, 8, 9), (1, 2, 3, 5, 9), tuple(range(1, 10)), (1, 5, 9)):
        lm = place_counter_masses(loaded, "least-mass", links)
        li = place_counter_masses(loaded, "least-inertia", links)
        assert sum(m for _, _, m in li[0]) <= li[2] * (1 + 1e-9)
        assert added_h(li[0]) <= added_h(lm[0]) * (1 + 1e-12)
