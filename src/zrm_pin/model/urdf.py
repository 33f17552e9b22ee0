"""The URDF of the 9-link manipulator: writing it, and reading it safely.

The mechanism has twelve revolute joints; a URDF can hold only a tree, so the
file keeps nine of them (``j1`` .. ``j9``, each named after its child link)
and declares the other three as loop closures in elements that standard
parsers ignore::

    <zrm_link_set set="1" links="link1 link4 link6"/>
    <zrm_loop_closure name="R" link1="link4" xyz1="0.5 0 0" link2="link5" xyz2="0.18 0 0"/>
    <zrm_end_effector link="link9" xyz="-0.3 0 0"/>

A link set shares one absolute angle (``q1``, ``q2`` or ``q3``); with them a
tree joint's angle is ``q[set(child)] - q[set(parent)]``. A closure says that
the point ``xyz1`` of ``link1`` and the point ``xyz2`` of ``link2`` (in each
link's frame [m]) coincide. Link frames sit at the link's joint with the parent,
x along the link; every link's inertia sits at its CM of
``shared/notes/mechanism.md``. Motion is in the x-y plane, joints about z.

Files are parsed without DTDs or entities and with a size bound, so an
untrusted file cannot read other files or expand without bound.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from lxml import etree

from ..errors import UrdfError
from ..files import read_bounded
from .parameters import Params

#: Largest URDF read [bytes].
MAX_URDF_BYTES = 1 << 20

#: Colours (RGBA) of the three link sets, used by the URDF and the viewer.
SET_COLOURS = {1: (0.85, 0.33, 0.10, 1.0), 2: (0.13, 0.55, 0.13, 1.0), 3: (0.12, 0.35, 0.80, 1.0)}

#: Link -> (parent link, set of the link, joint origin on the parent's x axis as a function of l).
_TREE = {
    "link1": ("base_link", 1, lambda l: 0.0),
    "link2": ("base_link", 2, lambda l: 0.0),
    "link3": ("base_link", 3, lambda l: 0.0),
    "link4": ("link2", 1, lambda l: l[1]),  # Q = l2 e(q2)
    "link5": ("link1", 2, lambda l: l[0]),  # P = l1 e(q1)
    "link6": ("link3", 1, lambda l: l[2]),  # T = l3 e(q3)
    "link7": ("link1", 3, lambda l: l[0]),  # P
    "link8": ("link7", 2, lambda l: l[2]),  # U = P + l3 e(q3)
    "link9": ("link5", 3, lambda l: -l[4]),  # S = P - l5 e(q2)
}

#: CM of link i on its own x axis [m] = sign_i * lc_i (see the mechanism notes).
_CM_SIGN = (1, 1, 1, 1, -1, 1, 1, -1, -1)


def _span(p: Params, i: int) -> tuple[float, float]:
    """Return the extent of link i+1 along its x axis [m] (joint points and CM)."""
    l = p.l
    points = {
        0: (0.0, l[0]), 1: (0.0, l[1]), 2: (0.0, l[2]), 3: (0.0, l[0]), 4: (-l[4], l[1]),
        5: (0.0, l[0]), 6: (0.0, l[2]), 7: (-l[4], 0.0), 8: (-l[8], l[2]),
    }[i]
    cm = _CM_SIGN[i] * p.lc[i]
    return min(*points, cm), max(*points, cm)


def closures(p: Params) -> list[tuple[str, str, tuple[float, float, float], str, tuple[float, float, float]]]:
    """Return the three loop closures (name, link1, point1, link2, point2) [m]."""
    l = p.l
    return [
        ("R", "link4", (l[0], 0.0, 0.0), "link5", (l[1], 0.0, 0.0)),
        ("U", "link6", (l[0], 0.0, 0.0), "link7", (l[2], 0.0, 0.0)),
        ("W", "link8", (-l[4], 0.0, 0.0), "link9", (l[2], 0.0, 0.0)),
    ]


def _f(x: float) -> str:
    return repr(float(x))


def urdf_string(p: Params) -> str:
    """Return the URDF text of the manipulator for a parameter set."""
    out = ['<?xml version="1.0"?>',
           "<!-- zero-reaction manipulator (Papadopoulos and Abu-Abed), written by zrm_pin; SI units -->",
           '<robot name="zrm">',
           '  <link name="base_link">',
           '    <visual><geometry><cylinder radius="0.03" length="0.08"/></geometry>',
           '      <material name="motor_axis"><color rgba="0.2 0.2 0.2 1"/></material></visual>',
           "  </link>"]
    for i in range(9):
        name = f"link{i + 1}"
        _, group, _ = _TREE[name]
        lo, hi = _span(p, i)
        width = 0.02
        z = 0.012 * (group - 2)  # the three sets on three layers, for the eye only
        cm = _CM_SIGN[i] * p.lc[i]
        rgba = " ".join(_f(c) for c in SET_COLOURS[group])
        I = p.I[i]
        out += [
            f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="{_f(cm)} 0 0" rpy="0 0 0"/>',
            f'      <mass value="{_f(p.m[i])}"/>',
            f'      <inertia ixx="{_f(0.01 * I)}" ixy="0" ixz="0" iyy="{_f(I)}" iyz="0" izz="{_f(I)}"/>',
            "    </inertial>",
            "    <visual>",
            f'      <origin xyz="{_f((lo + hi) / 2)} 0 {_f(z)}" rpy="0 0 0"/>',
            f'      <geometry><box size="{_f(hi - lo)} {_f(width)} 0.008"/></geometry>',
            f'      <material name="set{group}"><color rgba="{rgba}"/></material>',
            "    </visual>",
            "  </link>",
        ]
    for i in range(9):
        child = f"link{i + 1}"
        parent, _, at = _TREE[child]
        out += [
            f'  <joint name="j{i + 1}" type="revolute">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            f'    <origin xyz="{_f(at(p.l))} 0 0" rpy="0 0 0"/>',
            '    <axis xyz="0 0 1"/>',
            '    <limit lower="-1e3" upper="1e3" effort="1e3" velocity="1e3"/>',
            "  </joint>",
        ]
    for group in (1, 2, 3):
        links = " ".join(n for n, (_, s, _) in _TREE.items() if s == group)
        out.append(f'  <zrm_link_set set="{group}" links="{links}"/>')
    for name, a, pa, b, pb in closures(p):
        out.append(
            f'  <zrm_loop_closure name="{name}" link1="{a}" xyz1="{" ".join(_f(v) for v in pa)}" '
            f'link2="{b}" xyz2="{" ".join(_f(v) for v in pb)}"/>'
        )
    out.append(f'  <zrm_end_effector link="link9" xyz="{_f(-p.l[8])} 0.0 0.0"/>')
    out.append("</robot>")
    return "\n".join(out) + "\n"


def default_urdf_path() -> Path:
    """Return the path of the packaged URDF for Table I (found after ``pip install .``)."""
    return Path(str(resources.files("zrm_pin") / "data" / "zrm.urdf"))


@dataclass(frozen=True)
class Closure:
    """A loop closure declared in the URDF: point1 on link1 meets point2 on link2 [m]."""

    name: str
    link1: str
    point1: tuple[float, float, float]
    link2: str
    point2: tuple[float, float, float]


@dataclass(frozen=True)
class Mechanism:
    """What a checked URDF declares beyond the tree.

    Attributes:
        xml: The URDF text.
        parents: Child link -> (joint name, parent link) for every joint.
        link_sets: Link -> set number 1, 2 or 3 (its absolute angle q1, q2, q3).
        closures: The declared loop closures.
        end_effector: (link, point in its frame [m]) of the end effector E.
    """

    xml: str
    parents: dict[str, tuple[str, str]]
    link_sets: dict[str, int]
    closures: tuple[Closure, ...]
    end_effector: tuple[str, tuple[float, float, float]]


def _name(path: str, element: etree._Element) -> str:
    """Return the ``name`` of a <link> or <joint>, or raise if it has none."""
    name = element.get("name")
    if not name:
        raise UrdfError(path, f"{path}: a <{element.tag}> has no name; name every link and joint")
    return str(name)


def _joint_end(path: str, joint: etree._Element, tag: str, name: str, links: list[str]) -> str:
    """Return the link a joint's <parent> or <child> names, or raise if it names none that is defined."""
    end = joint.find(tag)
    link = end.get("link") if end is not None else None
    if link not in links:
        raise UrdfError(path, f"{path}: joint {name!r} names link {link!r}, which is not defined", name)
    return str(link)


