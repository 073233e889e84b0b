"""The paper's wave-aware behaviour (Sections IV-B and V), through real lockstep runs."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import Run, assert_soft_touchdown, completed, execute_runs
from landing import config
from landing.run import settings, summary

pytestmark = pytest.mark.system  # runs of the whole system

# Calm with half its lambda_s lands in rougher water (x = 33 m), where the moment of contact
# matters; without the abort, J_M^tilt alone times it, as in the paper.
ROUGHER = ("usv.lambda_s=5e4",)
NO_ABORT = ("landing.abort_deck_speed=100.0",)
RUNS = {
    "calm_lambda_s_1e3": Run("calm, lambda_s = 1e3", "calm", ("usv.lambda_s=1e3",)),
    "calm_lambda_s_1e6": Run("calm, lambda_s = 1e6", "calm", ("usv.lambda_s=1e6",)),
    "ride": Run("ride the wave, 40 s", "ride_the_wave", ("sim.duration=40",)),
    "loss_at_5s": Run("calm, 10 s link loss from 5 s", "calm", ("link.loss_windows=[[5.0, 10.0]]",)),
    "rough_blind": Run("calm, rougher water, lambda_m = 0, no abort", "calm",
                       (*ROUGHER, *NO_ABORT, "landing.lambda_m=0.0")),
    "rough_timed": Run("calm, rougher water, lambda_m = 1e4, no abort", "calm", (*ROUGHER, *NO_ABORT)),
    # the untimed landing with the abort on: it gives the rough contacts up and tries again
    "rough_blind_abort": Run("calm, rougher water, lambda_m = 0", "calm", (*ROUGHER, "landing.lambda_m=0.0")),
    # Fig. 6 in Calm's own water: lambda_m <= 1.3e4 lands at once (the window is calm), larger waits
    "calm_lambda_m_3e4": Run("calm, lambda_m = 3e4", "calm", ("landing.lambda_m=3e4",)),
    # the real-time budget: two Ipopt iterations a warm solve, for both controllers
    "calm_budget_2": Run("calm, 2 iterations a period", "calm",
                         ("uav.realtime.max_iterations=2", "usv.realtime.max_iterations=2")),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory, shared_runs):
    """name -> (summary, log) of every run above, two at a time, and of the shared Calm and Cooperative runs."""
    return execute_runs(RUNS, tmp_path_factory.mktemp("strategies"), shared_runs, ("calm", "cooperative"))


def test_calm_lands_in_calmer_water_than_cooperative_after_a_longer_trip(runs):
    calm, coop = completed(runs, "calm"), completed(runs, "cooperative")
    assert calm["landed"] and calm["outcome"] == "landed"  # within every [touchdown] limit
    assert_soft_touchdown(coop)  # blind to the tilt, but never faster than the flare allows
    # how calm the water is where they land: f_W over a wave period (the instant of contact
    # says less, since the flare meets the deck as it turns)
    assert calm["mean_f_w_at_touchdown"] < 0.2 * coop["mean_f_w_at_touchdown"]
    assert calm["usv_distance"] > coop["usv_distance"] + 10.0
    # Calm heads for the calm line x = 40 m of the paper's wave
    assert calm["touchdown"]["x"] > 25.0


def test_ride_the_wave_goal_keeps_moving_with_the_wave(runs):
    ride = completed(runs, "ride")
    goal = runs["ride"][1]["USV_GOAL"]
    late = goal.t > 20.0
    x = goal["position"][late, 0]
    # the goal follows the moving trough (phase speed omega / k = 0.5 m/s) instead of settling
    speed = np.polyfit(goal.t[late], x, 1)[0]
    assert abs(speed) > 0.3
    assert np.ptp(x) > 0.3 * np.ptp(goal.t[late])
    assert ride["outcome"] == "no_touchdown"


def _holds_over(t, series_t, values, window):
    """Whether `values` (sampled at series_t) are all true over [t - window, t]."""
    sel = (series_t >= t - window - 1e-9) & (series_t <= t + 1e-9)
    return bool(sel.any() and values[sel].all())


def test_tilt_m_switches_on_only_after_the_landing_conditions_hold(runs):
    s, log = completed(runs, "calm"), runs["calm"][1]
    cfg = config.load("calm")["landing"]
    t_on = s["tilt_active_time"]
    assert t_on is not None
    status = log["UAV_STATUS"]
    assert not status["tilt_active"][status.t < t_on].any()
    relayed = log["USV_GOAL_RELAYED"]  # what the multirotor heard from the USV: condition (21)
    assert _holds_over(t_on - 0.02, relayed.t, relayed["landing_possible"], cfg["hold_time"] - 0.1)
    uav, goal = log["UAV_STATE"], log["UAV_GOAL"]
    i = np.searchsorted(uav.t, t_on)
    j = np.searchsorted(goal.t, t_on) - 1
    assert np.linalg.norm(uav["position"][i] - goal["position"][j]) <= cfg["eps3"] + 1e-9  # (23)


def test_a_10_s_goal_link_loss_is_survived_and_ends_in_touchdown(runs):
    s, log = completed(runs, "loss_at_5s"), runs["loss_at_5s"][1]
    assert s["landed"] and s["outcome"] == "landed"
    relayed = log["USV_GOAL_RELAYED"]
    assert not ((relayed.t >= 5.05) & (relayed.t < 15.0)).any(), "no goal crosses the link while it is down"
    final = s["final_goals"]
    assert abs(final["uav"][0] - final["usv"][0]) < 0.1
    assert s["t_touchdown"] > 15.0


def test_larger_lambda_s_trades_a_longer_trip_for_calmer_water(runs):
    # Fig. 3: as lambda_s grows, the tilt at the landing spot falls and the USV travels further
    sweep = [completed(runs, n) for n in ("calm_lambda_s_1e3", "calm", "calm_lambda_s_1e6")]
    for s in sweep:  # the smallest lambda_s lands in rough water, where the tilt may break its limit
        assert_soft_touchdown(s)
    mean_f_w = [s["mean_f_w_at_touchdown"] for s in sweep]
    distance = [s["usv_distance"] for s in sweep]
    assert mean_f_w[0] > 2 * mean_f_w[1] > 4 * mean_f_w[2]
    assert distance[0] + 10.0 < distance[1] < distance[2]


def test_tilt_m_times_the_touchdown_for_a_calmer_deck_than_lambda_m_0_from_the_same_state(runs):
    timed, blind = completed(runs, "rough_timed"), completed(runs, "rough_blind")
    assert timed["touchdown"] is not None and blind["touchdown"] is not None
    t_on = timed["tilt_active_time"]
    assert t_on == blind["tilt_active_time"]
    # the same state when the landing starts: lambda_m acts only from the latch on
    for channel in ("UAV_STATE", "USV_STATE"):
        a, b = runs["rough_timed"][1][channel], runs["rough_blind"][1][channel]
        field = "position" if channel == "UAV_STATE" else "eta"
        assert np.array_equal(a[field][a.t <= t_on], b[field][b.t <= t_on])
    assert timed["touchdown"]["deck_tilt_deg"] < 0.5 * blind["touchdown"]["deck_tilt_deg"]
    assert timed["t_touchdown"] > blind["t_touchdown"]  # it waited for the calmer moment
    assert timed["landed"] and blind["outcome"] == "hard_landing"  # the blind one tilts beyond the limit
    assert [v["limit"] for v in blind["violations"]] == ["touchdown.max_deck_tilt"]


def test_larger_lambda_m_trades_a_longer_wait_for_a_calmer_touchdown(runs):
    # Fig. 6: as lambda_m grows, the deck's tilt at touchdown falls and the wait from the latch grows
    # (the whole sweep: landing experiments --only fig6)
    sweep = [completed(runs, n) for n in ("calm", "calm_lambda_m_3e4")]
    assert all(s["landed"] for s in sweep)
    tilt = [s["touchdown"]["deck_tilt_deg"] for s in sweep]
    wait = [s["time_to_land"] for s in sweep]
    assert tilt[0] > tilt[1]
    assert wait[0] < wait[1]


def test_an_untimed_landing_gives_up_rough_contacts_climbs_back_and_lands_within_the_limits(runs):
    s, log = completed(runs, "rough_blind_abort"), runs["rough_blind_abort"][1]
    assert s["landed"], s["violations"]  # without the abort the same landing tilts beyond the limit (above)
    assert s["aborts"] >= 1 and s["landing_attempts"] == s["aborts"] + 1
    status, uav = log["UAV_STATUS"], log["UAV_STATE"]
    solved = np.isin(status["mode"], summary.SOLVING)  # not the READY and STOPPED statuses around the run
    landing = status["tilt_active"][solved].astype(int)
    aborted = status.t[solved][np.flatnonzero(np.diff(landing) < 0) + 1]
    assert len(aborted) == s["aborts"]
    hold = config.load("calm")["landing"]["h_d"]
    for t in aborted:  # each abort climbs back to wait h_d above the deck's crest
        after = (uav.t >= t) & (uav.t <= t + 2.5)
        z = uav["position"][after, 2]
        assert z.max() > z[0] + 0.5 and z.max() > hold


def test_with_two_iterations_a_period_calm_still_meets_and_lands_where_it_did(runs):
    capped, full = completed(runs, "calm_budget_2"), completed(runs, "calm")
    assert capped["outcome"] == "landed"  # within every [touchdown] limit
    assert capped["consensus_time"] is not None and capped["consensus_time"] < full["consensus_time"] + 1.0
    assert abs(capped["touchdown"]["x"] - full["touchdown"]["x"]) < 0.5
    cfg = config.load("calm", list(RUNS["calm_budget_2"].overrides))
    log = runs["calm_budget_2"][1]
    for vehicle in ("uav", "usv"):
        lower, upper = next(row for row in settings.table(vehicle) if row.key == "bounds.u").value(cfg)
        c = capped["controllers"][vehicle]
        assert c["capped_applied"] > 0 and c["capped_applied"] <= c["capped"]
        status = log[f"{vehicle.upper()}_STATUS"]
        applied = [m for m in status.messages if m.capped and m.mode == summary.controller_status_t.MODE_RUNNING]
        assert len(applied) == c["capped_applied"]
        assert all(m.iterations == 2 for m in status.messages if m.capped)
        assert max(m.constraint_violation for m in applied) <= cfg[vehicle]["realtime"]["max_violation"]
        # a capped iterate is an interior point: its inputs keep their bounds (to Ipopt's relaxation)
        inputs = np.array([m.predicted_inputs for m in applied])
        slack = 1e-6 * (1 + np.abs(np.array([lower, upper])))
        assert (inputs >= np.array(lower) - slack[0]).all() and (inputs <= np.array(upper) + slack[1]).all()
