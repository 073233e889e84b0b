"""Scenario files: the schema, and a strict reader.

A scenario is one TOML file (or the JSON the launcher writes after resolving
one) and the single source of truth of a run. A file may start from another
with `extends = "NAME"` and give only what differs. Reading is strict: an unknown
key, a missing key, a value of the wrong type or out of its range is an error
that names the file and the key, and every error is reported at once.
`--set KEY=VALUE` overrides go through the same checks.
"""
from __future__ import annotations

import copy
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from landing.paths import SCENARIO_DIR


class ConfigError(ValueError):
    """A scenario that cannot be used; the message names file and keys."""


@dataclass(frozen=True)
class Field:
    kind: str  # "float", "int", "bool", "str", "vector", "windows"
    unit: str
    help: str
    lo: float | None = None
    hi: float | None = None
    length: int | None = None  # for vectors
    choices: tuple[str, ...] = ()
    lo_open: bool = False  # lo is excluded from the range


def F(unit, help, lo=None, hi=None, lo_open=False):  # noqa: N802 - reads as a table
    return Field("float", unit, help, lo, hi, lo_open=lo_open)


def I(unit, help, lo=None, hi=None):  # noqa: N802,E743
    return Field("int", unit, help, lo, hi)


def V(length, unit, help, lo=None, hi=None):  # noqa: N802
    return Field("vector", unit, help, lo, hi, length=length)


def WINDOWS(unit, help, hi):  # noqa: N802
    """A list of [start, duration] pairs, each value in [0, hi]."""
    return Field("windows", unit, help, 0, hi)


def B(help):  # noqa: N802
    return Field("bool", "-", help)


def S(help, choices):  # noqa: N802
    return Field("str", "-", help, choices=tuple(choices))


def _ipopt_schema() -> dict:
    return {
        "tol": F("-", "Ipopt tol: desired convergence tolerance", 0, 1, lo_open=True),
        "acceptable_tol": F("-", "Ipopt acceptable_tol", 0, 1e6, lo_open=True),
        "acceptable_iter": I("iterations", "Ipopt acceptable_iter (0 disables the acceptable heuristic)", 0, 1000),
        "max_iter": I("iterations", "Ipopt max_iter: iteration cap per solve", 1, 10000),
        "max_wall_time": F("s", "Ipopt max_wall_time: wall-time cap per solve in real time (--realtime, which also "
                             "caps it below the control period); a lockstep solve is never cut by the wall clock",
                             0, 1e6, lo_open=True),
        "mu_strategy": S("Ipopt mu_strategy", ("monotone", "adaptive")),
        "mu_init": F("-", "Ipopt mu_init: initial barrier parameter", 0, 1e3, lo_open=True),
        "warm_start_bound_push": F("-", "Ipopt warm_start_bound_push", 0, 1, lo_open=True),
        "warm_start_mult_bound_push": F("-", "Ipopt warm_start_mult_bound_push", 0, 1, lo_open=True),
        "print_level": I("-", "Ipopt print_level (0 silent .. 12)", 0, 12),
        "linear_solver": S("solver of Ipopt's KKT systems: block_ldl (this project's LDL^T with the OCP's pivot "
                           "pairs, cpp/ocp/block_ldl.hpp) or mumps (Ipopt's own)", ("block_ldl", "mumps")),
        "nlp_scaling_method": S("Ipopt nlp_scaling_method: gradient-based (from the gradients at each solve's start) "
                                "or none", ("gradient-based", "none")),
        "fixed_variable_treatment": S("Ipopt fixed_variable_treatment: how variables with equal bounds enter "
                                      "(the USV's yaw rate with yaw_rate_bound = 0)",
                                      ("make_parameter", "make_parameter_nodual", "make_constraint", "relax_bounds")),
        "bound_relax_factor": F("-", "Ipopt bound_relax_factor: relative relaxation of every bound (0: none)", 0, 1),
        "mehrotra_algorithm": S("Ipopt mehrotra_algorithm: Mehrotra's predictor-corrector without line search "
                                "(needs mu_strategy adaptive)", ("no", "yes")),
        "accept_every_trial_step": S("Ipopt accept_every_trial_step: take every full step, no line search",
                                     ("no", "yes")),
    }


