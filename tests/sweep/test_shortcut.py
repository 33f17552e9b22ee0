"""Tests of zrm_pin.sweep.shortcut: the designs whose area is converged are enough for the fronts, the best designs
and design 0's place, on real sweeps and on random tables; a converged area out of its bounds converges them all."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin.sweep import parse_space, sweep
from zrm_pin.sweep.result import SweepResult
from zrm_pin.sweep.shortcut import LEVELS, bounds, refinements

#: The example space with a coarse mesh (each design's converged area near 0.1 s).
SPACE = {"vary": {"l1": [0.40, 0.60], "l5": [0.36, 0.56], "l9": [0.25, 0.40], "m9": [0.15, 0.40]},
         "workspace": {"mesh": 0.08}}


@pytest.fixture(scope="module")
def both():
    """The same 24 designs swept with the shortcut and with every area converged, in this process."""
    space = parse_space(SPACE)
    return sweep(space, 24, workers=1), sweep(space, 24, workers=1, areas="all")


def _place(result: SweepResult) -> dict:
    s = result.summary()
    return {k: s[k] for k in ("pareto", "best", "base", "feasible", "reasons", "n")}


def test_the_shortcut_gives_the_fronts_and_the_front_designs_rows_of_every_area_converged(both):
    """With the shortcut: the same fronts, best designs and design 0's place as with every area converged, and the
    rows of the designs on them (design 0 too) bit for bit; it converged fewer areas."""
    fast, slow = both
    assert _place(fast) == _place(slow)
    on = {0, *fast.best(), *(i for idx in fast.fronts().values() for i in idx)}
    lines, all_lines = fast.csv().splitlines(), slow.csv().splitlines()  # line i + 1: design i (NaN as empty)
    assert all(lines[i + 1] == all_lines[i + 1] for i in on)
    assert fast.summary()["areas"]["converged"] < fast.n == slow.summary()["areas"]["converged"]
    assert set(fast.levels) <= set(LEVELS) and set(slow.levels) == {"converged"}


def test_every_bounded_area_holds_the_converged_one_and_only_the_area_figures_differ(both):
    """Each design's bounds (the raster's, or twice the mesh step's) hold its converged area, the table says the
    level (area_mesh empty for the raster's bounds), and every other column is the same."""
    fast, slow = both
    for f, s, level in zip(fast.rows, slow.rows, fast.levels, strict=True):
        low, high = bounds(f, level)
        assert low <= s["area"] <= high
        assert math.isnan(f["area_mesh"]) == (level == "bounds")
        assert {k: v for k, v in f.items() if not k.startswith("area")} == \
               {k: v for k, v in s.items() if not k.startswith("area")}


def test_a_converged_area_out_of_its_bounds_converges_every_area(monkeypatch, both):
    """Bounds that miss (here, made to): the sweep notices at the first area it converges and converges them all,
    giving the table of every area converged."""
    from zrm_pin.sweep import evaluate

    real = evaluate.area_bounds
    monkeypatch.setattr(evaluate, "area_bounds", lambda arm, b: tuple(0.5 * v for v in real(arm, b)))
    result = sweep(parse_space(SPACE), 24, workers=1)
    assert result.csv() == both[1].csv() and "converge-all" in result.stages


def _random_table(rng: np.random.Generator, n: int) -> tuple[list[dict], list[dict]]:
    """Return random rows with bounds (design 0 converged) and the same rows with a true area inside each bound."""
    bounded, true = [], []
    for i in range(n):
        area = rng.uniform(0.5, 1.0)
        width = rng.uniform(0.0, 0.08) * area
        mid = area + rng.uniform(-1.0, 1.0) * width
        feasible = bool(rng.random() > 0.1)
        base = {"index": i, "feasible": feasible, "reason": "" if feasible else "motion: x",
                "added_inertia": float(rng.choice([rng.normal(), 0.25])), "duration": float(rng.choice(
                    [rng.uniform(1, 2), 1.5])), "inertia_ratio": 1.0, "added_mass": 0.0}
        true.append(base | {"area": area, "area_error": 0.0})
        bounded.append(base | ({"area": area, "area_error": 0.0} if i == 0 else {"area": mid, "area_error": width}))
    return bounded, true


def _result(rows: list[dict]) -> SweepResult:
    space = parse_space({"vary": {"l1": [0.4, 0.6]}})
    full = [{**{k: math.nan for k in ("residual", "inertia_sum", "baseline_inertia_sum", "area_mesh", "b")},
             "l1": 0.5, **r} for r in rows]
    return SweepResult(space, 0, np.zeros((len(rows), 1)), full, (1.0, 1.0, 1.0), 1.0, 1, "test")


@pytest.mark.parametrize("seed", range(40))
def test_on_random_tables_refining_what_is_named_gives_the_fronts_of_the_true_areas(seed):
    """Random bounds with the true areas inside them (ties in added inertia and duration too): converging the
    designs refinements() names, round after round, leaves a table whose fronts, best designs and design 0's
    place are those of the true areas."""
    rng = np.random.default_rng(seed)
    rows, true = _random_table(rng, int(rng.integers(2, 60)))
    levels = ["converged"] + ["bounds"] * (len(rows) - 1)
    while todo := refinements(rows, levels, coarse=False):
        for i, level in todo.items():
            assert level == "converged" and levels[i] != "converged"
            rows[i], levels[i] = dict(true[i]), level
    assert _place(_result(rows)) == _place(_result(true))
