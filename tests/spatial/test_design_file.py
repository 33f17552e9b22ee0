"""Tests of zrm_pin.spatial.design_file: the spatial design written as TOML."""

from __future__ import annotations

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from zrm_pin.spatial.design_file import design_toml


def test_the_file_holds_the_design_exactly(arm):
    """The TOML parses and holds module 2's scale, the axis, the mount, home and both modules' links bit for bit."""
    doc = tomllib.loads(design_toml(arm))
    d = arm.design
    assert doc["spatial"]["scale"] == d.scale and doc["spatial"]["mount"] == d.mount
    assert np.array_equal(doc["spatial"]["axis"], d.axis) and np.array_equal(doc["spatial"]["home"], arm.home.q)
    for name, p, z in (("module1", d.module1, d.heights1), ("module2", d.module2, d.heights2)):
        assert tuple(doc[name]["m"]) == p.m and tuple(doc[name]["lc"]) == p.lc and np.array_equal(doc[name]["z"], z)
    assert sum(c["mass"] for c in doc["counter_mass"]) == d.added_mass
