"""Tests of zrm_pin.rebalancing: lumping, counter-masses, moved CMs, the penalty, the re-balanced arm."""

from __future__ import annotations

import itertools
import json
from dataclasses import replace

import numpy as np
import pytest

import zrm_pin
from zrm_pin import TABLE_I, Arm, ParamsError, analytic
from zrm_pin.cases import build_case
from zrm_pin.model.design import balance_residual, balance_system
from zrm_pin.model.hardware import Payload
from zrm_pin.model.robot import check_balance
from zrm_pin.rebalancing import (
    CounterMass,
    default_counter_masses,
    format_rebalanced,
    loaded_params,
    lump,
    rebalance,
)

from .conftest import random_params

A, B = (0.50, 0.50), (0.55, 0.90)


def _loaded(mass: float = 0.5, offset: float = 0.0, inertia: float = 0.0) -> Arm:
    """Return the exact design carrying a payload on link 9's line."""
    return Arm.exact().with_payload(Payload(mass, inertia, (offset, 0.0)))


def _random_payload(rng: np.random.Generator) -> Payload:
    """Return a payload on link 9's line: 0.05..2 kg, an offset of -0.2..0.25 m from E."""
    return Payload(float(rng.uniform(0.05, 2.0)), float(rng.uniform(0.0, 0.01)), (float(rng.uniform(-0.2, 0.25)), 0.0))


def _assert_one_line(exc: pytest.ExceptionInfo[ParamsError]) -> str:
    """Return the error's message after checking it is one line without Python reprs."""
    text = str(exc.value)
    assert "\n" not in text and "np." not in text and "None" not in text
    return text


# --------------------------------------------------------------------------- equivalent link parameters
def test_lumping_is_the_parallel_axis_theorem_at_every_point():
    """A lumped link has the mass, first moment and inertia about any point of its line of link plus bodies."""
    rng = np.random.default_rng(11)
    for _ in range(40):
        p = random_params(rng)
        bodies = [(int(rng.integers(1, 10)), float(rng.uniform(-0.5, 0.5)), float(rng.uniform(0, 3)),
                   float(rng.uniform(0, 0.05))) for _ in range(rng.integers(1, 5))]
        q = lump(p, bodies)
        for i in range(9):
            mine = [b for b in bodies if b[0] == i + 1]
            mass = p.m[i] + sum(b[2] for b in mine)
            moment = p.m[i] * p.lc[i] + sum(b[2] * b[1] for b in mine)
            assert q.m[i] == pytest.approx(mass, rel=1e-13)
            assert q.m[i] * q.lc[i] == pytest.approx(moment, rel=1e-12, abs=1e-14)
            for a in rng.uniform(-1, 1, 3):
                about = p.I[i] + p.m[i] * (p.lc[i] - a) ** 2 + sum(b[3] + b[2] * (b[1] - a) ** 2 for b in mine)
                assert q.I[i] + q.m[i] * (q.lc[i] - a) ** 2 == pytest.approx(about, rel=1e-12)


def test_loaded_params_have_the_dynamics_of_the_payload_as_a_point_on_link_9():
    """The equivalent links give the torques and H of the analytic payload model (Newton on the payload's CM)."""
    rng = np.random.default_rng(12)
    for _ in range(30):
        p, pay = random_params(rng), _random_payload(rng)
        loaded = loaded_params(p, pay)
        for _ in range(5):
            q, qd, qdd = rng.uniform(-np.pi, np.pi, 3), rng.normal(size=3), rng.normal(size=3)
            np.testing.assert_allclose(analytic.mass_matrix(loaded, q), analytic.mass_matrix(p, q, pay),
                                       rtol=1e-12, atol=1e-13)
            np.testing.assert_allclose(analytic.inverse_dynamics(loaded, q, qd, qdd),
                                       analytic.inverse_dynamics(p, q, qd, qdd, pay), rtol=1e-11, atol=1e-11)


def test_payload_off_link_9_line_is_refused():
    """A payload offset perpendicular to link 9 is refused in one line that names it, by lumping and re-balancing."""
    pay = Payload(0.5, 0.0, (0.0, 0.02))
    with pytest.raises(ParamsError, match=r"offset\[1\] = 0.02 m") as exc:
        loaded_params(TABLE_I, pay)
    _assert_one_line(exc)
    with pytest.raises(ParamsError, match="off link 9's line"):
        rebalance(Arm.exact().with_payload(pay))


