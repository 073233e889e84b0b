"""Faults of the processes and the solver, through real `landing run` runs."""
from __future__ import annotations

import json
import os
import subprocess

import lcm
import numpy as np
import pytest

from conftest import assert_soft_touchdown, finished, landing_run, no_process_left, wait_for_child, wait_for_sim_time
from landing import config
from landing.bus import logs
from landing.run import plots, summary
from landing.bus.messages import controller_status_t, sim_event_t

pytestmark = pytest.mark.system  # runs of the whole system

# the Cooperative multirotor is descending onto the deck from t = 5.4 s
DESCENDING = 5.8  # s
MAX_WALL_TIME_EXCEEDED = -5  # Ipopt's ApplicationReturnStatus Maximum_WallTime_Exceeded (IpReturnCodes_inc.h)


def _summary(out):
    return json.loads((out / "summary.json").read_text())


def _between(series, t0, t1):
    return (series.t >= t0) & (series.t <= t1)


def test_a_silent_controller_is_lost_its_multirotor_climbs_clear_and_it_rejoins(tmp_path):
    proc = landing_run(tmp_path)
    pid = wait_for_child(tmp_path, "uav_mpc")
    wait_for_sim_time(tmp_path, DESCENDING)
    subprocess.run(["kill", "-STOP", str(pid)], check=True)
    wait_for_sim_time(tmp_path, DESCENDING + 4.0)  # lost after sim.command_timeout, then flown by the failsafe
    subprocess.run(["kill", "-CONT", str(pid)], check=True)
    code, stdout, stderr = finished(proc)
    assert code == 0, stdout + stderr
    s = _summary(tmp_path)
    [loss] = s["controller_losses"]
    assert loss["vehicle"] == "uav" and DESCENDING - 0.1 < loss["lost"] < DESCENDING + 0.2
    # not before the resume (the simulator's clock sums 20 ms steps: 9.8 s reads 9.799999999999999)
    assert loss["rejoined"] is not None and loss["rejoined"] >= DESCENDING + 4.0 - 1e-9
    log = logs.read(tmp_path)
    uav, usv = log["UAV_STATE"], log["USV_STATE"]
    lost = _between(uav, loss["lost"], loss["rejoined"])
    touchdown = log.event(sim_event_t.TOUCHDOWN)
    assert touchdown.utime * 1e-6 > loss["rejoined"], "the failsafe never lands blind"
    # it holds x, y and climbs to failsafe_height above the deck's crest, without descending further
    cfg = config.load("cooperative")
    x0 = uav["position"][lost][0]
    crest = cfg["usv"]["deck_height"] + cfg["wave"]["amplitude_slope"] * abs(x0[0] - cfg["wave"]["calm_x"])
    z = uav["position"][lost][:, 2]
    assert z.min() > z[0] - 0.3
    assert z[-1] > crest + cfg["failsafe"]["height"] - 0.2
    assert np.abs(uav["position"][lost][-1, 0:2] - x0[0:2]).max() < 1.0
    # meanwhile the USV's controller kept the USV, and after the rejoin the vehicles land together
    assert not (s["controllers"]["usv"]["failures"])
    assert s["complete"]
    assert_soft_touchdown(s)
    final = s["final_goals"]
    assert abs(final["uav"][0] - final["usv"][0]) < 0.1
    assert len(usv) > 0
    no_process_left(tmp_path)


