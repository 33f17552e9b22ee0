"""The spatial arm's design as a TOML file: what ``zrm design --arm spatial --write-params FILE`` writes.

Tables: ``[spatial]`` (module 2's ``scale``, ``axis`` in link 9's frame, ``mount`` on link 9 [m from S towards E],
``mount_height`` [m], ``home`` [rad], ``home_tip`` [m]); ``[module1]`` (the re-balanced links, counter-masses
lumped) and ``[module2]`` (the scaled copy), each with ``l`` [m], ``m`` [kg], ``I`` [kg m^2], ``lc`` [m] as the
planar parameter files have them and ``z``, the layer heights of the link CMs [m]; ``[[counter_mass]]`` entries
(``link``, ``position`` [m] measured like its ``lc``, ``mass`` [kg]), already lumped into ``[module1]``.
Every number is written with all its digits (Python's ``repr``), so the file holds the design exactly.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..model.parameters import Params
    from .arm import SpatialArm

__all__ = ["design_toml"]


def _list(values: Iterable[float]) -> str:
    return "[" + ", ".join(repr(float(v)) for v in values) + "]"


def _module(name: str, p: Params, z: Iterable[float]) -> list[str]:
    return [f"[{name}]", f"l = {_list(p.l)}", f"m = {_list(p.m)}", f"I = {_list(p.I)}", f"lc = {_list(p.lc)}",
            f"z = {_list(z)}", ""]


def design_toml(arm: SpatialArm) -> str:
    """Return the TOML text of a spatial arm's design (see the module)."""
    d, h = arm.design, arm.home
    out = ["# the spatial zero-reaction arm, written by zrm_pin (zrm design --arm spatial); SI units", "",
           "[spatial]", f"scale = {d.scale!r}", f"axis = {_list(d.axis)}", f"mount = {d.mount!r}",
           f"mount_height = {d.mount_height!r}", f"placement = \"{d.placement}\"", f"home = {_list(h.q)}",
           f"home_tip = {_list(h.tip)}", "",
           *_module("module1", d.module1, d.heights1), *_module("module2", d.module2, d.heights2)]
    r = d.rebalanced
    for c, m in zip(r.counter_masses, r.masses, strict=True):
        if m > 0.0:
            out += ["[[counter_mass]]", f"link = {c.link}", f"position = {c.position!r}", f"mass = {m!r}", ""]
    return "\n".join(out)
