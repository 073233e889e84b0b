"""A lockstep run is a function of its scenario and seed: the wall clock never reaches a solve.

A second run of the same short Calm scenario, with its multirotor controller made slow and both
controllers' solves capped far below their wall time, logs the first run's trajectory to the bit.
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import SHARED, finished, landing_run
from landing.bus import logs

pytestmark = pytest.mark.system  # runs of the whole system

# A warm solve takes about a millisecond here: under this cap in real time every solve would stop
# after its first iteration.
SLOW_AND_CAPPED = ("uav.step_delay=0.005", "uav.ipopt.max_wall_time=1e-5", "usv.ipopt.max_wall_time=1e-5")
TRAJECTORY = {"UAV_STATE": ("position", "velocity", "quaternion"), "USV_STATE": ("eta", "nu", "propeller_speed"),
              "UAV_COMMAND": ("thrust", "body_rate"), "USV_COMMAND": ("propeller_speed",),
              "UAV_GOAL": ("position",), "USV_GOAL": ("position", "heave_amplitude", "heave_phase")}


def test_a_slow_controller_under_a_wall_time_cap_flies_the_plain_runs_trajectory(shared_runs, tmp_path):
    _, plain, _ = shared_runs["calm_2s_recorded"]
    run = SHARED["calm_2s_recorded"]
    overrides = [a for o in (*run.overrides, *SLOW_AND_CAPPED) for a in ("--set", o)]
    code, stdout, stderr = finished(landing_run(tmp_path, "--scenario", run.scenario, *overrides))
    assert code == 0, stdout + stderr
    assert not list(tmp_path.glob("*.png"))  # --no-figures, as conftest runs it
    params = (tmp_path / "uav.params").read_text().splitlines()
    assert not [line for line in params if line.startswith("ipopt.max_wall_time")]
    slow = logs.read(tmp_path)
    for channel, names in TRAJECTORY.items():
        assert len(plain[channel]) == len(slow[channel]) > 0, channel
        assert np.array_equal(plain[channel].t, slow[channel].t), channel
        for name in names:
            assert np.array_equal(plain[channel][name], slow[channel][name]), f"{channel}.{name}"
    capped = slow["UAV_STATUS"]["capped"]
    assert not capped.any(), f"{int(capped.sum())} multirotor solves were cut"
