"""The results pages are made from results.json alone, and the committed ones from the committed rows."""
from __future__ import annotations

import json

from landing.analysis import results_pages
from landing.paths import REPO_ROOT

STAMP = "Measured by `landing experiments --only x` at commit abc1234, on 2 x Test CPU."
TILT_LIMIT = {"limit": "touchdown.max_deck_tilt", "value": 34.2, "bound": 10.0, "unit": "deg"}


def row(run: str, scenario: str = "calm", overrides: tuple[str, ...] = (), **metrics) -> dict:
    """A made-up results.json row of a run that landed at t = 30 s, x = 37 m; `metrics` replace any of its metrics."""
    solves = {"median_ms": 2.0, "p99_ms": 9.0, "iterations_median": 3.0, "failures": 0}
    base = {"run": run, "scenario": scenario, "overrides": list(overrides), "outcome": "landed", "violations": [],
            "landed": True, "t_touchdown": 30.0, "x": 37.0, "v_rel_z": -0.22, "v_rel_xy": 0.017, "deck_v_z": 0.1,
            "deck_tilt_deg": 6.5, "f_w": 0.009, "landing_attempts": 1, "aborts": 0, "usv_distance": 36.7,
            "mean_f_w_at_touchdown": 0.0053, "consensus_time": 2.28, "consensus_x": 8.4, "arrival_time": None,
            "tilt_active_time": 28.0, "time_to_land": 2.0, "sim_time": 30.0, "wall_time": 12.0, "complete": True,
            "controllers": {"uav": dict(solves), "usv": dict(solves)}}
    return base | metrics


def entry(*runs: dict) -> dict:
    return {"stamp": STAMP, "jobs": 2, "runs": list(runs)}


def table(page: str) -> list[str]:
    return [line for line in page.splitlines() if line.startswith("|")]


def test_a_page_is_titled_and_stamped_with_its_measurement():
    page = results_pages.page("touchdown", entry(row("Calm")))
    assert page.startswith("# Touchdown in each run\n\n" + STAMP + " Lockstep runs, 2 at a time")


def test_the_strategies_page_sets_the_runs_side_by_side():
    coop = row("Cooperative", "cooperative", outcome="hard_landing", landed=False, violations=[TILT_LIMIT],
               t_touchdown=8.91, x=6.3, deck_v_z=0.67, deck_tilt_deg=34.2)
    ride = row("Ride the Wave", "ride_the_wave", outcome="no_touchdown", landed=False, t_touchdown=None, x=None,
               v_rel_z=None, deck_v_z=None, tilt_active_time=None)
    lines = table(results_pages.page("fig2", entry(coop, row("Calm"), ride)))
    assert lines[0] == "| metric | Cooperative | Calm | Ride the Wave |"
    assert lines[2] == ("| outcome | `hard_landing` (touchdown.max_deck_tilt: 34.2 deg > 10 deg) | `landed` "
                        "| `no_touchdown` |")
    assert "| touchdown | t = 8.91 s, x = 6.3 m | t = 30.00 s, x = 37.0 m | - |" in lines
    assert ("| deck at contact | heaving at +0.67 m/s, tilted 34.2° | heaving at +0.10 m/s, tilted 6.5° | - |"
            in lines)
    assert ("| `uav_mpc` solves | " + " | ".join(["median 2.00 ms, p99 9.0 ms; 3 iterations (median); 0 failures"] * 3)
            + " |") in lines
    assert "| wall time | 12.0 s for 30.0 s simulated | 12.0 s for 30.0 s simulated | 12.0 s for 30.0 s simulated |" in lines


def test_the_lambda_m_page_is_a_grid_of_weights_by_latch_phase():
    def run(weight, hold, **metrics):
        return row(f"lambda_m={weight:g}, latch +{hold:g} s",
                   overrides=(f"landing.lambda_m={weight!r}", f"landing.hold_time={hold!r}"), **metrics)

    rows = [run(0.0, 1.5), run(3e4, 1.5, deck_tilt_deg=0.8, time_to_land=3.34),
            run(0.0, 3.0, outcome="hard_landing", landed=False), run(3e4, 3.0, outcome="no_touchdown", t_touchdown=None)]
    assert table(results_pages.page("fig6", entry(*rows))) == [
        "| λ_m | latch +1.5 s: deck tilt, time to land | latch +3 s: deck tilt, time to land |",
        "|---|---|---|",
        "| 0 | 6.5°, 2.00 s | 6.5°, 2.00 s `hard_landing` |",
        "| 30000 | 0.8°, 3.34 s | `no_touchdown` |",
    ]