def test_a_killed_controller_is_restarted_and_its_vehicle_still_lands(tmp_path):
    proc = landing_run(tmp_path, "--restarts", "1")
    pid = wait_for_child(tmp_path, "usv_mpc")
    wait_for_sim_time(tmp_path, 3.0)
    subprocess.run(["kill", "-KILL", str(pid)], check=True)
    code, stdout, stderr = finished(proc)
    assert code == 0, stdout + stderr
    assert "usv_mpc exited with status -9; restart 1 of 1" in stderr
    s = _summary(tmp_path)
    assert s["restarts"] == {"usv_mpc": 1}
    [loss] = s["controller_losses"]
    assert loss["vehicle"] == "usv" and loss["rejoined"] is not None
    goal = logs.read(tmp_path)["USV_GOAL"]
    # the restarted controller starts from the current state, not from the scenario's
    # initial goal: its goal stays where the vehicles had agreed before the kill
    before = goal["position"][goal.t < loss["lost"]][-1]
    after = goal["position"][goal.t > loss["lost"]]
    assert np.abs(after[:10, 0:2] - before[0:2]).max() < 1.0
    assert s["complete"]
    assert_soft_touchdown(s)
    no_process_left(tmp_path)


def test_failed_solves_never_reach_the_actuators(tmp_path):
    # two Ipopt iterations cannot solve the multirotor OCP: most solves fail
    proc = landing_run(tmp_path, "--set", "uav.ipopt.max_iter=2", "--set", "sim.duration=3.0")
    code, stdout, stderr = finished(proc)
    assert code == 0, stdout + stderr
    s = _summary(tmp_path)
    assert s["controllers"]["uav"]["failures"] > 10
    log = logs.read(tmp_path)
    cmd, status = log["UAV_COMMAND"], log["UAV_STATUS"]
    cfg = config.load("cooperative")["uav"]
    thrust, rates = cmd["thrust"], cmd["body_rate"]
    assert np.isfinite(thrust).all() and np.isfinite(rates).all()
    lo, hi = cfg["thrust_bounds"]
    assert ((thrust >= lo) & (thrust <= hi)).all()
    assert (np.abs(rates) <= np.array(cfg["body_rate_bounds"]) + 1e-9).all()
    # each failure is flagged in the status that goes with its command
    flagged = np.isin(status["mode"], [controller_status_t.MODE_HOLD_PREVIOUS, controller_status_t.MODE_FAILSAFE])
    assert flagged.sum() == s["controllers"]["uav"]["failures"]


def test_a_log_without_messages_still_reads_summarises_and_plots(tmp_path):
    # what a run leaves when it fails at once (landing run writes scenario.json first): the
    # summary and figures must not hide the real error
    (tmp_path / "scenario.json").write_text(json.dumps(config.load("cooperative")))
    lcm.EventLog(str(tmp_path / "log.lcm"), "w").close()
    run = logs.read(tmp_path)
    assert run["UAV_STATE"]["position"].shape == (0, 3)
    s = summary.summarize(run)
    assert not s["landed"] and not s["complete"] and s["controller_losses"] == []
    assert s["outcome"] == "aborted_run" and s["violations"] == []
    assert all(p.exists() for p in plots.plot_run(run, tmp_path))


def _periods_add_up(c: dict) -> None:
    assert c["periods"] == c["on_time"] + c["late"] + c["deadline_misses"], c


