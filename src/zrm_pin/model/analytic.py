"""The paper's closed-form dynamics (Appendix A), with its erratum corrected.

``tau = H(q) qdd + V(q, qd) + G(q)`` (Eq. 6) in the three absolute angles
``q = [q1, q2, q3]`` [rad] of the link sets 1-4-6, 2-5-8 and 3-7-9; torques
[N m]. These functions are the independent reference against which the
Pinocchio model of :mod:`zrm_pin.model.robot` is tested.

Erratum. Appendix A prints the second term of ``v2`` as
``-(m8 l7 lc8 + m9 l5 lc9) sin(q2 - q3) qd3^2``. Lagrange's equations with
``h23 = c23 cos(q2 - q3)``, ``c23 = m9 l5 lc9 - m8 l7 lc8`` (Eq. A1, which
Pinocchio confirms) give ``+c23 sin(q2 - q3) qd3^2``, that is
``-(m8 l7 lc8 - m9 l5 lc9) sin(q2 - q3) qd3^2``: the sign of the
``m9 l5 lc9`` term is wrong in print. ``v3`` prints the same coefficient with
the right sign. :func:`coriolis` uses the corrected term; the paper's printed
version is kept as :func:`coriolis_as_printed` so the difference can be shown.

Beyond the paper, the same equations with a real arm's additions (:mod:`zrm_pin.model.hardware`),
written out by hand as the reference of the Pinocchio model's payload and rotors:

* a payload of mass ``m`` at ``r = u1 + u2 + u3`` with ``u1 = l1 e(q1)``, ``u2 = -l5 e(q2)``,
  ``u3 = R(q3) (offset - [l9, 0])`` (the end effector E plus the offset in link 9's frame), and inertia
  ``J`` turning with q3: ``h_ij += m u_i . u_j + J [i = j = 3]``, and by Newton on the point,
  ``tau_i += m u_i' . (r'' + g y) + J qdd3 [i = 3]`` with ``u_i' = d u_i / d q_i``;
* a rotor (inertia ``J``, gear ratio ``N``) turning at ``N qd_i`` relative to the base:
  ``h_ii += J N^2`` and the angular momentum about the base axis ``+= J N qd_i``;
* the angular momentum about the axis of the links and the payload is ``1^T H qd``: turning every absolute
  angle by the same amount turns those bodies rigidly about O, so the momentum conjugate to that turn
  is the angular momentum about the axis (:func:`momentum_row`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._checks import has_shape, params_error, state, state_batch
from .hardware import hardware_of
from .parameters import Params, a_params

if TYPE_CHECKING:
    from .hardware import Motors, Payload

#: What every function here checks (zrm_pin._checks): ``p`` a Params; ``q``, ``qd``, ``qdd``, ``tau`` three
#: finite real numbers each [rad, rad/s, rad/s^2, N m], angles at most 1e6 rad and the others 1e30 (so that
#: no result overflows); ``payload`` a Payload or None, ``motors`` a Motors or None. A bad one raises a ParamsError
#: naming the argument.


def coupling_coefficients(p: Params) -> tuple[float, float, float]:
    """Return c12, c13, c23 with h_ij = c_ij cos(q_i - q_j) [kg m^2]."""
    a_params(p)
    l1, l2, l3, _, l5, _, l7, _, _ = p.l
    _, _, _, m4, m5, m6, m7, m8, m9 = p.m
    _, _, _, lc4, lc5, lc6, lc7, lc8, lc9 = p.lc
    c12 = m4 * l2 * lc4 - m5 * l1 * lc5 - m8 * l1 * lc8 - m9 * l1 * l5
    c13 = m6 * l3 * lc6 + m7 * l1 * lc7 + m8 * l1 * l7 - m9 * l1 * lc9
    c23 = m9 * l5 * lc9 - m8 * l7 * lc8
    return c12, c13, c23


def mass_matrix_diagonal(p: Params) -> NDArray[np.float64]:
    """Return the constant diagonal [h11, h22, h33] of H (Eq. A1) [kg m^2]."""
    a_params(p)
    l1, l2, l3, _, l5, _, l7, _, _ = p.l
    m1, m2, m3, m4, m5, m6, m7, m8, m9 = p.m
    I1, I2, I3, I4, I5, I6, I7, I8, I9 = p.I
    lc1, lc2, lc3, lc4, lc5, lc6, lc7, lc8, lc9 = p.lc
    h11 = I1 + I4 + I6 + m1 * lc1**2 + m4 * lc4**2 + m6 * lc6**2 + (m5 + m7 + m8 + m9) * l1**2
    h22 = I2 + I5 + I8 + m2 * lc2**2 + m5 * lc5**2 + m8 * lc8**2 + m4 * l2**2 + m9 * l5**2
    h33 = I3 + I7 + I9 + m3 * lc3**2 + m7 * lc7**2 + m9 * lc9**2 + m6 * l3**2 + m8 * l7**2
    return np.array([h11, h22, h33])


def mass_matrix(p: Params, q: ArrayLike, payload: Payload | None = None,
                motors: Motors | None = None) -> NDArray[np.float64]:
    """Return the 3 x 3 mass matrix H(q) of Eq. (A1) [kg m^2], with a payload and rotors if given.

    Args:
        p: Parameter set.
        q: Absolute angles [q1, q2, q3] [rad].
        payload: A payload on link 9 (see the module notes), or None.
        motors: The rotors and gears (``J N^2`` on the diagonal), or None.
    """
    a_params(p)
    q1, q2, q3 = q = state(q, "q", "rad")
    payload, motors = hardware_of(payload, motors)
    c12, c13, c23 = coupling_coefficients(p)
    h12 = c12 * np.cos(q1 - q2)
    h13 = c13 * np.cos(q1 - q3)
    h23 = c23 * np.cos(q2 - q3)
    h11, h22, h33 = mass_matrix_diagonal(p)
    H = np.array([[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]])
    if payload is not None:
        u = _payload_vectors(p, payload, q)
        H = H + payload.mass * (u @ u.T)
        H[2, 2] += payload.inertia
    if motors is not None:
        H = H + np.diag(np.asarray(motors.rotor_inertia) * np.asarray(motors.gear_ratio) ** 2)
    return H


def _payload_vectors(p: Params, payload: Payload, q: ArrayLike) -> NDArray[np.float64]:
    """Return the rows ``u1, u2, u3`` whose sum is the payload's CM (see the module notes), (3, 2) [m]."""
    q1, q2, q3 = np.asarray(q, dtype=float)
    wx, wy = payload.offset[0] - p.l[8], payload.offset[1]
    c3, s3 = np.cos(q3), np.sin(q3)
    return np.array([[p.l[0] * np.cos(q1), p.l[0] * np.sin(q1)], [-p.l[4] * np.cos(q2), -p.l[4] * np.sin(q2)],
                     [c3 * wx - s3 * wy, s3 * wx + c3 * wy]])