# --------------------------------------------------------------------------- counter-masses
def test_default_counter_masses_are_the_lever_rule_of_the_parallelogram_chain():
    """On the exact design the masses at W, R and behind O are those of the lever rule about S, P and O."""
    rng = np.random.default_rng(13)
    exact = Arm.exact()
    l1, l2, l3, _, l5, _, _, _, l9 = exact.params.l
    for _ in range(10):
        pay = _random_payload(rng)
        r = rebalance(exact.with_payload(pay))
        places = default_counter_masses(exact.params)
        assert r.counter_masses == places
        s = l9 - pay.offset[0]  # the payload's distance from S
        at_w = pay.mass * s / l3  # E and W balance about S
        at_r = (pay.mass + at_w) * l5 / l2  # S and R balance about P
        behind_o = (pay.mass + at_w + at_r) * l1 / -places[2].position  # P and link 1's tail balance about O
        np.testing.assert_allclose(r.masses, [at_w, at_r, behind_o, 0.0, 0.0], rtol=1e-12, atol=1e-12)


def test_counter_masses_make_h_constant_diagonal_and_fix_the_cm():
    """After re-balancing, the analytic model with the payload has a constant diagonal H and the CM at O."""
    rng = np.random.default_rng(14)
    for _ in range(10):
        pay = _random_payload(rng)
        r = rebalance(_loaded().with_payload(pay))
        assert min(r.masses) >= 0.0
        assert np.abs(r.residual_after).max() < 1e-12
        H0 = analytic.mass_matrix(r.params, np.zeros(3), pay)
        total = sum(r.params.m) + pay.mass
        for q in rng.uniform(-np.pi, np.pi, (20, 3)):
            H = analytic.mass_matrix(r.params, q, pay)
            assert np.abs(H - np.diag(np.diag(H0))).max() < 1e-12
            cm = analytic.links_center_of_mass(r.params, q) * sum(r.params.m) + analytic.payload_point(
                r.params, pay, q) * pay.mass
            assert np.abs(cm / total).max() < 1e-13


def test_least_added_mass_when_places_are_many():
    """With more places than conditions, no basic solution of Eq. (10) with masses >= 0 adds less mass."""
    arm = _loaded(0.5, 0.05)
    p, pay = arm.params, arm.payload
    l1, l2, l3, _, l5, _, _, _, l9 = p.l
    places = [CounterMass(9, -l3), CounterMass(8, l5), CounterMass(5, -l2), CounterMass(4, l1), CounterMass(5, l5),
              CounterMass(7, l3), CounterMass(6, l1), CounterMass(1, -0.22), CounterMass(1, -0.3),
              CounterMass(2, -0.11), CounterMass(3, -0.16), CounterMass(9, -0.1)]
    r = rebalance(arm, counter_masses=places)
    res0 = balance_residual(loaded_params(p, pay))
    J = np.array([balance_residual(loaded_params(lump(p, [(c.link, c.position, 1.0, 0.0)]), pay)) - res0
                  for c in places]).T
    best = np.inf
    for basis in itertools.combinations(range(len(places)), np.linalg.matrix_rank(J)):
        Jb = J[:, basis]
        c = np.linalg.lstsq(Jb, -res0, rcond=None)[0]
        if np.abs(Jb @ c + res0).max() < 1e-10 and c.min() >= -1e-12:
            best = min(best, float(c.sum()))
    assert np.isfinite(best)
    assert r.added_mass <= best + 1e-9
    assert np.abs(r.residual_after).max() < 1e-12


def test_counter_masses_that_cannot_balance_name_the_condition():
    """Counter-masses that cannot meet Eq. (10) raise one line naming the unmet conditions and what to allow."""
    arm = _loaded()
    # a mass on link 1, 2 or 3 lies on one e(q_i) only: it touches no coupling h_ij
    with pytest.raises(ParamsError) as exc:
        rebalance(arm, counter_masses=[(1, -0.2), (2, -0.1), (3, -0.1)])
    text = _assert_one_line(exc)
    for name in ("h12", "h13", "h23"):
        assert name in text
    assert "allow a counter-mass" in text
    # on link 9 between S and E a counter-mass adds to the payload's h23 instead of cancelling it
    with pytest.raises(ParamsError, match="h23") as exc:
        rebalance(arm, counter_masses=[(9, 0.1), (5, -0.18), (1, -0.22)])
    assert "negative masses" in _assert_one_line(exc)
    with pytest.raises(ParamsError, match="no counter-mass allowed touches it") as exc:
        rebalance(arm, counter_masses=[])
    _assert_one_line(exc)
    # Table I as printed misses Eq. (10) in a direction the default chain cannot undo
    with pytest.raises(ParamsError, match="make them exact first") as exc:
        rebalance(Arm.table_i().with_payload(Payload(0.5)))
    _assert_one_line(exc)


