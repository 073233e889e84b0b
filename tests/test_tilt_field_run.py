"""Calm with the learned tilt field on the real sea, through the real processes: it searches, commits
where its map is confident that the deck stays within the tilt limit (after its search time, where
the map's median says so), and lands."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import Run, assert_soft_touchdown, execute
from landing.bus import logs
from landing.bus.wave_map import from_message
from landing.models.otter import world_xy
from landing.run import settings

pytestmark = pytest.mark.system  # runs of the whole system

RUN = Run("sea, learned tilt field", "sea", ("wave_map=learned",), figures=True)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("tilt_field") / "sea"
    out.mkdir()
    return execute(RUN, out), logs.read(out), out


def test_calm_with_the_learned_tilt_field_lands_within_every_limit_on_the_sea(run):
    s, _, out = run
    assert s["complete"] and s["outcome"] == "landed", (s["outcome"], s["violations"])
    assert_soft_touchdown(s)
    for vehicle in ("uav", "usv"):
        assert s["controllers"][vehicle]["failures"] == 0, vehicle
    assert s["wave_map"]["model"] == "field" and s["wave_map"]["observations"] >= 4
    assert 0 < s["exploration"] <= s["usv_distance"]
    assert (out / "wave_map.png").stat().st_size > 10_000
    assert (out / "deck_track.png").stat().st_size > 10_000  # the camera is on at sea


def test_the_map_knew_the_water_it_sailed_and_the_spot_it_landed_on(run):
    quality = run[0]["wave_map"]["quality"]
    print(f"coverage {quality['coverage']:.2f}, median |log error| {quality['median_log_error']:.3f}, "
          f"at touchdown {quality['at_touchdown']}")
    assert quality["coverage"] >= 0.8
    assert quality["at_touchdown"]["within_band"]


def test_the_usv_reports_landing_possible_only_where_the_cautious_bound_commits(run):
    s, log, _ = run
    cfg = RUN.resolved()
    commit = next(r for r in settings.table("usv") if r.key == "landing.commit_tilt").value(cfg)
    goals, usv, maps = log["USV_GOAL"], log["USV_STATE"], log.messages("WAVE_MAP")
    map_times = np.array([m.utime for m in maps]) * logs.SECONDS_PER_US
    possible = np.flatnonzero(goals["landing_possible"])
    assert len(possible) > 0
    for i in possible:
        t = goals.t[i]
        j = np.searchsorted(map_times, t, side="right") - 1  # the newest map the USV had
        k = np.searchsorted(usv.t, t, side="right") - 1
        here = world_xy(usv["eta"][k, 0], usv["eta"][k, 1])
        kappa = cfg["learning"]["confidence"] if t < cfg["learning"]["search_time"] else 0.0  # the median after
        assert j >= 0 and from_message(maps[j]).bound([here], kappa)[0] <= commit * (1 + 1e-9), t
    # and none before the map had any window
    first_window = next(m.utime for m in maps if m.n_observations > 0) * logs.SECONDS_PER_US
    assert goals.t[possible[0]] > first_window
