"""The learned wave map (landing.wavemap) against the paper's analytic f_W."""
from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from landing.models import wave
from landing.wavemap import gp, kernel

WAVE = [40.0, 0.05, math.pi / 5, 2 * math.pi / 5]  # the paper's wave: f_W has a period of 5 s
TILT_NOISE = 0.01  # rad, std of the measured pitch and roll
RATE = 10.0  # Hz at which the USV's tilt reaches the learner


def true_map(points) -> np.ndarray:
    """f_W (m^2/s^2) at each row (x, y, t) of points."""
    points = np.atleast_2d(points)
    return np.asarray(wave.WAVE_MAP(points[:, 0][None], points[:, 1][None], points[:, 2][None], WAVE)).reshape(-1)


def measured_tilt_squared(points, rng) -> np.ndarray:
    """phi^2 from noisy pitch and roll: the hull tilts by |dA_W/dt| rad per m/s, in pitch
    since the wave is long-crested along y."""
    tilt = np.sqrt(true_map(points))
    return gp.tilt_squared(tilt + rng.normal(0.0, TILT_NOISE, len(tilt)), rng.normal(0.0, TILT_NOISE, len(tilt)))


def holding(t, x=5.0):
    """A USV holding station near (x, 0) m: decimetres of drift."""
    t = np.asarray(t, dtype=float)
    return np.column_stack([x + 0.2 * np.sin(0.3 * t), 0.1 * np.cos(0.2 * t), t])


def transit(t):
    """A USV leaving x = 0 at up to 1.6 m/s and slowing down to arrive at x = 30 m at t = 30 s."""
    t = np.asarray(t, dtype=float)
    return np.column_stack([15.0 * (1 - np.cos(np.pi * np.minimum(t, 30.0) / 30.0)), 0.5 * np.sin(0.15 * t), t])


def learn(track, duration: float, seed: int, capacity: int = kernel.SUPPORT_POINTS, refit_interval: float = 5.0):
    """A learner fed the tilt along track(t) at RATE for duration (s), and its final estimate."""
    rng = np.random.default_rng(seed)
    learner = gp.WaveMapLearner(observation_interval=1.0, refit_interval=refit_interval, period_bounds=(2.0, 20.0),
                                capacity=capacity)
    times = np.arange(round(duration * RATE) + 1) / RATE
    points = track(times)
    for point, phi2 in zip(points, measured_tilt_squared(points, rng)):
        learner.observe(*point, phi2)
        if refit_interval < duration:
            learner.estimate(point[2])
    return learner, learner.estimate(duration)


def rmse(a, b) -> float:
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


@pytest.fixture(scope="module")
def held_station():
    """A learner after 32 s holding station at x = 10 m, fitted once at the end."""
    return learn(lambda t: holding(t, x=10.0), 31.9, seed=7, refit_interval=100.0)


def test_mean_approaches_the_wave_map_as_data_grows():
    """RMSE over the last second and the next period (where a landing is planned), averaged
    over three seeds, for the newest 8, 16 and 32 observations; against predicting the mean
    of the 32 observations."""
    duration = 31.9
    held_out = holding(np.linspace(duration - 1.0, duration + 5.0, 121))
    truth = true_map(held_out)
    errors = {8: [], 16: [], 32: []}
    baseline = []
    for seed in (0, 1, 2):
        for n in errors:
            learner, estimate = learn(holding, duration, seed, capacity=n, refit_interval=100.0)
            assert estimate.n_observations == n
            errors[n].append(rmse(estimate.mean(held_out), truth))
        baseline.append(rmse(np.mean([o[3] for o in learner.observations]), truth))
    mean_error = {n: float(np.mean(e)) for n, e in errors.items()}
    print("RMSE by n:", mean_error, "data mean:", np.mean(baseline))
    assert mean_error[8] > mean_error[16] > mean_error[32]
    assert mean_error[32] < 0.2 * np.mean(baseline)


def period_mean(estimate: gp.WaveMapEstimate, x: float, y: float, t: float) -> float:
    """mu at (x, y) averaged over one fitted period from t, at 101 times as the Calm strategy."""
    times = t + np.linspace(0.0, estimate.hyper[gp.PERIOD_INDEX], 101)
    return float(np.mean(estimate.mean(np.column_stack([np.full(101, x), np.full(101, y), times]))))


