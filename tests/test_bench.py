"""`landing bench` runs end to end and its baseline solves the controllers' own problems.

Figures only: no wall time is asserted here (see docs/speed.md)."""
from __future__ import annotations

import json
import subprocess
import sys

from landing.paths import REPO_ROOT


def test_the_bench_replays_every_solve_through_nlpsol_and_agrees_with_the_controllers(tmp_path):
    done = subprocess.run([sys.executable, "-m", "landing.cli", "bench", "--scenario", "cooperative",
                           "--horizon-steps", "20", "--out", str(tmp_path)], cwd=REPO_ROOT, capture_output=True,
                          text=True, timeout=900)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ratio baseline / uav_mpc" in done.stdout
    results = json.loads((tmp_path / "bench.json").read_text())
    entry = results["horizons"]["20"]
    assert entry["outcome"] in ("landed", "hard_landing")  # the run went on to its touchdown
    for vehicle in ("uav", "usv"):
        c = entry["controllers"][vehicle]
        assert c["solves"] > 0 and c["peak_rss_mb"] > 0 and 0 < c["eval_share"] < 1
        b = c["baseline"]
        assert b["solves"] == c["solves"]  # every solve was recorded and solved again
        # from the same start point with the same options, nlpsol lands on the same first input
        assert b["u0_difference"]["median"] < 1e-6
    # the controllers with Ipopt's own MUMPS, on the same problems (see test_cooperative_run)
    mumps = results["mumps"]
    assert mumps["outcome"] == entry["outcome"] and "ratio baseline / uav_mpc with MUMPS" in done.stdout
    for vehicle in ("uav", "usv"):
        assert mumps["controllers"][vehicle]["solves"] == entry["controllers"][vehicle]["solves"]
    assert (tmp_path / "horizon.png").exists()
    page = (tmp_path / "bench.md").read_text()
    assert page.startswith("Measured by `landing bench --scenario cooperative` at commit ") and "| uav_mpc |" in page


def test_the_simulator_bench_times_both_waters_and_pairs_the_runs(tmp_path):
    """`landing sim-bench`: the tick costs of both waters, and the lockstep runs in pairs, the
    ratio from the runs' own wall times (one short pair; figures only)."""
    done = subprocess.run([sys.executable, "-m", "landing.cli", "sim-bench", "--ticks", "20", "--duration", "1",
                           "--repeats", "1", "--out", str(tmp_path)], cwd=REPO_ROOT, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    results = json.loads((tmp_path / "sim_bench.json").read_text())
    assert [results["ticks"][s]["wave_model"] for s in ("calm", "sea")] == ["paper", "sea"]
    for s in ("calm", "sea"):
        us = results["ticks"][s]["us"]
        assert results["ticks"][s]["ticks"] == 20 and 0 < us["median"] <= us["p99"] <= us["max"]
    runs = results["runs"]
    walls = [json.loads((tmp_path / f"{s}_1" / "summary.json").read_text())["wall_time"] for s in ("calm", "sea")]
    assert [runs["wall_s"]["calm"][0], runs["wall_s"]["sea"][0]] == walls
    assert runs["ratio"] == [walls[1] / walls[0]]
    assert (tmp_path / "sim_bench.md").read_text().startswith("Measured by `landing sim-bench --paper calm --sea sea")


def test_the_simulator_bench_refuses_nonsense_counts():
    done = subprocess.run([sys.executable, "-m", "landing.cli", "sim-bench", "--repeats", "0"], cwd=REPO_ROOT,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "--repeats" in done.stderr
