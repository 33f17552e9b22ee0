"""What the tests of the spatial arm share: the default arm, designed and homed once."""

from __future__ import annotations

import numpy as np
import pytest

from zrm_pin.spatial.arm import SpatialArm, spatial_arm


@pytest.fixture(scope="session")
def arm() -> SpatialArm:
    """The default spatial arm (the design search's best) and its home."""
    return spatial_arm()


def near_home(arm: SpatialArm, n: int, spread: float = 0.3, seed: int = 0) -> np.ndarray:
    """Return ``n`` motor-angle sets (n, 6) [rad] uniform within ``spread`` of home."""
    rng = np.random.default_rng(seed)
    return arm.home.q + rng.uniform(-spread, spread, (n, 6))