def _rti_schema() -> dict:
    return {
        "qp_tol": F("-", "sqp_rti: HPIPM's tolerance on each QP's stationarity, equality, inequality and "
                    "complementarity residuals", 0, 1, lo_open=True),
        "qp_max_iter": I("iterations", "sqp_rti: HPIPM's interior-point iterations per QP at most (a QP stopped "
                         "there is a failed solve)", 1, 1000),
        "reg_epsilon": F("-", "sqp_rti: each stage's Hessian block is made positive definite by raising its "
                         "eigenvalues below this to it (acados's PROJECT)", 0, 1e6, lo_open=True),
        "iterations": I("iterations", "sqp_rti: SQP steps a control period: the real-time iteration, then "
                        "further steps at the same state (the period's time allowing)", 1, 20),
        "dynamics_hessian": B("sqp_rti: the dynamics' second derivatives, weighted by their multipliers, in each "
                              "step's Hessian (false: left out, Gauss-Newton in the dynamics; docs/speed.md)"),
        "slack_penalty": F("1/unit", "sqp_rti: the terminal stage's rows and the goal's bounds are soft, each unit of "
                           "violation costing this much of the objective (L1, exact above their multipliers); 0: hard",
                           0, 1e12),
        "hpipm_mode": S("sqp_rti: HPIPM's preset (acados hpipm_mode)", ("SPEED_ABS", "SPEED", "BALANCE", "ROBUST")),
        "condense": I("stages", "sqp_rti: HPIPM solves the QP partially condensed into blocks of this many stages "
                      "(1: the stages as they are)", 1, 400),
        "cost_scale": F("-", "sqp_rti: acados minimises this times the objective, which brings HPIPM's absolute "
                        "tolerances to the objective's size (the solution is the same)", 0, 1e6, lo_open=True),
    }


def _horizon_schema() -> dict:
    return {
        "solver": S("the solver of each control period: ipopt (interior point, to ipopt.tol) or sqp_rti (acados's "
                    "SQP real-time iteration: one convexified SQP step a period, its QP by HPIPM; cold starts by Ipopt)",
                    ("ipopt", "sqp_rti")),
        "horizon_steps": I("steps", "prediction steps N over the look-ahead", 1, 400),
        "horizon": F("s", "look-ahead time; the prediction step is horizon / horizon_steps", 0, 60, lo_open=True),
        "control_rate": F("Hz", "control (and state message) rate", 0, 1000, lo_open=True),
        "step_delay": F("s", "wall time the controller waits after each solve before it publishes: the latency "
                             "of a slower computer or of the link to the autopilot (0: none)", 0, 10),
    }


def _realtime_schema() -> dict:
    return {
        "max_iterations": I("iterations", "the work of one control period: Ipopt iterations of a warm solve at most "
                            "(its max_iter; the primal-dual iterate is carried into the next period's warm start, "
                            "as real-time-iteration schemes do). A cold solve keeps ipopt.max_iter. 0: no budget",
                            0, 10000),
        "max_violation": F("m, m/s, rad", "a solve stopped at a cap (max_iterations, or ipopt.max_wall_time in real "
                           "time) applies its iterate if no constraint is violated by more than this (the dynamics' "
                           "defects, in the states' units); otherwise it is a failed solve and the plan is held",
                           0, 1e3),
    }


AREA = 1e4  # m, bound of any coordinate anywhere

