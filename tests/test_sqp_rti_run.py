"""solver = sqp_rti through the real processes: Calm, both controllers on acados's real-time iteration.

Each period takes one SQP step, the first from the cold guess (docs/speed.md). The run lands
within the limits and reaches consensus when Ipopt's Calm does."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import Run, assert_soft_touchdown, completed, execute_runs
from landing.bus.messages import controller_status_t

pytestmark = pytest.mark.system

RTI = Run("calm, both controllers on sqp_rti", "calm", ("uav.solver=sqp_rti", "usv.solver=sqp_rti"))


@pytest.fixture(scope="module")
def runs(tmp_path_factory, shared_runs):
    return execute_runs({"rti": RTI}, tmp_path_factory.mktemp("sqp_rti"), shared_runs, ("calm",))


def test_calm_on_the_real_time_iteration_lands_within_the_limits(runs):
    s = completed(runs, "rti")
    assert s["outcome"] == "landed"
    assert_soft_touchdown(s)
    assert s["violations"] == []


def test_it_reaches_consensus_when_ipopts_calm_does(runs):
    rti, ipopt = completed(runs, "rti"), completed(runs, "calm")
    # measured: the same 2.28 s; the bound
    assert abs(rti["consensus_time"] - ipopt["consensus_time"]) <= 0.3
    assert abs(rti["touchdown"]["v_rel_z"] - ipopt["touchdown"]["v_rel_z"]) <= 0.1


def test_every_period_is_one_solved_real_time_iteration(runs):
    log = runs["rti"][1]
    for vehicle in ("UAV", "USV"):
        status = log[f"{vehicle}_STATUS"]
        running = status["mode"] == controller_status_t.MODE_RUNNING
        solver, outcome = status["solver"][running], status["outcome"][running]
        assert np.all(solver == controller_status_t.SOLVER_SQP_RTI), vehicle
        assert np.all(outcome == controller_status_t.OUTCOME_SOLVED), vehicle
        rti = status["solver"] == controller_status_t.SOLVER_SQP_RTI
        preparation, total = status["preparation_time_us"][rti], status["solve_time_us"][rti]
        assert np.all((0 < preparation) & (preparation <= total)), vehicle
        assert np.all(status["iterations"][rti] >= 1), vehicle  # HPIPM's
