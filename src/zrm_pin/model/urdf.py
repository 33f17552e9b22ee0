"""The URDF of the 9-link manipulator, read safely: :func:`parse_mechanism` and :func:`read_mechanism`.

The file's format (nine tree joints, the link sets, the loop closures, the end effector, the gravity
direction, the transmissions and Drake's constraints) is written by :mod:`zrm_pin.model.urdf_writer`, whose
:func:`urdf_string`, :func:`link_layout`, :func:`closures`, :data:`SET_COLOURS` and :data:`DRAKE_NAMESPACE`
this module also gives.

The reader takes what the file says beyond the tree and checks it: a transmission on a passive joint, a
second one on a motor, a gravity direction other than -y, or Drake constraints on other links than the
closures are refused.

Files are parsed without DTDs or entities and with a size bound, so an
untrusted file cannot read other files or expand without bound. The reader
takes only this mechanism, and says why it refuses anything else: the nine
links ``link1`` .. ``link9`` on the base, each on its revolute joint about z
from the mechanism's parent, in the plane, with its ``<inertial>``; the motors
``j1`` .. ``j3`` on the base axis at O; the link sets 1-4-6, 2-5-8, 3-7-9; one
closure on each of link4-link5, link6-link7, link8-link9 (that they close at
every configuration is checked with the model, by
:func:`zrm_pin.model.robot.load_robot`); the end effector on link 9. Every
number lies in :data:`zrm_pin.model.parameters.BOUNDS`, the bounds
:class:`~zrm_pin.model.parameters.Params` keeps, so the writer never writes a
file the reader refuses. The tree check is linear in the file's size.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from lxml import etree

from .._checks import shown
from ..errors import UrdfError
from ..files import read_bounded
from ..files.xml import urdf_root
from .parameters import bound_problem, shown_exactly
from .urdf_writer import (
    CLOSED_PAIRS,
    DRAKE_NAMESPACE,
    MECHANISM,
    MOTORS,
    SET_COLOURS,
    LinkLayout,
    closures,
    link_layout,
    urdf_string,
)

__all__ = [
    "DRAKE_NAMESPACE",
    "END_EFFECTOR_LINK",
    "MAX_URDF_BYTES",
    "MOTORS",
    "SET_COLOURS",
    "Closure",
    "LinkLayout",
    "Mechanism",
    "closures",
    "default_urdf_path",
    "link_layout",
    "parse_mechanism",
    "read_mechanism",
    "urdf_string",
]

#: Largest URDF read [bytes].
MAX_URDF_BYTES = 1 << 20


def default_urdf_path() -> Path:
    """Return the path of the packaged URDF for Table I (found after ``pip install .``)."""
    return Path(str(resources.files("zrm_pin") / "data" / "zrm.urdf"))


#: The link that carries the end effector E (E = S - l9 e(q3)).
END_EFFECTOR_LINK = "link9"

_ABOUT = "the zero-reaction mechanism is a base link and nine links link1..link9 on revolute joints j1..j9 " \
         "(each named after its child link), with three loop closures, as `zrm urdf` writes it"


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
        closures: The declared loop closures, in the order R (link4-link5), U (link6-link7), W (link8-link9).
        end_effector: (link, point in its frame [m]) of the end effector E.
        motors: The tree joints the motors drive, for q1, q2, q3 (:data:`MOTORS`).
    """

    xml: str
    parents: dict[str, tuple[str, str]]
    link_sets: dict[str, int]
    closures: tuple[Closure, ...]
    end_effector: tuple[str, tuple[float, float, float]]
    motors: tuple[str, ...] = MOTORS


def _label(name: object) -> str:
    """Return a name from the file for a message: quoted, cut after 40 characters."""
    text = str(name)
    return shown(text if len(text) <= 40 else text[:40] + "...")


def _names(names: list[str]) -> str:
    """Return a few names for a message: at most three, then how many more."""
    shown_names = ", ".join(_label(n) for n in names[:3])
    return shown_names if len(names) <= 3 else f"{shown_names} and {len(names) - 3} more"


def _name(path: str, element: etree._Element) -> str:
    """Return the ``name`` of a <link> or <joint>, or raise if it has none."""
    name = element.get("name")
    if not name:
        raise UrdfError(path, f"{path}: a <{element.tag}> has no name; name every link and joint")
    return str(name)


