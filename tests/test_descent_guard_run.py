"""The multirotor lands on the deck its camera sees, and never descends blind: the sea scenario
through the real processes, with a USV that stays 3 m from the goal it sends, with a camera that
fails from the start, and with the camera out for a second of the flare. The first two again with
the real-time iteration in both controllers (solver = sqp_rti): the guard acts through the goal's
height bound, which every period of either solver takes."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import Run, completed, execute_runs
from landing import config
from landing.bus import logs
from landing.models.otter import world_xy
from landing.run.summary import SOLVING

pytestmark = pytest.mark.system  # runs of the whole system

LIE = (0.0, 3.0)  # m, world: across the track, where the USV's co-operation cost has no weight (usv.W)
# The sea run's landing latches at about 28 s and touches down 2 s later; the dropout starts in
# between, and the blind run ends after holding a while.
DROPOUT = (28.4, 1.0)  # s, [start, duration]
BLIND_DURATION = 40.0  # s
RUNS = {
    "lie": Run("the USV 3 m from its goal", "sea", (f"link.usv_goal_offset=[{LIE[0]}, {LIE[1]}]",)),
    "blind": Run("the camera failed from the start", "sea",
                 ("camera.dropouts=[[0.0, 3600.0]]", f"sim.duration={BLIND_DURATION}")),
    "dropout": Run("the camera out for a second of the flare", "sea", (f"camera.dropouts=[[{DROPOUT[0]}, {DROPOUT[1]}]]",)),
}
SQP_RTI = ("uav.solver=sqp_rti", "usv.solver=sqp_rti")
RUNS |= {f"{name}_rti": Run(f"{RUNS[name].label}, sqp_rti", "sea", (*RUNS[name].overrides, *SQP_RTI))
         for name in ("lie", "blind")}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return execute_runs(RUNS, tmp_path_factory.mktemp("descent_guard"))


def _latch(run: logs.RunLog) -> float:
    status = run["UAV_STATUS"]
    active = np.flatnonzero(status["tilt_active"])
    assert active.size, "the landing never latched"
    return float(status.t[active[0]])


def _height_above_crest(run: logs.RunLog) -> tuple[np.ndarray, np.ndarray]:
    """Times and the multirotor's height (m) above the deck's crest as uav_mpc predicts it: the
    relayed USV goal's deck height plus its heave amplitude."""
    uav, goal = run["UAV_STATE"], run["USV_GOAL_RELAYED"]
    crest = np.interp(uav.t, goal.t, goal["position"][:, 2] + goal["heave_amplitude"])
    return uav.t, uav["position"][:, 2] - crest


def _usv_xy(run: logs.RunLog, t: float) -> np.ndarray:
    usv = run["USV_STATE"]
    return np.array(world_xy(np.interp(t, usv.t, usv["eta"][:, 0]), np.interp(t, usv.t, usv["eta"][:, 1])))


@pytest.mark.parametrize("name", ["lie", "lie_rti"])
def test_a_usv_away_from_its_goal_is_landed_on_not_its_goal(runs, name):
    s, run = completed(runs, name), runs[name][1]
    assert s["outcome"] == "landed" and s["violations"] == [], (s["outcome"], s["violations"])
    contact = np.array([s["touchdown"]["x"], s["touchdown"]["y"]])
    goal = run["USV_GOAL_RELAYED"]
    received = goal["position"][np.searchsorted(goal.t, s["t_touchdown"]) - 1, 0:2]
    hull = _usv_xy(run, s["t_touchdown"])
    print(f"touchdown {contact}, hull {hull}, the goal received {received}")
    # on the deck (within the footprint's margin, as landed says), 3 m from the goal it was sent
    assert np.linalg.norm(contact - hull) < 0.5
    assert np.linalg.norm(contact - received) > np.linalg.norm(LIE) - 0.5
    # the pad was out of view above the goal: the guard climbed to find it
    assert s["abort_reasons"].get("deck_lost", 0) >= 1, s["abort_reasons"]
    # the log accounts for every goal the link moved
    assert s["log_complete"], s["log"]


@pytest.mark.parametrize("name", ["blind", "blind_rti"])
def test_a_blind_multirotor_never_descends_below_the_guard_and_says_why(runs, name):
    s, run = completed(runs, name), runs[name][1]
    cfg = config.load("sea")
    assert s["outcome"] == "no_touchdown" and s["sim_time"] >= BLIND_DURATION - 0.1
    assert run.messages("DECK_DETECTION") == [] and s["deck_track"]["in_view"] == 0.0
    assert s["aborts"] >= 1 and set(s["abort_reasons"]) == {"deck_lost"}, s["abort_reasons"]
    t, height = _height_above_crest(run)
    after = t >= _latch(run)
    print(f"lowest {height[after].min():.2f} m above the crest after the latch, last {height[-1]:.2f} m")
    assert height[after].min() > cfg["landing"]["guard_height"]
    # it climbed to where the camera would see furthest, and waits there
    assert abs(height[-1] - cfg["landing"]["search_height"]) < 0.3
    status = run["UAV_STATUS"]
    solving = np.isin(status["mode"], SOLVING) & (status.t >= _latch(run) + 0.1)
    assert np.all(status["guard_holding"][solving])


def test_a_dropout_in_the_flare_is_predicted_through_and_the_guard_decides(runs):
    s, run = completed(runs, "dropout"), runs["dropout"][1]
    start, end = DROPOUT[0], DROPOUT[0] + DROPOUT[1]
    assert _latch(run) < start and (s["t_touchdown"] is None or s["t_touchdown"] > end), \
        "the dropout no longer falls in the flare: move DROPOUT"
    assert s["outcome"] in ("landed", "no_touchdown"), (s["outcome"], s["violations"])
    assert s["violations"] == []
    status = run["UAV_STATUS"]
    inside = (status.t > start + 0.1) & (status.t < end)
    # the track goes on: its age grows with the dropout, and so does its std
    age, std = status["deck_track_age"][inside], status["deck_track_std"][inside]
    assert np.all(status["deck_tracked"][inside]) and np.all(np.diff(age) > 0) and np.all(np.diff(std) > 0)
    assert age[-1] > DROPOUT[1] - 0.2
    # and the guard holds the multirotor up once the track no longer holds the pad
    lost = inside & ~status["deck_track_held"].astype(bool)
    assert lost.any() and np.all(status["guard_holding"][lost]), "the guard let a blind descent on"
    t, height = _height_above_crest(run)
    print(f"lowest {height[(t > start) & (t < end)].min():.2f} m above the crest in the dropout; "
          f"aborts {s['abort_reasons']}; {s['outcome']}")
