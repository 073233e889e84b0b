"""The learned tilt field (landing.wavemap.field, field_learner), without the simulator: a USV that
sails through a field whose expected squared tilt is known."""
from __future__ import annotations

import math

import numpy as np
import pytest

from landing.wavemap import field_learner
from landing.wavemap.field import FieldEstimate

SPEED, RATE, DURATION = 0.5, 10.0, 60.0  # m/s along x, tilt samples per s, s


def truth(x):
    """E[phi^2] (rad^2): rough water at x = 0 calming by a factor e every 15 m."""
    return 0.03 * np.exp(-np.asarray(x) / 15.0)


def sail(seed: int, duration: float = DURATION) -> tuple[field_learner.FieldLearner, FieldEstimate]:
    """The learner after a transit at SPEED along y = 0, phi^2 = roll^2 + pitch^2 of independent
    Gaussian roll and pitch of variance truth / 2 each (exponential about truth), held for 0.5 s."""
    rng = np.random.default_rng(seed)
    learner = field_learner.FieldLearner(window=5.0, memory=300.0)
    phi2 = 0.0
    for k in range(int(duration * RATE)):
        t = k / RATE
        x = SPEED * t
        if k % 5 == 0:  # the hull's tilt changes over about half a second
            phi2 = float(np.sum(rng.normal(0.0, math.sqrt(truth(x) / 2), 2) ** 2))
        learner.observe(x, 0.0, t, phi2)
    return learner, learner.estimate(duration)


@pytest.fixture(scope="module")
def sailed():
    return [sail(seed) for seed in range(8)]


def test_the_field_is_recovered_where_the_usv_sailed(sailed):
    """Over 8 seeds, along the 30 m sailed, the median's log error stays within 2 sigma, and within
    0.35 (a factor 1.4) as a median: a window's mean of 50 samples held 0.5 s has a relative error of
    about a third."""
    x = np.linspace(2.0, 28.0, 27)
    errors, within = [], []
    for _, estimate in sailed:
        mu, sigma = estimate.log_mean_and_std(np.column_stack([x, np.zeros_like(x)]))
        error = np.abs(mu - np.log(truth(x)))
        errors.append(np.median(error))
        within.append(np.mean(error <= 2 * sigma))
    print(f"median |log error| per seed {np.round(errors, 3)}, fraction within 2 sigma {np.round(within, 2)}")
    assert np.median(errors) < 0.35
    assert np.mean(within) >= 0.8


def test_the_variance_shrinks_where_observed_and_grows_away_from_the_data(sailed):
    for _, estimate in sailed:
        s = estimate.hyper[0]
        _, sigma = estimate.log_mean_and_std([[15.0, 0.0], [15.0, 40.0], [120.0, 0.0], [-80.0, 0.0]])
        assert sigma[0] < 0.5 * s  # in the middle of the windows
        assert sigma[1] > sigma[0] and sigma[2] > sigma[0]  # off to the side, and far ahead
        assert sigma[3] == pytest.approx(s, rel=1e-3)  # far behind the start: the prior's


def test_the_map_is_positive_at_every_query(sailed):
    rng = np.random.default_rng(0)
    queries = np.vstack([rng.uniform(-1e3, 1e3, (500, 2)), rng.uniform(-5.0, 35.0, (500, 2))])
    for _, estimate in sailed:
        for kappa in (-3.0, 0.0, 1.0, 3.0):
            assert (estimate.bound(queries, kappa) > 0).all() and np.isfinite(estimate.bound(queries, kappa)).all()


def test_the_ocps_expression_is_the_gaussian_process_posterior(sailed):
    """FieldEstimate (the CasADi expression the OCPs take, its time decay folded in) against the
    posterior computed here from the windows with numpy alone."""
    learner, estimate = sailed[0]
    windows = list(learner.windows)
    points = np.array([(w.x, w.y, w.t) for w in windows])
    y = np.array([w.log_mean for w in windows])
    noise = learner.noise**2
    s, length = estimate.hyper

    def k(a, b):
        r2 = ((a[:, None, :2] - b[None, :, :2]) ** 2).sum(axis=2)
        return s**2 * np.exp(-r2 / (2 * length**2) - (a[:, None, 2] - b[None, :, 2]) ** 2 / (2 * 300.0**2))

    gram = k(points, points) + noise * np.eye(len(y))
    ones = np.ones(len(y))
    prior = ones @ np.linalg.solve(gram, y) / (ones @ np.linalg.solve(gram, ones))
    queries = np.array([[x, yq, DURATION] for x in (-10.0, 3.0, 14.5, 29.0, 60.0) for yq in (0.0, 7.0)])
    cross = k(queries, points)
    mu = prior + cross @ np.linalg.solve(gram, y - prior)
    var = s**2 - np.einsum("ij,ji->i", cross, np.linalg.solve(gram, cross.T))
    got_mu, got_sigma = estimate.log_mean_and_std(queries[:, :2])
    np.testing.assert_allclose(got_mu, mu, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got_sigma**2, np.maximum(var, 0) + 1e-6, rtol=1e-7, atol=1e-9)


def test_a_window_is_one_observation_of_its_mean_at_its_place_and_middle_time():
    learner = field_learner.FieldLearner(window=5.0, memory=300.0)
    closed = [learner.observe(2.0 + 0.1 * k, 1.0, 0.1 * k, 0.01 * (1 + k % 2)) for k in range(51)]
    assert closed == [False] * 50 + [True]  # the sample at 5.0 s closes the window it is in
    (window,) = learner.windows
    assert window.x == pytest.approx(2.0 + 0.1 * 25) and window.y == 1.0 and window.t == pytest.approx(2.5)
    assert window.log_mean == pytest.approx(math.log(np.mean([0.01 * (1 + k % 2) for k in range(51)])))
    with pytest.raises(ValueError, match="non-finite"):
        learner.observe(math.nan, 0.0, 6.0, 0.01)