def _joint_end(path: str, joint: etree._Element, tag: str, name: str, links: Mapping[str, object]) -> str:
    """Return the link a joint's <parent> or <child> names, or raise if it names none that is defined."""
    end = joint.find(tag)
    link = end.get("link") if end is not None else None
    if link is None or link not in links:
        raise UrdfError(path, f"{path}: joint {_label(name)} names {tag} link {_label(link)}, which is not defined; "
                        "define it with a <link>", name)
    return str(link)


def _value(path: str, text: str | None, what: str, kind: str) -> float:
    """Return one number of the file, within :data:`~zrm_pin.model.parameters.BOUNDS` for its kind."""
    try:
        v = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise UrdfError(path, f"{path}: {what} needs a finite number, got {_label(text)}", what) from None
    if not math.isfinite(v):
        raise UrdfError(path, f"{path}: {what} needs a finite number, got {_label(text)}", what)
    problem = bound_problem(kind, v)
    if problem is not None:
        raise UrdfError(path, f"{path}: {what} = {shown_exactly(v)} {problem}", what)
    return v


def _xyz(path: str, text: str | None, what: str, kind: str = "offset") -> tuple[float, float, float]:
    """Return three numbers ("x y z" [m] or "roll pitch yaw" [rad]) within the bounds of their kind."""
    words = (text or "").split()
    if len(words) != 3:
        raise UrdfError(path, f"{path}: {what} needs three finite numbers, got {_label(text)}", what)
    x, y, z = (_value(path, w, what, kind) for w in words)
    return x, y, z


def _check_numbers(path: str, root: etree._Element) -> None:
    """Check every origin, mass and inertia: Pinocchio's URDF reader would print and go on with bad ones."""
    for link in root.iter("link"):
        name = _label(link.get("name"))
        for origin in link.iter("origin"):
            if origin.get("xyz") is not None:
                _xyz(path, origin.get("xyz"), f"origin xyz in link {name}")
            if origin.get("rpy") is not None:
                _xyz(path, origin.get("rpy"), f"origin rpy in link {name}", "angle")
        for inertial in link.findall("inertial"):
            mass = inertial.find("mass")
            if mass is None:
                raise UrdfError(path, f"{path}: the inertial of link {name} has no <mass>; give its mass [kg]", name)
            _value(path, mass.get("value"), f"the mass of link {name}", "mass")
            inertia = inertial.find("inertia")
            if inertia is None:
                raise UrdfError(path, f"{path}: the inertial of link {name} has no <inertia>; give its inertia "
                                "[kg m^2]", name)
            for attr in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                _value(path, inertia.get(attr), f"{attr} of the inertia of link {name}",
                       "inertia" if attr == "izz" else "inertia product")
    for joint in root.iter("joint"):
        name = joint.get("name")
        for origin in joint.findall("origin"):
            xyz = _xyz(path, origin.get("xyz", "0 0 0"), f"origin xyz of joint {_label(name)}")
            rpy = _xyz(path, origin.get("rpy", "0 0 0"), f"origin rpy of joint {_label(name)}", "angle")
            if xyz[2] != 0.0 or rpy[0] != 0.0 or rpy[1] != 0.0:
                raise UrdfError(path, f"{path}: joint {_label(name)} is placed out of the plane (xyz {shown(xyz)}, "
                                f"rpy {shown(rpy)}); the mechanism is planar: use z = 0, roll = pitch = 0", name)


def _tree_joints(path: str, root: etree._Element, links: Mapping[str, object]) -> dict[str, tuple[str, str]]:
    """Return child link -> (joint, parent link): every joint revolute about z, no link with two parents."""
    parents: dict[str, tuple[str, str]] = {}
    for j in root.findall("joint"):
        name = _name(path, j)
        parent, child = (_joint_end(path, j, tag, name, links) for tag in ("parent", "child"))
        if child in parents:
            raise UrdfError(
                path, f"{path}: link {_label(child)} has two parent joints ({_label(parents[child][0])} and "
                f"{_label(name)}); a URDF must be a tree: declare the extra joint as a <zrm_loop_closure>", name)
        if j.get("type") != "revolute":
            raise UrdfError(path, f"{path}: joint {_label(name)} is {_label(j.get('type'))}; every joint must be "
                            "revolute", name)
        axis = _xyz(path, j.find("axis").get("xyz") if j.find("axis") is not None else None, f"axis of {name}")
        if axis != (0.0, 0.0, 1.0):
            raise UrdfError(path, f"{path}: joint {_label(name)} turns about {shown(axis)}; the mechanism is planar, "
                            "use the axis 0 0 1", name)
        parents[child] = (name, parent)
    return parents