def _xyz(path: str, text: str | None, what: str) -> tuple[float, float, float]:
    try:
        vals = tuple(float(t) for t in (text or "").split())
    except ValueError:
        vals = ()
    if len(vals) != 3 or not all(abs(v) < 1e6 for v in vals):
        raise UrdfError(path, f"{path}: {what} needs three finite numbers, got {text!r}", what)
    return vals


def _number_attr(path: str, elem: etree._Element, attr: str, what: str, positive: bool = False) -> float:
    text = elem.get(attr)
    try:
        v = float(text)
    except (TypeError, ValueError):
        v = float("nan")
    if not (abs(v) < 1e6 and (v > 0 if positive else True)):
        need = "a positive finite number" if positive else "a finite number"
        raise UrdfError(path, f"{path}: {attr} of {what} needs {need}, got {text!r}", what)
    return v


def _check_numbers(path: str, root: etree._Element) -> None:
    """Check every origin, mass and inertia: Pinocchio's URDF reader would print and go on with bad ones."""
    for link in root.iter("link"):
        name = link.get("name")
        for origin in link.iter("origin"):
            for attr in ("xyz", "rpy"):
                if origin.get(attr) is not None:
                    _xyz(path, origin.get(attr), f"origin {attr} in link {name}")
        for inertial in link.findall("inertial"):
            mass = inertial.find("mass")
            if mass is None:
                raise UrdfError(path, f"{path}: the inertial of link {name!r} has no <mass>", name)
            _number_attr(path, mass, "value", f"the mass of link {name}", positive=True)
            inertia = inertial.find("inertia")
            if inertia is None:
                raise UrdfError(path, f"{path}: the inertial of link {name!r} has no <inertia>", name)
            for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                _number_attr(path, inertia, attr, f"the inertia of link {name}", positive=attr == "izz")
    for joint in root.iter("joint"):
        name = joint.get("name")
        for origin in joint.findall("origin"):
            xyz = _xyz(path, origin.get("xyz", "0 0 0"), f"origin xyz of joint {name}")
            rpy = _xyz(path, origin.get("rpy", "0 0 0"), f"origin rpy of joint {name}")
            if xyz[2] != 0.0 or rpy[0] != 0.0 or rpy[1] != 0.0:
                raise UrdfError(path, f"{path}: joint {name!r} is placed out of the plane (xyz {xyz}, rpy {rpy}); "
                                "the mechanism is planar: use z = 0, roll = pitch = 0", name)


