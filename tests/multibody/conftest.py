"""Fixtures the multibody tests share: the Panda's seven joints on a held base, and on a 100 kg free one."""

from __future__ import annotations

import pytest

from zrm_pin.multibody import Multibody, robot_urdf

from ._line_support import PANDA


@pytest.fixture(scope="module")
def fixed() -> Multibody:
    """The Panda on a held base, gravity on."""
    return Multibody.from_urdf(robot_urdf("panda"), joints=PANDA)


@pytest.fixture(scope="module")
def floating() -> Multibody:
    """The Panda on a 100 kg free base (inertia 10 kg m^2 about each axis), gravity off."""
    return Multibody.from_urdf(robot_urdf("panda"), joints=PANDA, base="floating", base_mass=100.0,
                               base_inertia=(10.0, 10.0, 10.0), gravity=False)
