"""The arm: one parameter set, its joint limits and every constant derived from them.

An :class:`Arm` is what every planning, timing and simulation function takes. It owns

* the parameter set (:class:`~zrm_pin.model.parameters.Params`: lengths, masses, inertias, CM distances,
  gravity), what a real arm adds to it (:mod:`zrm_pin.model.hardware`: a payload, the motors' rotors and
  gears, joint friction; None for the paper's ideal arm) and the joint limits (:class:`~zrm_pin.limits.Limits`);
* the constants derived from them, computed once: the lengths ``l1, l5, l9`` of the kinematics (Eq. 16) [m],
  the momentum row and the plane normal (below), the constant diagonal ``h_ii`` of the mass matrix [kg m^2],
  the reachable radii [m] and the point-independent arrays of the self-motion closed form on an alpha1 grid
  (Eq. 17);
* the self-motion curves of the last points asked for (:attr:`Arm.curves`);
* the Pinocchio model (:attr:`Arm.robot`, built on first use from the parameter set, the payload and the
  motors). The arm owns the robot; the robot does not know the arm;
* the base it sits on: fixed (``arm.base`` is None, the paper's) or a free-floating body in the plane
  (:class:`~zrm_pin.model.hardware.FloatingBase`, :meth:`Arm.with_base`: the arm on a satellite), whose model
  (:attr:`Arm.floating_robot`, :mod:`zrm_pin.model.floating`) is built on first use. A floating base needs
  gravity off: with gravity on the whole spacecraft would be in free fall, and the weight would put no moment
  on the base; it is refused (use ``Arm.exact(gravity=False)`` or :meth:`Arm.without_gravity`).

The plane. The base feels no moment when the angular momentum about the base axis, ``L = k(q) . qd``, stays
zero; when ``k`` is constant that holds on every plane ``k . q = b``, whose normal is ``lambda = k / k1``
(Eq. 14). ``k`` comes from the robot's momentum (Pinocchio's centroidal map about O): for the paper's arm
``k = [h11, h22, h33]`` (Eq. A1); a rotor adds ``J N`` (its momentum), not the ``J N^2`` it adds to the joint's
inertia, so an arm with geared motors has a plane of its own. When ``k`` is not constant (a design off
Eq. (10), or a payload not re-balanced) no plane is reactionless; ``lambda`` is then defined from the mean of
``k`` over the relative angles (its constant part, which is ``[h11, h22, h33]`` for any parameter set), and
:meth:`Arm.balance_effects` reports how far the normal at a configuration strays from it.

An arm never changes: :meth:`Arm.with_limits`, :meth:`Arm.without_gravity`, :meth:`Arm.with_payload`,
:meth:`Arm.with_motors`, :meth:`Arm.with_friction` and :meth:`Arm.with_base` return new arms.

Units: SI (m, kg, kg m^2, rad, m/s^2).
"""

from __future__ import annotations

import functools
import os
from collections import OrderedDict
from collections.abc import Hashable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import MAX_SAMPLES, ErrorClass, choice, count, flag, reals, shown
from ..errors import ParamsError, PlanningError
from ..limits import DEFAULT_LIMITS, Limits, a_limits
from ..model.chain import chain_tip
from ..model.design import solve_balance
from ..model.hardware import FloatingBase, Friction, Motors, Payload, hardware_of
from ..model.parameter_file import load_design
from ..model.parameters import TABLE_I, Params
from .alpha1_grid import Alpha1Grid
from .balance import BalanceEffects

if TYPE_CHECKING:
    from ..model.floating import FloatingRobot
    from ..model.robot import Robot

__all__ = ["Arm", "CURVES_KEPT", "DESIGNS", "GRIDS_KEPT", "a_robot", "an_arm"]

#: The paper's designs by name: Table I made exact (Eq. 10) and Table I as printed.
DESIGNS = ("exact", "table-i")

#: Self-motion curves an arm keeps (the last points asked for).
CURVES_KEPT = 32

