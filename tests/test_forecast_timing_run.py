"""Ride the Wave on the real sea through the real processes: the USV forecasts its deck's motion, the
multirotor waits low over the crest, commits in a lull the forecast finds, and lands within the
limits; every decision is logged with the forecast that justified it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import Run, completed, execute_runs
from landing import config
from landing.bus import channels
from landing.bus.messages import landing_decision_t

pytestmark = pytest.mark.system  # runs of the whole system

# A seed whose first lull comes within the scenario's 60 s: on these seeds the forecast takes
# 20-40 s to learn the hull's motion well enough to be trusted a second ahead.
RUNS = {"ride": Run("Ride the Wave on the sea", "sea", ("usv.strategy=ride_the_wave", "sim.seed=3"))}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return execute_runs(RUNS, tmp_path_factory.mktemp("forecast_timing"))


def _bound(goal, decision, confidence: float) -> list[float]:
    """The tilt bound (deg) at each of the goal's forecast points inside the decision's window."""
    age = (decision.utime - goal.utime) * 1e-6
    step = goal.tilt_forecast_step
    bounds = []
    for k in range(goal.tilt_forecast_count):
        ahead = (k + 1) * step - age
        if decision.window_start - step / 2 <= ahead <= decision.window_end + step / 2:
            roll = abs(goal.roll_forecast[k]) + confidence * goal.roll_forecast_std[k]
            pitch = abs(goal.pitch_forecast[k]) + confidence * goal.pitch_forecast_std[k]
            bounds.append(math.degrees(math.hypot(roll, pitch)))
    return bounds


def test_it_lands_within_the_limits_after_committing_on_the_forecast(runs):
    s = completed(runs, "ride")
    assert s["outcome"] == "landed" and s["violations"] == [], (s["outcome"], s["violations"])
    decisions = s["landing_decisions"]
    assert decisions["commits"] >= 1
    # the last commit sent it down, and the contact came within a few seconds of it
    last_commit = max(d["t"] for d in decisions["decisions"] if d["decision"] == "commit")
    assert 0 < s["t_touchdown"] - last_commit < 5.0, (last_commit, s["t_touchdown"])


def test_every_decision_is_logged_with_the_forecast_that_justified_it(runs):
    s, run = completed(runs, "ride"), runs["ride"][1]
    scenario = config.load("sea", list(RUNS["ride"].overrides))
    received = {(m.utime, m.sequence): m for m in run.messages("USV_GOAL_RELAYED")}
    decisions = run.messages("UAV_LANDING_DECISION")
    assert decisions
    for d in decisions:
        goal = received[d.forecast_utime, d.forecast_sequence]  # a goal the multirotor was sent
        assert d.confidence == pytest.approx(scenario["landing"]["quiescent_confidence"])
        assert list(d.tilt_bound) == pytest.approx(_bound(goal, d, d.confidence), abs=1e-3)
        assert d.max_tilt_bound == pytest.approx(max(d.tilt_bound), abs=1e-4)
        if d.decision == landing_decision_t.COMMIT:
            assert d.window_start == 0 and d.window_end == pytest.approx(scenario["landing"]["quiescent_window"])
            assert d.max_tilt_bound <= scenario["landing"]["quiescent_tilt"] + 1e-4
            # the forecast reached through the whole window
            assert goal.tilt_forecast_count * goal.tilt_forecast_step - (d.utime - goal.utime) * 1e-6 \
                >= d.window_end - goal.tilt_forecast_step / 2
        else:
            assert d.max_tilt_bound > scenario["landing"]["abort_tilt"]
    assert s["abort_reasons"].get("tilt_forecast", 0) == sum(d.decision == landing_decision_t.ABORT for d in decisions)


def test_it_waited_low_over_the_crest_until_it_committed(runs):
    s, run = completed(runs, "ride"), runs["ride"][1]
    scenario = config.load("sea", list(RUNS["ride"].overrides))
    status = run["UAV_STATUS"]
    # descending (tilt_active) only from the first commit on
    first_commit = s["landing_decisions"]["first_commit"]
    assert s["tilt_active_time"] >= first_commit - 1e-9
    uav, goal = run["UAV_STATE"], run["USV_GOAL_RELAYED"]
    crest = np.interp(uav.t, goal.t, goal["position"][:, 2] + goal["heave_amplitude"])
    height = uav["position"][:, 2] - crest
    # just before the commit it hovered at the wait, within eps3
    before = (uav.t > first_commit - 0.5) & (uav.t <= first_commit)
    assert np.all(np.abs(height[before] - scenario["landing"]["wait_height"]) <= scenario["landing"]["eps3"] + 1e-6)
    assert len(status)


def test_the_forecast_is_measured_and_the_goal_carries_only_its_skilful_part(runs):
    s, run = completed(runs, "ride"), runs["ride"][1]
    f = s["deck_forecast"]
    assert f["horizons"][0] == 0.5 and f["horizons"][-1] == 5.0
    for name in ("heave", "roll", "pitch"):  # half a second ahead it beats both references
        assert f["skill_persistence"][name][0] > 0.5 and f["skill_climatology"][name][0] > 0.5, name
    forecasts = {m.utime: m for m in run.messages("USV_DECK_FORECAST")}
    stride = round(config.load("sea", [])["forecast"]["send_spacing"] / forecasts[next(iter(forecasts))].step)
    for goal in run.messages("USV_GOAL"):
        forecast = forecasts[goal.utime]
        assert goal.tilt_forecast_count == min(forecast.usable // stride, channels.MAX_TILT_FORECAST)
        for k in range(goal.tilt_forecast_count):
            assert goal.roll_forecast[k] == forecast.roll[(k + 1) * stride - 1]
