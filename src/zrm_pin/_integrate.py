"""The classical Runge-Kutta step (RK4) that every integrator of zrm_pin takes.

:func:`rk4_step` advances ``dy/dt = rate(y, t)`` by one step of ``h``. The state need not be a vector: the step
moves it only through ``advance(y, dy)`` (``y + dy`` by default), so a configuration on a manifold is moved by its
own law (Pinocchio's ``integrate`` for the floating base's planar joint, whose configuration is ``(x, y, cos,
sin)``). A second-order system ``x'' = a(x, x')`` is stepped as the first-order one on ``y = (x, v)`` with the
rate ``[v; a]`` (:func:`rk4_motion_step`).

Who takes it: the control loops of :mod:`zrm_pin.simulation.closed_loop` (fixed base) and
:mod:`zrm_pin.simulation.floating` (:func:`rk4_motion_step`), and the planner that integrates a path's
``dq/ds`` in fixed steps, :func:`zrm_pin.cases.cartesian_min_norm_path` (the reaction null-space line,
:func:`zrm_pin.planning.rns.rns_cartesian_line`, takes scipy's DOP853 with error control).
The compiled loop (``simulation/_simloop.cpp``) writes the same step in C++.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, overload

import numpy as np
from numpy.typing import NDArray

__all__ = ["rk4_motion_step", "rk4_step"]

#: The state a step advances: a vector, or a pair such as (configuration, velocity).
State = TypeVar("State")

#: The rate of the state, ``dy/dt`` at ``(y, t)`` [state unit / time unit].
Rate = Callable[[State, float], NDArray[np.float64]]


def _plus(y: NDArray[np.float64], dy: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``y + dy``: the state advanced on a vector space."""
    return y + dy


@overload
def rk4_step(rate: Rate[NDArray[np.float64]], y: NDArray[np.float64], t: float, h: float, *,
             k1: NDArray[np.float64] | None = None) -> NDArray[np.float64]: ...


@overload
def rk4_step(rate: Rate[State], y: State, t: float, h: float, *, advance: Callable[[State, NDArray[np.float64]], State],
             k1: NDArray[np.float64] | None = None) -> State: ...


def rk4_step(rate: Rate[Any], y: Any, t: float, h: float, *, advance: Callable[[Any, NDArray[np.float64]], Any] = _plus,
             k1: NDArray[np.float64] | None = None) -> Any:
    """Return the state one classical RK4 step of ``h`` after ``y``, for ``dy/dt = rate(y, t)``.

    ::

        k1 = rate(y, t)
        k2 = rate(advance(y, h/2 k1), t + h/2)
        k3 = rate(advance(y, h/2 k2), t + h/2)
        k4 = rate(advance(y, h k3), t + h)
        y(t + h) = advance(y, h/6 (k1 + 2 k2 + 2 k3 + k4))

    The rates are called in this order, each once.

    Args:
        rate: ``dy/dt`` at a state and a time, a flat array [state unit / time unit].
        y: The state at ``t``.
        t: The step's start [time unit: s for a motion, the path parameter s for a path].
        h: The step [time unit].
        advance: ``advance(y, dy)``, the state moved by the change ``dy`` (a rate times a time); default
            ``y + dy``, for a state on a vector space.
        k1: ``rate(y, t)`` if the caller has it already (it is then not evaluated again).
    """
    if k1 is None:
        k1 = rate(y, t)
    k2 = rate(advance(y, 0.5 * h * k1), t + 0.5 * h)
    k3 = rate(advance(y, 0.5 * h * k2), t + 0.5 * h)
    k4 = rate(advance(y, h * k3), t + h)
    return advance(y, h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4))


def rk4_motion_step(acceleration: Callable[[State, NDArray[np.float64], float], NDArray[np.float64]], x: State,
                    v: NDArray[np.float64], t: float, h: float, *,
                    move: Callable[[State, NDArray[np.float64]], State] = _plus,  # type: ignore[assignment]
                    a0: NDArray[np.float64] | None = None) -> tuple[State, NDArray[np.float64]]:
    """Return ``(x, v)`` one :func:`rk4_step` of ``h`` after ``(x, v)``, for ``x'' = acceleration(x, v, t)``.

    The step of the first-order system on ``(x, v)`` with the rate ``[v; a]``: the velocity is advanced by
    ``v + dv``, the configuration by ``move(x, dx)`` (``x + dx`` by default; Pinocchio's ``integrate`` for a
    configuration on a manifold, ``dx`` a velocity times a time).

    Args:
        acceleration: ``x''`` at a configuration, a velocity and a time, (nv,) [rad/s^2, m/s^2].
        x: The configuration at ``t`` [rad, m].
        v: The velocity at ``t``, (nv,) [rad/s, m/s].
        t: The step's start [s].
        h: The step [s].
        move: ``move(x, dx)``, the configuration moved by the displacement ``dx``, (nv,) [rad, m].
        a0: ``acceleration(x, v, t)`` if the caller has it already (it is then not evaluated again).
    """
    nv = len(v)

    def rate(y: tuple[State, NDArray[np.float64]], ty: float) -> NDArray[np.float64]:
        return np.concatenate((y[1], acceleration(y[0], y[1], ty)))

    def advance(y: tuple[State, NDArray[np.float64]], dy: NDArray[np.float64]) -> tuple[State, NDArray[np.float64]]:
        return move(y[0], dy[:nv]), y[1] + dy[nv:]

    k1 = None if a0 is None else np.concatenate((v, a0))
    return rk4_step(rate, (x, v), t, h, advance=advance, k1=k1)