#: Evenly spaced alpha1 grids an arm keeps (one per sample count).
GRIDS_KEPT = 16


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
        payload: A payload carried at the end effector, or None. One of zero mass and inertia is None.
        motors: The motors' rotors and gears, or None (the paper's direct drive). Rotors all of zero
            inertia are None.
        friction: Joint friction (used by the simulation), or None. All-zero friction is None.
        base: The base: None (fixed, the default) or a :class:`~zrm_pin.model.hardware.FloatingBase`
            (free-floating, gravity off).

    Attributes:
        params: The parameter set.
        limits: The joint limits.
        name: The label.
        l1, l5, l9: The lengths of the forward kinematics (Eq. 16) [m].
        curves: The self-motion curves of the last :data:`CURVES_KEPT` points asked for
            (:func:`zrm_pin.planning.selfmotion.self_motion` fills it; ``arm.curves.clear()`` empties it).

    Raises:
        ParamsError: ``params`` is not a :class:`~zrm_pin.model.parameters.Params`, or ``payload``,
            ``motors``, ``friction``, ``base`` not of their class (or None); a floating base with gravity on.
        PlanningError: ``limits`` is not a :class:`~zrm_pin.limits.Limits`, or ``name`` is not text.
    """

    def __init__(self, params: Params, limits: Limits = DEFAULT_LIMITS, name: str = "custom",
                 *, payload: Payload | None = None, motors: Motors | None = None, friction: Friction | None = None,
                 base: FloatingBase | None = None, _robot: Robot | None = None) -> None:
        if not isinstance(params, Params):
            raise ParamsError("params", params, f"params is a {type(params).__name__}, not a Params; give "
                              "zrm_pin.Params(...) or use Arm.exact(), Arm.table_i() or Arm.from_file(path)")
        self.limits = a_limits(limits)
        if not isinstance(name, str):
            raise PlanningError(f"name = {shown(name)} is not text; give a label such as \"exact\" or a file name")
        self._payload, self._motors = hardware_of(payload, motors)
        if friction is not None and not isinstance(friction, Friction):
            raise ParamsError("friction", friction, f"friction = {shown(friction)} is not a Friction; give "
                              "Friction(coulomb=..., viscous=...) or None")
        self._friction = None if friction is None or friction.is_zero else friction
        self._base = _base_of(base, params.g)
        self._floating: FloatingRobot | None = None
        self.params = params
        self.name = name
        self.l1, self.l5, self.l9 = params.l[0], params.l[4], params.l[8]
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
        """Return the arm of a TOML parameter file, with its payload, motors, friction and base tables.

        See :func:`zrm_pin.model.parameter_file.load_design` for the file.

        Raises:
            InputFileError: The file cannot be read or is not TOML.
            ParamsError: A value is invalid, or the file has a ``[base]`` table and g > 0 (set g = 0).
        """
        d = load_design(path)
        return cls(d.params, limits, name=os.path.basename(os.fspath(path)), payload=d.payload, motors=d.motors,
                   friction=d.friction, base=d.base)

    # -- the real arm --------------------------------------------------------
    @property
    def payload(self) -> Payload | None:
        """The payload carried at the end effector, or None."""
        return self._payload

    @property
    def motors(self) -> Motors | None:
        """The motors' rotors and gears, or None (direct drive, rotors part of the links)."""
        return self._motors

    @property
    def friction(self) -> Friction | None:
        """The joints' friction, or None (ideal joints)."""
        return self._friction

    @property
    def base(self) -> FloatingBase | None:
        """The base: None when fixed (the paper's), else the free-floating base body."""
        return self._base

    def with_base(self, base: FloatingBase | None) -> Arm:
        """Return this arm on the base ``base`` (None: fixed), the rest unchanged; the fixed robot is shared.

        Raises:
            ParamsError: ``base`` is not a :class:`~zrm_pin.model.hardware.FloatingBase` or None, or this arm
                has gravity on (a floating base in gravity is a spacecraft in free fall: use
                :meth:`without_gravity`).
        """
        return Arm(self.params, self.limits, self.name, payload=self._payload, motors=self._motors,
                   friction=self._friction, base=base, _robot=self._robot)

    @property
    def floating_robot(self) -> FloatingRobot:
        """The Pinocchio model of this arm on its floating base (:mod:`zrm_pin.model.floating`), built on first use.

        Raises:
            ParamsError: The arm's base is fixed (``arm.base`` is None): give one with :meth:`with_base`.
        """
        if self._base is None:
            raise ParamsError("base", None, "this arm's base is fixed; give it a floating base first: "
                              "arm.with_base(FloatingBase(mass=..., inertia=...))")
        if self._floating is None:
            from ..model.floating import load_floating

            self._floating = load_floating(self.robot, self._base)
        return self._floating

    def with_payload(self, payload: Payload | None) -> Arm:
        """Return this arm carrying ``payload`` (None: none), the rest unchanged.

        Raises:
            ParamsError: ``payload`` is not a :class:`~zrm_pin.model.hardware.Payload` or None.
        """
        return Arm(self.params, self.limits, self.name, payload=payload, motors=self._motors, friction=self._friction,
                   base=self._base)

    def with_motors(self, motors: Motors | None) -> Arm:
        """Return this arm with the rotors and gears ``motors`` (None: direct drive), the rest unchanged.

        Raises:
            ParamsError: ``motors`` is not a :class:`~zrm_pin.model.hardware.Motors` or None.
        """
        return Arm(self.params, self.limits, self.name, payload=self._payload, motors=motors, friction=self._friction,
                   base=self._base)

    def with_friction(self, friction: Friction | None) -> Arm:
        """Return this arm with joint friction ``friction`` (None: none); the robot, which has none, is shared.

        Raises:
            ParamsError: ``friction`` is not a :class:`~zrm_pin.model.hardware.Friction` or None.
        """
        return Arm(self.params, self.limits, self.name, payload=self._payload, motors=self._motors,
                   friction=friction, base=self._base, _robot=self._robot)

    @property
    def ideal(self) -> Arm:
        """This arm without payload, rotors and friction: the paper's arm of the same parameter set (its base kept)."""
        if self._payload is None and self._motors is None and self._friction is None:
            return self
        return Arm(self.params, self.limits, self.name, base=self._base)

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
        arm = Arm(self.params, new, self.name, payload=self._payload, motors=self._motors, friction=self._friction,
                  base=self._base, _robot=self._robot)
        arm._floating = self._floating
        for key in ("momentum_row", "lam", "h_diagonal", "scalars"):  # none depends on the limits
            if key in self.__dict__:
                arm.__dict__[key] = self.__dict__[key]
        return arm

    def without_gravity(self) -> Arm:
        """Return this arm in space: the same parameters with ``g = 0`` (payload, motors, friction, base kept)."""
        return Arm(replace(self.params, g=0.0), self.limits, self.name, payload=self._payload, motors=self._motors,
                   friction=self._friction, base=self._base)

    # -- derived -----------------------------------------------------------
    @property
    def gravity(self) -> float:
        """Gravity magnitude [m/s^2], along -y."""
        return self.params.g

    @property
    def robot(self) -> Robot:
        """The Pinocchio model of this arm (URDF tree, three closures, payload and rotors), built on first use."""
        if self._robot is None:
            from ..model.robot import load_robot

            self._robot = load_robot(self.params, payload=self._payload, motors=self._motors)
        return self._robot

    @functools.cached_property
    def momentum_row(self) -> NDArray[np.float64]:
        """``k``: the angular momentum about the base axis per unit rate of q1, q2, q3 [kg m^2] (read-only).

        The robot's :meth:`~zrm_pin.model.robot.Robot.mean_momentum_row`: the row itself when it is constant (a
        balanced arm), its mean over the relative angles otherwise. ``[h11, h22, h33]`` for the paper's arm,
        ``h_ii + J_i N_i`` with rotors.
        """
        k = self.robot.mean_momentum_row()
        k.flags.writeable = False
        return k

    @functools.cached_property
    def lam(self) -> NDArray[np.float64]:
        """The plane normal ``k / k1`` (Eq. 14, from the momentum; see the module notes) [-] (read-only).

        ``[1, h22/h11, h33/h11]`` for the paper's arm.
        """
        lam = self.momentum_row / self.momentum_row[0]
        lam.flags.writeable = False
        return lam

    @functools.cached_property
    def h_diagonal(self) -> NDArray[np.float64]:
        """``[h11, h22, h33]``: the diagonal of the reduced mass matrix, constant for this mechanism [kg m^2].

        From CRBA (Eq. A1 for the paper's arm; a payload and the rotors' ``J N^2`` included). Read-only.
        """
        h = np.diag(self.robot.mass_matrix(np.zeros(3))).copy()
        h.flags.writeable = False
        return h

    @functools.cached_property
    def scalars(self) -> tuple[float, ...]:
        """``(l1, l5, l9, lambda1, lambda2, lambda3)`` as floats, for the scalar fast paths."""
        return (float(self.l1), float(self.l5), float(self.l9), *(float(v) for v in self.lam))

    def balance_effects(self, n: int = 1000, seed: int = 0) -> BalanceEffects:
        """Return what this arm's payload and motors do to the balance, against the same arm without them.

        The CM offset, the couplings of H and the gravity torque (on ``n`` random configurations,
        :func:`~zrm_pin.model.robot.check_balance`), the plane normal against the ideal arm's and how far the
        normal at a configuration strays from ``lambda``. The base moment of a motion is
        :func:`zrm_pin.motion.plan`'s verdict (it reads this arm's plane and robot).

        Raises:
            ParamsError: ``n`` is not an integer in 1..1_000_000, or ``seed`` not an integer >= 0.
        """
        from ..model.robot import check_balance

        loaded, ideal = check_balance(self.robot, n, seed), check_balance(self.ideal.robot, n, seed)
        return BalanceEffects(
            configurations=n, cm_offset=float(loaded["max_cm_offset"]),
            ideal_cm_offset=float(ideal["max_cm_offset"]), off_diagonal=float(loaded["max_off_diagonal"]),
            ideal_off_diagonal=float(ideal["max_off_diagonal"]),
            gravity_torque=float(loaded["max_gravity_torque"]), lam=self.lam, ideal_lam=self.ideal.lam,
            lam_change=float(np.abs(self.lam - self.ideal.lam).max()),
            lam_variation=float(loaded["max_plane_variation"]), momentum_row=self.momentum_row,
            h_diagonal=self.h_diagonal, mass=self.robot.mass)

    @functools.cached_property
    def reachable_radii(self) -> tuple[float, float]:
        """``(rmin, rmax)`` [m]: the range of ``|FK|`` over admissible poses (grid estimate, +-1 mm)."""
        a1 = np.linspace(*self.limits.alpha1, 801)[:, None]
        a2 = np.linspace(*self.limits.alpha2, 801)[None, :]
        ok = self.limits.admits_relative(a1, a2)

        a12 = a1 + a2  # the tip at q1 = 0: |FK| does not depend on q1
        v = chain_tip((self.l1, self.l5, self.l9), (1.0, np.cos(a1), -np.cos(a12)), (0.0, np.sin(a1), -np.sin(a12)))
        r = np.hypot(*v)[ok]
        return float(r.min()), float(r.max())

    def alpha1_terms(self, a1: ArrayLike, with_limits: bool = True) -> Alpha1Grid:
        """Return the :class:`Alpha1Grid` terms at alpha1 values ``a1`` [rad] (the limit terms if asked)."""
        a1 = reals(a1, "a1")
        with_limits = flag(with_limits, "with_limits", meaning="the limit terms too")
        return Alpha1Grid.at((self.l1, self.l5, self.l9), a1, self.limits if with_limits else None)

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

    def __getstate__(self) -> dict[str, Any]:
        """Return the arm for pickling (to worker processes) without its robot, which is rebuilt on first use.

        Pinocchio's constraint models do not pickle; the robot is derived from the parameters, payload and motors.
        """
        state = self.__dict__.copy()
        state["_robot"] = None
        state["_floating"] = None
        return state

    def __repr__(self) -> str:
        extra = "".join(f", {what}" for what, x in (("payload", self._payload), ("motors", self._motors),
                                                    ("friction", self._friction)) if x is not None)
        if self._base is not None:
            extra += f", floating base {self._base.name!r} ({self._base.mass:g} kg, {self._base.inertia:g} kg m^2)"
        return f"<Arm {self.name!r}: g = {self.params.g:g} m/s^2{extra}, {self.limits.describe()}>"




