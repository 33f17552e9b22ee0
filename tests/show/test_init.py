"""Tests of zrm_pin.show's public names: each resolves to its module's object, imported on first use."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import zrm_pin.show
from zrm_pin.show import figures, links, pages, viewer

SRC = str(Path(zrm_pin.show.__file__).resolve().parents[2])


def _modules_after(code: str) -> dict[str, bool]:
    """Run ``code`` in a fresh interpreter and return which of meshcat, the viewer and the figures it loaded."""
    probe = (f"{code}\nimport json, sys\n"
             "print(json.dumps({m: m in sys.modules for m in ('meshcat', 'pinocchio.visualize', "
             "'zrm_pin.show.viewer', 'zrm_pin.show.figures')}))")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    loaded: dict[str, bool] = json.loads(out.stdout.splitlines()[-1])
    return loaded


def test_public_names_are_sorted_and_resolve():
    """__all__ is sorted, and each name in it is the object its module defines (a figure, a page, the viewer, links)."""
    names = zrm_pin.show.__all__
    assert names == sorted(names) and len(set(names)) == len(names)
    for name in names:
        home = next(m for m in (figures, pages, viewer, links) if name in m.__all__)
        assert getattr(zrm_pin.show, name) is getattr(home, name)
        assert callable(getattr(zrm_pin.show, name))
    assert set(names) <= set(dir(zrm_pin.show))


def test_every_figure_is_public():
    """Each plot_* figure function of zrm_pin.show.figures, and save_png, is exported by zrm_pin.show."""
    drawn = {name for name in figures.__all__ if name.startswith("plot_")} | {"save_png"}
    assert drawn and drawn <= set(zrm_pin.show.__all__)


def test_an_unknown_name_is_an_attribute_error():
    """A name zrm_pin.show does not export raises AttributeError naming it, and a submodule still imports."""
    with pytest.raises(AttributeError, match="no attribute 'plot_nothing'"):
        _ = zrm_pin.show.plot_nothing  # type: ignore[attr-defined]
    from zrm_pin.show import scene

    assert scene.__name__ == "zrm_pin.show.scene"


def test_figures_import_without_meshcat():
    """Importing zrm_pin.show.figures, or a figure from zrm_pin.show, loads neither meshcat nor the viewer."""
    for code in ("import zrm_pin.show.figures", "from zrm_pin.show import plot_cases, link_segments"):
        loaded = _modules_after(code)
        assert loaded["zrm_pin.show.figures"], code
        assert not loaded["meshcat"] and not loaded["pinocchio.visualize"] and not loaded["zrm_pin.show.viewer"], code


def test_the_viewer_imports_meshcat_on_first_use():
    """Importing the package loads nothing of its own; the viewer's show, asked for by name, then loads meshcat."""
    assert _modules_after("import zrm_pin.show") == dict.fromkeys(
        ("meshcat", "pinocchio.visualize", "zrm_pin.show.viewer", "zrm_pin.show.figures"), False)
    loaded = _modules_after("from zrm_pin.show import show")
    assert loaded["meshcat"] and loaded["zrm_pin.show.viewer"] and not loaded["zrm_pin.show.figures"]