def _tree_root(path: str, links: Iterable[str], parent_of: Mapping[str, str]) -> str:
    """Return the one root of the links under ``parent_of`` (child -> parent), or raise: several roots, a cycle.

    Linear in the number of links: every link is walked through once (a walk stops at the first link already
    known to reach a root, and a walk that meets itself is a cycle).
    """
    names = list(links)
    roots = [n for n in names if n not in parent_of]
    if not roots:
        raise UrdfError(path, f"{path}: every link has a parent joint, so the joints form a cycle; a URDF must be a "
                        "tree hanging from one base link")
    if len(roots) != 1:
        raise UrdfError(path, f"{path}: the links form {len(roots)} trees (roots {_names(roots)}); need one base "
                        "link that every other link hangs from")
    done: set[str] = set(roots)  # links known to reach the root
    for start in names:
        walk: dict[str, None] = {}  # this walk's links, in order
        node = start
        while node not in done:
            if node in walk:
                raise UrdfError(path, f"{path}: joints around link {_label(node)} form a cycle; a URDF must be a "
                                "tree", node)
            walk[node] = None
            node = parent_of[node]
        done.update(walk)
    return roots[0]


def _check_tree(path: str, links: Mapping[str, etree._Element], parents: Mapping[str, tuple[str, str]],
                base: str) -> None:
    """Check that the tree is the mechanism's: its links, joints, parents and motors on the base axis."""
    if len(links) != 10 or len(parents) != 9:
        raise UrdfError(path, f"{path}: {len(links)} links on {len(parents)} joints; {_ABOUT}")
    strangers = [n for n in links if n != base and n not in MECHANISM]
    if strangers:
        raise UrdfError(path, f"{path}: link {_label(strangers[0])} is not one of the mechanism's; {_ABOUT}",
                        strangers[0])
    for link, (joint, parent, _) in MECHANISM.items():
        have_joint, have_parent = parents[link]
        if have_joint != joint:
            raise UrdfError(path, f"{path}: joint {_label(have_joint)} moves {_label(link)}; name it {_label(joint)} "
                            "(the tree joints are named after their child links)", have_joint)
        want = base if parent is None else parent
        if have_parent != want:
            raise UrdfError(path, f"{path}: joint {_label(joint)} hangs {_label(link)} from {_label(have_parent)}; "
                            f"the mechanism hangs it from {_label(want)}: fix its <parent>", joint)
        inertials = links[link].findall("inertial")
        if len(inertials) != 1:
            raise UrdfError(path, f"{path}: link {_label(link)} has {len(inertials) or 'no'} <inertial>; every moving "
                            "link needs one, with its <mass> and <inertia> (a massless link has no dynamics)", link)


def _check_motors(path: str, root: etree._Element) -> None:
    """Check that the motor joints sit on the base axis at O with no angle offset (so link k turns by q_k)."""
    for j in root.findall("joint"):
        if j.get("name") in MOTORS:
            origin = j.find("origin")
            xyz = _xyz(path, origin.get("xyz", "0 0 0"), "") if origin is not None else (0.0, 0.0, 0.0)
            rpy = _xyz(path, origin.get("rpy", "0 0 0"), "", "angle") if origin is not None else (0.0, 0.0, 0.0)
            if any(xyz) or any(rpy):
                raise UrdfError(path, f"{path}: motor joint {_label(j.get('name'))} is at xyz {shown(xyz)}, rpy "
                                f"{shown(rpy)}; the three motors share the base axis at O: give origin xyz 0 0 0, "
                                "rpy 0 0 0", j.get("name"))