def _base_of(base: object, g: float) -> FloatingBase | None:
    """Return the arm's base checked: None (fixed) or a :class:`FloatingBase` with gravity off."""
    if base is None:
        return None
    if not isinstance(base, FloatingBase):
        raise ParamsError("base", base, f"base = {shown(base)} is not a FloatingBase; give FloatingBase(mass=..., "
                          "inertia=..., cm=(x, y)) or None for a fixed base")
    if g != 0.0:
        raise ParamsError("base", base, f"a floating base with gravity on (g = {g:g} m/s^2) is a spacecraft in free "
                          "fall, whose weight puts no moment on it; turn gravity off (Arm.exact(gravity=False), "
                          "arm.without_gravity(), --gravity off)")
    return base


def _gravity(value: object) -> bool:
    """Return the ``gravity`` switch of the constructors: True or False only (not ``"9.81"``, not 1.62)."""
    return flag(value, "gravity", lambda text: ParamsError("g", value, text + "; for another g, use "
                                                           "Arm(dataclasses.replace(arm.params, g=...))"),
                meaning=f"g = {TABLE_I.g:g} m/s^2 along -y")


def an_arm(value: object, caller: str) -> Arm:
    """Return ``value`` if it is an :class:`~zrm_pin.arm.Arm`; else say what ``caller`` takes."""
    if not isinstance(value, Arm):
        raise PlanningError(f"{caller}() takes an Arm first, not a {type(value).__name__}; give zrm_pin.Arm.exact(), "
                            "zrm_pin.Arm.from_file(path) or zrm_pin.Arm(params)")
    return value


def a_robot(value: object, error: ErrorClass, name: str = "robot", *, arm: bool = True) -> Robot:
    """Return the :class:`~zrm_pin.model.robot.Robot` of an :class:`~zrm_pin.arm.Arm`, or ``value`` if it is a robot.

    ``name`` is what the message calls the argument (``"robot"``, ``"controller"``); ``arm=False`` refuses an
    arm too (for a callee that takes the robot its caller unwrapped).
    """
    from ..model.robot import Robot

    robot = value.robot if arm and isinstance(value, Arm) else value
    if not isinstance(robot, Robot):
        if not arm:
            raise error(f"{name} is a {type(value).__name__}, not a Robot; give an arm's .robot or "
                        "zrm_pin.load_robot(...)")
        raise error(f"{name} is a {type(value).__name__}, not a Robot or an Arm; give zrm_pin.Arm.exact() "
                    "(or another Arm), its .robot or zrm_pin.load_robot(...)")
    return robot
