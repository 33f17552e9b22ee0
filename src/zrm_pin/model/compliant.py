"""The arm on a compliant base (a truck, a rover, a Shuttle's arm): the floating base's body on springs and dampers.

:class:`CompliantBase` is the base body of :class:`~zrm_pin.model.hardware.FloatingBase` (mass, inertia about the
motor axis O, CM offset) held to the ground by a rotational spring and damper about O, ``K`` [N m/rad] and ``C``
[N m s/rad], and in translation either rigidly (the default: the base pinned to the ground on the motor axis, it
only rocks) or by springs and dampers at O along the ground's x and y, ``(KX, KY)`` [N/m] and ``(CX, CY)``
[N s/m]. :func:`load_compliant` builds it on the floating model of :mod:`zrm_pin.model.floating` (the planar root
joint carrying the base body and the arm's tree, its three closures); the rigid translation is one more closure,
a point constraint between the base joint's origin and the ground, so the same constrained dynamics run. The
springs and dampers act as generalized forces on the planar joint (:meth:`CompliantRobot.base_forces`).

Gravity acts as on the fixed base (on, along -y, unless the arm's is off). The springs are preloaded so that the
start configuration is at rest: they carry the static moment (and, with translational springs, the weight) the
base feels there (:attr:`CompliantRobot.preload`). On the balanced design with the base CM on the axis gravity
puts no moment about O in any configuration, so the base's equilibrium never moves; otherwise a motion ends with
the base deflected to a new static equilibrium (:meth:`CompliantRobot.equilibrium`), about which the residual
vibration is measured, and gravity adds a pendulum stiffness ``dg/dtheta`` to the rotational spring.

The base's modes (:meth:`CompliantRobot.modes`): the coupled system linearised at a configuration, the arm's
joints held by their servo. The computed-torque law makes each joint a spring ``Kp H`` and damper ``Kd H`` on the
arm's mass matrix ``H`` (the law's ``e'' + Kd e' + Kp e`` loaded by the base's acceleration), so the linear system
on ``(base, motors)`` is ``M x'' + C x' + K x = 0`` with ``M`` the reduced mass matrix of the base coordinates and
the motors, ``K`` the springs (plus gravity's pendulum stiffness ``dg/dtheta`` on the rotation) and the servo's,
``C`` the dampers and the servo's. The base's modes are the undamped ones (``K phi = w^2 M phi``) mostly in the
base's coordinates; their natural frequencies and damping ratios are those of the damped system's eigenvalues
(``|lambda|``, ``-Re lambda / |lambda|``). With the joints held rigidly (``servo=None``) the rocking mode is the
rigid arm's on the spring, ``I_base + sum(H)`` about O. A mode with ``zeta >= 1`` is overdamped: allowed, it has
no damped period (a shaper cannot be tuned to it).

Units: SI (kg, kg m^2, m, rad, N/m, N m/rad, N s/m, N m s/rad, rad/s, Hz, J).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from .._checks import finite, positive, shown
from ..errors import ParamsError
from .floating import FloatingRobot, load_floating
from .hardware import FloatingBase
from .robot import Robot

__all__ = ["EXAMPLE_COMPLIANT", "BaseModes", "CompliantBase", "CompliantRobot", "load_compliant"]

#: Finite-difference step of the gravity stiffness [rad].
_STEP = 1e-6


def _positive(value: object, name: str, unit: str) -> float:
    """Return ``value`` as a finite float > 0 [unit], or raise a ParamsError naming ``name``."""
    return positive(value, name, unit, lambda m: ParamsError(name, value, m))


def _non_negative(value: object, name: str, unit: str) -> float:
    """Return ``value`` as a finite float >= 0 [unit], or raise a ParamsError naming ``name``."""
    v = finite(value, name, lambda m: ParamsError(name, value, m), bound=None)
    if v < 0:
        raise ParamsError(name, value, f"{name} = {shown(value)} must be >= 0 [{unit}]; give 0 for none")
    return v


@dataclass(frozen=True)
class CompliantBase:
    """The base body on springs and dampers to the ground (see the module notes).

    Attributes:
        body: The base body (mass [kg], inertia about the motor axis [kg m^2], CM offset [m]).
        stiffness: Rotational stiffness about the motor axis ``K`` [N m/rad], > 0.
        damping: Rotational damping ``C`` [N m s/rad], >= 0.
        translational_stiffness: ``(KX, KY)`` [N/m], each > 0, or None: the base pinned on the motor axis.
        translational_damping: ``(CX, CY)`` [N s/m], each >= 0 (ignored when pinned).
        name: A label for reports.

    Raises:
        ParamsError: A stiffness that is not > 0, a damping that is not >= 0, or a body that is not a FloatingBase.
    """

    body: FloatingBase
    stiffness: float
    damping: float = 0.0
    translational_stiffness: tuple[float, float] | None = None
    translational_damping: tuple[float, float] = (0.0, 0.0)
    name: str = "custom"

    def __post_init__(self) -> None:
        if not isinstance(self.body, FloatingBase):
            raise ParamsError("base.body", self.body, f"base.body = {shown(self.body)} is not a FloatingBase; give "
                              "FloatingBase(mass=..., inertia=..., cm=(x, y))")
        object.__setattr__(self, "stiffness", _positive(self.stiffness, "base stiffness K", "N m/rad"))
        object.__setattr__(self, "damping", _non_negative(self.damping, "base damping C", "N m s/rad"))
        if self.translational_stiffness is not None:
            kx, ky = _pair(self.translational_stiffness, "base translational stiffness")
            object.__setattr__(self, "translational_stiffness",
                               (_positive(kx, "base stiffness KX", "N/m"), _positive(ky, "base stiffness KY", "N/m")))
        cx, cy = _pair(self.translational_damping, "base translational damping")
        object.__setattr__(self, "translational_damping",
                           (_non_negative(cx, "base damping CX", "N s/m"),
                            _non_negative(cy, "base damping CY", "N s/m")))

    @property
    def pinned(self) -> bool:
        """True when the base is pinned to the ground on the motor axis (no translational springs)."""
        return self.translational_stiffness is None

    @property
    def stiffnesses(self) -> NDArray[np.float64]:
        """The springs' stiffness on the planar joint's coordinates ``(x, y, theta)`` [N/m, N/m, N m/rad] (3,);
        zero in translation when pinned (the pin holds it)."""
        kx, ky = (0.0, 0.0) if self.translational_stiffness is None else self.translational_stiffness
        return np.array([kx, ky, self.stiffness])

    @property
    def dampings(self) -> NDArray[np.float64]:
        """The dampers on ``(x, y, theta)`` [N s/m, N s/m, N m s/rad] (3,); zero in translation when pinned."""
        cx, cy = (0.0, 0.0) if self.pinned else self.translational_damping
        return np.array([cx, cy, self.damping])

    def with_stiffness(self, factor: float) -> CompliantBase:
        """Return this base with every spring ``factor`` times stiffer (``factor = s^2`` scales its modes by ``s``)."""
        f = _positive(factor, "stiffness factor", "-")
        kt = None if self.translational_stiffness is None else (self.translational_stiffness[0] * f,
                                                                 self.translational_stiffness[1] * f)
        return CompliantBase(self.body, self.stiffness * f, self.damping, kt, self.translational_damping,
                             f"{self.name} x{f:.4g} stiffness")

    def describe(self) -> str:
        """Return one line saying the base: its body, springs and dampers, in SI units."""
        b = self.body
        text = (f"compliant base {self.name}: {b.mass:.4g} kg, {b.inertia:.4g} kg m^2 about the motor axis, CM at "
                f"({b.cm[0]:.4g}, {b.cm[1]:.4g}) m; K = {self.stiffness:.4g} N m/rad, C = {self.damping:.4g} "
                "N m s/rad")
        if self.translational_stiffness is None:
            return text + "; pinned to the ground on the motor axis (translation rigid)"
        kx, ky = self.translational_stiffness
        cx, cy = self.translational_damping
        return text + f"; KX, KY = {kx:.4g}, {ky:.4g} N/m, CX, CY = {cx:.4g}, {cy:.4g} N s/m"


def _pair(value: object, name: str) -> tuple[object, object]:
    """Return the two items of ``value``, or raise a ParamsError naming ``name``."""
    items = list(value) if isinstance(value, (tuple, list, np.ndarray)) else []
    if len(items) != 2:
        raise ParamsError(name, value, f"{name} = {shown(value)} is not two values; give (x, y)")
    return items[0], items[1]


#: A made-up base: a 50 kg platform of 5 kg m^2 about the motor axis, pinned on the axis, rocking at about 2 Hz
#: with the arm on it, lightly damped (about 2 %); no real vehicle's values.
EXAMPLE_COMPLIANT = CompliantBase(FloatingBase(50.0, 5.0, (0.0, 0.0), "example-platform"), 1000.0, 3.0,
                                  name="example-platform")


@dataclass(frozen=True)
class BaseModes:
    """The base's modes at a configuration, the arm's joints held by their servo (see the module notes).

    Attributes:
        frequencies: Undamped natural frequencies [rad/s], ascending, one per base coordinate.
        damping_ratios: Their damping ratios [-] (>= 1: overdamped).
        shapes: Mass-normalised mode shapes on the base coordinates ``(x, y, theta)`` (or ``theta`` alone when
            pinned), one column per mode.
        inertia: The rocking mass matrix entry, ``I_base + sum(H)`` about O [kg m^2].
    """

    frequencies: NDArray[np.float64]
    damping_ratios: NDArray[np.float64]
    shapes: NDArray[np.float64]
    inertia: float

    @property
    def hertz(self) -> NDArray[np.float64]:
        """The natural frequencies [Hz]."""
        return self.frequencies / (2 * math.pi)

    def damped_period(self, i: int = 0) -> float:
        """Return mode ``i``'s damped period ``2 pi / (w sqrt(1 - zeta^2))`` [s] (inf when overdamped)."""
        z = float(self.damping_ratios[i])
        return math.inf if z >= 1 else 2 * math.pi / (float(self.frequencies[i]) * math.sqrt(1 - z * z))

    @property
    def overdamped(self) -> bool:
        """True when some mode is overdamped (zeta >= 1)."""
        return bool(np.any(self.damping_ratios >= 1))

    def summary(self) -> dict[str, list[float]]:
        """The JSON fields: frequencies [Hz] and damping ratios [-]."""
        return {"base_mode_frequencies_hz": [float(f) for f in self.hertz],
                "base_mode_damping_ratios": [float(z) for z in self.damping_ratios]}


