"""acados's form of each OCP (landing.ocp.acados_ocp) is the OCP every other solver solves.

acados's full SQP (exact Hessian, each stage's block projected to be convex), iterated to tol,
reaches the KKT point nlpsol('ipopt') reaches on build_nlp: the same first input and objective."""
from __future__ import annotations

import numpy as np
import pytest

from landing.ocp import get_definition
from landing.ocp.acados_ocp import AcadosReference, AcadosSettings
from landing.ocp.nlp import build_nlp
from test_solver_matches_casadi import CASES, solve_with_casadi

CONVERGED = AcadosSettings(nlp_solver_type="SQP", max_iter=300, tol=1e-10)


def _solve(name: str, from_ipopt: bool):
    instance = CASES[name]
    nlp = build_nlp(get_definition(instance.vehicle), instance.horizon, len(instance.samples), instance.sample_group)
    w, _, costs = solve_with_casadi(instance)
    start = w if from_ipopt else nlp.cold_guess(instance)
    return AcadosReference(instance, CONVERGED).solve(instance, start), w[nlp.input_slice(0)], sum(costs.values())


# Cold, as the Ipopt tests start: the USV's Calm samples, the flare's rows binding the descent,
# and the multirotor's tilt samples on a learned map.
@pytest.mark.parametrize("name", ["usv_calm", "uav_flare", "uav_tilt_learned"])
def test_the_converged_sqp_from_the_cold_start_reaches_ipopts_solution(name):
    solution, u0, objective = _solve(name, from_ipopt=False)
    assert solution.success, solution.status
    assert np.max(np.abs(solution.u0 - u0)) < 1e-6
    assert abs(solution.objective - objective) < 1e-8 * abs(objective)


def test_ipopts_solution_is_a_solution_of_the_acados_form():
    """A long manoeuvre of the multirotor with its tilt samples. From the cold start the two solvers
    may reach different local optima of this non-convex problem; from Ipopt's primal solution
    (multipliers zero) acados stays at it."""
    solution, u0, objective = _solve("uav_tilt", from_ipopt=True)
    assert solution.success, solution.status
    assert np.max(np.abs(solution.u0 - u0)) < 1e-6
    assert abs(solution.objective - objective) < 1e-8 * abs(objective)
