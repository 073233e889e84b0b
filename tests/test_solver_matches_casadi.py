"""The compiled C++ solver finds the same solution as CasADi's nlpsol('ipopt').

The same OCP instance (the paper's initial situation of each vehicle), the same
Ipopt options with a tight tolerance and the same cold initial guess go to
`ocp_tool solve` and to CasADi's own Ipopt interface on `build_nlp`.
"""
import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from conftest import SHARED
from landing.models import wave
from landing.ocp import get_definition
from landing.ocp.nlp import Instance, build_nlp, run_ocp_tool
from landing.wavemap import field_learner, gp, kernel
from landing.wavemap.field import FieldEstimate

N = 20
WAVE = [40.0, 0.05, math.pi / 5, 2 * math.pi / 5]
SEA = [0.0149, 40.0, 0.2, 20.0]  # the sea scenario's block: open water's E[tilt^2], its calm line
AFTER_START = [0.0] + [1.0] * (N - 1)
ELAPSED = [0.1 * k for k in range(N)]  # s, k dt
OPTIONS = {"tol": 1e-10, "max_iter": 3000, "linear_solver": "mumps"}
SUCCEEDED, ACCEPTABLE = 0, 1  # Ipopt's ApplicationReturnStatus
STATUS = {"Solve_Succeeded": SUCCEEDED, "Solved_To_Acceptable_Level": ACCEPTABLE}  # CasADi's names of them

# How far apart two solves of one case may end, by how they ended (the looser if either stopped at
# the acceptable level): max |dw| and the costs' relative difference. The C++ solver (reference BLAS,
# with MUMPS and with block_ldl) and CasADi (the wheel's OpenBLAS) took the same iterates to within
# max |dw| = 6.1e-14 over all cases, but on another machine a solve may end an iteration earlier or
# later; measured with CasADi, that moves the end point by
# - converged: the last step, <= 3.3e-4 (uav_tilt), the costs by <= 2.1e-7;
# - acceptable level (the uav cases started on the paper's track y = 0, where the solve creeps along
#   a saddle of the symmetric problem for 700+ iterations): <= 3.1e-3 over 20 iterations, the costs
#   by <= 3.8e-6.
W_TOLERANCE = {SUCCEEDED: 1e-3, ACCEPTABLE: 1e-2}
COST_TOLERANCE = {SUCCEEDED: 1e-6, ACCEPTABLE: 1e-5}


def _map_params(estimate: gp.WaveMapEstimate) -> dict[str, list[float]]:
    return {name: values.tolist() for name, values in kernel.map_param_blocks(estimate).items()}


def _learned_map() -> gp.WaveMapEstimate:
    """A map of the paper's wave: f_W along a track x = 5..36 m (y = 0) over 31 s, fixed hyperparameters."""
    t = np.linspace(0.0, 31.0, kernel.SUPPORT_POINTS)
    points = np.column_stack([5.0 + t, np.zeros_like(t), t])
    values = np.array([float(wave.WAVE_MAP(x, y, s, WAVE)) for x, y, s in points])
    hyper, noise = np.array([0.3, 10.0, 0.3, 1.5, 5.0, 1.0]), 0.05
    prior = float(values.mean())
    weights = gp.posterior_weights(points, values, prior, hyper, noise)
    return gp.WaveMapEstimate(points, weights, prior, hyper, noise, len(points), 0.0)


def _field_params(estimate: FieldEstimate, kappa: float) -> dict[str, list[float]]:
    return {**{name: values.tolist() for name, values in estimate.blocks().items()}, "field_kappa": [kappa]}


def _learned_field() -> FieldEstimate:
    """A tilt field learned along x = 0..30 m (y = 0), 5 s windows of a squared tilt falling with x
    (the sea's open water to its lee, as windows of a noiseless statistic)."""
    learner = field_learner.FieldLearner(window=5.0, memory=300.0)
    for k in range(300):
        t = 0.1 * k
        x = t
        learner.observe(x, 0.0, t, 0.03 * math.exp(-x / 15.0) * (1.0 + 0.5 * math.sin(2.0 * t)))
    return learner.estimate(30.0)


NO_MAP = {**_map_params(gp.WaveMapEstimate.empty()),
          **_field_params(FieldEstimate.empty(field_learner.EMPTY_PRIOR, field_learner.DEFAULT_HYPER), 1.0)}