def parse_mechanism(data: bytes | str, path: str = "<string>") -> Mechanism:
    """Parse and check a zrm URDF: safe XML, a tree, link sets and closures.

    Raises:
        UrdfError: The file is not safe XML, not a tree, or lacks the declarations.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else data
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                             dtd_validation=False, huge_tree=False, remove_comments=True, remove_pis=True)
    if b"<!DOCTYPE" in raw or b"<!ENTITY" in raw:
        raise UrdfError(path, f"{path} declares a DOCTYPE or entities; remove them (URDF needs none)")
    try:
        root = etree.fromstring(raw, parser)
    except etree.XMLSyntaxError as exc:
        raise UrdfError(path, f"{path} is not well-formed XML ({exc}); give a URDF file") from None
    if root.tag != "robot":
        raise UrdfError(path, f"{path}: root element is <{root.tag}>, not <robot>; give a URDF file")
    if root.getroottree().docinfo.doctype or any(isinstance(e, etree._Entity) for e in root.iter()):
        raise UrdfError(path, f"{path} declares a DOCTYPE or entities; remove them (URDF needs none)")
    _check_numbers(path, root)
    links = [_name(path, e) for e in root.findall("link")]
    if len(set(links)) != len(links):
        dup = next(n for n in links if links.count(n) > 1)
        raise UrdfError(path, f"{path}: link {dup!r} is defined twice; link names must be unique", dup)
    parents: dict[str, tuple[str, str]] = {}
    for j in root.findall("joint"):
        name = _name(path, j)
        parent, child = (_joint_end(path, j, tag, name, links) for tag in ("parent", "child"))
        if child in parents:
            raise UrdfError(
                path, f"{path}: link {child!r} has two parent joints ({parents[child][0]!r} and {name!r}); "
                "a URDF must be a tree: declare the extra joint as a <zrm_loop_closure>", name)
        if j.get("type") != "revolute":
            raise UrdfError(path, f"{path}: joint {name!r} is {j.get('type')!r}; every joint must be revolute", name)
        axis = _xyz(path, j.find("axis").get("xyz") if j.find("axis") is not None else None, f"axis of {name}")
        if axis != (0.0, 0.0, 1.0):
            raise UrdfError(path, f"{path}: joint {name!r} turns about {axis}; the mechanism is planar, use z", name)
        parents[child] = (name, parent)
    roots = [n for n in links if n not in parents]
    if len(roots) != 1:
        raise UrdfError(path, f"{path}: the links form {len(roots)} trees (roots {roots}); need one base link")
    for start in links:  # no cycles: every link reaches the root
        seen, node = set(), start
        while node in parents:
            if node in seen:
                raise UrdfError(path, f"{path}: joints around link {node!r} form a cycle; a URDF must be a tree",
                                node)
            seen.add(node)
            node = parents[node][1]
    link_sets: dict[str, int] = {}
    for e in root.findall("zrm_link_set"):
        group = int(e.get("set", "0")) if (e.get("set") or "").isdigit() else 0
        if group not in (1, 2, 3):
            raise UrdfError(path, f"{path}: <zrm_link_set set={e.get('set')!r}> must be 1, 2 or 3")
        for n in (e.get("links") or "").split():
            if n not in links:
                raise UrdfError(path, f"{path}: link set {group} names unknown link {n!r}", n)
            if n == roots[0]:
                raise UrdfError(path, f"{path}: link set {group} names the base link {n!r}, which does not move", n)
            link_sets[n] = group
    missing = [n for n in links if n != roots[0] and n not in link_sets]
    if missing:
        raise UrdfError(path, f"{path}: links {missing} are in no <zrm_link_set>; every moving link needs one",
                        missing[0])
    found = []
    for e in root.findall("zrm_loop_closure"):
        name = e.get("name") or "?"
        a, b = e.get("link1"), e.get("link2")
        for n in (a, b):
            if n not in link_sets:
                raise UrdfError(path, f"{path}: closure {name!r} names unknown link {n!r}", name)
        found.append(Closure(name, a, _xyz(path, e.get("xyz1"), f"xyz1 of closure {name}"),
                             b, _xyz(path, e.get("xyz2"), f"xyz2 of closure {name}")))
    if not found:
        raise UrdfError(path, f"{path}: no <zrm_loop_closure> declared; the mechanism needs its three closures")
    ee = root.find("zrm_end_effector")
    if ee is None or ee.get("link") not in link_sets:
        raise UrdfError(path, f"{path}: no <zrm_end_effector link=... xyz=...> on a moving link; declare the tip")
    tip = (ee.get("link"), _xyz(path, ee.get("xyz"), "xyz of zrm_end_effector"))
    # the checked tree, re-serialised: no comments or processing instructions, UTF-8 whatever the input encoding
    return Mechanism(etree.tostring(root, encoding="unicode"), parents, link_sets, tuple(found), tip)


def read_mechanism(path: str | os.PathLike[str]) -> Mechanism:
    """Read and check a URDF file (at most :data:`MAX_URDF_BYTES`)."""
    return parse_mechanism(read_bounded(path, MAX_URDF_BYTES), str(path))
