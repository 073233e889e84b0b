"""Each outcome of a run, judged by the scenario's [touchdown] limits, through the real processes."""
from __future__ import annotations

import json

import pytest

from conftest import finished, landing_run
from landing import touchdown

# The USV starts beside the multirotor's track (NED y = world -y) and the multirotor's goal
# ignores the USV goal's y (W_m y = 0), so it comes down that far off the deck's centre line;
# eps2 lets the landing conditions hold with the goals that far apart.
BESIDE = ("--set", "uav.W=[1000,0,100]", "--set", "landing.eps2=1.0")
RUNS = {
    "tight": ("--set", "touchdown.max_v_rel_z=0.05"),
    "edge": ("--set", "usv.initial_eta=[0,0.5,0,0,0,0]", *BESIDE),  # 0.04 m inside the 0.54 m half beam
    # beside the deck; the multirotor meets the water at 8.9 s, and a run goes on after water contact
    "water": ("--set", "usv.initial_eta=[0,0.8,0,0,0,0]", *BESIDE, "--set", "sim.duration=12.0"),
    "short": ("--set", "sim.duration=4.0"),  # the Cooperative landing starts at 5.4 s
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name -> (exit status, printed summary, summary.json) of each Cooperative run above, two at a time."""
    started = {}
    results = {}
    for i, (name, args) in enumerate(RUNS.items()):
        out = tmp_path_factory.mktemp(name)
        started[name] = (out, landing_run(out, *args))
        if i % 2 == 1 or i == len(RUNS) - 1:
            for waiting, (folder, proc) in started.items():
                code, stdout, _ = finished(proc)
                results[waiting] = (code, stdout, json.loads((folder / "summary.json").read_text()))
            started = {}
    return results


@pytest.mark.system
def test_limits_too_tight_give_a_hard_landing_that_names_the_limit(runs):
    code, stdout, s = runs["tight"]
    assert code == 0, "a run that completes exits 0 whatever its outcome"
    assert stdout.splitlines()[0].startswith("outcome: hard_landing")
    assert "touchdown.max_v_rel_z" in stdout.splitlines()[0]
    assert s["outcome"] == "hard_landing" and not s["landed"]
    broken = {v["limit"]: v for v in s["violations"]}
    assert "touchdown.max_v_rel_z" in broken
    assert broken["touchdown.max_v_rel_z"]["value"] == pytest.approx(abs(s["touchdown"]["v_rel_z"]))
    assert broken["touchdown.max_v_rel_z"]["bound"] == 0.05
    assert abs(s["touchdown"]["v_rel_z"]) > 0.05


@pytest.mark.system
def test_a_contact_near_the_deck_s_edge_is_off_deck(runs):
    code, _, s = runs["edge"]
    assert code == 0
    assert s["outcome"] == "off_deck" and not s["landed"]
    assert 0 <= s["touchdown"]["edge_margin"] < 0.1
    assert [v["limit"] for v in s["violations"] if v["limit"].endswith("footprint_margin")] == [
        "touchdown.footprint_margin"]


@pytest.mark.system
def test_coming_down_beside_the_deck_is_water_contact(runs):
    code, _, s = runs["water"]
    assert code == 0
    assert s["outcome"] == "water_contact" and s["water_contact"] and not s["landed"]
    assert s["violations"] == []


@pytest.mark.system
def test_a_run_that_ends_before_any_contact_is_no_touchdown(runs):
    code, stdout, s = runs["short"]
    assert code == 0 and s["complete"]
    assert s["outcome"] == "no_touchdown" and s["touchdown"] is None and not s["landed"]
    assert stdout.splitlines()[0] == "outcome: no_touchdown"


def test_the_judge_applies_every_limit_and_orders_the_outcomes():
    limits = {"max_v_rel_z": 0.5, "max_v_rel_xy": 0.5, "max_deck_tilt": 10.0, "footprint_margin": 0.1}
    soft = {"v_rel_z": -0.3, "v_rel_xy": 0.1, "deck_tilt_deg": 4.0, "edge_margin": 0.5}
    assert touchdown.violations(soft, limits) == []
    assert touchdown.outcome("deck", [], complete=True) == "landed"
    for metric, value, limit in (("v_rel_z", -0.51, "max_v_rel_z"), ("v_rel_xy", 0.6, "max_v_rel_xy"),
                                 ("deck_tilt_deg", 10.5, "max_deck_tilt")):
        broken = touchdown.violations({**soft, metric: value}, limits)
        assert [v["limit"] for v in broken] == [f"touchdown.{limit}"]
        assert touchdown.outcome("deck", broken, complete=True) == "hard_landing"
    rough_at_the_edge = touchdown.violations({**soft, "v_rel_z": -2.0, "edge_margin": 0.02}, limits)
    assert len(rough_at_the_edge) == 2
    assert touchdown.outcome("deck", rough_at_the_edge, complete=True) == "off_deck"
    assert touchdown.outcome("water", [], complete=True) == "water_contact"
    assert touchdown.outcome(None, [], complete=True) == "no_touchdown"
    assert touchdown.outcome(None, [], complete=False) == "aborted_run"
