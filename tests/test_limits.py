"""Tests of zrm_pin.limits: the relative angles and the joint limits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from zrm_pin.errors import PlanningError
from zrm_pin.limits import Limits, angles_from_relative, distance_to_multiple, relative_angles


def test_relative_angles_round_trip():
    """angles_from_relative inverts relative_angles (Eq. 15)."""
    q = angles_from_relative(0.3, 1.2, 2.5)
    a1, a2 = relative_angles(q)
    assert (float(a1), float(a2)) == pytest.approx((1.2, 2.5), abs=1e-15)
    assert q[0] == 0.3


def test_limits_admit_checks_singularities():
    """Limits.admits rejects poses near any flat parallelogram, including alpha2 = pi."""
    wide = Limits(alpha1=(0.0, 2 * math.pi), alpha2=(0.0, 2 * math.pi), margin=0.1)
    good = angles_from_relative(0.0, 2.0, 2.0)
    assert wide.admits(good)
    assert not wide.admits(angles_from_relative(0.0, 2.0, math.pi))  # P-U-W-S flat, link 9 in line with 5
    assert not wide.admits(angles_from_relative(0.0, math.pi - 0.05, 2.0))  # O-P-R-Q
    assert not wide.admits(angles_from_relative(0.0, 1.0, math.pi - 1.0 + 0.05))  # O-P-U-T
    qs = angles_from_relative(np.zeros(3), np.array([2.0, 2.0, 1.1]), np.array([2.0, math.pi, 2.0]))
    assert wide.admits(qs).tolist() == [True, False, False]


def test_the_breach_names_the_first_limit_broken_with_its_value_and_bounds():
    """On random configurations Limits.breach is None exactly where admits holds; otherwise it names the relative
    angle or the parallelogram broken, its value lies outside its bounds, and violation says the same in words."""
    boxed = Limits(alpha1=(0.3, 2.8), alpha2=(0.5, 2.6), margin=0.15)  # the bands lie outside the box
    wide = Limits(alpha1=(0.0, 2 * math.pi), alpha2=(0.0, 2 * math.pi), margin=0.15)  # the bands only
    rng = np.random.default_rng(7)
    seen = set()
    for lim, q in [(lim, q) for lim in (boxed, wide) for q in rng.uniform(-2 * math.pi, 2 * math.pi, (1000, 3))]:
        breach = lim.breach(q)
        assert (breach is None) == bool(lim.admits(q))
        assert lim.violation(q) == (None if breach is None else breach.text)
        if breach is None:
            continue
        seen.add(breach.joint)
        assert not breach.lower <= breach.value <= breach.upper, breach
        a1, a2 = (float(v) for v in relative_angles(q, wrap=True))
        if breach.joint.startswith("alpha"):
            assert (breach.value, (breach.lower, breach.upper)) == {"alpha1": (a1, lim.alpha1),
                                                                     "alpha2": (a2, lim.alpha2)}[breach.joint]
            assert breach.text.startswith(f"{breach.joint} = {breach.value:.4f} ")
        else:
            angle = {"O-P-R-Q": a1, "P-U-W-S": a2, "O-P-U-T": a1 + a2}[breach.joint]
            assert min(breach.value, math.pi - breach.value) == pytest.approx(
                float(distance_to_multiple(angle, math.pi)), abs=1e-12)
            assert (breach.lower, breach.upper) == pytest.approx((lim.margin, math.pi - lim.margin))
            assert breach.text == f"parallelogram {breach.joint} within the margin of flat"
    assert seen == {"alpha1", "alpha2", "O-P-R-Q", "P-U-W-S", "O-P-U-T"}


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"alpha1": (2.0, 1.0)}, "alpha1"),
        ({"alpha2": (0.1, float("nan"))}, "alpha2"),
        ({"alpha1": (-0.5, 1.0)}, "alpha1"),
        ({"alpha2": (0.5, 7.0)}, "alpha2"),
        ({"margin": -0.1}, "margin"),
        ({"alpha1": (3.1, 3.14), "margin": 0.1}, "no admissible pose"),
    ],
)
def test_bad_limits_raise(kwargs, needle):
    """Invalid limits raise PlanningError naming the field or the empty result."""
    with pytest.raises(PlanningError, match=needle):
        Limits(**kwargs)


def test_limit_errors_show_numbers_with_units_not_reprs():
    """Bad limits given as numpy numbers are reported as plain numbers with their unit, never as Python reprs."""
    for kwargs in ({"alpha1": (np.float64(2.0), np.float64(1.0))}, {"margin": np.float64(2.0)},
                   {"alpha2": (np.float64(0.5), np.float64(7.0))}, {"alpha1": (3.1, 3.14)}):
        with pytest.raises(PlanningError) as err:
            Limits(**kwargs)
        text = str(err.value)
        assert "np." not in text and "float64" not in text and "rad" in text and "\n" not in text


def test_limits_refuse_text_complex_and_nan_wherever_they_enter():
    """Text, complex and NaN are refused by the fields (also through dataclasses.replace) and by every method,
    with the argument named; NaN never comes back as an answer."""
    import dataclasses

    for kwargs, needle in [({"alpha1": ("0.2", "2.9")}, "Limits.alpha1"), ({"alpha2": (0.2, 2.9j)}, "complex"),
                           ({"margin": "0.1"}, "Limits.margin"), ({"margin": [0.1, 0.2]}, "one number")]:
        with pytest.raises(PlanningError, match=needle):
            Limits(**kwargs)
    with pytest.raises(PlanningError, match="Limits.margin = nan"):
        dataclasses.replace(Limits(), margin=math.nan)
    lim = Limits()
    with pytest.raises(PlanningError, match=r"alpha2\[1\] = nan is not finite"):
        lim.slack_relative([1.0, 1.0], [1.0, math.nan])
    with pytest.raises(PlanningError, match=r"q\[0, 2\] = nan"):
        lim.admits(np.array([[0.0, 1.0, math.nan]]))
    with pytest.raises(PlanningError, match="shape 2 x 3; give one configuration"):
        lim.violation(np.zeros((2, 3)))
    with pytest.raises(PlanningError, match="shapes do not fit together"):
        angles_from_relative(np.zeros(2), np.zeros(3), 1.0)
