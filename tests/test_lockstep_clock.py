"""A lockstep run is a function of its scenario and seed: the wall clock never reaches a solve."""
from __future__ import annotations

import numpy as np

from conftest import finished, landing_run
from landing.bus import logs

SHORT = ("--scenario", "calm", "--set", "sim.duration=2")
# The multirotor's controller made slow, and its solves capped far below their wall time (a warm solve
# takes about a millisecond here): in real time the cap would stop every solve after its first iteration.
SLOW_AND_CAPPED = ("--set", "uav.step_delay=0.005", "--set", "uav.ipopt.max_wall_time=1e-5",
                   "--set", "usv.ipopt.max_wall_time=1e-5")
TRAJECTORY = {"UAV_STATE": ("position", "velocity", "quaternion"), "USV_STATE": ("eta", "nu", "propeller_speed"),
              "UAV_COMMAND": ("thrust", "body_rate"), "USV_COMMAND": ("propeller_speed",),
              "UAV_GOAL": ("position",), "USV_GOAL": ("position", "heave_amplitude", "heave_phase")}


def test_a_slow_controller_under_a_wall_time_cap_flies_the_plain_runs_trajectory(tmp_path):
    runs = {}
    for name, extra in (("plain", ()), ("slow_capped", SLOW_AND_CAPPED)):
        out = tmp_path / name
        code, stdout, stderr = finished(landing_run(out, *SHORT, *extra))
        assert code == 0, stdout + stderr
        runs[name] = logs.read(out)
    params = (tmp_path / "slow_capped" / "uav.params").read_text().splitlines()
    assert not [line for line in params if line.startswith("ipopt.max_wall_time")]
    plain, slow = runs["plain"], runs["slow_capped"]
    for channel, names in TRAJECTORY.items():
        assert len(plain[channel]) == len(slow[channel]) > 0, channel
        assert np.array_equal(plain[channel].t, slow[channel].t), channel
        for name in names:
            assert np.array_equal(plain[channel][name], slow[channel][name]), f"{channel}.{name}"
    capped = slow["UAV_STATUS"]["capped"]
    assert not capped.any(), f"{int(capped.sum())} multirotor solves were cut"
