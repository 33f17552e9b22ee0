"""Tests of zrm_pin.model.design.objectives: the design objectives and the balancing penalty."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from zrm_pin import TABLE_I, ParamsError, ZrmError, analytic
from zrm_pin.model.design import (
    BALANCE_RTOL,
    OBJECTIVES,
    Penalty,
    balance,
    balance_residual,
    balance_system,
    balancing_penalty,
    solve_balance,
    uniform_links,
    unmet_conditions,
)

from ...conftest import random_params

ALL_LINKS = tuple(range(1, 10))


def _objective_designs():
    """Return (name, params) of the designs the objective tests run on: Table I and random arms."""
    rng = np.random.default_rng(11)
    return [("table-i", TABLE_I)] + [(f"random-{k}", random_params(rng)) for k in range(4)]


def _pinocchio_balanced(design):
    """Assert that Pinocchio sees ``design.params`` balanced: H diagonal and constant, CM at O, no gravity torque."""
    from zrm_pin.model.robot import check_balance, load_robot

    c = check_balance(load_robot(design.params), 200)
    h = design.penalty.inertia_sum
    assert c["max_off_diagonal"] <= BALANCE_RTOL * h
    assert c["max_diagonal_change"] <= BALANCE_RTOL * h
    assert c["max_cm_offset"] <= BALANCE_RTOL * max(design.params.l)
    assert c["max_gravity_torque"] <= BALANCE_RTOL * 9.81 * sum(design.params.m) * max(design.params.l)


@pytest.mark.parametrize(("objective", "cm_links"), [
    *((name, links) for name in OBJECTIVES for links in (ALL_LINKS, (1, 2, 3, 6, 7, 8, 9))),
    ("min-norm", ()), ("least-inertia", ()),  # moved CMs (least-mass needs counter-masses: refused below)
])
def test_every_objective_meets_eq10_and_the_pinocchio_check(objective, cm_links):
    """Each objective's design meets Eq. (10) to BALANCE_RTOL, Pinocchio finds H diagonal and constant, and the
    penalty's sum h_ii is Pinocchio's (CRBA) sum of the diagonal."""
    from zrm_pin import Arm

    done = 0
    for _, p in _objective_designs():
        try:
            b = balance(p, objective, cm_links, mass_budget=None)
        except ParamsError as exc:  # some random arms cannot be balanced by these links: said in one line
            assert "cannot be met" in str(exc) and "\n" not in str(exc)
            continue
        assert unmet_conditions(b.params) == []
        assert b.residual == np.abs(balance_residual(b.params)).max()
        _pinocchio_balanced(b)
        assert b.penalty.inertia_sum == pytest.approx(float(Arm(b.params).h_diagonal.sum()), rel=1e-12)
        assert b.objective == objective and b.statement
        done += 1
    assert done >= 3


def _unit_effects(base, places):
    """Return Eq. (10)'s residual of ``base`` and, per kg at each (link, position), its change and sum h_ii's.

    Computed by lumping a unit point mass (parallel axis) and reading Eq. (10) and Eq. (A1) again: both are affine
    in a counter-mass at a fixed place, so these columns are exact; independent of design.py's first moments.
    """
    from zrm_pin.model.parameters import lump

    res0 = balance_residual(base)
    h0 = analytic.mass_matrix_diagonal(base).sum()
    J, dh = [], []
    for link, s in places:
        q = lump(base, [(link, s, 1.0, 0.0)])
        J.append(balance_residual(q) - res0)
        dh.append(analytic.mass_matrix_diagonal(q).sum() - h0)
    return res0, np.array(J).T, np.array(dh)


def _random_rivals(p, cm_links, rng, n, near=None, near_share=0.5):
    """Yield (masses, added sum h_ii) of counter-mass designs that balance ``uniform_links(p)``, positions drawn
    at random within reach (or, a share ``near_share`` of them, ``near``'s with one or two moved a little), masses
    from a fixed-position LP with a random positive cost."""
    from scipy.optimize import linprog

    base = uniform_links(p)
    for _ in range(n):
        if near is not None and rng.random() < near_share:
            s = np.array([near.get(j, 0.0) for j in cm_links])  # the optimum's, one or two of them moved
            moved = rng.choice(len(cm_links), size=rng.integers(1, 3), replace=False)
            s[moved] += rng.normal(0, 0.02, len(moved)) * np.array(p.l)[np.array(cm_links)[moved] - 1]
            s = np.clip(s, [-p.l[j - 1] for j in cm_links], [p.l[j - 1] for j in cm_links])
        else:
            s = np.array([rng.uniform(-p.l[j - 1], p.l[j - 1]) for j in cm_links])
        res0, J, dh = _unit_effects(base, list(zip(cm_links, s, strict=True)))
        lp = linprog(rng.uniform(0.5, 2.0, len(s)), A_eq=J, b_eq=-res0, bounds=(0, None), method="highs")
        if lp.status == 0:
            yield s, lp.x, dh


def test_least_mass_is_never_beaten_by_random_feasible_designs():
    """No counter-mass design that balances (positions drawn at random within reach, near the optimum's, or at the
    ends of the reach in every combination) adds less mass than least-mass's, the fixed-position LP of least mass
    included; one of the same mass has no less sum h_ii (least-mass takes the least inertia of those)."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(12)
    for _, p in _objective_designs()[:3]:
        best = balance(p, "least-mass", ALL_LINKS)
        mass = best.penalty.added_mass
        added_h = best.penalty.inertia_sum - analytic.mass_matrix_diagonal(uniform_links(p)).sum()
        assert mass == pytest.approx(sum(m for _, _, m in best.counter_masses), rel=1e-12)
        near = {j: s for j, s, _ in best.counter_masses}
        tried = ties = 0
        for s, dm, _ in _random_rivals(p, ALL_LINKS, rng, 150, near):
            assert dm.sum() >= mass * (1 - 1e-9)
            res0, J, dh = _unit_effects(uniform_links(p), list(zip(ALL_LINKS, s, strict=True)))
            lp = linprog(np.ones(len(s)), A_eq=J, b_eq=-res0, bounds=(0, None), method="highs")
            assert lp.fun >= mass * (1 - 1e-9)
            if lp.fun <= mass * (1 + 1e-9):  # as light: then no less inertia (the LP of least inertia at this mass)
                least_h = linprog(dh, A_ub=np.ones((1, len(s))), b_ub=[mass * (1 + 1e-9)], A_eq=J, b_eq=-res0,
                                  bounds=(0, None), method="highs")
                assert least_h.status == 0 and least_h.fun >= added_h - 1e-7 * best.penalty.inertia_sum
                ties += 1
            tried += 1
        for signs in itertools.product((-1.0, 1.0), repeat=9):  # every link's mass at one end of its reach
            s = np.array(signs) * np.array(p.l)
            res0, J, dh = _unit_effects(uniform_links(p), list(zip(ALL_LINKS, s, strict=True)))
            lp = linprog(np.ones(9), A_eq=J, b_eq=-res0, bounds=(0, None), method="highs")
            if lp.status != 0:
                continue
            assert lp.fun >= mass * (1 - 1e-9)
            if lp.fun <= mass * (1 + 1e-9):
                least_h = linprog(dh, A_ub=np.ones((1, 9)), b_ub=[mass * (1 + 1e-9)], A_eq=J, b_eq=-res0,
                                  bounds=(0, None), method="highs")
                assert least_h.fun >= added_h - 1e-7 * best.penalty.inertia_sum
                ties += 1
            tried += 1
        assert tried > 50 and ties > 0


def test_least_inertia_is_never_beaten_within_its_budget():
    """No balancing counter-mass design within the mass budget adds less sum h_ii than least-inertia's (random
    positions, or near the optimum's, each with the fixed-position LP of least inertia), whose budget is twice the
    least mass."""
    from scipy.optimize import linprog

    rng = np.random.default_rng(13)
    for _, p in _objective_designs()[:3]:
        best = balance(p, "least-inertia", ALL_LINKS)
        base_h = analytic.mass_matrix_diagonal(uniform_links(p)).sum()
        added = best.penalty.inertia_sum - base_h
        budget = best.mass_budget
        assert budget == pytest.approx(2 * balance(p, "least-mass", ALL_LINKS).penalty.added_mass, rel=1e-9)
        assert best.penalty.added_mass <= budget * (1 + 1e-9)
        near = {j: s for j, s, _ in best.counter_masses}
        tried = 0
        for s, _, _ in _random_rivals(p, ALL_LINKS, rng, 200, near, near_share=0.9):
            res0, J, dh = _unit_effects(uniform_links(p), list(zip(ALL_LINKS, s, strict=True)))
            lp = linprog(dh, A_ub=np.ones((1, len(s))), b_ub=[budget], A_eq=J, b_eq=-res0, bounds=(0, None),
                         method="highs")
            if lp.status == 0:
                assert lp.fun >= added - 1e-9 * best.penalty.inertia_sum
                tried += 1
        assert tried > 20


def test_min_norm_with_counter_masses_is_never_beaten():
    """No balancing counter-mass design (random positions and masses) has a smaller sum of squared masses than
    min-norm's with counter-masses."""
    rng = np.random.default_rng(14)
    for _, p in _objective_designs()[:3]:
        best = balance(p, "min-norm", ALL_LINKS)
        norm = sum(m * m for _, _, m in best.counter_masses)
        near = {j: s for j, s, _ in best.counter_masses}
        for _, dm, _ in _random_rivals(p, ALL_LINKS, rng, 100, near):
            assert np.sum(dm * dm) >= norm * (1 - 1e-9)


def test_moved_cm_least_inertia_is_min_norm_and_minimal():
    """Without counter-masses least-inertia is min-norm's design, and no other solution of Eq. (10) with the same
    masses has a smaller sum h_ii (moves in A's null space only add)."""
    rng = np.random.default_rng(15)
    for _, p in _objective_designs():
        li, mn = balance(p, "least-inertia"), balance(p, "min-norm")
        assert li.params == mn.params == solve_balance(p)
        assert li.penalty.added_mass == 0 and li.penalty.inertia_sum <= mn.penalty.inertia_sum
        A, _ = balance_system(p)
        null = np.linalg.svd(A)[2][6:]
        h = li.penalty.inertia_sum
        for _ in range(50):
            lc = np.array(li.params.lc) + null.T @ rng.normal(scale=0.05, size=3)
            other = analytic.mass_matrix_diagonal(replace(p, lc=tuple(lc))).sum()
            assert other >= h - 1e-12 * h


def test_objectives_rank_as_their_optimisations_say():
    """With counter-masses, least-mass adds no more mass than min-norm; least-inertia with min-norm's mass as its
    budget has no more sum h_ii than min-norm or least-mass."""
    for _, p in _objective_designs()[:3]:
        mn, lm = balance(p, "min-norm", ALL_LINKS), balance(p, "least-mass", ALL_LINKS)
        li = balance(p, "least-inertia", ALL_LINKS, mass_budget=mn.penalty.added_mass)
        assert lm.penalty.added_mass <= mn.penalty.added_mass * (1 + 1e-9)
        assert li.penalty.inertia_sum <= mn.penalty.inertia_sum * (1 + 1e-9)
        assert li.penalty.inertia_sum <= lm.penalty.inertia_sum * (1 + 1e-9)
        assert li.penalty.added_mass <= mn.penalty.added_mass * (1 + 1e-9)


def test_more_budget_never_costs_inertia():
    """Least-inertia's sum h_ii does not rise as its mass budget grows."""
    least = balance(TABLE_I, "least-mass", ALL_LINKS).penalty.added_mass
    sums = [balance(TABLE_I, "least-inertia", ALL_LINKS, mass_budget=least * f).penalty.inertia_sum
            for f in (1.0 + 1e-6, 1.5, 2.0, 4.0, 10.0)]
    assert all(b <= a * (1 + 1e-9) for a, b in itertools.pairwise(sums))


def test_counter_masses_stay_within_reach_and_lump_to_the_params():
    """Every counter-mass lies within |s| <= l of its link, has mass > 0, and lumped into the baseline links gives
    the balanced parameters."""
    from zrm_pin.model.parameters import lump

    for objective in OBJECTIVES:
        b = balance(TABLE_I, objective, ALL_LINKS)
        for link, s, mass in b.counter_masses:
            assert abs(s) <= TABLE_I.l[link - 1] and mass > 0
        again = lump(uniform_links(TABLE_I), [(j, s, m, 0.0) for j, s, m in b.counter_masses])
        assert again == b.params
        assert b.penalty.added_mass == pytest.approx(sum(m for *_, m in b.counter_masses), rel=1e-12)


def test_baseline_is_uniform_links_with_mid_length_cms():
    """The baseline puts every link's CM midway between its outer joints (the mechanism's points at random
    angles), keeps l, m, I, and its sum h_ii is Pinocchio's for those links."""
    from zrm_pin import Arm

    p = TABLE_I
    u = uniform_links(p)
    assert (u.l, u.m, u.I, u.g) == (p.l, p.m, p.I, p.g)
    l1, l2, l3, _, l5, _, _, _, l9 = p.l
    rng = np.random.default_rng(16)
    for q1, q2, q3 in rng.uniform(-np.pi, np.pi, (20, 3)):
        e1, e2, e3 = (np.array([np.cos(t), np.sin(t)]) for t in (q1, q2, q3))
        O = np.zeros(2)
        P, Q, T = l1 * e1, l2 * e2, l3 * e3
        R, U, S = Q + l1 * e1, T + l1 * e1, P - l5 * e2
        W, E = U - l5 * e2, S - l9 * e3
        lc = u.lc
        cms = [O + lc[0] * e1, O + lc[1] * e2, O + lc[2] * e3, Q + lc[3] * e1, P - lc[4] * e2, T + lc[5] * e1,
               P + lc[6] * e3, U - lc[7] * e2, S - lc[8] * e3]  # the mechanism notes' CM table
        ends = [(O, P), (O, Q), (O, T), (Q, R), (R, S), (T, U), (P, U), (U, W), (W, E)]
        for cm, (a, b) in zip(cms, ends, strict=True):
            np.testing.assert_allclose(cm, (a + b) / 2, atol=1e-15)
    pen = balance(p, "min-norm").penalty
    assert pen.baseline_inertia_sum == pytest.approx(float(Arm(u).h_diagonal.sum()), rel=1e-12)
    assert pen.inertia_ratio == pen.inertia_sum / pen.baseline_inertia_sum
    assert balancing_penalty(u, p) == Penalty(0.0, pen.baseline_inertia_sum, pen.baseline_inertia_sum, 1.0)


def test_given_links_that_balance_need_no_counter_mass():
    """Counter-masses added to links that already meet Eq. (10) (Table I made exact, links='given') weigh nothing."""
    exact = solve_balance(TABLE_I, near=TABLE_I.lc)
    for objective in OBJECTIVES:
        b = balance(exact, objective, ALL_LINKS, links="given")
        assert b.penalty.added_mass <= 1e-9
        np.testing.assert_allclose(b.params.lc, exact.lc, atol=1e-9)


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"objective": "least-weight"}, "objective"),
    ({"objective": "least-mass"}, "least-mass adds counter-masses"),
    ({"objective": "least-mass", "counter_mass_links": [0]}, "not a link number"),
    ({"objective": "least-mass", "counter_mass_links": [10]}, "not a link number"),
    ({"objective": "least-mass", "counter_mass_links": [1, 1]}, "twice"),
    ({"objective": "least-mass", "counter_mass_links": "123"}, "not a list"),
    ({"objective": "least-inertia", "counter_mass_links": ALL_LINKS, "mass_budget": 1.0}, "takes at least"),
    ({"objective": "least-inertia", "counter_mass_links": ALL_LINKS, "mass_budget": -1.0}, "> 0"),
    ({"objective": "least-mass", "counter_mass_links": ALL_LINKS, "mass_budget": 1.0}, "least-inertia only"),
    ({"objective": "least-mass", "counter_mass_links": (1, 2, 3, 5, 9)}, "condition h13"),
    ({"objective": "min-norm", "links": "bent"}, "links"),
])
def test_bad_objective_input_is_one_line(kwargs, match):
    """Unknown objectives, links out of 1..9, budgets that cannot hold and unbalanceable links are refused in one
    line naming the problem (and, for Eq. (10), the conditions left unmet)."""
    with pytest.raises(ZrmError, match=match) as exc:
        balance(TABLE_I, **kwargs)
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("argv", [
    ["--objective", "least-weight"],
    ["--objective", "least-mass", "--counter-mass-links", "10"],
    ["--objective", "least-mass", "--counter-mass-links", "0"],
    ["--objective", "least-mass", "--counter-mass-links", "2", "2"],
    ["--objective", "least-mass"],
    ["--counter-mass-links", "1", "2"],
    ["--objective", "least-mass", "--counter-mass-links", "1", "2", "3", "5", "9"],
])
def test_cli_bad_objective_input_exits_2(argv, capsys):
    """`zrm design` refuses bad objectives and counter-mass links with one line and status 2."""
    from zrm_pin.cli import main

    try:
        status = main(["design", *argv])
    except SystemExit as exc:  # argparse's own refusals exit from the parser
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.startswith("zrm: error: ") and err.count("\n") == 1


