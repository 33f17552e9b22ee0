"""The arm: one parameter set, its joint limits and every constant derived from them.

An :class:`Arm` is what every planning, timing and simulation function takes. It owns

* the parameter set (:class:`~zrm_pin.model.parameters.Params`: lengths, masses, inertias, CM distances,
  gravity) and the joint limits (:class:`~zrm_pin.limits.Limits`);
* the constants derived from them, computed once: the constant diagonal ``h_ii`` of the mass matrix
  (Eq. A1) [kg m^2], the plane normal ``lambda = [1, h22/h11, h33/h11]`` (Eq. 14) [-], the lengths
  ``l1, l5, l9`` of the kinematics (Eq. 16) [m], the reachable radii [m] and the point-independent
  arrays of the self-motion closed form on an alpha1 grid (Eq. 17);
* the self-motion curves of the last points asked for (:attr:`Arm.curves`);
* the Pinocchio model (:attr:`Arm.robot`, built from the parameter set on first use). The arm owns the
  robot; the robot does not know the arm.

An arm never changes: :meth:`Arm.with_limits` and :meth:`Arm.without_gravity` return new arms. Later
additions to the physical arm (a payload, motors, friction) belong here, beside the parameter set, so that
every derived constant and the robot are built from one description.

Units: SI (m, kg, kg m^2, rad, m/s^2).
"""

from __future__ import annotations

import functools
import math
import os
from collections import OrderedDict
from collections.abc import Hashable
from dataclasses import replace
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import MAX_SAMPLES, a_limits, choice, count, flag, reals, shown
from .errors import ParamsError, PlanningError
from .limits import DEFAULT_LIMITS, TWO_PI, Limits, distance_to_multiple
from .model.analytic import mass_matrix_diagonal
from .model.design import solve_balance
from .model.parameters import TABLE_I, Params, load_params

if TYPE_CHECKING:
    from .model.robot import Robot

__all__ = ["DESIGNS", "Alpha1Grid", "Arm"]

#: The paper's designs by name: Table I made exact (Eq. 10) and Table I as printed.
DESIGNS = ("exact", "table-i")

#: Self-motion curves an arm keeps (the last points asked for).
CURVES_KEPT = 32

#: Evenly spaced alpha1 grids an arm keeps (one per sample count).
GRIDS_KEPT = 16


class Alpha1Grid(NamedTuple):
    """The point-independent terms of the self-motion closed form (Eq. 17) at alpha1 values.

    For ``w = l1 exp(i a1) - l5``: ``cos a1``, ``sin a1``, ``arg w`` [rad], the alpha1 term
    ``2 l1 l5 cos a1`` of the numerator and the denominator ``2 l9 |w|`` of ``cos(alpha2 + arg w)``
    [m^2], the alpha1 parts ``l1 - l5 cos a1`` and ``-l5 sin a1`` of ``v`` [m]; with the limits, also
    ``alpha1 mod 2 pi`` and the alpha1 part of :meth:`~zrm_pin.limits.Limits.slack_relative` [rad].
    """

    a1: NDArray[np.float64]
    ca: NDArray[np.float64]
    sa: NDArray[np.float64]
    argw: NDArray[np.float64]
    num: NDArray[np.float64]
    den: NDArray[np.float64]
    vx0: NDArray[np.float64]
    vy0: NDArray[np.float64]
    a1m: NDArray[np.float64] | None
    slack1: NDArray[np.float64] | None


class _Kept:
    """A small least-recently-used store of an arm's derived data."""

    def __init__(self, size: int) -> None:
        self._size = size
        self._items: OrderedDict[Hashable, Any] = OrderedDict()

    def get(self, key: Hashable) -> Any:
        """Return the item under ``key`` (marking it recent), or None."""
        item = self._items.get(key)
        if item is not None:
            self._items.move_to_end(key)
        return item

    def put(self, key: Hashable, item: Any) -> None:
        """Keep ``item`` under ``key``, dropping the least recent beyond the size."""
        self._items[key] = item
        self._items.move_to_end(key)
        while len(self._items) > self._size:
            self._items.popitem(last=False)

    def clear(self) -> None:
        """Drop every item."""
        self._items.clear()

    def __len__(self) -> int:
        return len(self._items)


