"""The whole system, through `landing run`: real controllers, simulator, logger and LCM."""
from __future__ import annotations

import itertools
import json
import signal
import subprocess
import sys
import time

import lcm
import numpy as np
import pytest

from conftest import assert_soft_touchdown, finished, landing_run, no_process_left, wait_for_child
from landing.bus import channels, logs, rules
from landing.run import summary
from landing.models import otter, wave
from landing.bus.messages import controller_status_t, sim_event_t
from landing.paths import REPO_ROOT

pytestmark = pytest.mark.system  # runs of the whole system


# a run that goes on past touchdown, so that it is still running when a test interrupts it
LONG_RUN = ("--set", "sim.stop_at_touchdown=false")


@pytest.fixture(scope="module")
def run_dir(shared_runs):
    """The folder of the shared lockstep run of the cooperative scenario."""
    return shared_runs["cooperative"][2]


@pytest.fixture(scope="module")
def run(shared_runs) -> logs.RunLog:
    """Its log, as landing.bus.logs reads it."""
    return shared_runs["cooperative"][1]


def test_goals_reach_consensus_and_the_multirotor_touches_down(run_dir, run):
    s = json.loads((run_dir / "summary.json").read_text())
    assert s["complete"] and s["failure"] is None
    assert s["consensus_time"] is not None and s["consensus_time"] < 60
    assert 0 < s["t_touchdown"] < 60
    assert_soft_touchdown(s)  # the Cooperative strategy is blind to the tilt, not to the flare
    final = s["final_goals"]
    assert abs(final["uav"][0] - final["usv"][0]) < summary.CONSENSUS_TOLERANCE
    # the touchdown is on the deck: the multirotor is within the deck's length of the USV
    td = run.event(sim_event_t.TOUCHDOWN)
    usv_x = run["USV_STATE"]["eta"][-1, 0]
    assert abs(td.position[0] - usv_x) <= 1.0
    for vehicle in ("uav", "usv"):
        c = s["controllers"][vehicle]
        assert c["solves"] > 0 and c["failures"] == 0
        assert 0 < c["solve_ms"]["median"] <= c["solve_ms"]["p99"] <= c["solve_ms"]["max"]
        # lockstep waits for every answer: each state sent is a period answered on time
        states = len(run[f"{vehicle.upper()}_STATE"])
        assert (c["periods"], c["on_time"], c["late"], c["deadline_misses"]) == (states, states, 0, 0)


def _raw(path) -> dict[str, list]:
    """The log's messages by channel, decoded with lcm-gen's types alone (no landing.bus.logs, no landing.bus.rules)."""
    out: dict[str, list] = {}
    for event in lcm.EventLog(str(path), "r"):
        if event.channel in rules.TYPES:  # not LCM's own self-test
            out.setdefault(event.channel, []).append(rules.TYPES[event.channel].decode(event.data))
    return out


def test_summary_metrics_come_from_the_log(run_dir):
    """summary.json against metrics computed here from the raw log, by other code than landing.run.summary's."""
    s = json.loads((run_dir / "summary.json").read_text())
    raw = _raw(run_dir / "log.lcm")
    (touchdown,) = [e for e in raw["SIM_EVENT"] if e.kind == sim_event_t.TOUCHDOWN]
    assert s["t_touchdown"] == touchdown.utime / 1e6
    assert (s["touchdown"]["x"], s["touchdown"]["v_rel_z"]) == (touchdown.position[0], touchdown.v_rel[2])
    # consensus: the first time at which the newest goals of both vehicles agree in x
    newest, t_consensus = {}, None
    goals = sorted(raw["UAV_GOAL"] + raw["USV_GOAL"], key=lambda g: g.utime)
    for utime, sent in itertools.groupby(goals, key=lambda g: g.utime):
        newest.update({g.sender: g.position[0] for g in sent})
        if len(newest) == 2 and abs(np.subtract(*newest.values())) < summary.CONSENSUS_TOLERANCE:
            t_consensus = utime / 1e6
            break
    assert s["consensus_time"] == pytest.approx(t_consensus, abs=1e-9)
    usv = np.array([m.eta[:2] for m in raw["USV_STATE"]])
    assert s["usv_distance"] == pytest.approx(np.linalg.norm(np.diff(usv, axis=0), axis=1).sum(), rel=1e-12)
    for vehicle in ("uav", "usv"):
        statuses = raw[f"{vehicle.upper()}_STATUS"]
        solves = [m.solve_time_us / 1000 for m in statuses if m.mode in summary.SOLVING]
        metrics = s["controllers"][vehicle]
        assert metrics["solves"] == len(solves) and metrics["solve_ms"]["max"] == max(solves)
        assert s["log"][f"{vehicle.upper()}_STATUS"]["recorded"] == len(statuses)
    for png in ("x_t.png", "altitude.png", "solve_times.png"):
        assert (run_dir / png).stat().st_size > 10_000


