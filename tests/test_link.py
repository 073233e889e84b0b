"""The radio link's model (delay, jitter, drops, loss windows): the relay itself, and real lockstep runs over it."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import Run, execute_runs
from landing.bus import channels, logs, rules
from landing.bus.messages import artificial_goal_t
from landing.bus.run_end import LinkEnd
from landing.sim.relay import GoalRelay

GOAL_PERIOD = 0.02  # s, the multirotor's control period: how often it sends a goal


def binomial_tolerance(n: int, p: float) -> float:
    """Four standard deviations of a binomial count."""
    return 4 * math.sqrt(n * p * (1 - p))


def relay(delay=0.0, jitter=0.0, drop_probability=0.0, loss_windows=(), seed=1) -> GoalRelay:
    return GoalRelay(delay, jitter, drop_probability, list(loss_windows), seed)


def push_goals(r: GoalRelay, count: int, channel: str = "OUT") -> None:
    """`count` goals, one every GOAL_PERIOD from t = 0, each carrying its index."""
    for i in range(count):
        r.push(i * GOAL_PERIOD, channel, i.to_bytes(4, "big"))


def indices(data: list[bytes]) -> list[int]:
    return [int.from_bytes(d, "big") for d in data]


# --- the relay ---------------------------------------------------------------------
def test_the_default_link_delivers_every_goal_at_once_in_order():
    r = relay()
    push_goals(r, 100)
    assert indices(r.due(0.0, "OUT")) == [0]
    assert indices(r.due(99 * GOAL_PERIOD, "OUT")) == list(range(1, 100))
    assert r.delays == [0.0] * 100
    assert r.metrics() == LinkEnd(sent=100, delivered=100, dropped=0, lost=0, in_flight=0, delay_min=0.0,
                                  delay_mean=0.0, delay_max=0.0)


def test_a_fixed_delay_holds_each_goal_exactly_that_long():
    r = relay(delay=0.2)
    r.push(1.0, "OUT", b"a")
    assert r.due(1.19, "OUT") == []
    assert r.metrics().in_flight == 1
    assert r.due(1.2, "OUT") == [b"a"]
    assert r.delays == [0.2]


def test_goals_wait_for_their_own_channel():
    r = relay(delay=0.1)
    r.push(0.0, "A", b"a")
    r.push(0.0, "B", b"b")
    assert r.due(1.0, "A") == [b"a"]
    assert r.due(1.0, "B") == [b"b"]


def test_goals_sent_inside_a_loss_window_are_lost_and_counted():
    r = relay(loss_windows=[[0.25, 0.5], [2.0, 0.25]])  # [0.25, 0.75) and [2, 2.25)
    for i, t in enumerate((0.0, 0.25, 0.5, 0.75, 1.0, 2.0, 2.25)):
        r.push(t, "OUT", i.to_bytes(4, "big"))
    assert indices(r.due(3.0, "OUT")) == [0, 3, 4, 6]
    assert r.lost == 3 and r.dropped == 0


def test_drops_follow_the_probability_and_the_seed():
    n, p = 10_000, 0.3
    r = relay(drop_probability=p)
    push_goals(r, n)
    assert abs(r.dropped - p * n) <= binomial_tolerance(n, p)
    assert len(r.due(n * GOAL_PERIOD, "OUT")) == n - r.dropped
    everything, nothing = relay(drop_probability=1.0), relay(drop_probability=0.0)
    push_goals(everything, 100)
    push_goals(nothing, 100)
    assert everything.dropped == 100 and nothing.dropped == 0


def test_jitter_stays_within_its_bounds_and_reorders_goals():
    r = relay(delay=0.2, jitter=0.05)
    push_goals(r, 2000)
    delivered = indices(r.due(100.0, "OUT"))
    delays = np.array(r.delays)
    assert delays.min() >= 0.15 and delays.max() <= 0.25
    assert delays.min() < 0.151 and delays.max() > 0.249  # the whole interval is used
    assert abs(delays.mean() - 0.2) < 4 * 0.05 / math.sqrt(3 * len(delays))  # uniform: sd = jitter / sqrt(3)
    assert sorted(delivered) == list(range(2000)) and delivered != sorted(delivered)


def test_due_returns_goals_in_order_of_delivery_time():
    r = relay(delay=0.2, jitter=0.05)
    push_goals(r, 200)
    delivery = [i * GOAL_PERIOD + d for i, d in zip(indices(r.due(100.0, "OUT")), r.delays)]
    assert delivery == sorted(delivery)


def test_jitter_larger_than_the_delay_never_delivers_before_sending():
    r = relay(delay=0.01, jitter=0.05)
    push_goals(r, 1000)
    r.due(100.0, "OUT")
    assert min(r.delays) == 0.0
    assert sum(d == 0.0 for d in r.delays) > 100  # max(0, delay + u): u < -delay for 40 % of the goals


def test_the_same_seed_gives_the_same_link_and_another_seed_another():
    def outcome(seed):
        r = relay(delay=0.2, jitter=0.05, drop_probability=0.5, loss_windows=[[1.0, 1.0]], seed=seed)
        push_goals(r, 500)
        return indices(r.due(100.0, "OUT")), r.delays, r.metrics()

    assert outcome(7) == outcome(7)
    assert outcome(7)[0] != outcome(8)[0]


def test_the_counts_add_up():
    r = relay(delay=0.1, jitter=0.05, drop_probability=0.5, loss_windows=[[0.5, 0.5]])
    push_goals(r, 200)
    r.due(2.0, "OUT")
    f = r.metrics()
    assert f.in_flight > 0 and f.lost > 0 and f.dropped > 0
    assert f.sent == 200 == f.delivered + f.dropped + f.lost + f.in_flight


def test_a_usv_goal_crosses_the_link_moved_by_the_offset_and_the_log_reader_takes_the_moved_copy():
    goal = artificial_goal_t()
    goal.utime, goal.sender, goal.sequence, goal.position = 0, artificial_goal_t.SENDER_USV, 1, [20.0, 0.0, 0.0]
    sent, offset = goal.encode(), (0.0, 3.0)
    channel = channels.channel("USV_GOAL")
    moved = artificial_goal_t.decode(rules.relayed_goal(channel, goal, sent, offset))
    assert list(moved.position) == [20.0, 3.0, 0.0] and moved.sequence == 1
    uav_goal = channels.channel("UAV_GOAL")
    assert rules.relayed_goal(uav_goal, goal, sent, offset) == sent  # the multirotor's goals cross as they are
    assert rules.relayed_goal(channel, goal, sent, (0.0, 0.0)) == sent
    reader = rules.Gate(relayed=True, usv_goal_offset=offset)
    reader.sent(channels.channel("USV_STATE"), 0)  # the USV's clock, which a goal may not pass
    assert reader.accept(channel, sent) is not None
    relayed = channels.channel("USV_GOAL_RELAYED")
    assert reader.accept(relayed, sent) is None  # the unmoved copy is no goal the link carried
    assert reader.accept(relayed, rules.relayed_goal(channel, goal, sent, offset)) is not None
    assert rules.counts(reader.rejected) == {relayed: {"unsent": 1}}


# --- real runs over a faulty link ---------------------------------------------------
RUNS = {
    "drop": Run("calm, 50 % goal drop", "calm", ("link.drop_probability=0.5",)),
    "delay": Run("calm, 200 ms delay with 50 ms jitter", "calm", ("link.delay=0.2", "link.jitter=0.05")),
    "loss_at_0.02s": Run("calm, 10 s link loss from 0.02 s", "calm", ("link.loss_windows=[[0.02, 10.0]]",)),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name -> (summary, log) of every run above, two at a time."""
    return execute_runs(RUNS, tmp_path_factory.mktemp("link"))