SCHEMA: dict[str, Any] = {
    "description": S("one line saying what the scenario is for", ()),
    "wave_map": S("f_W of the tilt terms: known (the analytic wave of [wave]), learned (a Gaussian process "
                  "fitted online to the USV's tilt observations, see [learning]) or none (no tilt terms)",
                  ("known", "learned", "none")),
    "wave_model": S("the water the run is on: paper (the analytic A_W of [wave], the paper's scenarios) or sea "
                    "(the irregular sea of [sea], landing.models.sea)", ("paper", "sea")),
    "sim": {
        "duration": F("s", "simulated time", 0, 3600, lo_open=True),
        "step": F("s", "plant integration step (RK4)", 1e-5, 0.02),
        "touchdown_height": F("m", "multirotor height above the deck that counts as touchdown", 0, 1),
        "stop_at_touchdown": B("end the run at touchdown"),
        "command_timeout": F("s", "lockstep: wall-time wait for a command before its controller counts as lost "
                             "(its vehicle then flies its failsafe)", 0.1, 600),
        "lost_periods": I("-", "real time: control periods without a command before a controller counts as lost",
                          1, 1000),
        "realtime_solve_fraction": F("-", "real time: each solve's wall-time cap (Ipopt max_wall_time) as a "
                                     "fraction of its controller's period", 0.05, 1),
        "seed": I("-", "seed of every random generator of the run", 0, 2**31 - 1),
    },
    "touchdown": {
        "max_v_rel_z": F("m/s", "a touchdown counts as landed only if the multirotor's vertical speed relative to the "
                         "deck at contact is at most this (a small multirotor's gear: about 0.5)", 0, 20, lo_open=True),
        "max_v_rel_xy": F("m/s", "... and its horizontal speed relative to the deck at most this", 0, 20, lo_open=True),
        "max_deck_tilt": F("deg", "... and the deck's tilt at contact at most this (the hull's attitude, the one its "
                           "IMU reads: arccos(cos roll cos pitch))", 0, 90, lo_open=True),
        "footprint_margin": F("m", "... and the contact point at least this far inside the deck's edge (the deck is "
                              "the Otter's L x B footprint: at most B/2 = 0.54 m)", 0, 0.5),
    },
    "failsafe": {
        "height": F("m", "a multirotor without its optimiser (lost controller, too many failed solves) holds its "
                    "x, y and climbs to this height above the deck's crest", 0, 50),
    },
    "wave": {
        "calm_x": F("m", "x of the calm line of A_W (40 in the paper)", -AREA, AREA),
        "amplitude_slope": F("m/m", "amplitude growth per metre away from the calm line (1/20)", 0, 10),
        "omega": F("rad/s", "temporal frequency of A_W (pi/5)", 0, 100),
        "wavenumber": F("rad/m", "spatial frequency of A_W along x (2 pi/5)", -100, 100),
    },
    "sea": {
        "spectrum": S("wave_model sea: its spectrum (pierson_moskowitz is jonswap with gamma = 1)",
                      ("jonswap", "pierson_moskowitz")),
        "hs": F("m", "significant wave height 4 sqrt(m0) in open water", 0, 20, lo_open=True),
        "tp": F("s", "peak period", 0.5, 30),
        "gamma": F("-", "JONSWAP peak enhancement factor (3.3 typical; unused by pierson_moskowitz)", 1, 10),
        "direction": F("deg", "mean direction the waves travel towards, world frame, counter-clockwise from +x: "
                       "0 towards +x (north), 90 towards +y (west; the USV's NED y is -y)", -360, 360),
        "spreading": F("-", "s of the cos-2s spreading D = cos^2s((theta - direction)/2) (0: all directions "
                       "alike; larger: narrower)", 0, 1000),
        "components": I("-", "M wave components: equal-energy frequency bins, each frequency, direction and phase "
                        "drawn from sim.seed", 1, 10000),
        "calm_x": F("m", "x of the sheltered line where the sea is calmest (the paper's calm line)", -AREA, AREA),
        "calm_hs": F("m", "significant wave height on that line (at most hs)", 0, 20),
        "calm_width": F("m", "the local Hs rises from calm_hs to hs away from the line as "
                        "1 - exp(-((x - calm_x)/calm_width)^2)", 0, AREA, lo_open=True),
    },
    "learning": {
        "model": S("what the map learns: periodic (f_W in space and time with a kernel periodic in time, the "
                   "paper's deterministic wave; landing.wavemap.gp) or field (the hull's expected squared tilt as "
                   "a field in space that changes slowly in time, learned on its logarithm with its uncertainty, "
                   "for any sea; landing.wavemap.field_learner)", ("periodic", "field")),
        "window": F("s", "field: the USV's tilt is averaged over windows this long, one observation of the field each",
                    0.5, 600),
        "field_memory": F("s", "field: the kernel's time scale, how long the field stays what it was measured to be",
                          1, 1e6),
        "field_settle": F("s", "field: the tilt of the run's first seconds is left out: the simulator starts the "
                          "hull at rest on a moving sea, and its motion takes a few of its natural periods to "
                          "settle", 0, 600),
        "confidence": F("-", "field: kappa of the upper confidence bound exp(mu + kappa sigma) of E[tilt^2] that the "
                        "USV's landing decision takes, and its tilt term once it has committed to a landing or its "
                        "search time is over: caution (0: the posterior median)", 0, 10),
        "exploration": F("-", "field: kappa_e of the bound exp(mu - kappa_e sigma) that the USV's Calm cost takes "
                         "until it commits to a landing: water not measured may be calmer, so it goes to look "
                         "(0: the posterior median)", 0, 10),
        "search_time": F("s", "field: how long the USV may search (simulated time from the run's start); from then on "
                         "its Calm cost takes the cautious bound, which holds it on water it measured, and it "
                         "commits where the map's median allows a landing", 0, 3600),
        "commit_risk": F("-", "field: the USV reports landing possible (21) only where the map's upper bound puts the "
                         "chance that the deck's tilt at an instant exceeds touchdown.max_deck_tilt at most this",
                         0, 1, lo_open=True),
        "sensor_noise": F("rad", "standard deviation of the USV's measured roll and pitch (seeded by sim.seed)", 0, 1),
        "observation_interval": F("s", "simulated time between the tilt observations the map keeps", 0.01, 60),
        "refit_interval": F("s", "simulated time between fits of the kernel's hyperparameters", 0.1, 3600),
        "publish_interval": F("s", "simulated time between WAVE_MAP messages (a multiple of the USV's period)",
                              0.01, 3600),
        "period_bounds": V(2, "s", "[min, max] of the map's period in time when fitting it", 0.1, 3600),
        "recent_observations": I("-", "of the map's 32 observations, how many are the newest; the rest remember the "
                                 "water crossed (landing.wavemap.gp.WaveMapLearner)", 1, 32),
        "memory_spacing": F("m", "an older observation is remembered if this far from every one remembered", 0, 1e3),
        "heave_window": F("s", "wave_map learned or none, and on a sea: the USV fits the harmonic of its deck's heave "
                          "that it sends with its goal to the deck heights it measured over this long (known on the "
                          "paper's wave: the analytic A_W's)", 0.1, 600),
        "deck_forecast_order": I("-", "where the heave is no one harmonic (an irregular sea): order of the "
                                 "autoregressive model of the measured heave that forecasts the deck; the harmonic "
                                 "sent is the one nearest that forecast (0: no forecast, the deck standing at the "
                                 "window's highest rise)", 0, 50),
        "deck_forecast_span": F("s", "... over how long ahead the forecast is made and the harmonic fitted to it",
                                0, 10, lo_open=True),
        "fit_budget": I("evaluations", "likelihood evaluations (0.1-0.3 ms each) a hyperparameter fit may take per "
                        "USV state; a fit needs 100-200, so it runs over several states instead of stalling the "
                        "simulation", 1, 100000),
    },
    "wind": {
        "speed": F("m/s", "mean wind on the multirotor (landing.models.wind; its MPC does not know it)", 0, 40),
        "direction": F("deg", "where the mean wind blows towards, counter-clockwise from world +x (north) "
                              "towards +y (west)", -360, 360),
        "gust_intensity": F("m/s", "standard deviation of the horizontal gusts, a first-order Gauss-Markov "
                                   "process per axis (the vertical at half of it; seeded by sim.seed)", 0, 20),
        "gust_time": F("s", "correlation time of the gusts", 0.01, 600, lo_open=False),
        "drag": F("1/m", "the airframe's mass-normalised quadratic drag d: a = d |w - v| (w - v); "
                         "0: the plant of eq. (3), no air at all", 0, 10),
    },
    "current": {
        "speed": F("m/s", "a uniform water current on the Otter, which Fossen's model takes as a relative "
                          "velocity (its MPC does not know it)", 0, 5),
        "direction": F("deg", "where the current flows towards, counter-clockwise from world +x towards +y",
                       -360, 360),
    },
    "camera": {
        "enabled": B("the multirotor's downward camera publishes what it sees of the USV's pad on DECK_DETECTION "
                     "(landing.sim.camera; seeded by sim.seed)"),
        "rate": F("Hz", "images per second", 1, 200),
        "latency": F("s", "from an image to its detection on the bus", 0, 1),
        "field_of_view": F("deg", "full angle of the view's cone about the body's down axis", 1, 179),
        "range": F("m", "the farthest pad it detects", 0.1, 100),
        "noise": F("m", "std of each coordinate of a detection's position at zero range", 0, 1),
        "noise_per_m": F("-", "the std grows by this many metres per metre of range", 0, 1),
        "attitude_noise": F("rad", "std of a small rotation about each axis on the detected attitude", 0, 1),
        "max_incidence": F("deg", "the pad is not detected when the line of sight is further than this from "
                           "its normal", 0, 90),
        "drop_probability": F("-", "probability that a detection the view allows is lost, each independently",
                              0, 1),
        "dropouts": WINDOWS("s", "[start, duration] intervals in which the camera detects nothing", 3600),
        "track_acceleration": F("m/s^2", "uav_mpc's deck tracker: std of the pad's white acceleration, each axis",
                                0.01, 100),
        "track_initial_speed": F("m/s", "uav_mpc's deck tracker: std of each of the pad's velocity components at "
                                 "its first detection", 0.01, 100),
    },
    "link": {
        "delay": F("s", "fixed delay of the goal relay between the vehicles", 0, 10),
        "jitter": F("s", "each goal's delay is max(0, delay + u), u uniform on [-jitter, jitter] (seeded by sim.seed)",
                    0, 10),
        "drop_probability": F("-", "probability that a goal sent outside the loss windows is dropped, each "
                                   "independently (seeded by sim.seed)", 0, 1),
        "loss_windows": WINDOWS("s", "[start, duration] intervals in which every goal sent is lost", 3600),
        "usv_goal_offset": V(2, "m", "added to each USV goal the link carries (world x, y): a USV whose navigation "
                             "is this far off, so that it stays this far from the goal the multirotor receives",
                             -100, 100),
    },
    "ocp": {
        "goal_costs_per_stage": B("apply the co-operation costs (15), (19) and the Calm tilt cost (20) at each of "
                                  "the N prediction stages, like the tracking sums, instead of once (see the "
                                  "readings in docs/results.md)"),
        "record_problems": B("the controllers publish every problem they solve, with its start point, on "
                             "UAV_PROBLEM / USV_PROBLEM (for landing bench; ~10 kB per solve)"),
        "check_inertia": B("with linear_solver block_ldl, the controllers also factorise every KKT system with "
                           "MUMPS and count the factorisations whose inertia differs (a check; slower)"),
    },
    "landing": {
        "h_d": F("m", "holding height above the USV goal (15) and centre of the landing function (25)", 0, 20),
        "touchdown_hold_height": F("m", "holding height in (15) once the landing has started", 0, 20),
        "eps1": F("m", "(21): USV within this distance of its goal -> 'landing possible'", 0, 100),
        "eps2": F("m", "(22): multirotor goal within this distance of the USV goal raised by h_d", 0, 100),
        "eps3": F("m", "(23): multirotor within this distance of its goal", 0, 100),
        "hold_time": F("s", "(21)-(23) must hold this long before the landing starts (then latched)", 0, 60),
        "lambda_m": F("-", "weight of the multirotor tilt term (24)", 0, 1e9),
        "clear_heave": B("hold h_d above the deck's crest (its heave at the USV goal), not its still-water height"),
        "goal_z_rate": F("m/s", "once landing, the multirotor goal's height moves at most this fast "
                                "(see docs/touchdown.md)",
                         1e-3, 100),
        "touchdown_speed": F("m/s", "the flare: the multirotor closes on the deck at most this fast at contact ...",
                             0, 10, lo_open=True),
        "flare_time": F("s", "... plus its height above the deck over this time constant (see docs/touchdown.md)",
                        0, 100, lo_open=True),
        "abort_deck_speed": F("m/s", "a landing whose plan meets the deck while it heaves faster than this is "
                              "aborted: the multirotor climbs back to wait above the deck and tries again", 0, 100,
                              lo_open=True),
        "guard_height": F("m", "with the camera: below this height above the deck's crest the multirotor descends "
                          "only while its track of the pad places the planned contact on the pad (see "
                          "docs/touchdown.md)", 0, 20),
        "search_height": F("m", "with the camera: a landing whose track has lost the deck climbs to this height "
                           "above the deck's crest, where the camera sees further, until it finds it again", 0, 50),
        "guard_confidence": F("-", "with the camera: the planned contact must lie this many of the track's std "
                              "inside the pad's edge less touchdown.footprint_margin", 0, 10),
        "wait_height": F("m", "Ride the Wave on a sea: once (21)-(23) have held, the multirotor waits this high above "
                         "the deck's crest until the USV's forecast of the deck's tilt allows the touchdown", 0, 20),
        "quiescent_tilt": F("deg", "... it commits to the touchdown when the forecast's bound on the tilt stays at most "
                            "this ...", 0, 90, lo_open=True),
        "quiescent_window": F("s", "... from now through this long, and the contact its flare would make from the "
                              "wait comes within it ...", 0, 30, lo_open=True),
        "quiescent_confidence": F("-", "... the bound being sqrt((|roll| + c roll_std)^2 + (|pitch| + c pitch_std)^2) "
                                  "with this c, the forecast's verified std per axis", 0, 10),
        "abort_tilt": F("deg", "committed, and still able to climb away, it aborts and waits again when the newest "
                        "forecast reaches the planned contact and its bound there exceeds this", 0, 90, lo_open=True),
    },
    "forecast": {
        "lags": I("-", "the USV's deck-motion forecast on a sea: it regresses on this many past samples of each "
                  "measured channel (heave, roll, pitch and their rates) ...", 1, 50),
        "lag_spacing": F("s", "... spaced this far apart (rounded to the USV's control period)", 0, 10, lo_open=True),
        "horizon": F("s", "how far ahead it forecasts, in steps of the USV's control period", 0, 30, lo_open=True),
        "memory": F("s", "its least squares weigh a sample by exp(-age / memory)", 1, 3600),
        "warmup": F("s", "until its least squares hold this much of the hull's motion (weighted) it forecasts the "
                    "motion's mean, and neither verifies nor sends that", 0, 3600),
        "ridge": F("-", "ridge of its least squares, relative to the normal equations' mean diagonal", 0, 10),
        "verify_memory": F("s", "each horizon's error and skill, verified online on its own past forecasts, weigh an "
                           "error by exp(-age / verify_memory)", 1, 3600),
        "min_verified": F("s", "a horizon is used only once this much of its forecasts has been verified", 0, 600),
        "min_skill": F("-", "the USV's goal carries the forecast of roll and pitch out to the last horizon up to "
                       "which their verified skill (1 - MSE / MSE_reference) against the climatology and against "
                       "persistence is above this", -1e3, 1),
        "send_spacing": F("s", "the forecast points the goal carries are this far apart (rounded to the USV's "
                          "control period; at most 25 points)", 0, 10, lo_open=True),
    },
    "area": {
        "x": V(2, "m", "operating area: [min, max] of x (goal bounds)", -AREA, AREA),
        "y": V(2, "m", "operating area: [min, max] of y (goal bounds)", -AREA, AREA),
        "z": V(2, "m", "operating area: [min, max] of z (goal bounds)", -AREA, AREA),
    },
    "uav": {
        **_horizon_schema(),
        "initial_position": V(3, "m", "initial position, world frame", -AREA, AREA),
        "initial_velocity": V(3, "m/s", "initial velocity, world frame", -100, 100),
        "initial_attitude": V(4, "-", "initial unit quaternion [qw, qx, qy, qz]", -1, 1),
        "initial_goal": V(3, "m", "initial artificial goal, world frame", -AREA, AREA),
        "Q": V(3, "1/m^2", "diagonal of Q_m (x, y, z)", 0, 1e9),
        "R": V(4, "1/(m/s^2)^2, 1/(rad/s)^2", "diagonal of R_m (thrust, wx, wy, wz)", 0, 1e9),
        "W": V(3, "1/m^2", "diagonal of W_m (x, y, z)", 0, 1e9),
        "input_reference": V(4, "m/s^2, rad/s", "input R_m is taken about (hover thrust)", -100, 100),
        "thrust_bounds": V(2, "m/s^2", "[min, max] mass-normalised thrust", 0, 100),
        "body_rate_bounds": V(3, "rad/s", "bounds on |wx|, |wy|, |wz| (0 holds the heading)", 0, 100),
        "speed_bounds": V(3, "m/s", "bounds on |vx|, |vy|, |vz| in the prediction (vz: how fast it may descend)",
                          0, 100),
        "realtime": _realtime_schema(),
        "ipopt": _ipopt_schema(),
        "rti": _rti_schema(),
    },
    "usv": {
        **_horizon_schema(),
        "initial_eta": V(6, "m, rad", "initial pose [x, y, z, phi, theta, psi], NED", -AREA, AREA),
        "initial_goal": V(2, "m", "initial artificial goal [x, y], world frame", -AREA, AREA),
        "deck_height": F("m", "landing deck above the hull reference point; the USV goal's z", -10, 10),
        "Q": V(2, "1/m^2", "diagonal of Q_s (x, y)", 0, 1e9),
        "R": V(2, "1/(rad/s)^2", "diagonal of R_s on the commanded propeller speeds", 0, 1e9),
        "R_thrust": V(2, "1/N^2", "diagonal of R_s on the thrusts of those speeds (the paper's input u^s = tau, "
                      "forces)", 0, 1e9),
        "W": V(2, "1/m^2", "diagonal of W_s (x, y)", 0, 1e9),
        "propeller_bounds": V(2, "rad/s", "[min, max] commanded propeller speed", -1000, 1000),
        "yaw_rate_bound": F("rad/s", "bound on |r| in the prediction (0 keeps the heading: the paper is planar)", 0, 10),
        "strategy": S("USV tilt strategy: none, J_S^tilt of (20), or the short-horizon sum",
                      ("cooperative", "calm", "ride_the_wave")),
        "lambda_s": F("-", "weight of the USV tilt term (calm and ride_the_wave)", 0, 1e12),
        "calm_samples": I("-", "N_W of (20): f_W samples over one wave period (N_W + 1 points)", 1, 10000),
        "realtime": _realtime_schema(),
        "ipopt": _ipopt_schema(),
        "rti": _rti_schema(),
    },
}


