"""Tests of zrm_pin.counter_masses: counter-masses at fixed places and placed freely, against second solvers."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import linprog

from zrm_pin import Arm
from zrm_pin.counter_masses import (
    DEFAULT_LINKS,
    default_counter_masses,
    fixed_place_comparison,
    fixed_place_masses,
)
from zrm_pin.errors import ZrmError
from zrm_pin.model.analytic import mass_matrix_diagonal
from zrm_pin.model.design import balance_residual, counter_mass_reach
from zrm_pin.model.hardware import Payload
from zrm_pin.model.parameter_file import load_design
from zrm_pin.model.parameters import Params, loaded_params, lump
from zrm_pin.model.robot import check_balance, load_robot
from zrm_pin.motion import plan
from zrm_pin.rebalancing import place_freely

A, B = (0.50, 0.50), (0.55, 0.90)


def _loaded(mass: float = 0.5, offset: float = 0.0) -> Arm:
    """Return the exact design carrying a payload on link 9's line."""
    return Arm.exact().with_payload(Payload(mass, 0.0, (offset, 0.0)))


def _grid_best(loaded: Params, links: tuple[int, ...], grids: list[list[float]],
               cost: str, budget: float | None = None) -> tuple[float, dict[tuple[float, ...], float]]:
    """Return the least cost over a grid of fixed positions and each grid point's cost, the masses by linprog.

    Independent of the module: each place's column is Eq. (10)'s residual change per kg, by lumping 1 kg there; the
    cost per kg is 1 (``"mass"``) or the added sum h_ii per kg at that place (``"inertia"``, by Eq. A1 on the
    lumped links).
    """
    res0 = balance_residual(loaded)
    h0 = float(mass_matrix_diagonal(loaded).sum())
    out = {}
    for point in itertools.product(*grids):
        bodies = [[(j, s, 1.0, 0.0)] for j, s in zip(links, point, strict=True)]
        J = np.array([balance_residual(lump(loaded, b)) - res0 for b in bodies]).T
        per_kg = np.ones(len(links)) if cost == "mass" else np.array(
            [float(mass_matrix_diagonal(lump(loaded, b)).sum()) - h0 for b in bodies])
        extra = {} if budget is None else {"A_ub": np.ones((1, len(links))), "b_ub": [budget]}
        lp = linprog(per_kg, A_eq=J, b_eq=-res0, bounds=(0, None), method="highs", **extra)
        out[point] = float(lp.fun) if lp.status == 0 else np.inf
    return min(out.values()), out


def _added_inertia(r) -> float:
    """Return the added sum h_ii of a re-balanced loaded arm [kg m^2] (Eq. A1, after minus before)."""
    before, after = r.h_sums()
    return after - before


def test_least_mass_placed_freely_is_the_least_over_a_grid_of_places():
    """The linear programme's added mass is at most every grid point's (masses by linprog at fixed places) and equals
    the grid point at its own positions."""
    arm = _loaded()
    loaded = loaded_params(arm.params, arm.payload)
    r = place_freely(arm, "least-mass")
    reach = counter_mass_reach(arm.params)
    grids = [sorted({*np.linspace(*reach[j - 1], 3).tolist(),
                     *[c.position for c in r.counter_masses if c.link == j]}) for j in DEFAULT_LINKS]
    best, points = _grid_best(loaded, DEFAULT_LINKS, grids, "mass")
    assert r.added_mass <= best + 1e-9
    own = tuple(next((c.position for c in r.counter_masses if c.link == j), grids[k][0])
                for k, j in enumerate(DEFAULT_LINKS))
    assert points[own] == pytest.approx(r.added_mass, rel=1e-9)
    assert best == pytest.approx(r.added_mass, rel=1e-9)


def test_least_inertia_placed_freely_is_the_least_over_a_grid_of_places():
    """Least-inertia's added sum h_ii within a budget is at most every grid point's (masses by linprog at fixed
    places within the budget), uses the budget, and beats least-mass's."""
    arm = _loaded()
    loaded = loaded_params(arm.params, arm.payload)
    budget = 5.0
    r = place_freely(arm, "least-inertia", (1, 5, 9), mass_budget=budget)
    least = place_freely(arm, "least-mass", (1, 5, 9))
    grids = [sorted({*np.linspace(-length, length, 9).tolist(), *[c.position for c in r.counter_masses
                                                                  if c.link == j]})
             for j, length in ((1, arm.params.l[0]), (5, arm.params.l[4]), (9, arm.params.l[8]))]
    best, points = _grid_best(loaded, (1, 5, 9), grids, "inertia", budget)
    assert _added_inertia(r) <= best + 1e-9
    own = tuple(c.position for c in sorted(r.counter_masses, key=lambda c: c.link))
    assert points[own] == pytest.approx(_added_inertia(r), rel=1e-8)
    assert r.added_mass == pytest.approx(budget, rel=1e-9) and r.mass_budget == budget
    assert _added_inertia(r) < _added_inertia(least) - 1e-3


