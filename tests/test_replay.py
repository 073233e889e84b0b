"""Recorded problems solved again (`ocp_tool replay`, landing.ocp.replay), and the Ipopt options'
A/B built on them (landing.analysis.ipopt_options). Metrics only: no time is asserted."""
from __future__ import annotations

import json

import numpy as np
import pytest

from landing.analysis import ipopt_options
from landing.ocp import replay

pytestmark = pytest.mark.system  # runs of the whole system


@pytest.fixture(scope="module")
def recorded(shared_runs):
    """A short Calm run whose controllers record their problems."""
    _, log, out = shared_runs["calm_2s_recorded"]
    return log, json.loads((out / "scenario.json").read_text())


@pytest.mark.parametrize("vehicle", ["uav", "usv"])
def test_replaying_with_the_runs_options_repeats_every_solve_of_the_run(recorded, vehicle, tmp_path):
    log, cfg = recorded
    problems = log.messages(f"{vehicle.upper()}_PROBLEM")
    solved = replay.replay(replay.write_problems(problems, cfg[vehicle]["ipopt"], tmp_path, 0))
    status = {m.state_utime: m for m in log[f"{vehicle.upper()}_STATUS"].messages}
    assert [status[m.utime].iterations for m in problems] == list(solved["iterations"])
    applied = np.array([status[m.utime].predicted_inputs[0] for m in problems])
    assert np.array_equal(applied, solved["u0"])  # the very same solves, to the bit


def test_a_problem_file_of_another_vehicle_is_refused(recorded, tmp_path):
    log, cfg = recorded
    files = [*replay.write_problems(log.messages("UAV_PROBLEM")[:1], cfg["uav"]["ipopt"], tmp_path / "uav", 0),
             *replay.write_problems(log.messages("USV_PROBLEM")[:1], cfg["usv"]["ipopt"], tmp_path / "usv", 0)]
    with pytest.raises(RuntimeError, match="another vehicle, horizon or Ipopt options"):
        replay.replay(files)


def test_every_variant_solves_the_recorded_problems_and_the_hessian_is_not_constant(recorded, tmp_path):
    log, cfg = recorded
    metrics = ipopt_options.recorded_metrics(log, cfg, 1, tmp_path)
    assert set(metrics) == {*ipopt_options.VARIANTS, *(f"{n}, max_iter 0" for n in ipopt_options.FIXED_COST)}
    for vehicle in ("uav", "usv"):
        assert metrics["defaults"][vehicle]["u0_max_difference"] == 0
        assert metrics["defaults, max_iter 0"][vehicle]["iterations"]["max"] == 0
        assert metrics["nlp_scaling_method none"][vehicle]["problems"] == metrics["defaults"][vehicle]["problems"]
    assert min(ipopt_options.hessian_change(log, cfg, tmp_path).values()) > 1e-3