def landed_with_consensus(runs, name) -> dict:
    s = runs[name][0]
    assert s["complete"] and s["failure"] is None, f"{name} did not complete: {s['failure']}"
    assert s["landed"], f"{name} did not land"
    final = s["final_goals"]
    assert abs(final["uav"][0] - final["usv"][0]) < 0.1
    return s


def goal_counts_match_the_log(link: dict, log: logs.RunLog) -> None:
    assert link["sent"] == len(log["UAV_GOAL"]) + len(log["USV_GOAL"])
    assert link["delivered"] == len(log["UAV_GOAL_RELAYED"]) + len(log["USV_GOAL_RELAYED"])
    assert link["sent"] == link["delivered"] + link["dropped"] + link["lost"] + link["in_flight"]


@pytest.mark.system
def test_half_the_goals_dropped_still_ends_in_touchdown_with_consensus(runs):
    s, log = landed_with_consensus(runs, "drop"), runs["drop"][1]
    link = s["link"]
    goal_counts_match_the_log(link, log)
    assert link["lost"] == 0
    assert abs(link["dropped"] - link["sent"] / 2) <= binomial_tolerance(link["sent"], 0.5)
    assert link["delay"]["max"] == 0.0
    # without drops the multirotor hears the USV (10 Hz) at most 0.08 s after it sent; a dropped goal ages it
    assert s["controllers"]["uav"]["peer_goal_age_max"] > 0.1