LEARNED_MAP = _map_params(_learned_map())
LEARNED_FIELD = _field_params(_learned_field(), 1.0)
SEARCHING_FIELD = _field_params(_learned_field(), -1.0)  # the USV's search: kappa = -learning.exploration

UAV = Instance(
    vehicle="uav",
    horizon=N,
    params={
        "peer_goal": [20.0, 0.0, 0.0],
        "h_hold": [1.0],
        "floor": [0.0],
        "dt": [0.1],
        "Q": [1000.0, 1000.0, 100.0],
        "R": [0.1] * 4,
        "u_ref": [9.81, 0.0, 0.0, 0.0],
        "W": [1000.0, 1000.0, 100.0],
        "goal_cost_stages": [1.0],
        "h_d": [1.0],
        "wave": WAVE,
        "sea": SEA,
        "deck": [1.0, math.pi / 5, 0.3],  # the paper's wave at the USV goal x = 20 m
        "horizon_time": [N * 0.1],
        "flare": [0.25, 1.0],
        **NO_MAP,
    },
    stage_params={"after_start": AFTER_START, "elapsed": ELAPSED},
    # 0.5 m off the paper's track (y = 0): on it, the solve creeps along a saddle of the symmetric
    # problem for hundreds of iterations to the acceptable level, off it it converges in about 40
    x_init=[30.0, 0.5, 5.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    cold_input=[9.81, 0.0, 0.0, 0.0],
    cold_goal=[35.0, 0.0, 0.0],
    bounds={"input": ([2.0, -6.0, -6.0, -6.0], [20.0, 6.0, 6.0, 6.0])},
    options=OPTIONS,
)
USV = Instance(
    vehicle="usv",
    horizon=N,
    params={
        "peer_goal": [35.0, 0.0, 0.0],
        "dt": [0.1],
        "Q": [1000.0, 1000.0],
        "R": [0.1, 0.1],
        "R_thrust": [0.1, 0.1],
        "W": [1000.0, 0.0],
        "goal_cost_stages": [1.0],
        "wave": WAVE,
        "sea": SEA,
        **NO_MAP,
    },
    stage_params={"after_start": AFTER_START},
    x_init=[0.0] * 8,
    cold_input=[0.0, 0.0],
    cold_goal=[20.0, 0.0],
    bounds={"input": ([-101.74] * 2, [103.93] * 2)},
    options=OPTIONS,
)


# The USV's yaw rate held at 0, as in the scenarios (usv.yaw_rate_bound = 0).
HEADING_HELD = {**USV.bounds, "state": ([-math.inf] * 5 + [0.0] + [-math.inf] * 2, [math.inf] * 5 + [0.0] + [math.inf] * 2)}
USV_HELD = dataclasses.replace(USV, bounds=HEADING_HELD)

CASES = {
    "uav": UAV,
    "usv": USV,
    # Landing: 0.8 m above a deck that heaves 0.4 m and rises now, the goal free to go down to its
    # trough (h_hold = floor = 0.4 m below still water): the flare binds the descent.
    "uav_flare": dataclasses.replace(
        UAV, params={**UAV.params, "peer_goal": [30.0, 0.0, 0.0], "h_hold": [-0.4], "floor": [0.4],
                     "deck": [0.4, math.pi / 5, 0.0]},
        x_init=[30.0, 0.0, 0.8, 0.0, 0.0, -0.5, 1.0, 0.0, 0.0, 0.0], cold_goal=[30.0, 0.0, 0.0]),
    # J_M^tilt (24): t_k = k dt, lambda_m = 1e4, the multirotor goal guessed 1 m above the USV's.
    "uav_tilt": dataclasses.replace(
        UAV, cold_goal=[20.0, 0.0, 1.0], samples=[(0.1 * k, 1e4) for k in range(1, N + 1)]
    ),
    # Calm (22): one wave period in N_W + 1 = 11 samples, lambda_s = 1e5.
    "usv_calm": dataclasses.replace(USV, samples=[(0.5 * j, 1e5 / 11) for j in range(11)]),
    # The planar scenarios: Ipopt drops the fixed variables, which leaves the yaw-rate rows of the
    # USV's dynamics without the variable they define (block_ldl pairs them with another).
    "uav_planar": dataclasses.replace(UAV, bounds={"input": ([2.0, 0.0, -6.0, 0.0], [20.0, 0.0, 6.0, 0.0])}),
    "usv_heading_held": USV_HELD,
    # The tilt terms with f_W from a learned map (the tilt_learned group), the USV with its
    # heading held. (Free, its optimum here brakes the propellers through 0, where the Otter's
    # thrust n|n| has a kink that stalls Ipopt short of tol 1e-10.)
    "uav_tilt_learned": dataclasses.replace(
        UAV, params={**UAV.params, **LEARNED_MAP, "peer_goal": [30.0, 0.0, 0.0]}, cold_goal=[30.0, 0.0, 1.0],
        samples=[(31.0 + 0.1 * k, 1e4) for k in range(1, N + 1)], sample_group="tilt_learned"),
    "usv_calm_learned": dataclasses.replace(
        USV_HELD, params={**USV.params, **LEARNED_MAP}, samples=[(0.5 * j, 1e5 / 11) for j in range(11)],
        sample_group="tilt_learned"),
    # Calm with the learned map as the controller has it: one term, its envelope.
    "usv_calm_learned_mean": dataclasses.replace(
        USV_HELD, params={**USV.params, **LEARNED_MAP}, samples=[(0.0, 1e5)], sample_group="tilt_learned_period_mean"),
    # Calm with the learned tilt field as the USV has it while it searches (kappa < 0) and once it
    # has committed (kappa > 0): one term, the field's bound at the goal.
    "usv_calm_field_search": dataclasses.replace(
        USV_HELD, params={**USV.params, **SEARCHING_FIELD}, samples=[(0.0, 4e6)],
        sample_group="tilt_learned_field_period_mean"),
    "usv_calm_field_committed": dataclasses.replace(
        USV_HELD, params={**USV.params, **LEARNED_FIELD}, samples=[(0.0, 4e6)],
        sample_group="tilt_learned_field_period_mean"),
    # Calm on the real sea as the controller has it: one term, the hull's expected squared tilt.
    "usv_calm_sea": dataclasses.replace(USV_HELD, samples=[(0.0, 1e5)], sample_group="tilt_known_sea_period_mean"),
    # J_M^tilt on the real sea.
    "uav_tilt_sea": dataclasses.replace(
        UAV, cold_goal=[20.0, 0.0, 1.0], samples=[(0.1 * k, 1e4) for k in range(1, N + 1)], sample_group="tilt_known_sea"),
}


def solve_with_casadi(instance: Instance) -> tuple[np.ndarray, dict, dict]:
    """The primal solution, the solver statistics and each cost at the solution."""
    nlp = build_nlp(get_definition(instance.vehicle), instance.horizon, len(instance.samples), instance.sample_group)
    ipopt = {f"ipopt.{k}": v for k, v in instance.options.items()}
    options = {**ipopt, "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False}
    solver = ca.nlpsol("reference", "ipopt", nlp.nlp(), options)
    lbx, ubx = nlp.bounds(instance)
    parameters = nlp.parameters(instance)
    solution = solver(x0=nlp.cold_guess(instance), p=parameters, lbx=lbx, ubx=ubx, lbg=nlp.lbg, ubg=nlp.ubg)
    w = np.array(solution["x"]).ravel()
    costs = ca.Function("costs", [nlp.w, nlp.P], list(nlp.costs.values()))(w, parameters)
    return w, solver.stats(), {name: float(v) for name, v in zip(nlp.costs, costs)}


@pytest.mark.parametrize("linear_solver", ["mumps", "block_ldl"])
@pytest.mark.parametrize("case", CASES)
def test_cpp_primal_equals_casadi(case, linear_solver, tmp_path):
    """CasADi solves with MUMPS; the C++ solver with MUMPS and with its own block_ldl."""
    instance = CASES[case]
    cpp_instance = dataclasses.replace(instance, options={**instance.options, "linear_solver": linear_solver})
    problem = tmp_path / "problem.txt"
    problem.write_text(cpp_instance.to_text())
    cpp = run_ocp_tool("solve", problem)
    reference, stats, reference_costs = solve_with_casadi(instance)

    assert stats["return_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level"), stats["return_status"]
    assert cpp["status"][0] in (SUCCEEDED, ACCEPTABLE)
    ended = ACCEPTABLE if ACCEPTABLE in (cpp["status"][0], STATUS[stats["return_status"]]) else SUCCEEDED
    difference = np.abs(cpp["w"] - reference).max()
    print(f"{case}: {int(cpp['iterations'][0])} iterations (CasADi {stats['iter_count']}), max |dw| = {difference:.1e}")
    assert difference <= W_TOLERANCE[ended]
    for name, value in reference_costs.items():
        assert cpp[f"cost_{name}"][0] == pytest.approx(value, rel=COST_TOLERANCE[ended], abs=1e-8), name
    assert sum(reference_costs.values()) == pytest.approx(cpp["objective"][0], rel=COST_TOLERANCE[ended])
    assert (reference_costs["tilt"] > 0) == bool(instance.samples)


def test_the_flare_binds_the_descent_onto_a_rising_deck():
    """In the landing case the solution closes on the deck at exactly the flare's speed limit near it."""
    instance = CASES["uav_flare"]
    w, stats, _ = solve_with_casadi(instance)
    assert stats["return_status"] == "Solve_Succeeded"
    d = get_definition("uav")
    stride = d.nx + d.nu
    amplitude, frequency, phase = instance.params["deck"]
    speed, flare_time = instance.params["flare"]
    slack = []
    for k in range(1, N):
        x = w[d.ngoal + k * stride: d.ngoal + k * stride + d.nx]
        height, rate = (float(v) for v in wave.harmonic_heave(amplitude, frequency, phase, 0.1 * k))
        slack.append(x[5] - rate + speed + (x[2] - height) / flare_time)
    assert min(slack) > -1e-8  # never faster than the flare allows
    assert min(slack) < 1e-6  # and it binds: the goal below the deck pulls it down as fast as allowed


@pytest.mark.system
def test_block_ldl_reports_the_inertia_mumps_reports_over_a_calm_run(shared_runs):
    """ocp.check_inertia: every KKT system of a whole Calm run (both controllers, every trial
    factorisation of every solve) also factorised by MUMPS, its inertia compared."""
    s = shared_runs["calm"][0]
    assert "ocp.check_inertia=true" in SHARED["calm"].overrides
    assert s["landed"]
    for vehicle in ("uav", "usv"):
        c = s["controllers"][vehicle]
        print(f"{vehicle}: {c['inertia_checks']} factorisations compared, {c['inertia_mismatches']} with another "
              f"inertia, {c['singular_mismatches']} singular for one solver only")
        assert c["inertia_checks"] >= 3 * c["solves"]  # every trial factorisation, several per solve
        assert c["inertia_mismatches"] == 0
        # block_ldl calls a pivot lost to cancellation singular where MUMPS may still factorise: Ipopt then
        # regularises; measured 3 of 6590 (uav) and 1 of 1099 (usv)
        assert c["singular_mismatches"] <= 0.002 * c["inertia_checks"]


def test_block_ldl_hands_the_rest_of_a_solve_to_mumps(tmp_path):
    """ocp_tool --hand-over-at K: block_ldl hands the solve to MUMPS at its K-th factorisation, as it
    does when Ipopt asks for more accuracy (the same hand-over, counted alike), which no KKT system of
    a well-conditioned problem does and an ill-conditioned one does or not as rounding has it. The
    handed solve ends where MUMPS's own and CasADi's do, on a problem with one optimum in reach (the
    USV's: starts perturbed by 1e-6 relative end within 3.6e-14 of it)."""
    at = 5  # of the 15 factorisations this solve took here
    solved = {}
    for name, linear_solver, flags in (("handed", "block_ldl", ("--hand-over-at", str(at))),
                                       ("declined", "block_ldl", ("--hand-over-at", str(at), "--no-fallback")),
                                       ("alone", "block_ldl", ()), ("mumps", "mumps", ())):
        problem = tmp_path / f"{name}.txt"
        problem.write_text(dataclasses.replace(USV, options={**OPTIONS, "linear_solver": linear_solver}).to_text())
        solved[name] = run_ocp_tool("solve", problem, *flags)
    handed, declined, alone, mumps = (solved[name] for name in ("handed", "declined", "alone", "mumps"))
    reference, stats, _ = solve_with_casadi(USV)
    for run in (handed, declined, alone, mumps):
        assert run["status"][0] == SUCCEEDED
    assert stats["return_status"] == "Solve_Succeeded"
    assert handed["linear_solver_fallbacks"][0] == 1
    assert handed["factorisations"][0] == at - 1  # and none by block_ldl after it
    assert declined["linear_solver_fallbacks"][0] == 0 and declined["factorisations"][0] > at
    assert alone["linear_solver_fallbacks"][0] == 0
    # Here they end <= 2.8e-14 apart; the USV's last Ipopt step is 2.1e-6, so 1e-5 holds for solves that
    # end an iteration apart.
    assert np.abs(handed["w"] - mumps["w"]).max() <= 1e-5
    assert np.abs(handed["w"] - reference).max() <= 1e-5