def test_learned_map_ranks_calm_water():
    _, estimate = learn(transit, 31.0, seed=3)
    rough, calm = period_mean(estimate, 5.0, 0.0, 31.0), period_mean(estimate, 30.0, 0.0, 31.0)
    print(f"period mean of mu: x = 5 m {rough:.3f}, x = 30 m {calm:.3f}; true "
          f"{wave.mean_wave_map(5.0, 0.0, WAVE):.3f}, {wave.mean_wave_map(30.0, 0.0, WAVE):.3f}")
    assert calm < 0.3 * rough
    assert rough == pytest.approx(wave.mean_wave_map(5.0, 0.0, WAVE), rel=0.3)


def test_map_falls_off_away_from_rough_water_seen():
    """The zero prior: after holding station in rough water the map leads away from it."""
    _, estimate = learn(lambda t: holding(t, x=2.0), 20.0, seed=4)
    here = period_mean(estimate, 2.0, 0.0, 20.0)
    assert here == pytest.approx(wave.mean_wave_map(2.0, 0.0, WAVE), rel=0.2)
    assert period_mean(estimate, 12.0, 0.0, 20.0) < 0.8 * here
    assert period_mean(estimate, 2.0, 50.0, 20.0) < 0.1 * here  # unexplored: as calm as the prior


def test_period_is_recovered_at_a_near_stationary_point(held_station):
    _, estimate = held_station
    assert estimate.hyper[gp.PERIOD_INDEX] == pytest.approx(wave.wave_map_period(WAVE), abs=0.25)
    assert estimate.fitted_at == 31.9


def test_ocp_expression_matches_the_estimate(held_station):
    _, estimate = held_station
    x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
    p = ca.SX.sym("map", kernel.MAP_PARAM_SIZE)
    mu = ca.Function("mu", [x, y, t, p], [kernel.mean(x, y, t, *kernel.split_map_params(p))])
    points = holding(np.linspace(25.0, 37.0, 50), x=10.3)
    params = kernel.pack_map_params(estimate)
    from_ocp = np.array([float(mu(*point, params)) for point in points])
    np.testing.assert_allclose(from_ocp, estimate.mean(points), rtol=1e-12, atol=1e-12)


