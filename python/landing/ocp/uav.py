"""The multirotor's OCP (Section IV, eq. (12)) in the stage form of `definition`.

Tracking (13) with the input cost taken about a reference input (the hover
thrust), co-operation (15) about the USV goal received over the radio, the
height constraints (17)-(18), and the tilt term (24) as a sampled cost whose
times t_k = t_c + k dt and weight lambda_m are set by the controller when the
landing conditions (21)-(23) hold. The holding height in (15) is a live
parameter: h_d while the multirotor waits, the touchdown height once landing.
So is the floor of (17): over a heaving deck the goal may go down to the deck's
trough, so that once landing the multirotor descends until it meets the deck (and
one that gave its landing up below still water holds a goal where it is).

The flare: at every predicted state the multirotor closes on the deck no faster
than the touchdown speed plus its height above the deck over the flare time,

    (v_z - v_deck) + v_td + (z - z_deck) / tau_f >= 0,

with the deck's motion over the horizon from the harmonic the USV sends with its
goal (landing.models.wave.harmonic_heave). Far above the deck it binds nothing; near it,
the vertical speed relative to the deck falls with the height, to v_td at contact.
"""
from __future__ import annotations

import casadi as ca

from landing.models import wave
from landing.models import failsafe, multirotor
from landing.models.integrators import rk4
from landing.ocp.definition import (
    GOAL_COST_STAGES,
    FIELD_BLOCKS,
    SEA_BLOCK,
    WAVE_MAP_BLOCKS,
    OcpDefinition,
    ParamBlock,
    heave_aux,
    symbols,
    tilt_terms,
)

PARAMS = (
    ParamBlock("peer_goal", 3, live=True, unit="m", doc="USV artificial goal, world frame"),
    ParamBlock("h_hold", 1, live=True, unit="m", doc="holding height above the USV goal in (15)"),
    ParamBlock("floor", 1, live=True, unit="m",
               doc="depth below the USV goal that (17) admits: 0 in the paper, the deck's trough with clear_heave"),
    ParamBlock("dt", 1, unit="s", doc="prediction step"),
    ParamBlock("Q", 3, unit="1/m^2", doc="diagonal of Q_m (x, y, z)"),
    ParamBlock("R", 4, unit="1/input^2", doc="diagonal of R_m (thrust, wx, wy, wz)"),
    ParamBlock("u_ref", 4, unit="m/s^2, rad/s", doc="input the cost R_m is taken about"),
    ParamBlock("W", 3, unit="1/m^2", doc="diagonal of W_m (x, y, z)"),
    GOAL_COST_STAGES,
    ParamBlock("h_d", 1, live=True, unit="m", doc="holding height h_d in the landing function (25), from landing.h_d"),
    ParamBlock("wave", len(wave.WAVE_PARAM_NAMES), unit="see landing.models.wave", doc="wave map parameters"),
    SEA_BLOCK,
    ParamBlock("deck", 3, live=True, unit="m, rad/s, rad",
               doc="the deck's heave about the USV goal's z, as the USV sends it: amplitude, frequency, and its "
                   "phase at this solve's state"),
    ParamBlock("horizon_time", 1, live=True, unit="s", doc="N dt: the time of x_N, for its flare"),
    ParamBlock("flare", 2, unit="m/s, s",
               doc="touchdown speed relative to the deck, and the flare's time constant (landing.touchdown_speed, "
                   "landing.flare_time)"),
    *WAVE_MAP_BLOCKS,
    *FIELD_BLOCKS,
)
# after_start: 0 at k = 0, else 1: the sum (13), the constraint (18) and the flare start
# at k = 1 (x_0 is the measured state: bounding it would make a state a hair below the
# goal infeasible); elapsed: k dt (s), when x_k lies ahead of the solve's state
STAGE_PARAMS = ("after_start", "elapsed")


def landing_function(e_gz, h_d):
    """h(e_Gz) of eq. (25)."""
    above = 1 / (1 + ca.exp(-(e_gz - h_d) / -0.15))
    below = 1 / (1 + ca.exp((e_gz - h_d) / -0.01))
    return ca.if_else(e_gz >= 0.16, above, below)


def definition() -> OcpDefinition:
    nx, nu, ng = multirotor.NX, multirotor.NU, 3
    sym = symbols(nx, nu, ng, PARAMS, STAGE_PARAMS)
    x, u, goal, p, s, t, blocks = sym.x, sym.u, sym.goal, sym.p, sym.s, sym.t, sym.blocks
    peer, h_hold, dt = blocks["peer_goal"], blocks["h_hold"], blocks["dt"]
    Q, R, u_ref = blocks["Q"], blocks["R"], blocks["u_ref"]
    W = blocks["W"] * blocks["goal_cost_stages"]

    def tracking(xk):
        e = xk[0:3] - goal
        return ca.dot(Q, e**2)

    def flare(xk, ahead):
        """>= 0 when x_k, `ahead` s after the state, closes on the predicted deck no faster than the flare allows."""
        deck = blocks["deck"]
        heave, heave_rate = wave.harmonic_heave(deck[0], deck[1], deck[2], ahead)
        touchdown_speed, flare_time = blocks["flare"][0], blocks["flare"][1]
        return xk[5] - heave_rate + touchdown_speed + (xk[2] - peer[2] - heave) / flare_time

    x_next = rk4(multirotor.dynamics(), x, u, dt)
    stage_l = s[0] * tracking(x) + ca.dot(R, (u - u_ref) ** 2)

    e_coop = goal - peer - ca.vertcat(0, 0, h_hold)
    e_gz = goal[2] - peer[2]
    landing_weight = landing_function(e_gz, blocks["h_d"])

    return OcpDefinition(
        name="uav",
        nx=nx,
        nu=nu,
        ngoal=ng,
        params=PARAMS,
        stage_params=STAGE_PARAMS,
        stage=ca.Function("uav_stage", [x, u, goal, p, s],
                          [stage_l, x_next, s[0] * ca.vertcat(x[2] - goal[2], flare(x, s[1]))]),
        terminal=ca.Function("uav_terminal", [x, goal, p],
                             [tracking(x), ca.vertcat(x[2] - goal[2], flare(x, blocks["horizon_time"]))]),
        goal=ca.Function("uav_goal", [goal, p], [ca.dot(W, e_coop**2), e_gz + blocks["floor"]]),
        # f_W at the USV goal, weighted by the landing function (24)-(25)
        tilt=tilt_terms("uav", goal, p, t, peer[0], peer[1], blocks, landing_weight, timed=True),
        state_names=multirotor.STATE_NAMES,
        input_names=multirotor.INPUT_NAMES,
        plant_state_indices=tuple(range(multirotor.NX)),
        # the heave at a point given as the goal: how high the failsafe must climb there
        aux=heave_aux(goal, p, t, blocks["wave"]),
        failsafe=failsafe.multirotor_hold(),
        failsafe_reference_names=failsafe.HOLD_REFERENCE_NAMES,
    )