@dataclass
class CompliantRobot:
    """The arm on its compliant base: the floating model, the base's springs and the pin's closure.

    Attributes:
        floating: The floating model (planar root joint, base body, the arm's tree and closures).
        base: The compliant base.
        pin: The point constraint pinning O to the ground (a ``RigidConstraintModel``), or None.
        q0: The start motor angles [rad], where the springs' preload holds the arm at rest.
        preload: The springs' preload on ``(x, y, theta)`` at zero deflection [N, N, N m] (3,).
    """

    floating: FloatingRobot
    base: CompliantBase
    pin: pin.RigidConstraintModel | None
    q0: NDArray[np.float64]
    preload: NDArray[np.float64]

    @property
    def coordinates(self) -> NDArray[np.int64]:
        """The base coordinates that move: ``theta`` (index 2) when pinned, else ``x, y, theta``."""
        return np.array([2]) if self.base.pinned else np.arange(3)

    def gravity_on_base(self, q: ArrayLike, pose: ArrayLike = (0.0, 0.0, 0.0)) -> NDArray[np.float64]:
        """Return the generalized gravity ``g`` on the base rows ``(x, y, theta)`` [N, N, N m] (3,) at motor angles
        ``q`` [rad] and base pose ``pose`` [m, m, rad]: the force (x, y, in the base frame) and the moment about
        O the base must give to hold the system still."""
        fl = self.floating
        return np.asarray(pin.computeGeneralizedGravity(fl.model, fl.data, fl.configuration(q, pose))[:3], dtype=float)

    def base_forces(self, pose: NDArray[np.float64], v_base: NDArray[np.float64]) -> NDArray[np.float64]:
        """Return the springs' and dampers' generalized force on the planar joint ``(x, y, theta)`` (3,).

        Args:
            pose: Base pose ``(x, y, theta)`` [m, m, rad] in the ground frame.
            v_base: Base velocity ``(vx, vy, omega)`` in the base frame [m/s, m/s, rad/s].

        The translational force acts at O in the ground frame, ``F = pre - K_xy p - C_xy p'`` with ``p' = R v``,
        and enters as ``R^T F``; the moment is ``pre_theta - K theta - C omega`` [N m].
        """
        c, s = math.cos(pose[2]), math.sin(pose[2])
        R = np.array([[c, -s], [s, c]])
        K, C, pre = self.base.stiffnesses, self.base.dampings, self.preload
        out = np.empty(3)
        out[:2] = R.T @ (pre[:2] - K[:2] * pose[:2] - C[:2] * (R @ v_base[:2]))
        out[2] = pre[2] - K[2] * pose[2] - C[2] * v_base[2]
        return out

    def spring_energy(self, pose: NDArray[np.float64]) -> float:
        """Return the preloaded springs' potential energy at base pose ``pose`` [m, m, rad] [J]."""
        K, pre = self.base.stiffnesses, self.preload
        return float(0.5 * K @ (pose * pose) - pre @ pose)

    def equilibrium(self, q: ArrayLike) -> float:
        """Return the base rotation [rad] at which the springs hold the arm still at motor angles ``q`` [rad] (the
        translational equilibrium stays at zero: the weight does not change). Newton on ``K theta = pre - g``."""
        th = 0.0
        k = self.base.stiffness
        for _ in range(20):
            f = self.preload[2] - k * th - self.gravity_on_base(q, (0.0, 0.0, th))[2]
            df = -k - (self.gravity_on_base(q, (0.0, 0.0, th + _STEP))[2]
                       - self.gravity_on_base(q, (0.0, 0.0, th - _STEP))[2]) / (2 * _STEP)
            step = f / df
            th -= step
            if abs(step) < 1e-15:
                break
        return th

    def modes(self, q: ArrayLike | None = None, servo: tuple[float, float] | None = None) -> BaseModes:
        """Return the base's modes at motor angles ``q`` [rad] (default the start), linearised (module notes).

        Args:
            q: The motor angles [rad] (default :attr:`q0`).
            servo: The joints' computed-torque gains ``(Kp [1/s^2], Kd [1/s])``: the joints then hold their angles
                through the servo's stiffness ``Kp H`` and damping ``Kd H`` (``H`` the arm's mass matrix), the
                coupled system is ``(base, motors)``, and the base's modes are those whose motion is mostly the
                base's; None: the joints held rigidly (the rigid arm on the springs).

        Raises:
            ParamsError: Gravity's pendulum stiffness beats the rotational spring (the base would tip over).
        """
        q = self.q0 if q is None else np.asarray(q, dtype=float)
        idx = self.coordinates
        nb = len(idx)
        rows = np.concatenate([idx, [3, 4, 5]]) if servo is not None else idx
        Mr = self.floating.reduced_mass_matrix(q)
        M = Mr[np.ix_(rows, rows)]
        kg = (self.gravity_on_base(q, (0.0, 0.0, _STEP))[2]
              - self.gravity_on_base(q, (0.0, 0.0, -_STEP))[2]) / (2 * _STEP)
        kb = np.diag(self.base.stiffnesses)
        kb[2, 2] += kg
        if kb[2, 2] <= 0:
            raise ParamsError("base stiffness K", self.base.stiffness,
                              f"base stiffness K = {self.base.stiffness:.4g} N m/rad is below gravity's pendulum "
                              f"stiffness {-kg:.4g} N m/rad: the base would tip over; give a stiffer K")
        K = np.zeros((len(rows), len(rows)))
        C = np.zeros_like(K)
        K[:nb, :nb] = kb[np.ix_(idx, idx)]
        C[:nb, :nb] = np.diag(self.base.dampings)[np.ix_(idx, idx)]
        if servo is not None:
            H = Mr[3:, 3:]
            K[nb:, nb:], C[nb:, nb:] = servo[0] * H, servo[1] * H
        w2, phi = _generalized_eig(K, M)
        share = np.einsum("ji,jk,ki->i", phi[:nb], M[:nb, :nb], phi[:nb])
        keep = np.flatnonzero(share >= 0.5)[:nb] if servo is not None else np.arange(nb)
        w = np.sqrt(w2[keep])
        freq, zeta = _damped(M, C, K, nb, w, phi[:, keep])
        return BaseModes(freq, zeta, phi[:nb, keep], float(M[nb - 1, nb - 1]))

    def tip(self, qf: ArrayLike) -> NDArray[np.float64]:
        """Return the end-effector point in the ground frame [m] (2 values)."""
        return self.floating.tip(qf)