def test_the_touchdown_event_agrees_with_the_logged_states(run_dir):
    """The simulator's TOUCHDOWN metrics against the states in the log, carried to the contact time
    (at most a tick for the multirotor, a USV period for the USV) and the wave model."""
    s = json.loads((run_dir / "summary.json").read_text())
    raw = _raw(run_dir / "log.lcm")
    td, t = s["touchdown"], s["t_touchdown"]
    uav = max((m for m in raw["UAV_STATE"] if m.utime / 1e6 <= t), key=lambda m: m.utime)
    usv = max((m for m in raw["USV_STATE"] if m.utime / 1e6 <= t), key=lambda m: m.utime)
    dt_uav, dt_usv = t - uav.utime / 1e6, t - usv.utime / 1e6
    assert 0 < dt_uav <= 0.02 + 1e-9 and 0 < dt_usv <= 0.1 + 1e-9
    p = np.array(uav.position) + dt_uav * np.array(uav.velocity)
    assert np.hypot(td["x"] - p[0], td["y"] - p[1]) < 0.01
    # the USV in world axes (x north, y west) from its NED pose and body velocities
    psi, (u, v) = usv.eta[5], usv.nu[:2]
    usv_v = np.array([np.cos(psi) * u - np.sin(psi) * v, -(np.sin(psi) * u + np.cos(psi) * v)])
    usv_xy = np.array([usv.eta[0], -usv.eta[1]]) + dt_usv * usv_v
    assert td["v_rel_xy"] == pytest.approx(np.linalg.norm(np.array(uav.velocity[:2]) - usv_v), abs=0.05)
    assert td["v_rel_z"] + td["deck_v_z"] == pytest.approx(uav.velocity[2], abs=0.05)
    cfg = json.loads((run_dir / "scenario.json").read_text())
    params = wave.params(cfg)
    heave_rate = -usv.nu[2]  # NED heave (down) of the level hull
    deck_v = heave_rate + float(wave.ELEVATION_RATE(*usv_xy, t, params))
    # measured 0.048 apart (deck rising at 0.67 m/s): the plant differences the deck over one 2 ms substep,
    # and the hull's heave rate here is up to 0.1 s old
    assert td["deck_v_z"] == pytest.approx(deck_v, abs=0.1)
    deck_z = cfg["usv"]["deck_height"] - (usv.eta[2] + dt_usv * usv.nu[2]) + float(wave.ELEVATION(*usv_xy, t, params))
    assert -0.01 <= p[2] - deck_z <= cfg["sim"]["touchdown_height"] + 0.01
    assert td["f_w"] == pytest.approx(float(wave.WAVE_MAP(*usv_xy, t, params)), rel=0.05)
    offset = np.array([p[0] - usv_xy[0], -(p[1] - usv_xy[1])])  # NED north, east
    along = np.cos(psi) * offset[0] + np.sin(psi) * offset[1]
    across = -np.sin(psi) * offset[0] + np.cos(psi) * offset[1]
    hull = otter.PARAMS
    assert td["edge_margin"] == pytest.approx(min(hull.L / 2 - abs(along), hull.B / 2 - abs(across)), abs=0.02)


def test_the_log_holds_every_message_each_process_sent(run_dir, run):
    """The simulator counts what it sent in RUN_END, each controller in its statuses (the last one
    STOPPED, as it exits): every message is in the log."""
    s = json.loads((run_dir / "summary.json").read_text())
    assert s["log_complete"] is True
    assert set(s["log"]) == set(channels.CHANNELS)
    # wave_map = known, ocp.record_problems = false, camera.enabled = false, the paper's wave (no deck
    # forecast, no forecast-timed landing)
    unused = {"WAVE_MAP", "UAV_PROBLEM", "USV_PROBLEM", "DECK_DETECTION", "USV_DECK_FORECAST", "UAV_LANDING_DECISION"}
    for channel, counts in s["log"].items():
        assert counts["sent"] == counts["recorded"], channel
        assert (counts["sent"] > 0) == (channel not in unused), channel
    for vehicle in ("UAV", "USV"):
        assert run[f"{vehicle}_STATUS"]["mode"][-1] == controller_status_t.MODE_STOPPED
    assert "log: all" in summary.format_text(s)


