"""summary.json's `sea` metrics: what was asked, and the Hs the simulated surface had at the spot."""
import numpy as np

from landing import config
from landing.run.summary import sea_metrics


def test_on_the_paper_s_wave_there_are_no_sea_metrics():
    assert sea_metrics(config.load("calm"), None, np.zeros((1, 2)), 30.0) is None


def test_the_measured_hs_at_the_touchdown_spot_is_the_shelter_field_s():
    cfg = config.load("sea")
    lee, open_water = cfg["sea"]["calm_x"], cfg["sea"]["calm_x"] - 4 * cfg["sea"]["calm_width"]
    for x in (lee, open_water):
        metrics = sea_metrics(cfg, {"x": x, "y": 0.0}, np.zeros((0, 2)), 1200.0)  # 20 min: ~300 waves
        assert metrics["hs"] == cfg["sea"]["hs"] and metrics["tp"] == cfg["sea"]["tp"]
        assert metrics["at"] == [x, 0.0]
        assert abs(metrics["hs_measured"] / metrics["hs_local"] - 1) < 0.05, metrics
    # without a touchdown, at the USV's last position
    assert sea_metrics(cfg, None, np.array([[0.0, 0.0], [lee, 1.0]]), 60.0)["at"] == [lee, 1.0]