@pytest.mark.parametrize("bad", [[(0, 0.1)], [(10, 0.1)], [(True, 0.1)], [(1, float("nan"))], [(1, "0.1")],
                                 [(1, 1e7)], [(1,)], "link 1", [3.0], 5])
def test_bad_counter_masses_are_refused(bad):
    """Places that are not a link number 1..9 and a finite position [m] are refused in one line."""
    with pytest.raises(ParamsError) as exc:
        rebalance(_loaded(), counter_masses=bad)
    _assert_one_line(exc)


def test_no_payload_on_the_exact_design_needs_no_counter_mass():
    """The exact design without a payload is already balanced: every counter-mass is zero and nothing changes."""
    r = rebalance(Arm.exact())
    assert r.masses == (0.0,) * len(r.counter_masses)
    assert r.params == Arm.exact().params


# --------------------------------------------------------------------------- moved CMs
def test_moved_cms_restore_eq10_by_the_least_change():
    """Moving the allowed CMs meets Eq. (10) for the loaded arm, keeps the rest, and no other solution moves less."""
    arm = _loaded(0.5, 0.05, 0.002)
    p, pay = arm.params, arm.payload
    rng = np.random.default_rng(15)
    for movable in ([1, 2, 3, 4, 5, 6, 7, 8, 9], [1, 2, 3, 5, 8, 9], [2, 3, 4, 5, 6, 7, 8, 9]):
        r = rebalance(arm, movable=movable)
        assert r.params.m == p.m and r.params.I == p.I and r.added_mass == 0.0
        d = r.lc_change
        assert np.all(d[[i for i in range(9) if i + 1 not in movable]] == 0.0)
        assert np.abs(balance_residual(loaded_params(r.params, pay))).max() < 1e-12
        # the residual is affine in the movable links' own lc: its null space holds every other solution
        cols = [i - 1 for i in movable]
        J = np.array([balance_residual(loaded_params(replace(r.params, lc=tuple(np.add(r.params.lc, np.eye(9)[i]))),
                                                     pay)) - r.residual_after for i in cols]).T
        null = np.linalg.svd(J)[2][np.linalg.matrix_rank(J):]
        for _ in range(20):
            other = d[cols] + null.T @ rng.normal(scale=0.05, size=len(null))
            assert np.sum(other**2) >= np.sum(d[cols] ** 2) - 1e-14


def test_moved_cms_that_cannot_balance_name_the_condition():
    """Links whose CMs cannot meet Eq. (10) raise one line naming the untouched conditions and the links to allow."""
    A_, _ = balance_system(loaded_params(Arm.exact().params, Payload(0.5)))
    movable = [1, 2, 3]
    untouched = [k for k in range(6) if not np.any(A_[k, [i - 1 for i in movable]])]
    with pytest.raises(ParamsError, match="also let") as exc:
        rebalance(_loaded(), movable=movable)
    text = _assert_one_line(exc)
    names = ("g1", "g2", "g3", "h12", "h13", "h23")
    assert [n for n in names if n in text] == [names[k] for k in untouched]
    with pytest.raises(ParamsError, match="not both"):
        rebalance(_loaded(), counter_masses=[(9, -0.2)], movable=[9])
    with pytest.raises(ParamsError, match="twice"):
        rebalance(_loaded(), movable=[9, 9])


# --------------------------------------------------------------------------- the loaded arm's motion
def test_rebalanced_arm_moves_without_reaction_and_the_unloaded_one_does_not():
    """The paper's motion reacts with a 0.5 kg payload, not after re-balancing (planned and simulated), and
    again without the payload."""
    loaded = _loaded(0.5)
    m = zrm_pin.motion.plan(loaded, A, B).summary()
    assert m["reactionless"] is False and m["peak_base_moment"] > 1e-3
    r = rebalance(loaded)
    planned = zrm_pin.motion.plan(r.arm, A, B).summary()
    assert planned["reactionless"] is True and planned["peak_base_moment"] <= 1e-9
    run = zrm_pin.simulate(r.arm, build_case("reactionless", r.arm, b=None).trajectory).summary()
    assert run["peak_base_moment"] <= 1e-9
    unloaded = zrm_pin.motion.plan(r.arm.with_payload(None), A, B).summary()
    assert unloaded["reactionless"] is False and unloaded["peak_base_moment"] > 1e-3


