"""The wind on the multirotor: its gusts' statistics, and the drag the plant feels."""
import math

import casadi as ca
import numpy as np

from landing.models import multirotor
from landing.models.integrators import rk4
from landing.models.wind import VERTICAL_INTENSITY, Gusts, Wind, dynamics_in_wind

WIND = Wind(speed=5.0, direction=0.0, gust_intensity=1.5, gust_time=2.0, drag=0.04)
STEP = 0.02  # s, the multirotor's control period


def test_gusts_have_the_asked_intensity_and_correlation_time():
    gusts = Gusts(WIND, STEP, seed=1)
    samples = np.array([gusts.next() for _ in range(500_000)]) - WIND.mean  # 10,000 s: 5,000 tau
    sigma = WIND.gust_intensity * np.array([1.0, 1.0, VERTICAL_INTENSITY])
    # the standard deviation of a Gauss-Markov record of T = 5000 tau is known to ~ sqrt(tau / T) = 1.4 %
    assert np.allclose(samples.std(axis=0), sigma, rtol=0.05)
    lag = round(WIND.gust_time / STEP)
    for axis in range(3):
        x = samples[:, axis]
        correlation = np.corrcoef(x[:-lag], x[lag:])[0, 1]
        assert abs(correlation - math.exp(-1.0)) < 0.03, (axis, correlation)
    assert np.allclose(samples.mean(axis=0), 0.0, atol=0.1 * sigma)


def test_gusts_are_seeded():
    a, b, c = Gusts(WIND, STEP, seed=1), Gusts(WIND, STEP, seed=1), Gusts(WIND, STEP, seed=2)
    first = [a.next() for _ in range(10)]
    assert np.array_equal(first, [b.next() for _ in range(10)])
    assert not np.allclose(first, [c.next() for _ in range(10)])


def test_a_level_multirotor_at_hover_thrust_is_carried_off_as_quadratic_drag_has_it():
    x, uw = ca.SX.sym("x", multirotor.NX), ca.SX.sym("uw", multirotor.NU + 3)  # input and wind, held
    step = ca.Function("step", [x, uw], [rk4(dynamics_in_wind(WIND.drag), x, uw, 0.01)])
    state = np.array([0, 0, 5, 0, 0, 0, 1, 0, 0, 0], dtype=float)
    hover_in_wind = np.array([multirotor.GRAVITY, 0, 0, 0, *WIND.mean])
    for _ in range(2_000):
        state = np.ravel(step(state, hover_in_wind))
    # dv_rel/dt = -d v_rel^2 from v_rel = V: v_rel(t) = V / (1 + d V t), here after 20 s
    relative = WIND.speed / (1 + WIND.drag * WIND.speed * 20.0)
    assert np.allclose(state[3:6], [WIND.speed - relative, 0.0, 0.0], atol=1e-6)


def test_the_tilt_that_holds_station_against_the_wind_balances_the_drag():
    # c sin(theta) = d V^2 against the wind, c cos(theta) = g
    drag_acc = WIND.drag * WIND.speed**2
    theta = math.atan2(drag_acc, multirotor.GRAVITY)
    thrust = math.hypot(drag_acc, multirotor.GRAVITY)
    # pitched about body y by -theta: the body z axis leans towards -x, against the wind along +x
    q = [math.cos(theta / 2), 0.0, -math.sin(theta / 2), 0.0]
    state = np.array([0, 0, 5, 0, 0, 0, *q])
    xdot = np.ravel(dynamics_in_wind(WIND.drag)(state, [thrust, 0, 0, 0, *WIND.mean]))
    assert np.allclose(xdot[3:6], 0.0, atol=1e-9)
    # the same vehicle without wind accelerates against it
    still = np.ravel(dynamics_in_wind(WIND.drag)(state, [thrust, 0, 0, 0, 0, 0, 0]))
    assert still[3] < -drag_acc * 0.99