def test_the_wave_map_page_gathers_a_learned_map_s_seeds_in_one_line():
    rows = [row("paper wave, known", overrides=("wave_map=known",)),
            *(row(f"calm at 15 m, 3.9 s, learned, seed {s}", overrides=("wave.calm_x=15.0", "wave_map=learned",
                                                                         f"sim.seed={s}"), t_touchdown=20.0 + s)
              for s in (1, 2))]
    lines = table(results_pages.page("wavemap", entry(*rows)))
    assert lines[2].startswith("| paper wave | known | `landed` | 30.0 | 37.0 |")
    assert lines[3].startswith("| calm at 15 m, 3.9 s | learned, 2 seeds | `landed`, `landed` | 21.0, 22.0 |")


def test_the_readings_page_gives_the_paper_s_four_numbers_per_reading():
    reading = "the default"
    rows = [row(f"{reading} | cooperative", "cooperative", consensus_time=2.56, arrival_time=4.7),
            row(f"{reading} | calm", x=37.0, t_touchdown=32.5, tilt_active_time=30.3),
            row(f"{reading} | ride_the_wave", "ride_the_wave", consensus_x=6.6, outcome="no_touchdown", x=None,
                controllers={v: {"median_ms": 1.0, "p99_ms": 2.0, "iterations_median": 3.0, "failures": 2}
                             for v in ("uav", "usv")})]
    lines = table(results_pages.page("readings", entry(*rows)))
    assert lines[2] == "| the paper | ~5 s | ~36 m | ~15 s | ~4.9 m |  |"
    assert lines[3] == "| the default | 2.6 s / 4.7 s | 37.0 m, 32.5 s (landed) | 30.3 s | 6.6 m | 4 |"


def test_the_sea_page_counts_each_case_s_outcomes_over_its_seeds():
    """...and beside each case's touchdowns, how well the deck forecast did against a standing deck."""
    deck = [dict(deck_rmse_height=h, deck_rmse_height_still=3 * h, deck_rmse_v_z=2 * h, deck_rmse_v_z_still=4 * h)
            for h in (0.01, 0.03, 0.02)]
    runs = [row("Calm, known | seed 1", "sea", v_rel_z=-0.1, deck_tilt_deg=1.0, x=37.0, **deck[0]),
            row("Calm, known | seed 2", "sea", v_rel_z=-0.3, deck_tilt_deg=3.0, x=39.0, **deck[1]),
            row("Calm, known | seed 3", "sea", outcome="hard_landing", landed=False, v_rel_z=-0.6, deck_tilt_deg=2.0,
                x=38.0, time_to_land=4.0, **deck[2]),
            row("Cooperative | seed 1", "sea", outcome="no_touchdown", landed=False, v_rel_z=None, deck_tilt_deg=None,
                x=None, time_to_land=None)]
    lines = table(results_pages.page("sea", entry(*runs)))
    assert lines[2] == ("| Calm, known | 3 | landed 2, hard_landing 1 | 0.30 (0.60) | 2.00 (3.00) | 2.00 (4.00) | 38.0 "
                        "| 0.020 (0.030) | 0.060 (0.090) | 0.040 (0.060) | 0.080 (0.120) |")
    assert lines[3] == "| Cooperative | 1 | no_touchdown 1 | - | - | - | - | - | - | - | - |"


def test_the_committed_rows_keep_no_run_folder():
    rows = json.loads((REPO_ROOT / "docs" / "results" / results_pages.ROWS_FILE).read_text())
    assert not [r for e in rows.values() for r in e["runs"] if "folder" in r]
    assert results_pages.docs_rows({"x": entry(row("Calm") | {"folder": "runs/abc"})}) == {"x": entry(row("Calm"))}


def test_the_committed_results_pages_are_what_their_committed_rows_make():
    docs = REPO_ROOT / "docs" / "results"
    rows = json.loads((docs / results_pages.ROWS_FILE).read_text())
    assert sorted(rows) == sorted(results_pages.PAGES), "every experiment has its page"
    for name, measured in rows.items():
        assert (docs / f"{name}.md").read_text() == results_pages.page(name, measured), (
            "regenerate: python -m landing.analysis.results_pages --docs docs/results")