def payload_point(p: Params, payload: Payload, q: ArrayLike) -> NDArray[np.float64]:
    """Return the payload's CM in the base plane [m] (2 values): E plus the offset in link 9's frame."""
    a_params(p)
    payload, q = _a_payload(payload), state(q, "q", "rad")
    return np.asarray(_payload_vectors(p, payload, q).sum(axis=0), dtype=np.float64)


def payload_torques(p: Params, payload: Payload, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
    """Return the motor torques [N m] that carry the payload alone, by Newton on its CM (module notes)."""
    a_params(p)
    payload, q = _a_payload(payload), state(q, "q", "rad")
    qd, qdd = state(qd, "qd", "rad/s"), state(qdd, "qdd", "rad/s^2")
    return _payload_torques(p, payload, q, qd, qdd)


def _a_payload(payload: object) -> Payload:
    """Return ``payload`` if it is a Payload (None and other objects refused)."""
    from .hardware import Payload

    if not isinstance(payload, Payload):
        raise params_error("payload", payload)(f"payload is a {type(payload).__name__}, not a Payload; give "
                                               "Payload(mass=..., inertia=..., offset=(x, y))")
    return payload


def _payload_torques(p: Params, payload: Payload, q: NDArray[np.float64], qd: NDArray[np.float64],
                     qdd: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`payload_torques` of checked arguments."""
    u = _payload_vectors(p, payload, q)
    du = u @ np.array([[0.0, 1.0], [-1.0, 0.0]])  # d u_i / d q_i: u_i turned by +90 degrees
    acc = qdd @ du - (qd**2) @ u + np.array([0.0, p.g])
    tau = payload.mass * (du @ acc)
    tau[2] += payload.inertia * qdd[2]
    return np.asarray(tau, dtype=np.float64)


def links_center_of_mass(p: Params, q: ArrayLike) -> NDArray[np.float64]:
    """Return the nine links' CM in the base plane [m] (2 values): ``sum_i k_i e(q_i) / M`` (Eq. A3's k)."""
    q = state(q, "q", "rad")
    k = gravity_coefficients(p)
    return np.array([k @ np.cos(q), k @ np.sin(q)]) / float(sum(p.m))


def momentum_row(p: Params, q: ArrayLike, payload: Payload | None = None,
                 motors: Motors | None = None) -> NDArray[np.float64]:
    """Return ``k(q)`` with the angular momentum about the base axis ``L = k . qd`` [kg m^2] (3 values).

    ``1^T H(q)`` for the links and the payload (see the module notes) plus ``J N`` per rotor.
    """
    payload, motors = hardware_of(payload, motors)
    k = mass_matrix(p, q, payload).sum(axis=0)
    if motors is not None:
        k = k + np.asarray(motors.rotor_inertia) * np.asarray(motors.gear_ratio)
    return np.asarray(k, dtype=np.float64)


def coriolis(p: Params, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """Return the centripetal vector V(q, qd) of Eq. (A2), corrected [N m].

    Args:
        p: Parameter set.
        q: Absolute angles [rad].
        qd: Angular rates [rad/s].
    """
    q1, q2, q3 = state(q, "q", "rad")
    w1, w2, w3 = state(qd, "qd", "rad/s") ** 2
    c12, c13, c23 = coupling_coefficients(p)
    s12, s13, s23 = np.sin(q1 - q2), np.sin(q1 - q3), np.sin(q2 - q3)
    v1 = c12 * s12 * w2 + c13 * s13 * w3
    v2 = -c12 * s12 * w1 + c23 * s23 * w3  # erratum: printed as -(m8 l7 lc8 + m9 l5 lc9)
    v3 = -c13 * s13 * w1 - c23 * s23 * w2
    return np.array([v1, v2, v3])


def coriolis_as_printed(p: Params, q: ArrayLike, qd: ArrayLike) -> NDArray[np.float64]:
    """Return V(q, qd) exactly as Appendix A prints it (with its sign error) [N m]."""
    v = coriolis(p, q, qd)
    q1, q2, q3 = state(q, "q", "rad")
    w1, _, w3 = state(qd, "qd", "rad/s") ** 2
    c12, _, _ = coupling_coefficients(p)
    printed = -(p.m[7] * p.l[6] * p.lc[7] + p.m[8] * p.l[4] * p.lc[8])
    v[1] = -c12 * np.sin(q1 - q2) * w1 + printed * np.sin(q2 - q3) * w3
    return v


def gravity_coefficients(p: Params) -> NDArray[np.float64]:
    """Return k with G = g [k1 cos q1, k2 cos q2, k3 cos q3] (Eq. A3) [kg m]."""
    a_params(p)
    l1, l2, l3, _, l5, _, l7, _, _ = p.l
    m1, m2, m3, m4, m5, m6, m7, m8, m9 = p.m
    lc1, lc2, lc3, lc4, lc5, lc6, lc7, lc8, lc9 = p.lc
    k1 = m1 * lc1 + m4 * lc4 + m6 * lc6 + (m5 + m7 + m8 + m9) * l1
    k2 = m2 * lc2 + m4 * l2 - m5 * lc5 - m8 * lc8 - m9 * l5
    k3 = m3 * lc3 + m6 * l3 + m7 * lc7 + m8 * l7 - m9 * lc9
    return np.array([k1, k2, k3])


def gravity(p: Params, q: ArrayLike) -> NDArray[np.float64]:
    """Return the gravity torques G(q) of Eq. (A3) [N m] (gravity along -y)."""
    k = gravity_coefficients(p)
    return p.g * k * np.cos(state(q, "q", "rad"))


def inverse_dynamics(p: Params, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, payload: Payload | None = None,
                     motors: Motors | None = None) -> NDArray[np.float64]:
    """Return the motor torques of Eq. (6), H qdd + V + G [N m], with a payload and rotors if given.

    The payload's torques are :func:`payload_torques`; a rotor adds ``J N^2 qdd_i``.
    """
    payload, motors = hardware_of(payload, motors)
    q, qd, qdd = state(q, "q", "rad"), state(qd, "qd", "rad/s"), state(qdd, "qdd", "rad/s^2")
    tau = mass_matrix(p, q) @ qdd + coriolis(p, q, qd) + gravity(p, q)
    if payload is not None:
        tau = tau + _payload_torques(p, payload, q, qd, qdd)
    if motors is not None:
        tau = tau + np.asarray(motors.rotor_inertia) * np.asarray(motors.gear_ratio) ** 2 * qdd
    return np.asarray(tau, dtype=np.float64)


def forward_dynamics(p: Params, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> NDArray[np.float64]:
    """Return qdd = H^-1 (tau - V - G) [rad/s^2] for motor torques tau [N m]."""
    rhs = state(tau, "tau", "N m") - coriolis(p, q, qd) - gravity(p, q)
    return np.asarray(np.linalg.solve(mass_matrix(p, q), rhs), dtype=np.float64)


def inverse_dynamics_batch(p: Params, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
    """Return the motor torques of Eq. (6) for many states at once, shape (..., 3) [N m].

    The same expressions as :func:`inverse_dynamics`, vectorized over the leading axes of
    ``q``, ``qd``, ``qdd`` (each (..., 3)); equal to it to rounding (1e-16 relative).
    """
    qa, qda, qdda = (state_batch(x, name, unit) for x, name, unit in ((q, "q", "rad"), (qd, "qd", "rad/s"),
                                                                       (qdd, "qdd", "rad/s^2")))
    try:
        shape = np.broadcast_shapes(qa.shape, qda.shape, qdda.shape)
    except ValueError:
        raise params_error("q", q)(f"the shapes do not fit together (q {has_shape(qa.shape)}, qd "
                                   f"{has_shape(qda.shape)}, qdd {has_shape(qdda.shape)}); give states of one "
                                   "shape (..., 3)") from None
    q1, q2, q3 = qa[..., 0], qa[..., 1], qa[..., 2]
    w = qda * qda
    a1, a2, a3 = qdda[..., 0], qdda[..., 1], qdda[..., 2]
    c12, c13, c23 = coupling_coefficients(p)
    h11, h22, h33 = mass_matrix_diagonal(p)
    gk = p.g * gravity_coefficients(p)
    d12, d13, d23 = q1 - q2, q1 - q3, q2 - q3
    h12, h13, h23 = c12 * np.cos(d12), c13 * np.cos(d13), c23 * np.cos(d23)
    s12, s13, s23 = c12 * np.sin(d12), c13 * np.sin(d13), c23 * np.sin(d23)
    out = np.empty(shape)
    out[..., 0] = (h11 * a1 + h12 * a2 + h13 * a3) + (s12 * w[..., 1] + s13 * w[..., 2]) + gk[0] * np.cos(q1)
    out[..., 1] = (h12 * a1 + h22 * a2 + h23 * a3) + (-s12 * w[..., 0] + s23 * w[..., 2]) + gk[1] * np.cos(q2)
    out[..., 2] = (h13 * a1 + h23 * a2 + h33 * a3) + (-s13 * w[..., 0] - s23 * w[..., 1]) + gk[2] * np.cos(q3)
    return out


class InverseDynamicsFunction:
    """The closed-form inverse dynamics of a parameter set as a callable, with a vectorized form.

    ``f(q, qd, qdd)`` is :func:`inverse_dynamics` for one state (three torques [N m]);
    ``f.batch(q, qd, qdd)`` is :func:`inverse_dynamics_batch` for (N, 3) arrays of states.
    :mod:`zrm_pin.timing` uses ``batch`` when a callable has one: TOPPRA's torque coefficients
    and the dense torque checks are then one numpy evaluation instead of thousands of calls.

    Args:
        p: Parameter set.
    """

    def __init__(self, p: Params) -> None:
        self.params = a_params(p)

    def __call__(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Return the three motor torques [N m] for one state."""
        return inverse_dynamics(self.params, q, qd, qdd)

    def batch(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> NDArray[np.float64]:
        """Return the motor torques [N m] for (N, 3) arrays of states, shape (N, 3)."""
        return inverse_dynamics_batch(self.params, q, qd, qdd)