def test_pinocchio_confirms_the_rebalanced_loaded_arm():
    """CRBA and the CM of the loaded Pinocchio model: H constant and diagonal, CM at O, after either way only."""
    for arm in (_loaded(0.5), _loaded(1.2, -0.1, 0.003)):
        before = check_balance(arm.robot, 50)
        assert before["max_off_diagonal"] > 1e-3 and before["max_cm_offset"] > 1e-3
        for r in (rebalance(arm), rebalance(arm, movable=range(1, 10))):
            c = check_balance(r.arm.robot, 300, seed=1)
            assert c["max_off_diagonal"] < 1e-12 and c["max_diagonal_change"] < 1e-12
            assert c["max_gravity_torque"] < 1e-11 and c["max_cm_offset"] < 1e-13


def test_penalty_figures_agree_with_pinocchio_and_the_analytic_model():
    """The penalty's mass and h_ii sums are Pinocchio's, its torques the analytic inverse dynamics of the motion."""
    r = rebalance(_loaded(0.5, 0.02, 0.001))
    pen = r.penalty()
    assert pen["added_mass"] == pytest.approx(r.arm.robot.mass - r.original.robot.mass, rel=1e-12)
    for arm, key in ((r.original, "h_sum_before"), (r.arm, "h_sum_after")):
        H = arm.robot.mass_matrix(np.array([0.3, 2.0, -1.1]))
        assert pen[key] == pytest.approx(np.trace(H), rel=1e-12)
    assert pen["h_ratio"] > 1.0
    for arm, suffix in ((r.original, "before"), (r.arm, "after")):
        m = zrm_pin.motion.plan(arm, A, B)
        tau = np.array([analytic.inverse_dynamics(arm.params, q, qd, qdd, arm.payload)
                        for q, qd, qdd in zip(m.q, m.qd, m.qdd, strict=True)])
        np.testing.assert_allclose(pen[f"peak_torque_{suffix}"], np.abs(tau).max(axis=0), rtol=1e-9)
    assert pen["reactionless_before"] is False and pen["reactionless_after"] is True


def test_summary_is_json_and_the_written_file_carries_the_payload(tmp_path):
    """The summary serialises; the written file reads back as the re-balanced loaded arm, balanced."""
    r = rebalance(_loaded(0.5))
    s = r.summary(n=50)
    json.dumps(s)
    assert sum(c["mass"] for c in s["counter_masses"]) == pytest.approx(s["penalty"]["added_mass"])
    text = format_rebalanced(s)
    assert all(name in text for name in s["conditions"])
    path = tmp_path / "rb.toml"
    r.write_params(path)
    back = Arm.from_file(path)
    assert back.params == r.params and back.payload == r.payload
    assert np.abs(balance_residual(loaded_params(back.params, back.payload))).max() < 1e-12
    assert np.abs(balance_residual(back.params)).max() > 1e-3


def test_the_printed_check_states_gravity_at_the_arms_g():
    """The re-balanced check's gravity torque is that of the arm's g (linear in g); in space it is zero and said so."""
    on_earth = rebalance(_loaded()).summary(n=20)
    c = on_earth["check"]
    assert c["g"] == 9.81 and c["max_gravity_torque_at_g"] == c["max_gravity_torque"]
    assert "at g = 9.81 m/s^2" in format_rebalanced(on_earth)
    space = rebalance(Arm.exact().without_gravity().with_payload(Payload(0.5))).summary(n=20)
    c = space["check"]
    assert c["g"] == 0.0 and c["max_gravity_torque_at_g"] == 0.0 < c["max_gravity_torque"]
    assert "max |G| 0 N m at g = 0 m/s^2 (zero by construction" in format_rebalanced(space)


@pytest.mark.parametrize("seed", range(4))
def test_a_payload_beyond_what_link_9_can_carry_is_refused_naming_the_payload(seed):
    """A payload whose mass (or inertia) with link 9's own passes the bound of a link is refused naming the payload
    and the most it may be (MAX_MAGNITUDE less link 9's own), not the lumped m9; one at that most is lumped."""
    from zrm_pin.model.parameters import MAX_MAGNITUDE, shown_exactly

    p = random_params(np.random.default_rng(seed))
    most_mass, most_inertia = MAX_MAGNITUDE - p.m[8], MAX_MAGNITUDE - p.I[8]
    for payload, field, most in ((Payload(np.nextafter(most_mass, np.inf)), "payload.mass", most_mass),
                                 (Payload(1.0, min(MAX_MAGNITUDE, 2 * most_inertia)), "payload.inertia", most_inertia)):
        with pytest.raises(ParamsError) as info:
            loaded_params(p, payload)
        message = str(info.value)
        assert info.value.field == field and message.startswith(field) and "m9 =" not in message, message
        assert f"at most {shown_exactly(most)} " in message, message
    assert loaded_params(p, Payload(most_mass, offset=(0.0, 0.0))).m[8] == pytest.approx(MAX_MAGNITUDE, rel=1e-15)