def _link_sets(path: str, root: etree._Element, links: Mapping[str, object], base: str) -> dict[str, int]:
    """Return link -> set (1, 2, 3) from the <zrm_link_set> declarations, each link in one set, the mechanism's."""
    link_sets: dict[str, int] = {}
    for e in root.findall("zrm_link_set"):
        text = e.get("set") or ""
        group = int(text) if text in ("1", "2", "3") else 0
        if group == 0:
            raise UrdfError(path, f"{path}: <zrm_link_set set={_label(text)}> must be 1, 2 or 3")
        for n in (e.get("links") or "").split():
            if n not in links:
                raise UrdfError(path, f"{path}: link set {group} names unknown link {_label(n)}", n)
            if n == base:
                raise UrdfError(path, f"{path}: link set {group} names the base link {_label(n)}, which does not "
                                "move", n)
            if link_sets.get(n, group) != group:
                raise UrdfError(path, f"{path}: link {_label(n)} is in link sets {link_sets[n]} and {group}; give "
                                "each link one set", n)
            link_sets[n] = group
    missing = [n for n in links if n != base and n not in link_sets]
    if missing:
        raise UrdfError(path, f"{path}: links {_names(missing)} are in no <zrm_link_set>; every moving link needs one",
                        missing[0])
    for link, (_, _, group) in MECHANISM.items():
        if link_sets.get(link) != group:
            members = " ".join(n for n, (_, _, s) in MECHANISM.items() if s == group)
            raise UrdfError(path, f"{path}: link {_label(link)} is in link set {link_sets.get(link)}; the mechanism "
                            f"moves it with set {group} ({members}): fix the <zrm_link_set>", link)
    return link_sets


def _closures(path: str, root: etree._Element, link_sets: Mapping[str, int]) -> tuple[Closure, ...]:
    """Return the three declared loop closures, one on each pair of links the mechanism closes."""
    elements = root.findall("zrm_loop_closure")
    pairs = ", ".join("-".join(sorted(pair)) for pair in CLOSED_PAIRS)
    if not elements:
        raise UrdfError(path, f"{path}: no <zrm_loop_closure> declared; the mechanism needs its three closures "
                        f"({pairs})")
    if len(elements) != len(CLOSED_PAIRS):
        raise UrdfError(path, f"{path}: {len(elements)} <zrm_loop_closure> declared; the mechanism has three, "
                        f"one on each of {pairs}")
    found: dict[frozenset[str], Closure] = {}
    for e in elements:
        name = e.get("name") or "?"
        a, b = e.get("link1"), e.get("link2")
        for n in (a, b):
            if n not in link_sets:
                raise UrdfError(path, f"{path}: closure {_label(name)} names unknown link {_label(n)}", name)
        pair = frozenset((str(a), str(b)))
        if pair not in CLOSED_PAIRS or pair in found:
            raise UrdfError(path, f"{path}: closure {_label(name)} joins {_label(a)} and {_label(b)}; the mechanism "
                            f"closes {pairs}, once each", name)
        found[pair] = Closure(name, str(a), _xyz(path, e.get("xyz1"), f"xyz1 of closure {_label(name)}"),
                              str(b), _xyz(path, e.get("xyz2"), f"xyz2 of closure {_label(name)}"))
    return tuple(found[pair] for pair in CLOSED_PAIRS)


def _end_effector(path: str, root: etree._Element) -> tuple[str, tuple[float, float, float]]:
    """Return the one declared end effector, on link 9."""
    elements = root.findall("zrm_end_effector")
    if len(elements) != 1 or elements[0].get("link") != END_EFFECTOR_LINK:
        got = f"{len(elements)} <zrm_end_effector> are declared" if len(elements) != 1 else \
            f"the end effector is on {_label(elements[0].get('link'))}"
        raise UrdfError(path, f"{path}: {got}; declare one, on {END_EFFECTOR_LINK}: <zrm_end_effector "
                        f"link=\"{END_EFFECTOR_LINK}\" xyz=...> (the tip E = S - l9 e(q3))")
    return END_EFFECTOR_LINK, _xyz(path, elements[0].get("xyz"), "xyz of zrm_end_effector")


def _check_gravity(path: str, root: etree._Element) -> None:
    """Check the declared gravity direction, if any: ``<zrm_gravity direction="0 -1 0"/>``, once."""
    elements = root.findall("zrm_gravity")
    if not elements:
        return
    direction = _xyz(path, elements[0].get("direction"), "direction of zrm_gravity", "offset")
    if len(elements) != 1 or direction != (0.0, -1.0, 0.0):
        got = f"{len(elements)} <zrm_gravity> are declared" if len(elements) != 1 else \
            f"<zrm_gravity> points along {shown(direction)}"
        raise UrdfError(path, f"{path}: {got}; the mechanism's gravity is along -y, in its plane: declare one, "
                        "<zrm_gravity direction=\"0 -1 0\"/>, or none")