class Arm:
    """The zero-reaction manipulator: a parameter set, its joint limits and what is derived from them.

    Args:
        params: The physical parameters [SI].
        limits: The joint limits (default :data:`~zrm_pin.limits.DEFAULT_LIMITS`).
        name: A label for reports (``"exact"``, ``"table-i"``, a file name...).

    Attributes:
        params: The parameter set.
        limits: The joint limits.
        name: The label.
        h_diagonal: ``[h11, h22, h33]`` of Eq. (A1) [kg m^2] (read-only).
        lam: The plane normal ``[1, h22/h11, h33/h11]`` (Eq. 14) [-] (read-only).
        l1, l5, l9: The lengths of the forward kinematics (Eq. 16) [m].
        curves: The self-motion curves of the last :data:`CURVES_KEPT` points asked for
            (:func:`zrm_pin.planning.selfmotion.self_motion` fills it; ``arm.curves.clear()`` empties it).

    Raises:
        ParamsError: ``params`` is not a :class:`~zrm_pin.model.parameters.Params`.
        PlanningError: ``limits`` is not a :class:`~zrm_pin.limits.Limits`, or ``name`` is not text.
    """

    def __init__(self, params: Params, limits: Limits = DEFAULT_LIMITS, name: str = "custom",
                 *, _robot: Robot | None = None) -> None:
        if not isinstance(params, Params):
            raise ParamsError("params", params, f"params is a {type(params).__name__}, not a Params; give "
                              "zrm_pin.Params(...) or use Arm.exact(), Arm.table_i() or Arm.from_file(path)")
        self.limits = a_limits(limits)
        if not isinstance(name, str):
            raise PlanningError(f"name = {shown(name)} is not text; give a label such as \"exact\" or a file name")
        self.params = params
        self.name = name
        h = mass_matrix_diagonal(params)
        self.h_diagonal = h
        self.lam = h / h[0]
        for arr in (self.h_diagonal, self.lam):
            arr.flags.writeable = False
        self.l1, self.l5, self.l9 = params.l[0], params.l[4], params.l[8]
        #: ``(l1, l5, l9, lambda1, lambda2, lambda3)`` as floats, for the scalar fast paths.
        self.scalars: tuple[float, ...] = (float(self.l1), float(self.l5), float(self.l9),
                                            *(float(v) for v in self.lam))
        self.curves = _Kept(CURVES_KEPT)
        self._grids = _Kept(GRIDS_KEPT)
        self._robot = _robot

    # -- constructors ------------------------------------------------------
    @classmethod
    def exact(cls, gravity: bool = True) -> Arm:
        """Return Table I made exact: Eq. (10)'s solution nearest the printed ``lc`` (the paper's arm).

        Args:
            gravity: True for Table I's g (9.81 m/s^2 along -y), False for space (g = 0).

        Raises:
            ParamsError: ``gravity`` is not True or False (another g: ``Arm(replace(arm.params, g=...))``).
        """
        g = _gravity(gravity)
        p = solve_balance(TABLE_I, near=TABLE_I.lc)
        return cls(p if g else replace(p, g=0.0), name="exact")

    @classmethod
    def table_i(cls, gravity: bool = True) -> Arm:
        """Return Table I as printed (it satisfies Eq. (10) only to its printed digits).

        ``gravity`` is as in :meth:`exact`.
        """
        return cls(TABLE_I if _gravity(gravity) else replace(TABLE_I, g=0.0), name="table-i")

    @classmethod
    def design(cls, name: str, gravity: bool = True) -> Arm:
        """Return a design of the paper by name: ``"exact"`` or ``"table-i"``; ``gravity`` as in :meth:`exact`.

        Raises:
            ChoiceError: Unknown design name.
            ParamsError: ``gravity`` is not True or False.
        """
        name = choice(name, "design", DESIGNS)
        return cls.exact(gravity) if name == "exact" else cls.table_i(gravity)

    @classmethod
    def from_file(cls, path: str | os.PathLike[str], limits: Limits = DEFAULT_LIMITS) -> Arm:
        """Return the arm of a TOML parameter file (see :mod:`zrm_pin.model.parameters`).

        Raises:
            InputFileError: The file cannot be read or is not TOML.
            ParamsError: A value is invalid.
        """
        return cls(load_params(path), limits, name=os.path.basename(os.fspath(path)))

    def with_limits(self, limits: Limits | None = None, *, alpha1: tuple[float, float] | None = None,
                    alpha2: tuple[float, float] | None = None, margin: float | None = None) -> Arm:
        """Return this arm under other joint limits: a whole :class:`~zrm_pin.limits.Limits`, or fields of it.

        The robot, which does not depend on the limits, is shared.

        Raises:
            PlanningError: ``limits`` is not a :class:`~zrm_pin.limits.Limits`, or a field is invalid.
        """
        new = self.limits if limits is None else a_limits(limits)
        if alpha1 is not None or alpha2 is not None or margin is not None:
            new = Limits(new.alpha1 if alpha1 is None else alpha1, new.alpha2 if alpha2 is None else alpha2,
                         new.margin if margin is None else margin)
        return Arm(self.params, new, self.name, _robot=self._robot)

    def without_gravity(self) -> Arm:
        """Return this arm in space: the same parameters with ``g = 0``."""
        return Arm(replace(self.params, g=0.0), self.limits, self.name)

    # -- derived -----------------------------------------------------------
    @property
    def gravity(self) -> float:
        """Gravity magnitude [m/s^2], along -y."""
        return self.params.g

    @property
    def robot(self) -> Robot:
        """The Pinocchio model of this arm (URDF tree and three closures), built on first use."""
        if self._robot is None:
            from .model.robot import load_robot

            self._robot = load_robot(self.params)
        return self._robot

    @functools.cached_property
    def reachable_radii(self) -> tuple[float, float]:
        """``(rmin, rmax)`` [m]: the range of ``|FK|`` over admissible poses (grid estimate, +-1 mm)."""
        a1 = np.linspace(*self.limits.alpha1, 801)[:, None]
        a2 = np.linspace(*self.limits.alpha2, 801)[None, :]
        ok = self.limits.admits_relative(a1, a2)
        a12 = a1 + a2
        v = (self.l1 - self.l5 * np.cos(a1) + self.l9 * np.cos(a12), -self.l5 * np.sin(a1) + self.l9 * np.sin(a12))
        r = np.hypot(*v)[ok]
        return float(r.min()), float(r.max())

    def alpha1_terms(self, a1: ArrayLike, with_limits: bool = True) -> Alpha1Grid:
        """Return the :class:`Alpha1Grid` terms at alpha1 values ``a1`` [rad] (the limit terms if asked)."""
        a1 = reals(a1, "a1")
        with_limits = flag(with_limits, "with_limits", meaning="the limit terms too")
        l1, l5, l9 = self.l1, self.l5, self.l9
        ca, sa = np.cos(a1), np.sin(a1)
        wx, wy = l1 * ca - l5, l1 * sa
        a1m = slack1 = None
        if with_limits:
            lim = self.limits
            a1m = np.mod(a1, TWO_PI)
            slack1 = np.minimum(np.minimum(a1m - lim.alpha1[0], lim.alpha1[1] - a1m),
                                distance_to_multiple(a1m, math.pi) - lim.margin)
        return Alpha1Grid(a1, ca, sa, np.arctan2(wy, wx), 2 * l1 * l5 * ca, 2 * l9 * np.hypot(wx, wy),
                          l1 - l5 * ca, -l5 * sa, a1m, slack1)

    def alpha1_grid(self, n: int) -> Alpha1Grid:
        """Return the terms on ``n`` evenly spaced alpha1 values over the alpha1 limits (kept, read-only).

        Raises:
            PlanningError: ``n`` is not an integer from 2 to :data:`~zrm_pin._checks.MAX_SAMPLES`.
        """
        n = count(n, "n", 2, PlanningError, maximum=MAX_SAMPLES, what="alpha1 samples")
        grid = self._grids.get(n)
        if grid is None:
            grid = self.alpha1_terms(np.linspace(*self.limits.alpha1, n))
            for arr in grid:
                if arr is not None:
                    arr.flags.writeable = False
            self._grids.put(n, grid)
        return grid

    def __repr__(self) -> str:
        return f"<Arm {self.name!r}: g = {self.params.g:g} m/s^2, {self.limits.describe()}>"


def _gravity(value: object) -> bool:
    """Return the ``gravity`` switch of the constructors: True or False only (not ``"9.81"``, not 1.62)."""
    return flag(value, "gravity", lambda text: ParamsError("g", value, text + "; for another g, use "
                                                           "Arm(dataclasses.replace(arm.params, g=...))"),
                meaning=f"g = {TABLE_I.g:g} m/s^2 along -y")
