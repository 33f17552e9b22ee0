"""Tests of the package as installed: public names, data files, entry points."""

from __future__ import annotations

import subprocess
import sys

import zrm_pin


def test_public_names_are_sorted_and_exist():
    """__all__ is sorted and every name in it resolves."""
    assert zrm_pin.__all__ == sorted(zrm_pin.__all__)
    for name in zrm_pin.__all__:
        assert getattr(zrm_pin, name) is not None


def test_packaged_urdf_loads_outside_the_checkout(tmp_path):
    """The installed package finds its URDF from any working directory."""
    code = "import zrm_pin; r = zrm_pin.load_robot(); print(r.model.nq, len(r.constraint_models))"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["9", "3"]


def test_one_exception_root():
    """Every public error class derives from ZrmError."""
    errors = [getattr(zrm_pin, n) for n in zrm_pin.__all__ if n.endswith("Error")]
    assert errors and all(issubclass(e, zrm_pin.ZrmError) for e in errors)