def _damped(M: NDArray[np.float64], C: NDArray[np.float64], K: NDArray[np.float64], nb: int, w: NDArray[np.float64],
            phi: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return the natural frequencies [rad/s] and damping ratios of the damped system ``M x'' + C x' + K x = 0``
    for its undamped base modes ``w``, ``phi``: each the underdamped eigenvalue ``lambda`` of the state-space
    matrix, mostly the base's motion, nearest ``w`` (``|lambda|``, ``-Re lambda / |lambda|``); a mode with none is
    overdamped: ``w`` and the modal ratio ``phi^T C phi / (2 w)``, at least 1."""
    n = len(M)
    Mi = np.linalg.inv(M)
    lam, X = np.linalg.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]]))
    under = [(complex(lam[i]), X[:n, i]) for i in range(2 * n) if lam[i].imag > 1e-9 * abs(lam[i])]
    based = [lv for lv, x in under
             if abs(np.conj(x[:nb]) @ M[:nb, :nb] @ x[:nb]) >= 0.5 * abs(np.conj(x) @ M @ x)]
    freq, zeta = np.array(w, dtype=float), np.empty(len(w))
    for i, wi in enumerate(w):
        if based:
            j = int(np.argmin([abs(abs(lv) - wi) for lv in based]))
            lv = based.pop(j)
            freq[i], zeta[i] = abs(lv), -lv.real / abs(lv)
        else:
            zeta[i] = max(1.0, float(phi[:, i] @ C @ phi[:, i] / (2 * wi)))
    return freq, zeta


def _generalized_eig(K: NDArray[np.float64], M: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(w^2, phi)`` of ``K phi = w^2 M phi`` for symmetric K and positive definite M, ascending, ``phi``
    mass-normalised (``phi^T M phi = I``), through the Cholesky factor of M."""
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    w2, y = np.linalg.eigh(Li @ K @ Li.T)
    return w2, Li.T @ y


def load_compliant(robot: Robot, base: CompliantBase, q0: ArrayLike) -> CompliantRobot:
    """Build the arm on its compliant base, its springs preloaded to hold the start ``q0`` [rad] at rest.

    Args:
        robot: The fixed-base robot (its tree, payload, rotors and gravity are kept).
        base: The compliant base.
        q0: The start motor angles [rad] (3 values).

    Raises:
        ParamsError: ``base`` is not a :class:`CompliantBase` (and as :func:`~zrm_pin.model.floating.load_floating`).
    """
    if not isinstance(base, CompliantBase):
        raise ParamsError("base", base, f"base = {shown(base)} is not a CompliantBase; give "
                          "CompliantBase(FloatingBase(...), stiffness=..., damping=...)")
    fl = load_floating(robot, base.body)
    constraint = None
    if base.pinned:
        jid = fl.model.getJointId("base_joint")
        constraint = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, fl.model, jid, pin.SE3.Identity(), 0,
                                              pin.SE3.Identity(), pin.ReferenceFrame.LOCAL)
    q0 = np.asarray(q0, dtype=float)
    out = CompliantRobot(fl, base, constraint, q0, np.zeros(3))
    out.preload = out.gravity_on_base(q0)
    return out
