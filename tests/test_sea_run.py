"""Calm on the real sea, through the real processes: the hull feels the sea, the multirotor a
5 m/s wind with gusts, the Otter a 0.3 m/s current across its track; it lands in the lee."""
import json

import numpy as np
import pytest

from conftest import finished, landing_run
from landing import config
from landing.bus import logs
from landing.models import otter
from landing.models.sea import Sea
from landing.sim.camera import quaternion_to_matrix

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
    camera_check(out, cfg, s["t_touchdown"])
    # uav_mpc's track of the pad over the final approach: within centimetres of the true one
    track = s["deck_track"]
    print(f"deck track: {track}")
    assert track["to"] == s["t_touchdown"] and 0.3 < track["in_view"] <= 1.0
    assert 0 < track["rms_error"] < 0.1 and 0 <= track["dropouts"] and track["longest_dropout"] < 2.0


def camera_check(out, cfg: dict, t_touchdown: float) -> None:
    """The camera's detections, put back into the world through the multirotor's logged pose, lie
    on the hull's logged position as their stated noise says (each coordinate's std: the horizontal
    error is Rayleigh, median 1.18 std), and the pad stays in view down to the last seconds."""
    run = logs.read(out)
    seen, uav, usv = run["DECK_DETECTION"], run["UAV_STATE"], run["USV_STATE"]
    image = seen["image_utime"] * logs.SECONDS_PER_US
    np.testing.assert_allclose(seen.t - image, cfg["camera"]["latency"], atol=1e-6)
    at = np.searchsorted(uav.t, image - 1e-9)  # an image is taken at a multirotor state
    assert np.allclose(uav.t[at], image)
    turns = np.array([quaternion_to_matrix(q) for q in uav["quaternion"][at]])
    world = uav["position"][at] + np.einsum("kij,kj->ki", turns, seen["position"])
    hull = otter.world_xy(np.interp(image, usv.t, usv["eta"][:, 0]), np.interp(image, usv.t, usv["eta"][:, 1]))
    ratio = np.hypot(world[:, 0] - hull[0], world[:, 1] - hull[1]) / seen["position_std"]
    print(f"{len(seen)} detections: horizontal error / std median {np.median(ratio):.2f}, max {ratio.max():.2f}")
    assert len(seen) > 100 and 0.9 < np.median(ratio) < 1.5 and ratio.max() < 5.0
    final = (image >= t_touchdown - 2.0) & (image <= t_touchdown)
    assert final.sum() >= 10, final.sum()
