"""Tests of zrm_pin.spatial.search: the design search's ranking and the figure of the chosen design."""

from __future__ import annotations

import numpy as np

from zrm_pin.spatial.design import DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE
from zrm_pin.spatial.home import SIGMA_FLOOR
from zrm_pin.spatial.search import conditioning_map, rank, search


def test_the_default_design_ranks_first_around_it():
    """Searched with its runner-up axis and the next smaller scale, the default design comes first: it reaches
    every direction above the floor, while the smaller module 2 (less penalty) does not reach."""
    rows = search(axes=[DEFAULT_AXIS, (-1.0, 1.0, 0.0)], mounts=[DEFAULT_MOUNT], scales=[0.35, DEFAULT_SCALE])
    best = rows[0]
    assert np.allclose(best.design.axis, np.array(DEFAULT_AXIS) / np.linalg.norm(DEFAULT_AXIS))
    assert (best.design.mount, best.design.scale) == (DEFAULT_MOUNT, DEFAULT_SCALE)
    assert best.reaches and best.home.check.square >= SIGMA_FLOOR
    smaller = [c for c in rows if c.design.scale == 0.35]
    assert smaller and not any(c.reaches for c in smaller)
    assert all(c.design.added_mass < best.design.added_mass for c in smaller)
    assert rank(reversed(rows)) == rank(rows)


def test_the_conditioning_map_is_of_admissible_reaction_free_configurations(arm):
    """The map's tips surround home in 3-D and its singular values are positive."""
    tips, sigma = conditioning_map(arm.design, arm.home.q, n=300)
    assert len(tips) > 50 and np.all(sigma > 0)
    spread = tips.max(axis=0) - tips.min(axis=0)
    assert np.all(spread > 0.05)


def test_the_axis_matters_at_the_default_scale():
    """At the default scale and mount, module 2's axis across link 9 (0, 1, 0) leaves some 0.1 m lines
    inadmissible, the default axis none; each axis's conditioning map still spans a 3-D region."""
    from zrm_pin.spatial.search import evaluate

    across = evaluate((0.0, 1.0, 0.0), DEFAULT_MOUNT, DEFAULT_SCALE)
    default = evaluate(DEFAULT_AXIS, DEFAULT_MOUNT, DEFAULT_SCALE)
    assert default.reaches and not across.reaches
    assert across.home.check.admissible < default.home.check.admissible
    for c in (across, default):
        tips, sigma = conditioning_map(c.design, c.home.q, n=300)
        assert np.all(tips.max(axis=0) - tips.min(axis=0) > 0.05) and np.all(sigma > 0)
