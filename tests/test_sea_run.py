"""Calm on the real sea, through the real processes: the hull feels the sea, the multirotor a
5 m/s wind with gusts, the Otter a 0.3 m/s current across its track; it lands in the lee."""
import json

import pytest

from conftest import finished, landing_run
from landing import config
from landing.models import otter
from landing.models.sea import Sea

pytestmark = pytest.mark.system  # runs of the whole system

OVERRIDES = ("--set", "wind.speed=5.0", "--set", "current.speed=0.3", "--set", "current.direction=90")


def test_calm_on_the_sea_in_wind_and_current_lands_in_the_lee(tmp_path):
    out = tmp_path / "sea"
    code, stdout, stderr = finished(landing_run(out, "--scenario", "sea", *OVERRIDES))
    assert code == 0, f"{stdout}\n{stderr}"
    s = json.loads((out / "summary.json").read_text())
    cfg = config.load("sea")
    assert s["outcome"] == "landed" and s["violations"] == [], (s["outcome"], s["violations"])
    # led out of the rough water to the calm line, where the shelter field holds the sea low
    assert s["touchdown"]["x"] > cfg["sea"]["calm_x"] - cfg["sea"]["calm_width"]
    assert s["sea"]["hs"] == cfg["sea"]["hs"] and s["sea"]["hs_local"] < 0.5 * cfg["sea"]["hs"]
    assert s["sea"]["at"] == [s["touchdown"]["x"], s["touchdown"]["y"]]
    # f_W at touchdown is the sea's (rad^2): well below the open water's
    assert json.loads((out / "scenario.json").read_text())["wave_model"] == "sea"
    open_water = Sea.from_config(cfg).hull_tilt_variance(otter.PARAMS.L, otter.PARAMS.B)
    assert 0 < s["touchdown"]["f_w"] < 0.25 * open_water
    # the deck's motion the multirotor held over the last second, scored against the deck (the
    # metrics are reported, not bounded: on an irregular sea the USV's one-harmonic fit need not
    # beat a standing deck; the still deck's error is the deck's own rms motion there)
    # the wind the multirotor's MPC does not know shows as its tracking error
    assert s["uav_prediction_error"]["samples"] > 100 and 0 < s["uav_prediction_error"]["rms_m"] < 0.2
    prediction = s["deck_prediction"]
    assert prediction["samples"] >= 5
    assert 0 < prediction["rmse_height_still"] < s["sea"]["hs_local"], prediction
    assert all(0 <= prediction[k] < 2.0 for k in ("rmse_height", "rmse_v_z", "rmse_v_z_still")), prediction