def test_cli_objective_prints_the_optimisation_and_writes_the_design(tmp_path, capsys):
    """`zrm design --objective` states the optimisation, prints the penalty against the baseline and the objectives
    compared, and --write-params writes the chosen design (Eq. 10 to rounding)."""
    import json

    from zrm_pin import load_params
    from zrm_pin.cli import main

    out = tmp_path / "least_mass.toml"
    links = [str(j) for j in ALL_LINKS]
    argv = ["design", "--objective", "least-mass", "--counter-mass-links", *links, "--configurations", "20"]
    assert main([*argv, "--write-params", str(out)]) == 0
    text = capsys.readouterr().out
    b = balance(TABLE_I, "least-mass", ALL_LINKS)
    assert b.statement in text and f"added mass {b.penalty.added_mass:.4g} kg" in text
    assert f"x {b.penalty.inertia_ratio:.4g}" in text and ": balanced" in text
    assert all(f"{name} (" in text for name in OBJECTIVES) and "min-norm (moved CMs)" in text
    assert load_params(out) == b.params
    assert main([*argv, "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["objective"]["penalty"] == b.penalty.as_dict()
    assert s["objective"]["check"]["configurations"] == 20
    assert set(s["objectives"]) == {"min-norm (moved CMs)", *(f"{n} (counter-masses)" for n in OBJECTIVES)}


def test_place_counter_masses_is_balances_design_on_the_given_links():
    """place_counter_masses on links as given finds balance's counter-mass design with links="given" (same masses,
    places and least mass), for each objective."""
    from zrm_pin.model.design import place_counter_masses

    p = solve_balance(TABLE_I, near=TABLE_I.lc)
    for objective in OBJECTIVES:
        b = balance(TABLE_I, objective, ALL_LINKS, links="given")
        used, least, budget, statement = place_counter_masses(TABLE_I, objective, ALL_LINKS)
        assert statement == b.statement and budget == b.mass_budget
        assert np.allclose(np.array(used), np.array(b.counter_masses), rtol=1e-9, atol=1e-12)
        assert least <= b.penalty.added_mass * (1 + 1e-9)
    assert place_counter_masses(p, "least-mass", ALL_LINKS)[1] <= 1e-9 * sum(p.m)  # balanced already: none

