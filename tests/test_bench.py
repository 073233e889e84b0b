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
