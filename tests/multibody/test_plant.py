"""Tests of zrm_pin.multibody.plant: the computed torque realises the acceleration it is computed for, and its
metric is the slope of the effort, on held and free bases, open and closed chains."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from zrm_pin.multibody import Multibody, robot_urdf
from zrm_pin.multibody.plant import Plant
from zrm_pin.multibody.simulate import BAUMGARTE

ROOT = Path(__file__).resolve().parents[2]

#: The Panda's seven arm joints, and a configuration away from its limits [rad].
PANDA = tuple(f"panda_joint{k}" for k in range(1, 8))
Q_PANDA = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8])

#: A spacecraft: mass [kg] and diagonal inertia [kg m^2].
SPACECRAFT = {"base_mass": 100.0, "base_inertia": (10.0, 12.0, 8.0)}


def _arm(kind: str, base: str) -> tuple[Multibody, np.ndarray]:
    """An open arm (the Panda) or the planar closed chain (urdf/zrm.urdf), on a held or free base, gravity off on
    a free one, and a configuration of its moving joints."""
    if kind == "open":
        body = Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base=base, gravity=base == "fixed",
                                   **SPACECRAFT)
        return body, Q_PANDA
    body = Multibody.from_urdf(ROOT / "urdf" / "zrm.urdf", joints=("j1", "j2", "j3"), base=base,
                               gravity=base == "fixed", **SPACECRAFT)
    return body, body.moving_values(body.reference) + np.array([0.1, -0.05, 0.08])


def _state(plant: Plant, qm: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A plant state at the moving joints ``qm``, the moving rates random, the passive ones following them; a free
    base turning and moving too."""
    body = plant.body
    q = body.configuration(qm)
    v = np.zeros(body.model.nv)
    v[6:] = body.velocity_map(q) @ rng.normal(size=body.nm)
    if plant.floating:
        v[:6] = rng.normal(size=6) * 0.1
        return q, v
    return q[7:], v[6:]


@pytest.mark.parametrize("kind", ["open", "closed"])
@pytest.mark.parametrize("base", ["fixed", "floating"])
def test_computed_torque_realises_the_commanded_acceleration(kind, base):
    """The plant's dynamics under the computed torque for a moving acceleration give that acceleration back (to
    1e-8 of its size), the closures and a free base moving as the rigid model says."""
    rng = np.random.default_rng(1)
    body, qm = _arm(kind, base)
    plant = Plant(body, BAUMGARTE)
    for _ in range(3):
        x, v = _state(plant, qm, rng)
        a = rng.normal(size=body.nm)
        got = plant.acceleration(x, v, plant.torque(x, v, a))[plant.mv]
        assert np.abs(got - a).max() <= 1e-8 * np.abs(a).max()


@pytest.mark.parametrize("kind", ["open", "closed"])
def test_the_metric_is_the_slope_of_the_effort_and_a_free_base_lowers_it(kind):
    """``effort(a + d) - effort(a)`` is ``metric() d`` (to 1e-10), the metric is symmetric positive definite, and
    on a free base it is below the held base's (their difference positive semidefinite: the base gives way)."""
    rng = np.random.default_rng(2)
    metrics = {}
    for base in ("fixed", "floating"):
        body, qm = _arm(kind, base)
        plant = Plant(body, BAUMGARTE)
        q = body.configuration(qm)
        x, v = (q, np.zeros(body.model.nv)) if plant.floating else (q[7:], np.zeros(body.model.nv - 6))
        reduced = plant.reduced(x, v)
        H = reduced.metric()
        a, d = rng.normal(size=body.nm), rng.normal(size=body.nm)
        slope = reduced.effort(a + d) - reduced.effort(a)
        assert np.abs(slope - H @ d).max() <= 1e-10 * np.abs(H @ d).max()
        assert np.allclose(H, H.T, rtol=0, atol=1e-12 * np.abs(H).max())
        assert np.linalg.eigvalsh(H).min() > 0
        metrics[base] = H
    gap = np.linalg.eigvalsh(metrics["fixed"] - metrics["floating"])
    assert gap.min() >= -1e-12 * np.abs(metrics["fixed"]).max()
    assert gap.max() > 0


def test_moving_values_read_back_the_configuration():
    """The moving joints' values of a plant configuration are those it was built at."""
    body, qm = _arm("closed", "fixed")
    plant = Plant(body, BAUMGARTE)
    assert np.abs(plant.moving(body.configuration(qm)[7:]) - qm).max() <= 1e-12