def test_a_log_that_misses_messages_says_so(run_dir, tmp_path):
    """The same log with five commands and a relayed goal left out, as a lossy logger would."""
    (tmp_path / "scenario.json").write_text((run_dir / "scenario.json").read_text())
    dropped = {"UAV_COMMAND": 5, "USV_GOAL_RELAYED": 1}
    events = list(lcm.EventLog(str(run_dir / "log.lcm"), "r"))
    left_out = {i for channel, n in dropped.items()
                for i in [i for i, e in enumerate(events) if e.channel == channel][50:50 + n]}
    lossy = lcm.EventLog(str(tmp_path / "log.lcm"), "w")
    for i, event in enumerate(events):
        if i not in left_out:
            lossy.write_event(event.timestamp, event.channel, event.data)
    lossy.close()
    s = summary.summarize(logs.read(tmp_path))
    assert s["log_complete"] is False
    for channel, counts in s["log"].items():
        assert counts["sent"] - counts["recorded"] == dropped.get(channel, 0), channel
    assert "LOG INCOMPLETE" in summary.format_text(s) and "UAV_COMMAND" in summary.format_text(s)


def test_the_log_holds_every_channel(run):
    """Every channel but WAVE_MAP, which carries a learned map only (wave_map = learned),
    DECK_DETECTION, which carries the camera's (camera.enabled), and the deck forecast and the
    landing decisions, which only a sea has."""
    for key in logs.FIELDS:
        carried = key not in ("WAVE_MAP", "DECK_DETECTION", "USV_DECK_FORECAST", "UAV_LANDING_DECISION")
        assert (len(run[key]) > 0) == carried, f"{key}: {len(run[key])} messages in the log"
    assert run.undecodable == 0
    assert run.event(sim_event_t.RUN_END) is not None


# How far apart two lockstep runs may fly whose solves stop at other iterates within Ipopt's tol, by
# channel: ten times what the first 5 s of Cooperative moved when every solve of both controllers
# stopped at tol = 1e-5 instead of 1e-4 (states and goals 1.2e-5 and 3.3e-5 m, thrust 3.1e-3 m/s^2,
# propellers 2.3e-2 rad/s). MUMPS and block_ldl agreed there to 4e-12.
SAME_SOLUTIONS = {("UAV_STATE", "position"): 1e-4, ("USV_STATE", "eta"): 1e-4, ("UAV_COMMAND", "thrust"): 0.03,
                  ("USV_COMMAND", "propeller_speed"): 0.2, ("UAV_GOAL", "position"): 3e-4,
                  ("USV_GOAL", "position"): 3e-4}


def test_either_linear_solver_flies_the_same_trajectory(run, tmp_path):
    """block_ldl (the scenarios' default) and Ipopt's own MUMPS solve the same problems, through the
    goals' consensus (5 s; the landing's discrete events come later)."""
    mumps = ("--set", "uav.ipopt.linear_solver=mumps", "--set", "usv.ipopt.linear_solver=mumps")
    code, stdout, stderr = finished(landing_run(tmp_path, *mumps, "--set", "sim.duration=5"))
    assert code == 0, stdout + stderr
    assert "ipopt.linear_solver = mumps" in (tmp_path / "uav.params").read_text()
    a, b = run, logs.read(tmp_path)
    for (channel, field), tolerance in SAME_SOLUTIONS.items():
        n = len(b[channel])
        assert n > 0 and np.array_equal(a[channel].t[:n], b[channel].t), channel
        assert np.abs(a[channel][field][:n] - b[channel][field]).max() <= tolerance, channel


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


def test_a_launcher_killed_outright_takes_its_children_with_it(tmp_path):
    """SIGKILL reaches no handler of the launcher's: its children go because their parent did."""
    proc = landing_run(tmp_path, *LONG_RUN)
    wait_for_child(tmp_path, "landing.sim")
    proc.kill()
    proc.wait()
    deadline = time.monotonic() + 10.0
    while subprocess.run(["pgrep", "-f", str(tmp_path)], capture_output=True).returncode == 0:
        assert time.monotonic() < deadline, "a child outlived its killed launcher"
        time.sleep(0.1)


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
