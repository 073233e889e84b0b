"""`landing bench` runs end to end and its baseline solves the controllers' own problems.

Metrics only: no wall time is asserted here (see docs/speed.md)."""
from __future__ import annotations

import json
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from landing.analysis import bench
from landing.ocp import get_definition
from landing.ocp.nlp import build_nlp
from landing.paths import REPO_ROOT
from test_solver_matches_casadi import CASES

USV_CALM = CASES["usv_calm"]


@pytest.mark.system
def test_the_bench_replays_every_solve_through_nlpsol_and_fatrop_and_agrees_with_the_controllers(tmp_path):
    """The first 2 s of Cooperative, while the goals travel to meet."""
    done = subprocess.run([sys.executable, "-m", "landing.cli", "bench", "--scenario", "cooperative",
                           "--horizon-steps", "20", "--no-realtime", "--kkt-periods", "3", "--set", "sim.duration=2",
                           "--out", str(tmp_path)],
                          cwd=REPO_ROOT, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ratio nlpsol baseline / uav_mpc" in done.stdout and "ratio FATROP reference / uav_mpc" in done.stdout
    results = json.loads((tmp_path / "bench.json").read_text())
    rti = results["sqp_rti"]["cooperative, N = 20"]["controllers"]
    for vehicle in ("uav", "usv"):  # real-time iterations from the first period
        assert rti[vehicle]["rti"]["steps"] > 0
        # every problem an iteration stepped on, solved again to convergence by nlpsol
        assert rti[vehicle]["baseline"]["solves"] == rti[vehicle]["solves"]
        assert rti[vehicle]["baseline"]["u0_difference"]["max"] >= 0
        # three periods' KKT residuals: each iteration ends nearer a KKT point than it started
        kkt = rti[vehicle]["kkt"]
        assert kkt["sampled"] == 3 and kkt["rti_over_start"]["max"] < 1.0
    assert "solver = sqp_rti" in done.stdout and "Where one real-time iteration got" in done.stdout
    assert "How near a KKT point each period ends" in done.stdout
    entry = results["horizons"]["20"]
    assert entry["sim_time_s"] == pytest.approx(2.0) and entry["outcome"] == "no_touchdown"  # --set reached the run
    for vehicle in ("uav", "usv"):
        c = entry["controllers"][vehicle]
        assert c["solves"] > 0 and c["peak_rss_mb"] > 0 and 0 < c["eval_share"] < 1
        b = c["baseline"]
        assert b["solves"] == c["solves"]  # every solve was recorded and solved again
        # from the same start point with the same options, nlpsol lands on the same first input
        assert b["u0_difference"]["median"] < 1e-6
        # FATROP takes another path to the same tolerance: its failures are counted, not hidden
        f = c["fatrop"]
        assert f["solves"] == c["solves"] and 0 <= f["failures"] <= f["solves"] and f["u0_difference"]
    # the controllers with Ipopt's own MUMPS, on the same problems (see test_cooperative_run)
    mumps = results["mumps"]
    assert mumps["outcome"] == entry["outcome"] and "ratio nlpsol baseline / uav_mpc with MUMPS" in done.stdout
    for vehicle in ("uav", "usv"):
        assert mumps["controllers"][vehicle]["solves"] == entry["controllers"][vehicle]["solves"]
    # the controllers on the wheel's OpenBLAS: the same run, and that BLAS's warm-up of its buffer in memory
    openblas = results["openblas"]
    assert openblas["outcome"] == entry["outcome"]
    for vehicle in ("uav", "usv"):
        reference, wheel = entry["controllers"][vehicle], openblas["controllers"][vehicle]
        assert wheel["solves"] == reference["solves"]
        assert reference["peak_rss_mb"] <= 40 < 100 + reference["peak_rss_mb"] < wheel["peak_rss_mb"]
    assert (tmp_path / "horizon.png").exists()
    page = (tmp_path / "bench.md").read_text()
    assert page.startswith("Measured by `landing bench --scenario cooperative --horizon-steps 20 --budget 2 "
                           "--kkt-periods 3 --no-realtime --set sim.duration=2` at commit ") and "| uav_mpc |" in page
    assert "| uav_mpc p99 at N = 20 <= 2 ms | cooperative |" in page  # the targets table


@pytest.mark.system
def test_the_simulator_bench_times_both_waters_and_pairs_the_runs(tmp_path):
    """`landing sim-bench`: the tick costs of both waters, and the lockstep runs in pairs, the
    ratio from the runs' own wall times (one short pair; metrics only)."""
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


def _problem(instance, nlp) -> SimpleNamespace:
    """A recorded problem (ocp_problem_t's fields) of `instance`, cold, its whole P in `p`."""
    lower, upper = nlp.bounds(instance)
    return SimpleNamespace(p=nlp.parameters(instance), x_init=[], stage_params=[], sample_times=[], sample_weights=[],
                           n_samples=len(instance.samples), sample_group=instance.sample_group, warm=False,
                           w_start=nlp.cold_guess(instance), w_lower=np.maximum(lower, -1e20),
                           w_upper=np.minimum(upper, 1e20))


def test_fatrop_on_the_stagewise_form_solves_the_same_ocp_as_nlpsol_ipopt():
    """The goal carried as states (build_stagewise_nlp) is the same OCP: FATROP lands where Ipopt does."""
    instance = USV_CALM  # the tilt samples of the goal on the last stage, the propellers bounded
    nlp = build_nlp(get_definition(instance.vehicle), instance.horizon, len(instance.samples), instance.sample_group)
    problem = _problem(instance, nlp)
    options = {"tol": 1e-8, "max_iter": 200, "print_level": 0}
    fatrop = bench._Fatrop(instance.vehicle, instance.horizon, options).solve(problem)
    ipopt = bench._Baseline(instance.vehicle, instance.horizon, options).solve(problem)
    assert fatrop.success and ipopt.success and fatrop.iterations > 0
    assert np.max(np.abs(fatrop.u0 - ipopt.u0)) < 1e-5
    assert abs(fatrop.objective - ipopt.objective) < 1e-8 * abs(ipopt.objective)


def _run(uav_p99: float, uav_max: float, usv_p99: float, rss: float = 30.0) -> dict:
    controllers = {"uav": {"warm_ms": {"p99": uav_p99, "max": uav_max}, "peak_rss_mb": rss},
                   "usv": {"warm_ms": {"p99": usv_p99, "max": 2 * usv_p99}, "peak_rss_mb": rss}}
    return {"controllers": controllers, "horizon_steps": 20}


def test_the_targets_are_met_or_missed_by_the_metrics_and_not_run_where_nothing_was_measured():
    results = {"scenario": "calm", "scenarios": ["calm", "cooperative"],
               "horizons": {"20": _run(1.9, 4.0, 3.1), "100": _run(10.5, 20.0, 5.0, rss=41.0)},
               "more_scenarios": {"cooperative": _run(2.0, 5.1, 2.0)}, "mumps": _run(3.0, 6.0, 4.0),
               "budget": {bench.budget_label("calm", 2): _run(1.5, 4.5, 3.5)},
               "learned_map": _run(2.5, 5.0, 3.0), "command": "landing bench", "realtime": {
                   "command": "landing run --scenario calm --realtime --controller-cpus 0",
                   "controllers": {"uav": {"deadline_misses": 0}, "usv": {"deadline_misses": 2}}},
               "sqp_rti": {"calm, N = 20": {"scenario": "calm", "horizon_steps": 20, "controllers": {
                   "uav": {"rti": {"feedback_ms": {"median": 0.25}, "total_ms": {"p99": 1.2, "max": 2.0}},
                           "peak_rss_mb": 30.0},
                   "usv": {"rti": {"total_ms": {"p99": 0.9, "max": 1.5}}, "peak_rss_mb": 30.0}}}},
               "realtime_rti": {"command": "landing run --scenario calm --realtime --controller-cpus 0 --set ...",
                                "controllers": {"uav": {"deadline_misses": 0}, "usv": {"deadline_misses": 0}}}}
    verdicts = {(row["target"], row["scenario"]): row["met"] for row in bench.targets(results)}
    assert verdicts == {
        ("uav_mpc p99 at N = 20 <= 2 ms", "calm"): True, ("uav_mpc p99 at N = 20 <= 2 ms", "cooperative"): True,
        ("uav_mpc p99 at N = 20 <= 2 ms", "calm, budget 2 iterations"): True,
        ("uav_mpc max at N = 20 <= 5 ms", "calm, budget 2 iterations"): True,
        ("usv_mpc p99 at N = 20 <= 3 ms", "calm, budget 2 iterations"): False,
        ("uav_mpc max at N = 20 <= 5 ms", "calm"): True, ("uav_mpc max at N = 20 <= 5 ms", "cooperative"): False,
        ("usv_mpc p99 at N = 20 <= 3 ms", "calm"): False, ("usv_mpc p99 at N = 20 <= 3 ms", "cooperative"): True,
        ("uav_mpc p99 at N = 100 <= 10 ms", "calm"): False, ("uav_mpc p99 at N = 100 <= 10 ms", "cooperative"): None,
        ("uav_mpc peak resident memory <= 40 MB", "every lockstep run"): False,
        ("usv_mpc peak resident memory <= 40 MB", "every lockstep run"): False,
        ("uav_mpc deadline misses <= 0 periods", "calm, real time, controllers on core 0"): True,
        ("usv_mpc deadline misses <= 0 periods", "calm, real time, controllers on core 0"): False,
        ("uav_mpc sqp_rti feedback median at N = 20 <= 0.3 ms", "calm"): True,
        ("uav_mpc sqp_rti total p99 at N = 20 <= 1 ms", "calm"): False,
        ("uav_mpc sqp_rti total max at N = 20 <= 3 ms", "calm"): True,
        ("usv_mpc sqp_rti total p99 at N = 20 <= 1 ms", "calm"): True,
        ("uav_mpc sqp_rti total p99 at N = 100 <= 4 ms", "calm"): None,  # no sqp_rti run at N = 100
        ("uav_mpc deadline misses <= 0 periods", "calm, real time, controllers on core 0, sqp_rti at 4x the control "
                                                 "rates"): True,
        ("usv_mpc deadline misses <= 0 periods", "calm, real time, controllers on core 0, sqp_rti at 4x the control "
                                                 "rates"): True,
    }
    table = "\n".join(bench.target_table(results))
    assert "| uav_mpc p99 at N = 100 <= 10 ms | cooperative | not run | - |" in table
    assert "| usv_mpc deadline misses <= 0 periods | calm, real time, controllers on core 0 | 2 | **missed** |" in table
    failed = bench.targets({**results, "realtime_rti": {"command": "landing run", "failure": "exit status 1: boom"}})
    assert [(r["shown"], r["met"]) for r in failed[-2:]] == [("run failed: exit status 1: boom", False)] * 2
    unrun = bench.targets({**results, "realtime_rti": None})
    assert [(r["shown"], r["met"]) for r in unrun[-2:]] == [("not run (--no-realtime)", None)] * 2