def test_the_design_command_names_the_payload_bound(capsys):
    """`zrm design --payload 1e6` is refused in one line naming payload.mass and the most link 9 can carry, not m9."""
    from zrm_pin.cli import main
    from zrm_pin.model.parameters import MAX_MAGNITUDE, shown_exactly

    assert main(["design", "--payload", "1e6"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("zrm: error: payload.mass = 1e+06 kg") and err.count("\n") == 1, err
    assert f"at most {shown_exactly(MAX_MAGNITUDE - TABLE_I.m[8])} kg" in err and "m9 =" not in err, err


# --------------------------------------------------------------------------- placed freely, from scratch
def test_moved_cms_from_scratch_are_the_least_own_first_moments():
    """Moved CMs from scratch meet the loaded Eq. (10) to rounding and have the least sum m_i lc_i^2 of the links'
    own CMs: no step along the loaded system's null space (random directions) lowers it."""
    arm = _loaded(0.7, 0.05)
    r = rebalance(arm, movable=range(1, 10), scratch=True)
    assert np.abs(r.residual_after).max() <= 1e-12 and r.added_mass == 0
    m = np.asarray(arm.params.m)
    lc = np.asarray(r.params.lc)
    cost = float(m @ lc**2)
    mp, s = 0.7, arm.params.l[8] - 0.05
    rng = np.random.default_rng(3)
    for _ in range(30):
        d = rng.normal(size=9)
        for t in (1e-3, 1e-1):
            trial = replace(r.params, lc=tuple(lc + t * d))
            A_, r_ = balance_system(loaded_params(trial, arm.payload))
            # project the step back onto the loaded Eq. (10) (linear in the own lc: link 9's column scaled)
            scale = np.ones(9)
            scale[8] = arm.params.m[8] / (arm.params.m[8] + mp)
            Aown = A_ * scale
            x = lc + t * d
            x -= np.linalg.pinv(Aown) @ (Aown @ x - (r_ - A_[:, 8] * mp * s / (arm.params.m[8] + mp)))
            assert float(m @ x**2) >= cost - 1e-12
    assert cost < float(m @ np.asarray(rebalance(arm, movable=range(1, 10)).params.lc) ** 2)


def test_rebalance_takes_one_way_and_free_options_need_an_objective():
    """Fixed places, an objective and moved CMs are exclusive; the free placement's options without an objective are
    refused in one line naming the fix."""
    arm = _loaded()
    with pytest.raises(ParamsError, match="not both movable and objective") as exc:
        rebalance(arm, objective="least-mass", movable=[1, 2, 3])
    _assert_one_line(exc)
    for key, value in (("counter_mass_links", (1, 5, 9)), ("mass_budget", 5.0), ("reach", [(-0.1, 0.1)])):
        with pytest.raises(ParamsError, match=f"{key} places counter-masses freely; give objective") as exc:
            rebalance(arm, **{key: value})
        _assert_one_line(exc)


def test_placed_freely_reports_its_objective_and_the_fixed_places():
    """A free placement's summary has the added mass (the sum of its counter-masses), the optimisation solved and the
    fixed places on the same links compared (more mass there); its text says what to build and compares both."""
    r = rebalance(_loaded(), objective="least-mass")
    s = r.summary(n=10)
    assert s["added_mass"] == pytest.approx(sum(c["mass"] for c in s["counter_masses"]), rel=1e-12)
    assert s["objective"] == "least-mass" and "linear program" in s["statement"]
    fixed = rebalance(_loaded())
    assert s["fixed_places"]["added_mass"] == pytest.approx(fixed.added_mass, rel=1e-12)
    assert fixed.added_mass > s["added_mass"]
    text = format_rebalanced(s)
    assert "what to build" in text and f"added mass {fixed.added_mass:.4f} kg" in text
    assert rebalance(_loaded()).summary(n=10)["fixed_places"] is None