def scenario_path(name_or_file: str) -> Path:
    """A scenario file from its name (a file in landing/scenarios) or its path."""
    candidate = Path(name_or_file)
    if candidate.suffix in (".toml", ".json"):
        if not candidate.is_file():
            raise ConfigError(f"scenario file {candidate} does not exist")
        return candidate
    builtin = SCENARIO_DIR / f"{name_or_file}.toml"
    if not builtin.is_file():
        known = ", ".join(sorted(p.stem for p in SCENARIO_DIR.glob("*.toml")))
        raise ConfigError(f"no scenario named '{name_or_file}' (known: {known}); or give a .toml file")
    return builtin


def _check_value(field: Field, value: Any, key: str) -> tuple[Any, str | None]:
    """The value converted to its kind, or an error message."""
    if field.kind == "bool":
        return (value, None) if isinstance(value, bool) else (None, f"{key}: expected true or false, got {value!r}")
    if field.kind == "str":
        if not isinstance(value, str):
            return None, f"{key}: expected a string, got {value!r}"
        if field.choices and value not in field.choices:
            return None, f"{key}: '{value}' is not one of {', '.join(field.choices)}"
        return value, None
    if field.kind == "windows":
        if not isinstance(value, list) or not all(isinstance(w, list) and len(w) == 2 for w in value):
            return None, f"{key}: expected a list of [start, duration] pairs ({field.unit}), got {value!r}"
        pairs = []
        for w in value:
            checked, error = _check_value(Field("vector", field.unit, field.help, field.lo, field.hi, length=2), w, key)
            if error:
                return None, error
            pairs.append(checked)
        return pairs, None
    if field.kind == "vector":
        if not isinstance(value, list) or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value):
            return None, f"{key}: expected a list of {field.length} numbers ({field.unit}), got {value!r}"
        if len(value) != field.length:
            return None, f"{key}: expected {field.length} numbers, got {len(value)}"
        items = [float(v) for v in value]
    else:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return None, f"{key}: expected a number ({field.unit}), got {value!r}"
        if field.kind == "int" and not isinstance(value, int):
            return None, f"{key}: expected an integer, got {value!r}"
        items = [value if field.kind == "int" else float(value)]
    for v in items:
        if not math.isfinite(v):
            return None, f"{key}: {v} is not finite"
        low_bad = field.lo is not None and (v <= field.lo if field.lo_open else v < field.lo)
        if low_bad or (field.hi is not None and v > field.hi):
            lo = "(" if field.lo_open else "["
            return None, f"{key}: {v} is outside {lo}{field.lo}, {field.hi}] {field.unit}"
    return (items if field.kind == "vector" else items[0]), None


