"""Tests of zrm_pin._integrate: the classical RK4 step, on a vector space, on a manifold and for a second-order
system."""

from __future__ import annotations

import math

import numpy as np

from zrm_pin._integrate import rk4_motion_step, rk4_step


def test_a_step_of_a_linear_system_is_the_exponential_to_fourth_order():
    """For dy/dt = A y one step is sum_{j <= 4} (h A)^j / j! applied to y, the Taylor polynomial of exp(h A)."""
    rng = np.random.default_rng(3)
    A, y, h = rng.normal(size=(4, 4)), rng.normal(size=4), 0.3
    step = rk4_step(lambda x, t: A @ x, y, 0.0, h)
    taylor, term = y.copy(), y.copy()
    for j in range(1, 5):
        term = h * A @ term / j
        taylor += term
    np.testing.assert_allclose(step, taylor, rtol=1e-13, atol=1e-14)


def test_the_error_falls_sixteenfold_when_the_step_halves():
    """On dy/dt = y^2 cos(t) (solution 1 / (1/y0 - sin t)) the error at t = 1 falls by 14 to 18 as h halves
    (fourth order), the rate evaluated at the stage times t, t + h/2, t + h/2, t + h."""
    y0 = np.array([0.5])

    def error(n: int) -> float:
        y, h = y0, 1.0 / n
        for k in range(n):
            y = rk4_step(lambda x, t: x**2 * math.cos(t), y, k * h, h)
        return abs(float(y[0]) - 1.0 / (1.0 / y0[0] - math.sin(1.0)))

    ratios = [error(n) / error(2 * n) for n in (10, 20, 40)]
    assert all(14.0 < r < 18.0 for r in ratios), ratios


def test_the_rates_are_called_once_each_in_order_and_a_given_first_rate_is_used():
    """The rate is called at t, t + h/2, t + h/2, t + h (once each); with k1 given, only the last three, and the
    step is the same bit for bit."""
    calls: list[float] = []

    def rate(y: np.ndarray, t: float) -> np.ndarray:
        calls.append(t)
        return np.sin(y) + t

    y, t, h = np.array([0.2, -1.1]), 0.7, 0.1
    full = rk4_step(rate, y, t, h)
    assert calls == [t, t + 0.5 * h, t + 0.5 * h, t + h]
    calls.clear()
    given = rk4_step(rate, y, t, h, k1=np.sin(y) + t)
    assert calls == [t + 0.5 * h, t + 0.5 * h, t + h]
    np.testing.assert_array_equal(given, full)


def test_a_state_on_the_circle_moves_as_its_angle_does():
    """The pendulum theta'' = -sin(theta) stepped on the unit circle (state e^{i theta}, advanced by multiplying by
    e^{i dtheta}) stays on the circle and equals the step of the angle itself to rounding."""
    def acc_angle(th: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        return -np.sin(th)

    def acc_circle(z: complex, v: np.ndarray, t: float) -> np.ndarray:
        return -np.array([z.imag])

    def move(z: complex, d: np.ndarray) -> complex:
        return z * complex(math.cos(d[0]), math.sin(d[0]))

    th, z, v, w = np.array([0.4]), complex(math.cos(0.4), math.sin(0.4)), np.array([1.3]), np.array([1.3])
    for _ in range(200):
        th, v = rk4_motion_step(acc_angle, th, v, 0.0, 0.05)
        z, w = rk4_motion_step(acc_circle, z, w, 0.0, 0.05, move=move)
    assert abs(abs(z) - 1.0) < 1e-13
    assert abs(z - complex(math.cos(th[0]), math.sin(th[0]))) < 1e-12
    np.testing.assert_allclose(w, v, rtol=0, atol=1e-12)


def test_the_motion_step_is_the_step_of_the_first_order_system():
    """rk4_motion_step on (x, v) equals rk4_step on the flat state [x; v] with the rate [v; a], bit for bit, and a
    given start acceleration changes nothing."""
    def acc(x: np.ndarray, v: np.ndarray, t: float) -> np.ndarray:
        return -np.sin(x) - 0.3 * v * np.cos(t) + x[::-1] * v

    x, v, t, h = np.array([0.3, -0.8, 1.9]), np.array([1.1, 0.2, -0.5]), 0.25, 0.01
    flat = rk4_step(lambda y, s: np.concatenate((y[3:], acc(y[:3], y[3:], s))), np.concatenate((x, v)), t, h)
    x1, v1 = rk4_motion_step(acc, x, v, t, h)
    np.testing.assert_array_equal(np.concatenate((x1, v1)), flat)
    x2, v2 = rk4_motion_step(acc, x, v, t, h, a0=acc(x, v, t))
    np.testing.assert_array_equal(x2, x1)
    np.testing.assert_array_equal(v2, v1)