@pytest.mark.system
def test_200_ms_delay_with_50_ms_jitter_still_ends_in_touchdown_with_consensus(runs):
    s, log = landed_with_consensus(runs, "delay"), runs["delay"][1]
    link = s["link"]
    goal_counts_match_the_log(link, log)
    assert link["dropped"] == 0 and link["lost"] == 0
    delay = link["delay"]
    assert 0.15 <= delay["min"] and delay["max"] <= 0.25 and abs(delay["mean"] - 0.2) < 0.005
    # the age of the peer's goal at each solve: at least the shortest delay, at most the longest one plus
    # the sender's period (a goal every 0.1 s from the USV, 0.02 s from the multirotor)
    for vehicle, sender_period in (("uav", 0.1), ("usv", 0.02)):
        ages = log[f"{vehicle.upper()}_STATUS"]["peer_goal_age"]
        ages = ages[ages >= 0]
        assert ages.min() >= 0.15 - 1e-9
        assert s["controllers"][vehicle]["peer_goal_age_max"] == ages.max() <= 0.25 + sender_period + 1e-9
    # jitter reorders the multirotor's goals; the USV controller rejects each one older than one it has
    sequence = log["UAV_GOAL_RELAYED"]["sequence"]
    stale = int(np.sum(sequence[1:] <= np.maximum.accumulate(sequence)[:-1]))
    assert stale > 0
    assert log["USV_STATUS"]["rejected_messages"][-1] == stale


@pytest.mark.system
def test_a_10_s_goal_link_loss_from_0_02_s_is_survived_and_ends_in_touchdown(runs):
    s, log = landed_with_consensus(runs, "loss_at_0.02s"), runs["loss_at_0.02s"][1]
    link = s["link"]
    goal_counts_match_the_log(link, log)
    in_window = sum(int(np.sum((log[c].t >= 0.02) & (log[c].t < 10.02))) for c in ("UAV_GOAL", "USV_GOAL"))
    assert link["lost"] == in_window > 0 and link["dropped"] == 0
    for c in ("UAV_GOAL_RELAYED", "USV_GOAL_RELAYED"):
        assert not ((log[c].t >= 0.02) & (log[c].t < 10.02)).any(), "no goal sent while the link is down arrives"
    for vehicle in ("uav", "usv"):  # both last heard the other at t = 0
        assert s["controllers"][vehicle]["peer_goal_age_max"] >= 10.0
    assert s["t_touchdown"] > 10.02