def _validate(schema: dict, data: Any, prefix: str, errors: list[str]) -> dict:
    if not isinstance(data, dict):
        errors.append(f"{prefix or 'top level'}: expected a table, got {data!r}")
        return {}
    out = {}
    for key in data:
        if key not in schema:
            errors.append(f"{prefix}{key}: unknown key")
    for key, spec in schema.items():
        full = f"{prefix}{key}"
        if key not in data:
            errors.append(f"{full}: missing key" + ("" if isinstance(spec, dict) else f" ({spec.help}, {spec.unit})"))
            continue
        if isinstance(spec, dict):
            out[key] = _validate(spec, data[key], full + ".", errors)
        else:
            value, error = _check_value(spec, data[key], full)
            if error:
                errors.append(error)
            else:
                out[key] = value
    return out


def _cross_checks(cfg: dict) -> list[str]:
    """Relations between keys that single-key ranges cannot express."""
    errors = []
    for name in ("x", "y", "z"):
        lo, hi = cfg["area"][name]
        if lo >= hi:
            errors.append(f"area.{name}: min {lo} must be below max {hi}")
    for vehicle, key in (("uav", "thrust_bounds"), ("usv", "propeller_bounds")):
        lo, hi = cfg[vehicle][key]
        if lo >= hi:
            errors.append(f"{vehicle}.{key}: min {lo} must be below max {hi}")
    q = cfg["uav"]["initial_attitude"]
    if abs(math.sqrt(sum(v * v for v in q)) - 1) > 1e-6:
        errors.append(f"uav.initial_attitude: {q} is not a unit quaternion")
    rates = cfg["uav"]["control_rate"] / cfg["usv"]["control_rate"]
    if abs(rates - round(rates)) > 1e-9 or round(rates) < 1:
        errors.append("uav.control_rate: must be an integer multiple of usv.control_rate (the simulator's tick)")
    if cfg["sea"]["calm_hs"] > cfg["sea"]["hs"]:
        errors.append(f"sea.calm_hs: {cfg['sea']['calm_hs']} m must be at most sea.hs {cfg['sea']['hs']} m")
    lo, hi = cfg["learning"]["period_bounds"]
    if lo >= hi:
        errors.append(f"learning.period_bounds: min {lo} must be below max {hi}")
    usv_period = 1 / cfg["usv"]["control_rate"]
    publish = cfg["learning"]["publish_interval"] / usv_period
    if abs(publish - round(publish)) > 1e-6 or round(publish) < 1:
        errors.append("learning.publish_interval: must be a multiple of the USV's control period 1/usv.control_rate")
    tick = 1 / cfg["uav"]["control_rate"]
    if abs(tick / cfg["sim"]["step"] - round(tick / cfg["sim"]["step"])) > 1e-6:
        errors.append("sim.step: must divide the multirotor control period 1/uav.control_rate")
    if cfg["landing"]["search_height"] < cfg["landing"]["guard_height"]:
        errors.append(f"landing.search_height: {cfg['landing']['search_height']} m must be at least "
                      f"landing.guard_height {cfg['landing']['guard_height']} m")
    return errors


