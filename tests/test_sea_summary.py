"""summary.json's `sea` figures: what was asked, and the Hs the simulated surface had at the spot."""
import numpy as np

from landing import config
from landing.run.summary import sea_figures


def test_on_the_paper_s_wave_there_are_no_sea_figures():
    assert sea_figures(config.load("calm"), None, np.zeros((1, 2)), 30.0) is None


def test_the_measured_hs_at_the_touchdown_spot_is_the_shelter_field_s():
    cfg = config.load("sea")
    lee, open_water = cfg["sea"]["calm_x"], cfg["sea"]["calm_x"] - 4 * cfg["sea"]["calm_width"]
    for x in (lee, open_water):
        figures = sea_figures(cfg, {"x": x, "y": 0.0}, np.zeros((0, 2)), 1200.0)  # 20 min: ~300 waves
        assert figures["hs"] == cfg["sea"]["hs"] and figures["tp"] == cfg["sea"]["tp"]
        assert figures["at"] == [x, 0.0]
        assert abs(figures["hs_measured"] / figures["hs_local"] - 1) < 0.05, figures
    # without a touchdown, at the USV's last position
    assert sea_figures(cfg, None, np.array([[0.0, 0.0], [lee, 1.0]]), 60.0)["at"] == [lee, 1.0]
