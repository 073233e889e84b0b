"""The USV's OCP (Section IV, eq. (11)) in the stage form of `definition`.

The prediction model is the Otter's surge-sway-yaw reduction with propeller
lag (`landing.models.otter.reduced_dynamics`, state in NED). Goals are in the
world frame (x north, y west), so the tracking output is C x = [x_ned, -y_ned].
Tracking (14) with the input cost about zero propeller speed and zero thrust
(R_s of the paper weighs its input u^s = tau, forces: `R_thrust` on each propeller's
thrust at the commanded speed, with the prediction's thrust map; `R` on the speed
itself), co-operation
(19) about the multirotor goal received over the radio, and the tilt term as
a sampled cost over the goal: the controller picks the sample times and
weights of the strategy (Calm: one wave period, weight lambda_s / (N_W + 1);
Ride the Wave: t_c + k dt; Cooperative: none).
"""
from __future__ import annotations

import casadi as ca

from landing.models import wave
from landing.models import failsafe, otter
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
    tilt_field_aux,
    tilt_terms,
)

PARAMS = (
    ParamBlock("peer_goal", 3, live=True, unit="m", doc="multirotor artificial goal, world frame"),
    ParamBlock("dt", 1, unit="s", doc="prediction step"),
    ParamBlock("Q", 2, unit="1/m^2", doc="diagonal of Q_s (x, y)"),
    ParamBlock("R", 2, unit="s^2/rad^2", doc="diagonal of R_s on the propeller speeds"),
    ParamBlock("R_thrust", 2, unit="1/N^2", doc="diagonal of R_s on the propeller thrusts"),
    ParamBlock("W", 2, unit="1/m^2", doc="diagonal of W_s (x, y)"),
    GOAL_COST_STAGES,
    ParamBlock("wave", len(wave.WAVE_PARAM_NAMES), unit="see landing.models.wave", doc="wave map parameters"),
    SEA_BLOCK,
    *WAVE_MAP_BLOCKS,
    *FIELD_BLOCKS,
)
STAGE_PARAMS = ("after_start",)  # 0 at k = 0 (the sum in (14) starts at k = 1), else 1


def world_position(x):
    """Horizontal world position [x, y] of a reduced NED state."""
    return ca.vertcat(*otter.world_xy(x[0], x[1]))


def definition() -> OcpDefinition:
    nx, nu, ng = otter.NX_REDUCED, otter.NU, 2
    sym = symbols(nx, nu, ng, PARAMS, STAGE_PARAMS)
    x, u, goal, p, s, t, blocks = sym.x, sym.u, sym.goal, sym.p, sym.s, sym.t, sym.blocks
    peer, dt, Q, R = blocks["peer_goal"], blocks["dt"], blocks["Q"], blocks["R"]
    W = blocks["W"] * blocks["goal_cost_stages"]
    thrust = otter.propeller_thrust(u, smoothing=otter.THRUST_SMOOTHING)  # N, as the prediction has it
    input_cost = ca.dot(R, u**2) + ca.dot(blocks["R_thrust"], thrust**2)

    def tracking(xk):
        return ca.dot(Q, (world_position(xk) - goal) ** 2)

    x_next = rk4(otter.reduced_dynamics(), x, u, dt)
    none = ca.SX(0, 1)
    return OcpDefinition(
        name="usv",
        nx=nx,
        nu=nu,
        ngoal=ng,
        params=PARAMS,
        stage_params=STAGE_PARAMS,
        stage=ca.Function("usv_stage", [x, u, goal, p, s], [s[0] * tracking(x) + input_cost, x_next, none]),
        terminal=ca.Function("usv_terminal", [x, goal, p], [tracking(x), none]),
        goal=ca.Function("usv_goal", [goal, p], [ca.dot(W, (goal - peer[0:2]) ** 2), none]),
        tilt=tilt_terms("usv", goal, p, t, goal[0], goal[1], blocks),  # f_W at the USV goal
        state_names=otter.REDUCED_STATE_NAMES,
        input_names=otter.INPUT_NAMES,
        plant_state_indices=otter.REDUCED_INDICES,
        aux=heave_aux(goal, p, t, blocks["wave"]) + tilt_field_aux(goal, p, t, blocks),
        failsafe=failsafe.usv_stop(),
    )