@pytest.mark.realtime
def test_real_time_caps_every_solve_below_its_period_and_reports_deadline_misses(tmp_path):
    proc = landing_run(tmp_path, "--realtime")
    code, stdout, stderr = finished(proc)
    assert code == 0, stdout + stderr
    s = _summary(tmp_path)
    assert_soft_touchdown(s)
    cfg = config.load("cooperative")
    log = logs.read(tmp_path)
    for vehicle in ("uav", "usv"):
        period = 1 / cfg[vehicle]["control_rate"]
        cap = cfg["sim"]["realtime_solve_fraction"] / cfg[vehicle]["control_rate"]
        assert f"ipopt.max_wall_time = {cap!r}" in (tmp_path / f"{vehicle}.params").read_text()
        c = s["controllers"][vehicle]
        _periods_add_up(c)
        states = len(log[f"{vehicle.upper()}_STATE"])
        assert c["periods"] in (states - 1, states)  # one period per state sent; the last may be open
        # with no iteration budget, a capped solve is one Ipopt stopped at its wall-time cap: it ran at least that long
        status = log[f"{vehicle.upper()}_STATUS"]
        capped = status["capped"].astype(bool)
        assert c["capped"] == capped.sum() and (status["return_status"][capped] == MAX_WALL_TIME_EXCEEDED).all()
        assert c["peak_rss_mb"] == status["peak_rss_kb"].max() / 1024 and c["peak_rss_mb"] > 0
        # the reference BLAS stands in for OpenBLAS, whose warm-up alone made 130 MB (cpp/blas)
        assert c["peak_rss_mb"] <= 40
        assert (status["solve_time_us"][capped] >= 0.99e6 * cap).all()
        # an answer is on time only if it came within its period: never more of them than solves that short
        assert c["on_time"] <= (np.isin(status["mode"], summary.SOLVING) & (status["solve_time_us"] < 1e6 * period)).sum()
    commands = log["UAV_COMMAND"]
    lo, hi = cfg["uav"]["thrust_bounds"]
    assert len(commands) > 0 and ((commands["thrust"] >= lo) & (commands["thrust"] <= hi)).all()
    assert np.isfinite(commands["body_rate"]).all()


@pytest.mark.realtime
def test_a_controller_slower_than_its_period_is_counted_late_then_missed_and_lost(tmp_path):
    """uav_mpc answers 30 ms after each state, its period 20 ms: never on time."""
    delay, duration = 0.03, 3.0
    proc = landing_run(tmp_path, "--realtime", "--set", f"uav.step_delay={delay}", "--set", f"sim.duration={duration}")
    code, stdout, stderr = finished(proc)
    assert code == 0, stdout + stderr
    s = _summary(tmp_path)
    cfg = config.load("cooperative")
    uav, usv = s["controllers"]["uav"], s["controllers"]["usv"]
    for c in (uav, usv):
        _periods_add_up(c)
    assert abs(uav["periods"] - duration * cfg["uav"]["control_rate"]) <= 1
    assert uav["on_time"] == 0 and uav["late"] >= 1
    # lost after sim.lost_periods late periods; its answers to older states then rejoin nothing
    [loss] = s["controller_losses"]
    lost_after = cfg["sim"]["lost_periods"] / cfg["uav"]["control_rate"]
    assert loss["vehicle"] == "uav" and loss["rejoined"] is None and loss["lost"] <= lost_after + 0.1
    assert uav["late"] <= cfg["sim"]["lost_periods"]
    # every command it sent while the simulator ran came late, or after its loss answered an older state than
    # the newest (stale); + 1: the logger and the simulator may hear the last one on either side of RUN_END
    stale = s["rejected"]["simulator"]["UAV_COMMAND"]["stale"]
    answers = uav["late"] + stale
    commands = 0
    for event in lcm.EventLog(str(tmp_path / "log.lcm"), "r"):
        if event.channel == "SIM_EVENT" and sim_event_t.decode(event.data).kind == sim_event_t.RUN_END:
            break
        commands += event.channel == "UAV_COMMAND"
    assert stale > 0 and answers <= commands <= answers + 1
    assert usv["on_time"] >= 0.9 * usv["periods"]  # the USV's controller keeps its deadline


def test_controller_cpus_pins_both_controllers_and_a_bad_list_is_refused(tmp_path):
    proc = landing_run(tmp_path / "pinned", "--controller-cpus", "0", "--set", "sim.duration=2.0")
    for name in ("uav_mpc", "usv_mpc"):
        assert os.sched_getaffinity(wait_for_child(tmp_path / "pinned", name)) == {0}
    code, stdout, stderr = finished(proc)
    assert code == 0, stdout + stderr
    for bad in ("0-x", "4096"):
        code, _, stderr = finished(landing_run(tmp_path / bad, "--controller-cpus", bad))
        assert code == 1 and f"--controller-cpus '{bad}'" in stderr and not (tmp_path / bad).exists()
