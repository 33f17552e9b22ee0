"""Tests of zrm_pin.model.hardware: payloads, motors and friction are checked where they are made."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from zrm_pin import ParamsError
from zrm_pin.model.hardware import MAX_HARDWARE, CounterMassBody, Friction, Motors, Payload, hardware_of

from ..conftest import PROPERTY

#: Bad values and what the message says (a field that takes one number for all says "not a list" of text).
_BAD_NUMBERS = [(-1.0, "must be >(=)? 0"), (math.nan, "not finite"), (math.inf, "not finite"),
                (-math.inf, "not finite"), ("1.5", "not a (number|list)"), (True, "not a (number|list)"),
                (None, "not a (number|list)"), (1j, "not a (number|list)"), (2 * MAX_HARDWARE, "above"),
                (10**400, "above")]


def _one_line(exc: pytest.ExceptionInfo[ParamsError]) -> str:
    text = str(exc.value)
    assert "\n" not in text and "np." not in text and len(text) < 200, text
    return text


@pytest.mark.parametrize(("value", "pattern"), _BAD_NUMBERS)
@pytest.mark.parametrize("make", [
    lambda v: Payload(v), lambda v: Payload(1.0, inertia=v), lambda v: Motors(rotor_inertia=v),
    lambda v: Motors(gear_ratio=[1.0, v, 1.0]), lambda v: Friction(coulomb=v),
    lambda v: Friction(viscous=[0.0] * 8 + [v]),
], ids=["payload.mass", "payload.inertia", "rotor_inertia", "gear_ratio", "coulomb", "viscous"])
def test_bad_values_are_refused_in_one_line(make, value, pattern):
    """A negative, non-finite, non-numeric or huge payload, rotor, gear or friction value is one line naming it."""
    with pytest.raises(ParamsError, match=pattern) as exc:
        make(value)
    field = exc.value.field
    assert field.split(".")[0] in ("payload", "motors", "friction") and field in _one_line(exc)


@pytest.mark.parametrize(("make", "pattern"), [
    (lambda: Motors(gear_ratio=0), r"gear_ratio\[0\] = 0 must be > 0"),
    (lambda: Motors(rotor_inertia=[1e-4, 1e-4]), "has 2 values; give 3"),
    (lambda: Friction(coulomb=[0.1] * 10), "more than 9 values"),
    (lambda: Friction(viscous="fast"), "not a list"),
    (lambda: Payload(1.0, offset=(0.1,)), "has 1 value; give a pair"),
    (lambda: Payload(1.0, offset=(0.1, math.nan)), r"offset\[1\] = nan is not finite"),
    (lambda: Payload(1.0, offset=(-2 * MAX_HARDWARE, 0.0)), r"offset\[0\] .* beyond"),
    (lambda: Payload(1.0, offset=0.1), "not a list"),
    (lambda: Motors(rotor_inertia=iter(lambda: 1.0, None)), "more than 3 values"),  # endless: not read whole
])
def test_bad_shapes_are_refused_in_one_line(make, pattern):
    """Wrong counts, text for a list, a zero gear ratio and bad offsets are refused, each in one line."""
    with pytest.raises(ParamsError, match=pattern) as exc:
        make()
    _one_line(exc)


def test_a_single_number_applies_to_every_motor_and_joint():
    """One rotor inertia, gear ratio or friction coefficient stands for all; numpy numbers are taken as floats."""
    m = Motors(np.float64(1e-4), np.int64(50))
    assert m.rotor_inertia == (1e-4,) * 3 and m.gear_ratio == (50.0,) * 3
    assert all(type(v) is float for v in m.rotor_inertia + m.gear_ratio)
    f = Friction(0.2, 0.0)
    assert f.coulomb == (0.2,) * 9 and f.viscous == (0.0,) * 9 and not f.is_zero and Friction().is_zero
    assert Payload(0.5, offset=np.array([0.1, -0.2])).offset == (0.1, -0.2)


def test_rotor_terms_scale_apart_with_the_gear_ratio():
    """The reflected inertia is J N^2, the momentum gain J N: doubling N doubles one and quadruples the other."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        J, N = rng.uniform(0, 1e-3, 3), rng.uniform(0.5, 100, 3)
        one, two = Motors(tuple(J), tuple(N)), Motors(tuple(J), tuple(2 * N))
        np.testing.assert_allclose(two.momentum_gain, 2 * np.array(one.momentum_gain), rtol=1e-15)
        np.testing.assert_allclose(two.reflected_inertia, 4 * np.array(one.reflected_inertia), rtol=1e-15)
        np.testing.assert_allclose(one.reflected_inertia, np.array(one.momentum_gain) * N, rtol=1e-15)