def _check_transmissions(path: str, root: etree._Element) -> None:
    """Check that every <transmission> drives one motor joint (j1, j2, j3), each at most once."""
    driven: list[str] = []
    for t in root.findall("transmission"):
        joints = [j.get("name") for j in t.findall("joint")]
        for joint in joints:
            if joint not in MOTORS or joint in driven:
                why = "is passive" if joint not in MOTORS else "already has one"
                raise UrdfError(path, f"{path}: transmission {_label(t.get('name'))} drives joint {_label(joint)}, "
                                f"which {why}; the motors are {', '.join(MOTORS)}, one transmission each",
                                str(joint))
            driven.append(str(joint))


def _check_drake_closures(path: str, root: etree._Element, found: tuple[Closure, ...]) -> None:
    """Check that the Drake ball constraints, if any, join the pairs of links the declared closures join, once each.

    Their points are not compared: the <zrm_loop_closure> is what zrm_pin reads, and whether it closes is checked
    with the model (:func:`zrm_pin.model.robot.load_robot`), which names the closure that is open.
    """
    ns = f"{{{DRAKE_NAMESPACE}}}"
    elements = root.findall(f"{ns}ball_constraint")
    if not elements:
        return
    want = [frozenset((c.link1, c.link2)) for c in found]
    have = []
    for e in elements:
        bodies = [e.find(f"{ns}ball_constraint_body_{x}") for x in "AB"]
        have.append(frozenset(str(None if b is None else b.get("name")) for b in bodies))
    if sorted(map(sorted, have)) != sorted(map(sorted, want)):
        pairs = ", ".join("-".join(sorted(p)) for p in have)
        raise UrdfError(path, f"{path}: the <drake:ball_constraint> join {_label(pairs)}; the <zrm_loop_closure> "
                        f"join {', '.join('-'.join(sorted(p)) for p in want)}: make the two agree (or drop Drake's)")


def parse_mechanism(data: bytes | str, path: str = "<string>") -> Mechanism:
    """Parse and check a zrm URDF: safe XML, a tree, and the zero-reaction mechanism's structure.

    Refused: anything but the nine links ``link1`` .. ``link9`` on the base, each on its revolute joint about z
    ``j1`` .. ``j9`` from the mechanism's parent, in the plane, with its <inertial>; the motors ``j1`` .. ``j3``
    off the base axis; link sets other than 1-4-6, 2-5-8, 3-7-9; closures other than one on each of link4-link5,
    link6-link7 and link8-link9; an end effector off link 9; numbers beyond
    :data:`~zrm_pin.model.parameters.BOUNDS`. (That the closures close is checked with the model, by
    :func:`zrm_pin.model.robot.load_robot`.)

    Raises:
        UrdfError: The file is not safe XML, not a tree, or not the mechanism; the message says why.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else data
    root = urdf_root(raw, path)
    _check_numbers(path, root)
    links: dict[str, etree._Element] = {}
    for e in root.findall("link"):
        name = _name(path, e)
        if name in links:
            raise UrdfError(path, f"{path}: link {_label(name)} is defined twice; link names must be unique", name)
        links[name] = e
    parents = _tree_joints(path, root, links)
    base = _tree_root(path, links, {child: parent for child, (_, parent) in parents.items()})
    if not root.findall("zrm_loop_closure"):
        _closures(path, root, {})  # says that none is declared
    _check_tree(path, links, parents, base)
    _check_motors(path, root)
    link_sets = _link_sets(path, root, links, base)
    found = _closures(path, root, link_sets)
    tip = _end_effector(path, root)
    _check_gravity(path, root)
    _check_transmissions(path, root)
    _check_drake_closures(path, root, found)
    # the checked tree, re-serialised: no comments or processing instructions, UTF-8 whatever the input encoding
    return Mechanism(etree.tostring(root, encoding="unicode"), parents, link_sets, found, tip, MOTORS)


def read_mechanism(path: str | os.PathLike[str]) -> Mechanism:
    """Read and check a URDF file (at most :data:`MAX_URDF_BYTES`)."""
    return parse_mechanism(read_bounded(path, MAX_URDF_BYTES), str(path))
