"""acados's form of each OCP (landing.ocp.acados_ocp) is the OCP every other solver solves.

acados's full SQP (exact Hessian, each stage's block projected to be convex), iterated to tol,
reaches the KKT point nlpsol('ipopt') reaches on build_nlp: the same first input and objective."""
from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from landing import config
from landing.ocp import get_definition
from landing.ocp.acados_ocp import AcadosReference, AcadosSettings
from landing.ocp.kkt import KktResidual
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


# The next period's state: one step on along the converged plan, pushed off it as a gust or a wave
# would, by this on every entry (m or m/s on each position and velocity, rad or rad/s on the rest).
DISTURBANCE = 0.05
SETTLING_PERIODS = 20  # iterations on the first problem from its converged plan, for their multipliers


def _shift(blocks: np.ndarray, first: int, size: int, count: int) -> np.ndarray:
    """`count` blocks of `size` from `first`, each taking the next one's values, the last kept."""
    out = blocks.copy()
    for k in range(count - 1):
        out[first + k * size:][:size] = blocks[first + (k + 1) * size:][:size]
    return out


def _shifted(nlp, w: np.ndarray, lam_g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The warm start one stage on, as cpp/ocp/primal_dual.cpp shifts it: w (and lam_x) block by
    block, and the costates and path rows' multipliers of lam_g."""
    d, n = nlp.definition, nlp.horizon
    shifted_w = _shift(w, d.ngoal, d.nx + d.nu, n)  # (x_k, u_k) <- (x_k+1, u_k+1), the last pair kept
    shifted_w[nlp.state_slice(n - 1)] = w[nlp.state_slice(n)]  # x_N kept, and repeated before it
    stage = d.nx + d.nh_stage
    lam = _shift(lam_g, d.nx, stage, n)
    lam[:d.nx] = -lam_g[d.nx:2 * d.nx]  # the costate of x_1 moves onto the rows x_0 - x_init
    return shifted_w, lam


@pytest.mark.parametrize("name", ["usv_calm", "uav_flare"])
def test_one_real_time_iteration_from_the_shifted_plan_ends_nearer_a_kkt_point_than_ipopts_first(name):
    """A period of each backend from the same warm start: the converged plan of one problem, shifted
    a stage, for the problem of the next (disturbed) state. The controllers' acados keeps its
    multipliers from one period to the next (here those its iterations settle to at the converged
    plan of the first problem), Ipopt's warm start shifts its own. The KKT residual of
    either end point is landing.ocp.kkt's, at the multipliers that fit it best."""
    instance = CASES[name]
    cfg = config.load("calm")[instance.vehicle]
    d = get_definition(instance.vehicle)
    nlp = build_nlp(d, instance.horizon, len(instance.samples), instance.sample_group)
    lbx, ubx = nlp.bounds(instance)
    ipopt = {k: v for k, v in cfg["ipopt"].items() if k != "max_wall_time"} | {"linear_solver": "mumps", "sb": "yes"}
    converged = ca.nlpsol("converged", "ipopt", nlp.nlp(), {"ipopt": ipopt | {"tol": 1e-10}, "print_time": False})(
        x0=nlp.cold_guess(instance), p=nlp.parameters(instance), lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    w, lam_g, lam_x = (np.array(converged[k]).ravel() for k in ("x", "lam_g", "lam_x"))

    x_next = w[nlp.state_slice(1)] + DISTURBANCE
    following = dataclasses.replace(instance, x_init=list(x_next))
    start, start_lam_g = _shifted(nlp, w, lam_g)
    start_lam_x, _ = _shifted(nlp, lam_x, lam_g)

    rti = AcadosReference(instance, AcadosSettings.of(cfg["rti"]))
    rti.load(instance, w)
    for _ in range(SETTLING_PERIODS):
        assert rti.iterate().status == 0
    rti.load(following, start)
    step = rti.iterate()
    assert step.status == 0, step.status

    first = ca.nlpsol("first", "ipopt", nlp.nlp(),
                      {"ipopt": ipopt | {"warm_start_init_point": "yes", "max_iter": 1}, "print_time": False})(
        x0=start, lam_x0=start_lam_x, lam_g0=start_lam_g, p=nlp.parameters(following), lbx=lbx, ubx=ubx,
        lbg=nlp.lbg, ubg=nlp.ubg)

    residual = KktResidual(nlp)
    P = nlp.parameters(following)
    at_start = residual(start, P, lbx, ubx)
    after_rti = residual(step.w, P, lbx, ubx)
    after_ipopt = residual(np.array(first["x"]).ravel(), P, lbx, ubx)
    assert after_rti.value < at_start.value
    assert after_rti.value <= after_ipopt.value, (after_rti, after_ipopt)
