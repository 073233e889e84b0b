"""The whole system, through `landing run`: real controllers, simulator, logger and LCM."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import assert_soft_touchdown, finished, landing_run, no_process_left, wait_for_child
from landing import logs, summary
from landing.messages import sim_event_t
from landing.paths import REPO_ROOT


# a run that goes on past touchdown, so that it is still running when a test interrupts it
LONG_RUN = ("--set", "sim.stop_at_touchdown=false")


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    """Two lockstep runs of the cooperative scenario, one after the other."""
    runs = []
    for name in ("a", "b"):
        out = tmp_path_factory.mktemp(f"cooperative_{name}")
        code, stdout, stderr = finished(landing_run(out))
        assert code == 0, f"landing run failed:\n{stdout}\n{stderr}"
        runs.append(out)
    return runs


def test_goals_reach_consensus_and_the_multirotor_touches_down(two_runs):
    s = json.loads((two_runs[0] / "summary.json").read_text())
    assert s["complete"] and s["failure"] is None
    assert s["consensus_time"] is not None and s["consensus_time"] < 60
    assert 0 < s["t_touchdown"] < 60
    assert_soft_touchdown(s)  # the Cooperative strategy is blind to the tilt, not to the flare
    final = s["final_goals"]
    assert abs(final["uav"][0] - final["usv"][0]) < summary.CONSENSUS_TOLERANCE
    run = logs.read(two_runs[0])
    # the touchdown is on the deck: the multirotor is within the deck's length of the USV
    td = run.event(sim_event_t.TOUCHDOWN)
    usv_x = run["USV_STATE"]["eta"][-1, 0]
    assert abs(td.position[0] - usv_x) <= 1.0
    for vehicle in ("uav", "usv"):
        c = s["controllers"][vehicle]
        assert c["solves"] > 0 and c["failures"] == 0 and c["deadline_misses"] == 0
        assert 0 < c["solve_ms"]["median"] <= c["solve_ms"]["p99"] <= c["solve_ms"]["max"]


def test_summary_figures_come_from_the_log(two_runs):
    written = json.loads((two_runs[0] / "summary.json").read_text())
    recomputed = summary.summarize(logs.read(two_runs[0] / "log.lcm"))
    for key, value in recomputed.items():
        assert written[key] == json.loads(json.dumps(value)), key
    for png in ("x_t.png", "altitude.png", "solve_times.png"):
        assert (two_runs[0] / png).stat().st_size > 10_000


def test_the_log_holds_every_channel(two_runs):
    """Every channel but WAVE_MAP, which carries a learned map only (wave_map = learned)."""
    run = logs.read(two_runs[0])
    for key in logs.FIELDS:
        assert (len(run[key]) > 0) == (key != "WAVE_MAP"), f"{key}: {len(run[key])} messages in the log"
    assert run.undecodable == 0
    assert run.event(sim_event_t.RUN_END) is not None


@pytest.mark.parametrize("channel", ["UAV_STATE", "USV_STATE", "UAV_COMMAND", "USV_COMMAND", "UAV_GOAL", "USV_GOAL"])
def test_two_lockstep_runs_are_identical_to_the_last_bit(two_runs, channel):
    a, b = (logs.read(out)[channel] for out in two_runs)
    assert len(a) == len(b)
    assert np.array_equal(a.t, b.t)
    for name in a.fields:
        assert np.array_equal(a[name], b[name]), f"{channel}.{name} differs between the runs"


def test_a_controller_that_dies_ends_the_run_naming_it(tmp_path):
    proc = landing_run(tmp_path, *LONG_RUN)
    pid = wait_for_child(tmp_path, "usv_mpc")
    time.sleep(1.0)
    subprocess.run(["kill", "-KILL", str(pid)], check=True)
    code, _, err = finished(proc)
    assert code == 1
    assert "usv_mpc exited with status -9" in err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["complete"] is False and "usv_mpc" in s["failure"]
    assert s["outcome"] == "aborted_run" and not s["landed"]
    assert (tmp_path / "log.lcm").stat().st_size > 0
    no_process_left(tmp_path)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_stop_signal_stops_every_child_and_keeps_a_readable_log(tmp_path, sig):
    proc = landing_run(tmp_path, *LONG_RUN)
    wait_for_child(tmp_path, "landing.sim")
    time.sleep(1.5)
    proc.send_signal(sig)
    code, _, err = finished(proc)
    assert code == 1 and f"interrupted by {sig.name}" in err
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["complete"] is False
    assert len(logs.read(tmp_path)["UAV_STATE"]) > 0
    no_process_left(tmp_path)
    plot = subprocess.run([sys.executable, "-m", "landing.cli", "plot", str(tmp_path), "--out", str(tmp_path / "re")],
                          cwd=REPO_ROOT, capture_output=True, text=True)
    assert plot.returncode == 0 and (tmp_path / "re" / "x_t.png").exists()
