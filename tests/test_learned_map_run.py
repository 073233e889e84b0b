"""The wave map learned online (wave_map = learned) and no map at all (none), in real lockstep runs."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import Run, assert_soft_touchdown, completed, execute_runs
from landing.analysis.experiments import EXPERIMENTS
from landing.models import wave
from landing.bus.wave_map import from_message

pytestmark = pytest.mark.system  # runs of the whole system

# the wave-map study's second wave (landing/campaign/specs/wavemap.toml): its calm line and period
OTHER_WAVE = next(tuple(o for o in c.overrides if not o.startswith("wave_map="))
                  for c in EXPERIMENTS["wavemap"].cases if c.label == "calm at 15 m, 3.9 s, none")

RUNS = {
    "learned": Run("calm, learned map", "calm", ("wave_map=learned",), figures=True),
    "none": Run("calm, no map", "calm", ("wave_map=none",), figures=True),
    # with Calm's landing law (its abort), so that only the USV's strategy differs
    "cooperative": Run("cooperative, no map", "cooperative", ("wave_map=none", "landing.abort_deck_speed=0.15")),
    "other_learned": Run("calm, other wave, learned map", "calm", (*OTHER_WAVE, "wave_map=learned")),
    "other_none": Run("calm, other wave, no map", "calm", (*OTHER_WAVE, "wave_map=none")),
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """name -> (summary, log) of every run above, two at a time."""
    return execute_runs(RUNS, tmp_path_factory.mktemp("learned_map"))


@pytest.mark.parametrize("name", ["learned", "other_learned"])
def test_no_solve_fails_with_the_learned_map(runs, name):
    for vehicle in ("uav", "usv"):
        assert completed(runs, name)["controllers"][vehicle]["failures"] == 0, vehicle


@pytest.mark.parametrize("learned,none", [("learned", "none"), ("other_learned", "other_none")])
def test_with_the_learned_map_calm_heads_for_calmer_water_and_lands(runs, learned, none):
    """On the other wave the calm line (15 m) lies between the vehicles, so even the known map
    gains less there: 0.36 of no map's mean f_W at the touchdown spot (landing experiments)."""
    with_map, without = completed(runs, learned), completed(runs, none)
    assert with_map["landed"]  # within every [touchdown] limit
    assert_soft_touchdown(without)  # in rough water, blind to its tilt
    assert with_map["mean_f_w_at_touchdown"] < 0.8 * without["mean_f_w_at_touchdown"]
    assert with_map["usv_distance"] > without["usv_distance"]


def test_on_the_paper_wave_the_learned_map_takes_the_usv_toward_the_calm_line(runs):
    s = completed(runs, "learned")
    assert s["touchdown"]["x"] > 25.0  # the calm line is x = 40 m; without a map it lands near 7 m
    assert s["mean_f_w_at_touchdown"] < 0.1 * completed(runs, "none")["mean_f_w_at_touchdown"]


def test_both_controllers_take_every_map_the_simulator_publishes(runs):
    s, log = runs["learned"]
    maps = log.messages("WAVE_MAP")
    assert len(maps) == pytest.approx(s["t_touchdown"] / 0.5, abs=1)  # learning.publish_interval = 0.5 s
    assert s["rejected"]["uav_mpc"] == {} and s["rejected"]["usv_mpc"] == {} and "WAVE_MAP" not in s["rejected"]["log"]
    kept = RUNS["learned"].resolved()["learning"]["recent_observations"]
    assert kept < maps[-1].n_observations <= maps[-1].n_support  # the newest, and some remembered
    tilt = [m.cost_values[m.cost_names.index("tilt")] for m in log.messages("USV_STATUS") if m.n_costs]
    assert max(tilt) > 0  # the USV's J_S^tilt ran on the learned map
    # the run draws its map; a run without one does not
    assert (log.path.parent / "wave_map.png").stat().st_size > 10_000
    assert not (runs["none"][1].path.parent / "wave_map.png").exists()


def test_while_the_usv_travels_the_map_envelope_follows_the_period_mean_of_f_w(runs):
    """Along the stretch its newest observations cover (while that spans 10 m: it travels), the
    learned envelope (what Calm minimises) against f_W's true mean over a period: it ranks the
    stretch's ends as the truth does, and its error is less than half that of the best constant
    (the true std): measured 0.047 against 0.112 m^2/s^2 (pytest -s prints it)."""
    _, log = runs["learned"]
    params = wave.params(RUNS["learned"].resolved())
    recent = RUNS["learned"].resolved()["learning"]["recent_observations"]
    errors, spreads = [], []
    for msg in log.messages("WAVE_MAP"):
        estimate = from_message(msg)
        seen = estimate.support[: estimate.n_observations]
        newest = seen[np.argsort(seen[:, 2])][-recent:, 0]
        if newest.max() - newest.min() < 10.0:
            continue
        x = np.linspace(newest.min(), newest.max(), 25)
        true = np.array([wave.mean_wave_map(v, 0.0, params) for v in x])
        learned = estimate.envelope(np.column_stack([x, np.zeros_like(x)]))
        assert (learned[-1] - learned[0]) * (true[-1] - true[0]) > 0, f"t = {msg.utime / 1e6} s"
        errors.append(np.sqrt(np.mean((learned - true) ** 2)))
        spreads.append(true.std())
    assert len(errors) >= 10
    print(f"median RMSE {np.median(errors):.3f} against a spread of {np.median(spreads):.3f} m^2/s^2")
    assert np.median(errors) < 0.5 * np.median(spreads)


def test_without_a_map_calm_flies_the_cooperative_trajectory_to_the_bit(runs):
    """wave_map = none: neither OCP has a tilt term, so the Calm strategy is the Cooperative one
    (both with the heave the USV measures, as without a known map)."""
    _, none = runs["none"]
    _, coop = runs["cooperative"]
    for channel, field in (("UAV_STATE", "position"), ("USV_STATE", "eta"), ("UAV_GOAL", "position")):
        assert np.array_equal(none[channel][field], coop[channel][field]), channel
    for channel in ("UAV_STATUS", "USV_STATUS"):
        assert all(m.cost_values[m.cost_names.index("tilt")] == 0.0 for m in none.messages(channel) if m.n_costs)
    assert len(none.messages("WAVE_MAP")) == 0
