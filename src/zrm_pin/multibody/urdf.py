"""Reading any arm's URDF safely: the tree for Pinocchio, its loop closures, gravity and actuated joints.

The file is untrusted: at most :data:`MAX_URDF_BYTES`, parsed by lxml with no DTD, no entities and no network
(so it cannot read other files or expand without bound), comments and processing instructions dropped. What
Pinocchio builds the kinematic tree from is the re-serialised, checked XML, never the raw bytes. Meshes are not
read here (the kinematic and inertial model needs none).

Loop closures are what a URDF tree cannot hold: a point of one link that must stay at a point of another.
Two spellings are read, and may both be present for the same closure (the project's own ``urdf/zrm.urdf``
declares each of its three closures both ways, for tools that read one or the other):

* ``<zrm_loop_closure name="R" link1="A" xyz1="x y z" link2="B" xyz2="x y z"/>``, points in each link's frame [m];
* Drake's ``<drake:ball_constraint>`` with ``<drake:ball_constraint_body_A name="A"/>``,
  ``<drake:ball_constraint_p_AP value="x y z"/>``, ``<drake:ball_constraint_body_B name="B"/>`` and
  ``<drake:ball_constraint_p_BQ value="x y z"/>``.

``<zrm_assembly joints="j1 j2 ..." values="v1 v2 ..."/>`` gives a configuration at which a closed chain is
assembled (joints left out are at 0): the closures are solved from it and followed from there, since a closed
chain can close in several ways (a parallelogram also closes crossed) and its zeros may be where two meet.

``<zrm_gravity direction="x y z"/>`` gives the direction of gravity in the root link's frame (the URDF
convention, ``-z``, when absent).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
from lxml import etree

from ..errors import UrdfError
from ..files import read_bounded
from ..files.xml import urdf_root

__all__ = ["MAX_URDF_BYTES", "Closure", "UrdfFile", "parse_urdf", "read_urdf"]

#: Largest URDF file read [bytes] (the Panda's is 15 kB; meshes are separate files).
MAX_URDF_BYTES = 4 << 20

_DRAKE = "{http://drake.mit.edu}"


@dataclass(frozen=True)
class Closure:
    """A loop closure: the point ``point1`` of ``link1`` stays at the point ``point2`` of ``link2``.

    Attributes:
        name: Its name (``zrm_loop_closure``'s ``name``; Drake's are numbered ``ball1``, ``ball2``, ...).
        link1: The first link.
        point1: The point in ``link1``'s frame [m].
        link2: The second link.
        point2: The point in ``link2``'s frame [m].
    """

    name: str
    link1: str
    point1: tuple[float, float, float]
    link2: str
    point2: tuple[float, float, float]

    def same_as(self, other: Closure) -> bool:
        """Whether ``other`` joins the same two points (either way round) to 1e-12 m."""
        def close(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
            return bool(np.allclose(a, b, rtol=0.0, atol=1e-12))
        return ((self.link1, self.link2) == (other.link1, other.link2) and close(self.point1, other.point1)
                and close(self.point2, other.point2)) or \
               ((self.link1, self.link2) == (other.link2, other.link1) and close(self.point1, other.point2)
                and close(self.point2, other.point1))


@dataclass(frozen=True)
class UrdfFile:
    """What a URDF says beyond its tree.

    Attributes:
        path: The file (``"<string>"`` when read from text).
        xml: The checked XML that Pinocchio builds the tree from.
        links: Every link's name, in file order.
        joint_names: Every joint's name, in file order.
        closures: The loop closures (``zrm`` and Drake spellings merged).
        gravity_direction: The unit direction of gravity in the root link's frame.
        actuated: The joints named by ``<transmission>`` elements, in file order (empty if none).
        assembly: ``(joint, value)`` pairs of ``<zrm_assembly>`` [rad or m] (empty if none).
    """

    path: str
    xml: str
    links: tuple[str, ...]
    joint_names: tuple[str, ...]
    closures: tuple[Closure, ...]
    gravity_direction: tuple[float, float, float]
    actuated: tuple[str, ...]
    assembly: tuple[tuple[str, float], ...] = ()


def _assembly(path: str, root: etree._Element) -> tuple[tuple[str, float], ...]:
    e = root.find("zrm_assembly")
    if e is None:
        return ()
    names = (e.get("joints") or "").split()
    try:
        values = [float(v) for v in (e.get("values") or "").split()]
    except ValueError:
        values = []
    if not names or len(values) != len(names) or not all(math.isfinite(v) and abs(v) < 1e6 for v in values):
        raise UrdfError(path, f"{path}: <zrm_assembly> needs joints=\"...\" and as many finite values=\"...\"; "
                        f"give one value per joint [rad or m]")
    return tuple(zip(names, values, strict=True))


def _triple(path: str, text: str | None, what: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in (text or "").split())
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) and abs(v) < 1e6 for v in values):
        raise UrdfError(path, f"{path}: {what} is {text!r}; give three finite numbers [m]")
    return values


def _link(path: str, name: str | None, links: tuple[str, ...], what: str) -> str:
    if name not in links:
        raise UrdfError(path, f"{path}: {what} names link {name!r}, which the file does not have; "
                        f"name one of its links", str(name))
    return name


def _closures(path: str, root: etree._Element, links: tuple[str, ...]) -> tuple[Closure, ...]:
    found: list[Closure] = []
    for k, e in enumerate(root.findall("zrm_loop_closure")):
        name = e.get("name") or f"closure{k + 1}"
        what = f"<zrm_loop_closure {name}>"
        found.append(Closure(name, _link(path, e.get("link1"), links, what), _triple(path, e.get("xyz1"), what),
                             _link(path, e.get("link2"), links, what), _triple(path, e.get("xyz2"), what)))
    for k, e in enumerate(root.findall(f"{_DRAKE}ball_constraint")):
        what = f"<drake:ball_constraint> number {k + 1}"

        def child(tag: str, attr: str, e: etree._Element = e, what: str = what) -> str | None:
            c = e.find(f"{_DRAKE}{tag}")
            if c is None:
                raise UrdfError(path, f"{path}: {what} has no <drake:{tag}>; give body_A, p_AP, body_B and p_BQ")
            return c.get(attr)

        drake = Closure(f"ball{k + 1}", _link(path, child("ball_constraint_body_A", "name"), links, what),
                        _triple(path, child("ball_constraint_p_AP", "value"), what),
                        _link(path, child("ball_constraint_body_B", "name"), links, what),
                        _triple(path, child("ball_constraint_p_BQ", "value"), what))
        if not any(drake.same_as(c) for c in found):
            found.append(drake)
    return tuple(found)


def _gravity(path: str, root: etree._Element) -> tuple[float, float, float]:
    e = root.find("zrm_gravity")
    if e is None:
        return (0.0, 0.0, -1.0)
    d = np.array(_triple(path, e.get("direction"), "<zrm_gravity direction>"))
    n = float(np.linalg.norm(d))
    if n < 1e-9:
        raise UrdfError(path, f"{path}: <zrm_gravity direction> is zero; give the direction of gravity")
    return tuple(float(v) for v in d / n)  # type: ignore[return-value]


def parse_urdf(data: bytes | str, path: str = "<string>") -> UrdfFile:
    """Check URDF text and return what it says (see :class:`UrdfFile`).

    Raises:
        UrdfError: Not XML, not a ``<robot>``, a DOCTYPE or entities, or a closure naming a missing link.
    """
    raw = data.encode() if isinstance(data, str) else bytes(data)
    root = urdf_root(raw, path)
    links = tuple(str(e.get("name")) for e in root.findall("link"))
    if not links:
        raise UrdfError(path, f"{path} has no <link>; give a URDF file of an arm")
    actuated = tuple(str(j.get("name")) for t in root.findall("transmission") for j in t.findall("joint"))
    joint_names = tuple(str(e.get("name")) for e in root.findall("joint"))
    return UrdfFile(path, etree.tostring(root, encoding="unicode"), links, joint_names, _closures(path, root, links),
                    _gravity(path, root), actuated, _assembly(path, root))


def read_urdf(path: str | os.PathLike[str]) -> UrdfFile:
    """Read and check a URDF file (at most :data:`MAX_URDF_BYTES`); see :func:`parse_urdf`."""
    return parse_urdf(read_bounded(path, MAX_URDF_BYTES), str(path))