def test_placed_freely_balances_random_payloads_with_less_mass_than_fixed_places():
    """For random payloads on link 9's line, the free placement meets Eq. (10) to rounding, keeps each counter-mass
    within |s| <= l, and never needs more mass than the fixed places on the same links."""
    rng = np.random.default_rng(5)
    for _ in range(8):
        arm = _loaded(float(rng.uniform(0.05, 2.0)), float(rng.uniform(-0.2, 0.25)))
        r = place_freely(arm)
        assert np.abs(r.residual_after).max() <= 1e-12
        for c in r.counter_masses:
            assert abs(c.position) <= arm.params.l[c.link - 1] * (1 + 1e-12)
        fixed = fixed_place_comparison(arm.params, arm.payload)
        assert r.added_mass <= fixed["added_mass"] + 1e-9
        assert r.least_mass == pytest.approx(r.added_mass, rel=1e-9)


def test_fixed_places_have_unique_masses():
    """At the five default places Eq. (10)'s 6 x 5 system has rank 5: the fixed-place masses are its one solution."""
    arm = _loaded()
    loaded = loaded_params(arm.params, arm.payload)
    res0 = balance_residual(loaded)
    places = default_counter_masses(arm.params)
    J = np.array([balance_residual(lump(loaded, [(c.link, c.position, 1.0, 0.0)])) - res0 for c in places]).T
    assert np.linalg.matrix_rank(J) == 5
    compared = fixed_place_comparison(arm.params, arm.payload)
    assert compared["rank"] == 5 and compared["unique"]
    c = fixed_place_masses(arm.params, arm.payload, places)
    assert np.allclose(c, np.linalg.lstsq(J, -res0, rcond=None)[0], rtol=1e-9, atol=1e-12)


def test_user_bounds_are_kept_and_cost_mass():
    """Counter-masses within bounds the user gives stay within them and need at least the unbounded least mass; a
    place named by equal bounds is kept exactly."""
    arm = _loaded()
    free = place_freely(arm)
    reach = [(-0.3, 0.0), (-0.18, -0.18), (-0.2, 0.2), (-0.2, 0.0), (-0.2, -0.2)]
    r = place_freely(arm, reach=reach)
    bounds = dict(zip(DEFAULT_LINKS, reach, strict=True))
    for c in r.counter_masses:
        lo, hi = bounds[c.link]
        assert lo - 1e-12 <= c.position <= hi + 1e-12
    assert [c.position for c in r.counter_masses if c.link == 9] == [-0.2]
    assert r.added_mass >= free.added_mass - 1e-9 and np.abs(r.residual_after).max() <= 1e-12


def test_the_file_written_is_reactionless_again_when_loaded(tmp_path):
    """The free placement written as [[counter_mass]] entries loads back to an arm whose mass matrix is constant and
    diagonal (Pinocchio, 1e-12) and whose reactionless motion puts at most 1e-9 N m on the base; the links' own
    values are the arm's as given."""
    arm = _loaded()
    r = place_freely(arm, "least-inertia")
    path = tmp_path / "rb.toml"
    r.write_params(path)
    d = load_design(path)
    assert d.links == arm.params and len(d.counter_masses) == len(r.bodies()) > 0
    loaded = Arm(d.params, payload=d.payload)
    check = check_balance(loaded.robot, 50)
    assert check["max_off_diagonal"] <= 1e-12 and check["max_diagonal_change"] <= 1e-12
    assert plan(loaded, A, B).summary()["peak_base_moment"] <= 1e-9
    robot, direct = load_robot(d.params), load_robot(r.params)
    for q in np.random.default_rng(0).uniform(-np.pi, np.pi, size=(5, 3)):
        assert np.allclose(robot.mass_matrix(q), direct.mass_matrix(q), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"counter_mass_links": (10,)}, "not a link number"),
    ({"counter_mass_links": (9,)}, "also allow counter-masses on"),
    ({"reach": [(-0.5, 0.0)] * 5}, "beyond its reach |s| <= l2 = 0.18 m"),
    ({"reach": [(0.1, -0.1)] * 5}, "give lo <= hi"),
    ({"reach": [(-0.1, 0.1)] * 4}, "4 intervals for 5 links"),
    ({"objective": "least-inertia", "mass_budget": 1.0}, "takes at least 3.5 kg"),
    ({"objective": "least-mass", "mass_budget": 10.0}, "least-inertia only"),
    ({"objective": "cheapest"}, "cheapest"),
])
def test_bad_free_placement_raises_one_line_naming_the_fix(kwargs, words):
    """Unknown links, bounds beyond |s| <= l or reversed, a budget below the least mass: one line naming the fix."""
    with pytest.raises(ZrmError) as exc:
        place_freely(_loaded(), **kwargs)
    text = str(exc.value)
    assert words in text and "\n" not in text, text