def _lookup(schema: dict, dotted: str) -> Field:
    node: Any = schema
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            raise ConfigError(f"--set {dotted}: unknown key")
        node = node[part]
    if isinstance(node, dict):
        raise ConfigError(f"--set {dotted}: is a table, give one of its keys")
    return node


def field(dotted: str) -> Field:
    """The schema's field of a dotted key (`usv.lambda_s`); ConfigError if the schema has none."""
    return _lookup(SCHEMA, dotted)


def parse_override(text: str) -> tuple[str, Any]:
    """'KEY=VALUE' with VALUE in TOML syntax (strings may go unquoted)."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE")
    key, raw = (s.strip() for s in text.split("=", 1))
    field = _lookup(SCHEMA, key)
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        if field.kind != "str":
            raise ConfigError(f"--set {key}: cannot read {raw!r} as a {field.kind}") from None
        value = raw
    return key, value


def _apply_override(data: dict, key: str, value: Any) -> None:
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def _read(path: Path) -> dict:
    try:
        if path.suffix == ".json":
            return json.loads(path.read_text())
        with path.open("rb") as f:
            return tomllib.load(f)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: does not parse: {exc}") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read: {exc.strerror}") from None


def _merge(base: dict, top: dict) -> dict:
    """`top` over `base`: tables merge key by key, any other value replaces."""
    out = copy.deepcopy(base)
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _read_extended(path: Path, chain: tuple[Path, ...] = ()) -> dict:
    """A scenario file with its `extends = "NAME"` base (recursively) merged under it."""
    if path.resolve() in chain:
        raise ConfigError(f"{path}: extends itself through {' -> '.join(str(p) for p in chain)}")
    data = _read(path)
    base = data.pop("extends", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise ConfigError(f"{path}: extends: expected a scenario name, got {base!r}")
    return _merge(_read_extended(scenario_path(base), chain + (path.resolve(),)), data)


def load(name_or_file: str, overrides: list[str] | tuple[str, ...] = ()) -> dict:
    """The validated scenario (a plain dict), with `overrides` applied."""
    path = scenario_path(name_or_file)
    data = _read_extended(path)
    for text in overrides:
        _apply_override(data, *parse_override(text))
    errors: list[str] = []
    cfg = _validate(SCHEMA, data, "", errors)
    if not errors:
        errors = _cross_checks(cfg)
    if errors:
        raise ConfigError(f"{path}:\n  " + "\n  ".join(errors))
    return cfg


def describe(schema: dict = SCHEMA, prefix: str = "") -> list[str]:
    """One line per key: name, unit, range and meaning (for docs and --help)."""
    lines = []
    for key, spec in schema.items():
        if isinstance(spec, dict):
            lines += describe(spec, f"{prefix}{key}.")
            continue
        rng = f" in [{spec.lo}, {spec.hi}]" if spec.lo is not None else ""
        opts = f" one of {', '.join(spec.choices)}" if spec.choices else ""
        lines.append(f"{prefix}{key} ({spec.kind}, {spec.unit}){rng}{opts}: {spec.help}")
    return lines


SCENARIOS = ("cooperative", "calm", "ride_the_wave", "sea")  # the shipped scenarios, in the page's columns


def _value_text(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, str) else value
    return text.replace("|", "\\|")


def scenarios_page() -> str:
    """docs/scenarios.md: every key of the schema with its unit, range and meaning, and its value in
    each shipped scenario (`python -m landing.config --docs FILE` writes it; a test keeps it current)."""
    loaded = {name: load(name) for name in SCENARIOS}
    lines = ["# Scenario keys", "",
             "Generated from the schema (`python/landing/config.py`) and the shipped scenarios by "
             "`python -m landing.config --docs docs/scenarios.md`; do not edit. Every key is required "
             "(a scenario may take it from the one it extends), and `--set KEY=VALUE` checks it the same way.", ""]

    def walk(schema: dict, path: tuple[str, ...]) -> None:
        leaves = [(k, s) for k, s in schema.items() if not isinstance(s, dict)]
        if leaves:
            lines.extend([f"## `[{'.'.join(path)}]`" if path else "## top level", "",
                          f"| key | unit | range | {' | '.join(SCENARIOS)} | meaning |",
                          "|---|---|---|" + "---|" * len(SCENARIOS) + "---|"])
            for key, spec in leaves:
                if spec.choices:
                    rng = ", ".join(spec.choices)
                elif spec.lo is not None:
                    rng = f"{'(' if spec.lo_open else '['}{spec.lo:g}, {spec.hi:g}]"
                else:
                    rng = ""
                if spec.kind == "vector":
                    rng = f"{spec.length} values{' in ' + rng if rng else ''}"
                values = []
                for name in SCENARIOS:
                    node = loaded[name]
                    for part in (*path, key):
                        node = node[part]
                    values.append(f"`{_value_text(node)}`")
                lines.append(f"| `{key}` | {spec.unit} | {rng} | {' | '.join(values)} | {spec.help.replace('|', '/')} |")
            lines.append("")
        for key, spec in schema.items():
            if isinstance(spec, dict):
                walk(spec, (*path, key))

    walk(SCHEMA, ())
    return "\n".join(lines)


def main() -> int:
    import argparse

    parser = argparse.ArgumentParser(description="Write the scenario keys' page from the schema.")
    parser.add_argument("--docs", type=Path, required=True, help="the page to write, e.g. docs/scenarios.md")
    args = parser.parse_args()
    args.docs.write_text(scenarios_page())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
