"""The run-time parameter file of each C++ controller, resolved from a scenario.

The controllers read no TOML: `landing run` (or `python -m landing.run.controller_params`)
writes one flat file per controller, `key = v1 v2 ...` per line, and the
controller reads it strictly (unknown or missing keys are errors). The OCP's
static parameter blocks appear as `param.<block>`; this module checks it
writes exactly the blocks the OCP definition declares, so the two cannot drift.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from landing import config
from landing.models import wave
from landing.models import otter
from landing.ocp import get_definition

INF = math.inf


def _fmt(value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    values = value if isinstance(value, (list, tuple)) else [value]
    return " ".join("inf" if v == INF else "-inf" if v == -INF else repr(float(v)) for v in values)


def _horizon(cfg: dict, vehicle: str) -> dict:
    v = cfg[vehicle]
    return {
        "horizon_steps": v["horizon_steps"],
        "control_period": 1.0 / v["control_rate"],
        "step_delay": v["step_delay"],
        "param.dt": v["horizon"] / v["horizon_steps"],
        "record_problems": cfg["ocp"]["record_problems"],
        "check_inertia": cfg["ocp"]["check_inertia"],
        "wave_map": cfg["wave_map"],
    }


def _ipopt(cfg: dict, vehicle: str) -> dict:
    return {f"ipopt.{key}": value for key, value in cfg[vehicle]["ipopt"].items()}


def goal_cost_stages(cfg: dict, vehicle: str) -> int:
    """How many times the goal-only costs count: N if applied per stage, else once."""
    return cfg[vehicle]["horizon_steps"] if cfg["ocp"]["goal_costs_per_stage"] else 1


def _by_name(names: tuple[str, ...], default: float, values: dict[str, float]) -> list[float]:
    """One entry per name (a state's or an input's), `default` where `values` has none."""
    unknown = set(values) - set(names)
    if unknown:
        raise ValueError(f"no such entries {sorted(unknown)} in {names}")
    return [values.get(name, default) for name in names]


def _uav(cfg: dict) -> dict:
    u, land, area = cfg["uav"], cfg["landing"], cfg["area"]
    rates, speeds = u["body_rate_bounds"], u["speed_bounds"]
    if not area["z"][0] <= cfg["usv"]["deck_height"] <= area["z"][1]:  # the USV goal's z is its deck height
        raise config.ConfigError(f"usv.deck_height: {cfg['usv']['deck_height']} lies outside area.z {area['z']}: "
                                 f"uav_mpc rejects a USV goal outside the operating area")
    usv_goal = [*cfg["usv"]["initial_goal"], cfg["usv"]["deck_height"]]
    definition = get_definition("uav")
    x, inputs = definition.state_names, definition.input_names
    return {
        "vehicle": "uav",
        **_horizon(cfg, "uav"),
        "initial_goal": u["initial_goal"],
        "peer_initial_goal": usv_goal,
        "input_guess": u["input_reference"],
        "param.Q": u["Q"],
        "param.R": u["R"],
        "param.u_ref": u["input_reference"],
        "param.W": [w * goal_cost_stages(cfg, "uav") for w in u["W"]],
        "param.wave": wave.params(cfg),
        "param.flare": [land["touchdown_speed"], land["flare_time"]],
        "bounds.x_lower": _by_name(x, -INF, {name: -v for name, v in zip(("vx", "vy", "vz"), speeds)}),
        "bounds.x_upper": _by_name(x, INF, dict(zip(("vx", "vy", "vz"), speeds))),
        "bounds.u_lower": _by_name(inputs, -INF, {"thrust": u["thrust_bounds"][0],
                                                  **{name: -r for name, r in zip(("wx", "wy", "wz"), rates)}}),
        "bounds.u_upper": _by_name(inputs, INF, {"thrust": u["thrust_bounds"][1], **dict(zip(("wx", "wy", "wz"), rates))}),
        "bounds.goal_lower": [area["x"][0], area["y"][0], area["z"][0]],
        "bounds.goal_upper": [area["x"][1], area["y"][1], area["z"][1]],
        "landing.h_d": land["h_d"],
        "landing.touchdown_hold_height": land["touchdown_hold_height"],
        "landing.eps2": land["eps2"],
        "landing.eps3": land["eps3"],
        "landing.hold_time": land["hold_time"],
        "landing.lambda_m": land["lambda_m"],
        "landing.clear_heave": land["clear_heave"],
        "landing.goal_z_rate": land["goal_z_rate"],
        "landing.abort_deck_speed": land["abort_deck_speed"],
        "failsafe.height": cfg["failsafe"]["height"],
        **_ipopt(cfg, "uav"),
    }


def _usv(cfg: dict) -> dict:
    s, area = cfg["usv"], cfg["area"]
    lo, hi = s["propeller_bounds"]
    rounding = 0.01  # rad/s: the reference quotes the limits to two decimals
    if lo < otter.PARAMS.n_min - rounding or hi > otter.PARAMS.n_max + rounding:
        raise config.ConfigError(f"usv.propeller_bounds: {s['propeller_bounds']} exceeds the Otter's propeller "
                                 f"limits [{otter.PARAMS.n_min}, {otter.PARAMS.n_max}] rad/s")
    x = get_definition("usv").state_names
    return {
        "vehicle": "usv",
        **_horizon(cfg, "usv"),
        "initial_goal": s["initial_goal"],
        "peer_initial_goal": cfg["uav"]["initial_goal"],
        "input_guess": [0.0, 0.0],
        "deck_height": s["deck_height"],
        "strategy": s["strategy"],
        # (20) is one term of the objective, the Ride-the-Wave sum already runs over the stages
        "tilt.lambda_s": s["lambda_s"] * (goal_cost_stages(cfg, "usv") if s["strategy"] == "calm" else 1),
        "tilt.period": wave.wave_map_period(wave.params(cfg)),
        "tilt.samples": s["calm_samples"],
        "heave_window": cfg["learning"]["heave_window"],
        "param.Q": s["Q"],
        "param.R": s["R"],
        "param.R_thrust": s["R_thrust"],
        "param.W": [w * goal_cost_stages(cfg, "usv") for w in s["W"]],
        "param.wave": wave.params(cfg),
        "bounds.x_lower": _by_name(x, -INF, {"r": -s["yaw_rate_bound"]}),
        "bounds.x_upper": _by_name(x, INF, {"r": s["yaw_rate_bound"]}),
        "bounds.u_lower": [s["propeller_bounds"][0]] * 2,
        "bounds.u_upper": [s["propeller_bounds"][1]] * 2,
        "bounds.goal_lower": [area["x"][0], area["y"][0]],
        "bounds.goal_upper": [area["x"][1], area["y"][1]],
        "landing.eps1": cfg["landing"]["eps1"],
        **_ipopt(cfg, "usv"),
    }


def resolve(cfg: dict, vehicle: str) -> dict:
    """The controller parameters of `vehicle` as an ordered key -> value dict."""
    params = {"uav": _uav, "usv": _usv}[vehicle](cfg)
    declared = {b.name for b in get_definition(vehicle).params if not b.live}
    written = {k.split(".", 1)[1] for k in params if k.startswith("param.")}
    if declared != written:
        raise RuntimeError(f"{vehicle}: parameter file blocks {sorted(written)} != OCP static blocks {sorted(declared)}")
    return params


def render(cfg: dict, vehicle: str, source: str) -> str:
    lines = [f"# {vehicle}_mpc parameters resolved from {source}; regenerate, do not edit"]
    lines += [f"{key} = {_fmt(value)}" for key, value in resolve(cfg, vehicle).items()]
    return "\n".join(lines) + "\n"


def write(cfg: dict, vehicle: str, path: Path, source: str) -> Path:
    path.write_text(render(cfg, vehicle, source))
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description="Write a controller's parameter file from a scenario.")
    parser.add_argument("--scenario", required=True, help="scenario name or file")
    parser.add_argument("--vehicle", required=True, choices=("uav", "usv"))
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key")
    parser.add_argument("--out", type=Path, required=True, help="file to write")
    args = parser.parse_args()
    try:
        cfg = config.load(args.scenario, args.set)
    except config.ConfigError as exc:
        parser.exit(2, f"error: {exc}\n")
    write(cfg, args.vehicle, args.out, args.scenario)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