def test_the_envelope_is_the_posterior_mean_of_the_envelope_term(held_station):
    """kernel.envelope (the Calm strategy's cost) is mu with the wave term's variance at 0,
    at any time: the slow spatial part of the same posterior."""
    _, estimate = held_station
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    support, weights = ca.DM(estimate.support.reshape(-1)), ca.DM(estimate.weights)
    ocp = ca.Function("envelope", [x, y], [kernel.envelope(x, y, support, weights, estimate.prior_mean, estimate.hyper)])
    hyper = estimate.hyper.copy()
    hyper[kernel.HYPER_NAMES.index("s_wave")] = 0.0
    envelope_only = dataclasses.replace(estimate, hyper=hyper)
    points = holding(np.linspace(0.0, 40.0, 9), x=12.0)
    expected = envelope_only.mean(points)
    np.testing.assert_allclose([float(ocp(px, py)) for px, py, _ in points], expected, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(estimate.envelope(points[:, :2]), expected, rtol=1e-12, atol=1e-14)


def test_the_envelope_ranks_calm_water_after_a_transit():
    _, estimate = learn(transit, 31.0, seed=3)
    rough, calm = estimate.envelope(np.array([[5.0, 0.0], [30.0, 0.0]]))
    print(f"envelope at x = 5 m: {rough:.3f}, at x = 30 m: {calm:.3f}")
    assert calm < 0.5 * rough


def test_pack_and_split_round_trip():
    learner, estimate = learn(holding, 4.0, seed=1, refit_interval=100.0)
    assert estimate.n_observations == 5  # below MIN_FIT_POINTS: the default hyperparameters, envelope alone
    expected = gp.default_hyper((2.0, 20.0))
    expected[kernel.HYPER_NAMES.index("s_wave")] = gp.PREFIT_WAVE_SIGMA
    np.testing.assert_array_equal(estimate.hyper, expected)
    params = kernel.pack_map_params(estimate)
    assert params.shape == (kernel.MAP_PARAM_SIZE,)
    support, weights, prior_mean, hyper = kernel.split_map_params(params)
    np.testing.assert_array_equal(support.reshape(-1, 3), estimate.support)
    np.testing.assert_array_equal(weights, estimate.weights)
    np.testing.assert_array_equal(hyper, estimate.hyper)
    assert prior_mean == estimate.prior_mean
    assert np.all(estimate.weights[5:] == 0) and np.any(estimate.weights[:5] != 0)
    np.testing.assert_array_equal(estimate.support[5:], np.tile(estimate.support[0], (kernel.SUPPORT_POINTS - 5, 1)))


def test_kernel_is_the_same_on_sx_mx_and_numbers():
    hyper = np.array([0.3, 15.0, 0.6, 2.0, 5.0, 1.2])
    a, b = np.array([1.0, 2.0, 3.0]), np.array([2.5, 1.0, 4.2])
    values = []
    for sym in (ca.SX, ca.MX):
        sa, sb, sh = sym.sym("a", 3), sym.sym("b", 3), sym.sym("h", len(kernel.HYPER_NAMES))
        values.append(float(ca.Function("k", [sa, sb, sh], [kernel.kernel(sa, sb, sh)])(a, b, hyper)))
    values.append(float(kernel.cross_covariance(a[None], b[None], hyper)[0, 0]))
    r2, dt = np.sum((a[:2] - b[:2]) ** 2), a[2] - b[2]
    by_hand = 0.3**2 * np.exp(-r2 / (2 * 15.0**2)) + 0.6**2 * np.exp(-r2 / 8.0) * np.exp(
        -2 * np.sin(np.pi * dt / 5.0) ** 2 / 1.2**2)
    np.testing.assert_allclose(values, by_hand, rtol=1e-14)


def test_empty_map_is_publishable():
    learner = gp.WaveMapLearner(1.0, 5.0, (2.0, 20.0))
    estimate = learner.estimate(0.0)
    assert estimate.n_observations == 0 and np.all(estimate.weights == 0) and estimate.prior_mean == 0
    assert np.all(estimate.hyper > 0)  # wave_map_t requires each hyperparameter > 0
    params = kernel.pack_map_params(estimate)
    assert params.shape == (kernel.MAP_PARAM_SIZE,) and np.all(np.isfinite(params))
    np.testing.assert_array_equal(estimate.mean(np.array([[3.0, 1.0, 2.0], [40.0, 0.0, 7.0]])), 0.0)


@pytest.mark.parametrize("bad", [(math.nan, 0, 0, 0.1), (0, math.inf, 0, 0.1), (0, 0, math.nan, 0.1),
                                 (0, 0, 0, math.nan)])
def test_observe_rejects_non_finite_input(bad):
    learner = gp.WaveMapLearner(1.0, 5.0, (2.0, 20.0))
    with pytest.raises(ValueError):
        learner.observe(*bad)
    assert len(learner.observations) == 0


def test_observations_are_thinned_and_bounded():
    learner = gp.WaveMapLearner(observation_interval=1.0, refit_interval=5.0, period_bounds=(2.0, 20.0), capacity=10)
    kept = [learner.observe(0.1 * k, 0.0, k / RATE, 0.5) for k in range(301)]  # 30 s at 10 Hz
    assert sum(kept) == 31
    times = [o[2] for o in learner.observations]
    assert len(times) == 10 and times == [float(s) for s in range(21, 31)]  # the newest 10
    assert np.all(np.diff(times) >= 1.0)
    assert not learner.observe(0.0, 0.0, 30.5, 0.5)


def test_refits_on_schedule_and_reweights_on_new_data():
    rng = np.random.default_rng(5)
    learner = gp.WaveMapLearner(observation_interval=1.0, refit_interval=5.0, period_bounds=(2.0, 20.0))
    points = holding(np.arange(20.0))
    for point, phi2 in zip(points[:8], measured_tilt_squared(points[:8], rng)):
        learner.observe(*point, phi2)
    first = learner.estimate(7.0)
    assert first.fitted_at == 7.0 and first.n_observations == 8
    assert learner.estimate(7.5) is first  # nothing changed
    learner.observe(*points[8], 0.7)
    second = learner.estimate(8.0)
    assert second.fitted_at == 7.0 and second.n_observations == 9
    np.testing.assert_array_equal(second.hyper, first.hyper)
    assert not np.array_equal(second.weights, first.weights)
    third = learner.estimate(12.0)
    assert third.fitted_at == 12.0
