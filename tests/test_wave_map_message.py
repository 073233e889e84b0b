"""The WAVE_MAP message: what the learner sends, and what a reader of the bus rejects (landing.bus.rules)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from landing.bus import channels, rules
from landing.bus.messages import usv_state_t
from landing.bus.wave_map import from_message, to_message
from landing.wavemap import field_learner, gp, kernel
from landing.wavemap.field import FieldEstimate

CHANNEL = channels.channel("WAVE_MAP")


@pytest.fixture(scope="module")
def estimate() -> gp.WaveMapEstimate:
    """A fitted map of 20 observations of the paper's wave along x = 5..15 m."""
    learner = gp.WaveMapLearner(observation_interval=0.3, refit_interval=5.0, period_bounds=(2.0, 20.0))
    for k in range(20):
        t = 0.4 * k
        learner.observe(5.0 + 0.5 * k, 0.0, t, 0.3 + 0.2 * math.cos(2 * math.pi * t / 5.0))
    return learner.estimate(8.0)


@pytest.fixture(scope="module")
def tilt_field() -> FieldEstimate:
    """A tilt field of 5 windows along x = 0..15 m."""
    learner = field_learner.FieldLearner(window=5.0, memory=300.0)
    for k in range(300):
        t = 0.1 * k
        learner.observe(0.5 * t, 0.0, t, 0.02 * math.exp(-0.05 * t) * (1.0 + 0.3 * math.sin(3.0 * t)))
    return learner.estimate(30.0)


def gate_at(usv_utime: int) -> rules.Gate:
    """A reader whose USV clock is usv_utime (the map rule is held to it)."""
    gate = rules.Gate()
    state = usv_state_t()
    state.utime = usv_utime
    gate.accept(channels.channel("USV_STATE"), state.encode())
    return gate


def test_the_message_carries_the_map_exactly(estimate):
    msg = to_message(estimate, 8_000_000)
    back = from_message(type(msg).decode(msg.encode()))
    np.testing.assert_array_equal(back.support, estimate.support)
    np.testing.assert_array_equal(back.weights, estimate.weights)
    np.testing.assert_array_equal(back.hyper, estimate.hyper)
    assert (back.prior_mean, back.n_observations, back.fitted_at) == (estimate.prior_mean, 20, estimate.fitted_at)
    points = np.array([[7.0, 0.0, 9.0], [30.0, 2.0, 1.0]])
    np.testing.assert_array_equal(back.mean(points), estimate.mean(points))


def test_a_valid_map_is_accepted_and_an_older_one_is_stale(estimate):
    gate = gate_at(8_000_000)
    assert gate.accept(CHANNEL, to_message(estimate, 8_000_000).encode()) is not None
    assert gate.accept(CHANNEL, to_message(estimate, 8_000_000).encode()) is None
    assert gate.rejected == {(CHANNEL, "stale"): 1}


@pytest.mark.parametrize("points", [kernel.SUPPORT_POINTS - 1, kernel.SUPPORT_POINTS + 1])
def test_a_map_of_another_size_is_rejected(estimate, points):
    msg = to_message(estimate, 8_000_000)
    msg.n_support = points
    msg.support = (msg.support + [[0.0, 0.0, 0.0]])[:points]
    msg.weight = (msg.weight + [0.0])[:points]
    gate = gate_at(8_000_000)
    assert gate.accept(CHANNEL, msg.encode()) is None
    assert gate.rejected == {(CHANNEL, "field"): 1}


@pytest.mark.parametrize("field", ["support", "weight", "prior_mean", "hyper"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_map_is_rejected(estimate, field, bad):
    msg = to_message(estimate, 8_000_000)
    if field == "support":
        msg.support[3][1] = bad
    elif field == "prior_mean":
        msg.prior_mean = bad
    else:
        getattr(msg, field)[2] = bad
    gate = gate_at(8_000_000)
    assert gate.accept(CHANNEL, msg.encode()) is None
    assert gate.rejected == {(CHANNEL, "non_finite"): 1}


def test_a_hyperparameter_not_positive_or_a_map_far_ahead_is_rejected(estimate):
    gate = gate_at(8_000_000)
    for value in (0.0, -1.0):
        msg = to_message(estimate, 8_000_000)
        msg.hyper[kernel.HYPER_NAMES.index("l_env")] = value
        assert gate.accept(CHANNEL, msg.encode()) is None
    assert gate.accept(CHANNEL, to_message(estimate, 8_000_000 + channels.MAX_LEAD_US + 1).encode()) is None
    assert gate.rejected == {(CHANNEL, "field"): 2, (CHANNEL, "future"): 1}


def test_the_message_carries_the_tilt_field_exactly(tilt_field):
    msg = to_message(tilt_field, 30_000_000)
    assert msg.model == msg.MODEL_FIELD
    back = from_message(type(msg).decode(msg.encode()))
    for name in ("support", "weights", "hyper", "factor"):
        np.testing.assert_array_equal(getattr(back, name), getattr(tilt_field, name))
    assert (back.prior, back.n_windows, back.fitted_at) == (tilt_field.prior, 5, tilt_field.fitted_at)
    points = np.array([[7.0, 0.0], [40.0, 3.0]])
    np.testing.assert_array_equal(back.bound(points, 1.0), tilt_field.bound(points, 1.0))
    assert gate_at(30_000_000).accept(CHANNEL, msg.encode()) is not None


@pytest.mark.parametrize("field", ["field_support", "field_weight", "field_prior", "field_hyper", "field_factor"])
def test_a_tilt_field_with_a_nan_in_its_mean_or_its_variance_is_rejected(tilt_field, field):
    msg = to_message(tilt_field, 30_000_000)
    if field == "field_prior":
        msg.field_prior = math.nan
    elif field in ("field_support", "field_factor"):
        getattr(msg, field)[1][0] = math.nan
    else:
        getattr(msg, field)[0] = math.nan
    gate = gate_at(30_000_000)
    assert gate.accept(CHANNEL, msg.encode()) is None
    assert gate.rejected == {(CHANNEL, "non_finite"): 1}


def test_a_tilt_field_of_another_size_or_an_unknown_model_is_rejected(tilt_field):
    gate = gate_at(30_000_000)
    unknown = to_message(tilt_field, 30_000_000)
    unknown.model = 3
    smaller = to_message(tilt_field, 30_000_000)
    smaller.n_field -= 1
    smaller.field_support, smaller.field_weight = smaller.field_support[:-1], smaller.field_weight[:-1]
    smaller.field_factor = [row[:-1] for row in smaller.field_factor[:-1]]
    for msg in (unknown, smaller):
        assert gate.accept(CHANNEL, msg.encode()) is None
    assert gate.rejected == {(CHANNEL, "field"): 2}
