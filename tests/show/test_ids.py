"""Tests of zrm_pin.show._ids: meshcat's uuid1 ids replaced by ids from what is drawn, references kept."""

from __future__ import annotations

import uuid
from typing import Any

import meshcat.geometry as mg
import numpy as np
import pytest
from meshcat.commands import SetObject, SetProperty
from meshcat.path import Path

from zrm_pin.show._ids import NAMESPACE, stable_ids


def _png() -> bytes:
    import io

    from PIL import Image

    out = io.BytesIO()
    Image.new("RGB", (4, 2), (200, 10, 10)).save(out, format="PNG")
    return out.getvalue()


def _drawings(size: float) -> list[Any]:
    """Fresh meshcat objects of every kind the viewer draws (each call: new uuid1 ids)."""
    texture = mg.ImageTexture(image=mg.PngImage(_png()))
    pts = np.array([[0, size, 1], [0, 1, size], [0, 0, 0]], dtype=np.float32)
    return [(mg.Box([size, 0.1, 0.2]), mg.MeshLambertMaterial(color=0x222222)),
            (mg.Cylinder(size, 0.01), mg.MeshBasicMaterial(color=0x555555)),
            (mg.Sphere(size), None),
            (mg.Box([size, 1, 0.001]), mg.MeshBasicMaterial(map=texture)),
            (mg.Line(mg.PointsGeometry(pts), mg.LineBasicMaterial(color=0xD81B90)), None),
            (mg.PerspectiveCamera(fov=size), None)]


def _lowered(size: float, path: str = "zrm/a") -> list[dict[str, Any]]:
    return [SetObject(g, m, Path(("meshcat", *path.split("/")))).lower() for g, m in _drawings(size)]


def _ids(node: Any) -> list[str]:
    """Return the values of every ``uuid`` key under a command, in order."""
    if isinstance(node, dict):
        own = [v for k, v in node.items() if k == "uuid"]
        return own + [i for k, v in node.items() if k != "uuid" for i in _ids(v)]
    if isinstance(node, (list, tuple)):
        return [i for item in node for i in _ids(item)]
    return []


def _relabelling(old: Any, new: Any, mapping: dict[str, str]) -> None:
    """Check that ``new`` is ``old`` with strings relabelled by one mapping (built here), all else equal."""
    if isinstance(old, str):
        assert isinstance(new, str)
        assert mapping.setdefault(old, new) == new
    elif isinstance(old, dict):
        assert isinstance(new, dict) and list(old) == list(new)
        for key in old:
            _relabelling(old[key], new[key], mapping)
    elif isinstance(old, (list, tuple)):
        assert isinstance(new, (list, tuple)) and len(old) == len(new)
        for a, b in zip(old, new, strict=True):
            _relabelling(a, b, mapping)
    else:
        assert type(old) is type(new) and old == new


@pytest.mark.parametrize("size", [0.3, 0.05])
def test_the_same_drawing_gets_the_same_ids_whatever_meshcat_drew(size):
    """The same objects, built twice (meshcat gives new uuid1 ids each time), are sent as identical commands."""
    first, second = _lowered(size), _lowered(size)
    assert all(_ids(a) != _ids(b) for a, b in zip(first, second, strict=True))  # meshcat's ids differ
    assert [stable_ids(c) for c in first] == [stable_ids(c) for c in second]


def test_every_reference_follows_its_id_and_nothing_else_changes():
    """Only the ids change, one to one: an id and every reference to it get one new id, distinct ids stay distinct."""
    for command in _lowered(0.2):
        new = stable_ids(command)
        mapping: dict[str, str] = {}
        _relabelling(command, new, mapping)
        ids = set(_ids(command))
        assert ids and {old for old, n in mapping.items() if old != n} == ids
        assert len({mapping[i] for i in ids}) == len(ids)
        obj = new["object"]
        for field, key in (("geometries", "geometry"), ("materials", "material")):
            if key in obj["object"]:
                assert [g["uuid"] for g in obj[field]] == [obj["object"][key]]
        for material in obj.get("materials", []):
            if "map" in material:
                (texture,) = obj["textures"]
                (image,) = obj["images"]
                assert material["map"] == texture["uuid"] and texture["image"] == image["uuid"]


def test_the_ids_name_neither_the_host_nor_the_time():
    """Every new id is a name-based uuid5 in the project's namespace: no MAC address, no clock."""
    rng = np.random.default_rng(17)
    for size in rng.uniform(0.01, 2.0, 5):
        for command in _lowered(float(size), f"zrm/motion{rng.integers(6)}"):
            for i in _ids(stable_ids(command)):
                u = uuid.UUID(i)
                assert u.version == 5 and not i.endswith(f"{uuid.getnode():012x}")
    assert NAMESPACE.version == 5


def test_another_path_or_another_content_gets_other_ids():
    """The same drawing at another path, or a drawing of another size at the same path, shares no id."""
    base = [set(_ids(stable_ids(c))) for c in _lowered(0.2, "zrm/motion0")]
    moved = [set(_ids(stable_ids(c))) for c in _lowered(0.2, "zrm/motion1")]
    resized = [set(_ids(stable_ids(c))) for c in _lowered(0.2 * (1 + 1e-6), "zrm/motion0")]  # float32 differs too
    for a, b, c in zip(base, moved, resized, strict=True):
        assert not a & b and not a & c


def test_commands_without_ids_pass_through():
    """A command that carries no id (a property, a transform) is sent as it is."""
    command = SetProperty("visible", True, Path(("meshcat", "zrm"))).lower()
    assert stable_ids(command) is command
