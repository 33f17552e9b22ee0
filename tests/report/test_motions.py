"""Tests of zrm_pin.report.motions: the report's Fig. 5 cases and a simulated run as CSV."""

from __future__ import annotations

import re

import numpy as np
import pytest

from zrm_pin import Arm
from zrm_pin.cases import build_case
from zrm_pin.model.hardware import FloatingBase
from zrm_pin.report import simulation_csv
from zrm_pin.simulation import simulate


def test_joint_and_cartesian_cases_share_their_end_configurations(report):
    """In the summary case 2 starts and ends on the pose constants of case 1 (only the path differs)."""
    _, s = report
    for key in ("cases", "cases_table_i"):
        c1, c2 = s[key]["cartesian"], s[key]["joint"]
        assert (c2["b_start"], c2["b_goal"]) == pytest.approx((c1["b_start"], c1["b_goal"]), abs=1e-12)



def test_simulation_csv_headers_state_their_units_and_the_columns_are_the_run():
    """Every header of simulation_csv is ``name [unit]`` with its quantity's SI unit (a floating base's pose and the
    inertial tip too), and each column read back by its name is the run's samples."""
    arm = Arm.exact(gravity=False).with_base(FloatingBase(100.0, 10.0))
    res = simulate(arm, build_case("cartesian", arm, duration=0.3).trajectory)
    lines = simulation_csv(res).splitlines()
    parsed = [re.fullmatch(r"([a-z_0-9]+) \[([^\]]+)\]", h) for h in lines[0].split(",")]
    assert all(parsed), lines[0]
    units = {p.group(1): p.group(2) for p in parsed}
    expected = {"t": "s", "q": "rad", "q_ref": "rad", "qd": "rad/s", "qdd": "rad/s^2", "tau": "N m", "f": "N",
                "n": "N m", "closure_gap": "m", "base_": "m", "base_theta": "rad", "tip_": "m"}
    for name, unit in units.items():
        key = name if name in expected else name.rstrip("123xyz")
        assert unit == expected[key], (name, unit)
    data = np.loadtxt(lines[1:], delimiter=",")
    column = {p.group(1): data[:, i] for i, p in enumerate(parsed)}
    np.testing.assert_allclose(column["q_ref1"], res.q_ref[:, 0], rtol=1e-11)
    np.testing.assert_allclose(column["nz"], res.wrench[:, 5], rtol=1e-11, atol=1e-15)
    np.testing.assert_allclose(column["base_theta"], res.base_pose[:, 2], rtol=1e-11, atol=1e-20)
    np.testing.assert_allclose(column["tip_y"], res.inertial_tip[:, 1], rtol=1e-11)