def test_hardware_that_changes_nothing_is_the_ideal_arm():
    """A payload of zero mass and inertia and rotors of zero inertia become None; wrong types are refused."""
    assert hardware_of(Payload(0.0, offset=(0.3, 0.1)), Motors(0.0, 50.0)) == (None, None)
    p, m = Payload(0.0, inertia=1e-3), Motors([0.0, 1e-5, 0.0])
    assert hardware_of(p, m) == (p, m)
    with pytest.raises(ParamsError, match="not a Payload") as exc:
        hardware_of(0.5, None)
    _one_line(exc)
    with pytest.raises(ParamsError, match="not a Motors"):
        hardware_of(None, Friction())


def test_tables_round_trip_through_their_dicts():
    """Each object rebuilt from its file table (as_dict) is equal to it."""
    rng = np.random.default_rng(8)
    for _ in range(20):
        p = Payload(*rng.uniform(0, 2, 2), offset=tuple(rng.normal(size=2)))
        m = Motors(tuple(rng.uniform(0, 1e-3, 3)), tuple(rng.uniform(0.1, 100, 3)))
        f = Friction(tuple(rng.uniform(0, 1, 9)), tuple(rng.uniform(0, 1, 9)))
        for obj in (p, m, f):
            assert type(obj)(**obj.as_dict()) == obj


@PROPERTY
@given(st.text(min_size=0, max_size=12), st.sampled_from([chr(c) for c in (*range(0, 32), 127, *range(0x80, 0xA0))]
                                                         + ["\u2028", "\u202e"]), st.integers(0, 12))
def test_a_floating_base_name_with_a_control_character_is_refused_escaped(text, control, at):
    """A base name holding a control (non-printable) character anywhere is refused in one line that shows it escaped
    (no raw control character reaches a terminal); a printable name is kept as given."""
    from zrm_pin.model.hardware import FloatingBase

    name = text[:at] + control + text[at:]
    with pytest.raises(ParamsError) as exc:
        FloatingBase(100.0, 10.0, (0.0, 0.0), name)
    message = _one_line(exc)
    assert message.startswith("base.name = ") and "printable" in message and message.isprintable(), message
    printable = "".join(c for c in text if c.isprintable())
    assert FloatingBase(100.0, 10.0, (0.0, 0.0), printable).name == printable


@pytest.mark.parametrize(("make", "pattern"), [
    (lambda: CounterMassBody(0, 1.0, 0.1), "counter_mass.link = 0 is not a link"),
    (lambda: CounterMassBody(True, 1.0, 0.1), "counter_mass.link = true is not a link"),
    (lambda: CounterMassBody(1, 0.0, 0.1), r"counter_mass.mass = 0(\.0)? must be > 0"),
    (lambda: CounterMassBody(1, -1.0, 0.1), "counter_mass.mass = -1(\\.0)? must be > 0"),
    (lambda: CounterMassBody(1, 1.0, math.nan), "counter_mass.position = nan is not finite"),
    (lambda: CounterMassBody(1, 1.0, 2 * MAX_HARDWARE), "counter_mass.position .* beyond"),
    (lambda: CounterMassBody(1, 1.0, 0.1, -1e-3), "counter_mass.inertia = -0.001 must be >= 0"),
])
def test_bad_counter_masses_are_refused_in_one_line(make, pattern):
    """A counter-mass on no link, of no or negative mass, at a non-finite or huge place, or with a negative inertia
    is one line naming the field and the fix."""
    with pytest.raises(ParamsError, match=pattern) as exc:
        make()
    assert "give" in _one_line(exc)


def test_a_counter_mass_is_the_body_lump_takes():
    """A counter-mass's body is (link, position, mass, inertia), its entry the same values by name."""
    c = CounterMassBody(np.int64(5), 1.25, -0.46, 2e-3)
    assert c.body() == (5, -0.46, 1.25, 2e-3) and type(c.link) is int
    assert c.as_dict() == {"link": 5, "mass": 1.25, "position": -0.46, "inertia": 2e-3}
