"""Every setting a controller reads, defined once: the tables both sides are made from.

A controller is configured by the rows of `common(vehicle)` and of its own table
(`UAV`, `USV`). From these rows alone
- `landing.run.controller_params` writes its parameter file from a scenario, one
  `key = v1 v2 ...` line a row;
- the build writes `landing/controller_settings.hpp` (`python -m landing.run.settings
  --cpp-header FILE`): a typed settings struct per vehicle, whose members are the rows
  (`landing.h_d` is `settings.landing.h_d`), and its strict reader, which checks each
  row's size and range as the table gives them and refuses unknown and missing keys.

Adding a setting is one row here and the code that uses it. A row says where its
value comes from: one scenario key (`scenario`, which takes kind, unit and range
from the scenario schema) or a function of the scenario (`derived`).
"""
from __future__ import annotations

import argparse
import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from landing import config
from landing.models import otter, sea, wave
from landing.ocp import get_definition as _build_definition

INF = math.inf

# kind -> C++ type of the struct member
CPP_TYPES = {
    "number": "double",
    "integer": "int",
    "flag": "bool",
    "vehicle": "std::string",
    "text": "std::string",
    "numbers": "std::vector<double>",
    "bounds": "BlockBounds",
    "params": "StaticParams",
    "options": "IpoptOptions",
}
get_definition = functools.cache(_build_definition)  # building a definition is slow, and many rows read it
OCP_SIZES = ("nx", "nu", "ngoal")  # sizes a row may take from the OCP descriptor


@dataclass(frozen=True)
class Setting:
    """One row: a key of the parameter file and a member of the settings struct.

    Kinds: number, integer, flag, vehicle (the file's vehicle, which must be the
    controller's), choice (an enum), numbers (`size` values), bounds (`<key>_lower` and
    `<key>_upper`, `size` each, lower <= upper), params (`param.<block>` for every
    static block of the OCP, sizes from its descriptor), options (`<key>.<name>`, Ipopt's).
    """

    key: str
    kind: str
    unit: str
    source: str  # the scenario keys it is made from
    value: Callable[[dict], Any]
    size: int | str = 1  # numbers and bounds: a count, or one of OCP_SIZES
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple[str, ...] = ()
    enum: str = ""  # choice: the C++ enum's name

    @property
    def member(self) -> tuple[str, ...]:
        return tuple(self.key.split("."))


def _lookup(cfg: dict, dotted: str) -> Any:
    node = cfg
    for part in dotted.split("."):
        node = node[part]
    return node


_KINDS = {"float": "number", "int": "integer", "bool": "flag", "vector": "numbers", "str": "choice"}


def scenario(key: str, source: str | None = None, enum: str = "") -> Setting:
    """A row whose value is the scenario key `source` (default `key`), with its kind, unit and range."""
    source = source or key
    field = config._lookup(config.SCHEMA, source)
    kind = _KINDS[field.kind]
    if kind == "choice" and not enum:
        raise ValueError(f"{key}: a choice needs the name of its C++ enum")
    return Setting(key, kind, field.unit, source, lambda cfg: _lookup(cfg, source), field.length or 1,
                   field.lo, field.hi, field.lo_open, field.choices, enum)


def derived(key: str, kind: str, unit: str, source: str, value: Callable[[dict], Any], **kw) -> Setting:
    """A row whose value `value(cfg)` is made from the scenario keys `source`."""
    return Setting(key, kind, unit, source, value, **kw)


def goal_cost_stages(cfg: dict, vehicle: str) -> int:
    """How many times the goal-only costs count: N if applied per stage, else once."""
    return cfg[vehicle]["horizon_steps"] if cfg["ocp"]["goal_costs_per_stage"] else 1


def _by_name(names: tuple[str, ...], default: float, values: dict[str, float]) -> list[float]:
    """One entry per name (a state's or an input's), `default` where `values` has none."""
    unknown = set(values) - set(names)
    if unknown:
        raise ValueError(f"no such entries {sorted(unknown)} in {names}")
    return [values.get(name, default) for name in names]


def _symmetric(names: tuple[str, ...], limits: dict[str, float]) -> tuple[list[float], list[float]]:
    """Bounds -limit <= v <= limit on the named entries, none on the others."""
    return _by_name(names, -INF, {n: -v for n, v in limits.items()}), _by_name(names, INF, limits)


def common(vehicle: str) -> tuple[Setting, ...]:
    """The rows both controllers have alike; `vehicle` says whose scenario keys they read."""
    peer = "usv" if vehicle == "uav" else "uav"
    return (
        derived("vehicle", "vehicle", "-", "-", lambda cfg: vehicle),
        scenario("horizon_steps", f"{vehicle}.horizon_steps"),
        derived("control_period", "number", "s", f"{vehicle}.control_rate",
                lambda cfg: 1.0 / cfg[vehicle]["control_rate"], lo=0, lo_open=True),
        scenario("step_delay", f"{vehicle}.step_delay"),
        scenario("realtime.max_iterations", f"{vehicle}.realtime.max_iterations"),
        scenario("realtime.max_violation", f"{vehicle}.realtime.max_violation"),
        scenario("record_problems", "ocp.record_problems"),
        scenario("check_inertia", "ocp.check_inertia"),
        scenario("wave_map", enum="WaveMapKind"),
        scenario("wave_model", enum="WaveModel"),
        scenario("learning_model", "learning.model", enum="LearningModel"),
        scenario("field.confidence", "learning.confidence"),
        derived("initial_goal", "numbers", "m", f"{vehicle}.initial_goal", lambda cfg: _initial_goal(cfg, vehicle),
                size="ngoal"),
        derived("peer_initial_goal", "numbers", "m", f"{peer}.initial_goal, usv.deck_height",
                lambda cfg: _initial_goal(cfg, peer, full=True), size=3),
        derived("bounds.goal", "bounds", "m", "area",
                lambda cfg: tuple([cfg["area"][a][i] for a in ("x", "y", "z")[:_ngoal(vehicle)]] for i in (0, 1)),
                size="ngoal"),
        derived("ipopt", "options", "-", f"{vehicle}.ipopt", lambda cfg: cfg[vehicle]["ipopt"]),
        scenario("solver", f"{vehicle}.solver", enum="Solver"),
        derived("rti.slots", "text", "group:samples", "wave_map, wave_model, learning.model, "
                f"{vehicle}.horizon_steps, usv.calm_samples",
                lambda cfg: " ".join(f"{s.group}:{s.capacity}" for s in rti_slots(cfg, vehicle)) or "none"),
        scenario("rti.iterations", f"{vehicle}.rti.iterations"),
        derived("rti.bound", "number", "-", "landing.ocp.acados_ocp.BOUND", lambda cfg: _acados_bound(), lo=0,
                lo_open=True),
        derived("rti.library", "text", "-", f"{vehicle}.solver, {vehicle}.rti and the OCP's shapes",
                lambda cfg: rti_library(cfg, vehicle)),
    )


def rti_slots(cfg: dict, vehicle: str) -> tuple:
    """The sample slots of acados's parameters: the tilt groups the controller gives samples, the
    one at the sample times with room for a sample per stage (Ride the Wave, the multirotor's
    J_M^tilt) or for the USV's N_W + 1 over a period (Calm, where the map has no period-mean group),
    the period mean's for one."""
    from landing.ocp import acados_ocp

    horizon = cfg[vehicle]["horizon_steps"]
    d = get_definition(vehicle)
    groups = acados_ocp.tilt_groups(d, cfg["wave_map"], cfg["wave_model"], cfg["learning"]["model"])
    mean_sampled = vehicle == "usv" and not any(g.period_mean for g in groups)
    capacity = max(horizon, cfg["usv"]["calm_samples"] + 1) if mean_sampled else horizon
    return acados_ocp.sample_slots(groups, capacity)


def _acados_bound() -> float:
    """How far acados's solver clips an infinite side of a bounded entry (the library's own)."""
    from landing.ocp import acados_ocp

    return acados_ocp.BOUND


def rti_library(cfg: dict, vehicle: str) -> str:
    """With solver = sqp_rti, acados's solver of this controller's OCP (generated and compiled once
    per shape into the build tree, landing.ocp.acados_ocp); `none` with ipopt."""
    if cfg[vehicle]["solver"] != "sqp_rti":
        return "none"
    from landing.ocp import acados_ocp

    rows = {row.key: row for row in table(vehicle)}
    bounds = {block: rows[key].value(cfg) for block, key in
              (("state", "bounds.x"), ("input", "bounds.u"), ("goal", "bounds.goal"))}
    d = get_definition(vehicle)
    options = acados_ocp.AcadosSettings.of(cfg[vehicle]["rti"])
    return str(acados_ocp.generate_solver(d, cfg[vehicle]["horizon_steps"], rti_slots(cfg, vehicle), bounds,
                                          options)[1])


def field_commit_tilt(cfg: dict) -> float:
    """The largest upper bound of E[phi^2] (rad^2) at which the USV reports landing possible with the
    learned tilt field. Roll and pitch of a hull on a sea are nearly Gaussian, so phi^2 at an instant
    is nearly exponential about its mean E: it exceeds limit^2 with probability exp(-limit^2 / E),
    at most commit_risk for E <= limit^2 / ln(1 / commit_risk)."""
    limit = math.radians(cfg["touchdown"]["max_deck_tilt"])
    risk = cfg["learning"]["commit_risk"]
    return INF if risk >= 1 else limit**2 / math.log(1 / risk)


def forecast_timing(cfg: dict) -> bool:
    """Ride the Wave on a sea: the multirotor times the touchdown by the USV's forecast of its deck's
    tilt (the paper's Ride the Wave, on its wave, keeps its own)."""
    return cfg["usv"]["strategy"] == "ride_the_wave" and cfg["wave_model"] == "sea"


def _usv_steps(cfg: dict, seconds: float) -> int:
    """`seconds` in the USV's control periods, at least one."""
    return max(1, round(seconds * cfg["usv"]["control_rate"]))


def _ngoal(vehicle: str) -> int:
    return get_definition(vehicle).ngoal


def _initial_goal(cfg: dict, vehicle: str, full: bool = False) -> list[float]:
    """A vehicle's first goal; the USV's, in the world (`full`), stands at its deck's height."""
    if vehicle == "uav":
        return cfg["uav"]["initial_goal"]
    return [*cfg["usv"]["initial_goal"], cfg["usv"]["deck_height"]] if full else cfg["usv"]["initial_goal"]


def _static(cfg: dict, vehicle: str) -> dict[str, Any]:
    """The static blocks both OCPs have."""
    v = cfg[vehicle]
    return {"dt": v["horizon"] / v["horizon_steps"], "Q": v["Q"], "R": v["R"], "W": v["W"],
            "goal_cost_stages": goal_cost_stages(cfg, vehicle), "wave": wave.params(cfg), "sea": _sea_block(cfg)}


def _sea_block(cfg: dict) -> list[float]:
    """What the OCPs know of the real sea (definition.SEA_BLOCK), whichever wave the run is on."""
    return sea.Sea.from_config(cfg).tilt_block(otter.PARAMS.L, otter.PARAMS.B)


def _uav_static(cfg: dict) -> dict[str, Any]:
    area = cfg["area"]
    if not area["z"][0] <= cfg["usv"]["deck_height"] <= area["z"][1]:  # the USV goal's z is its deck height
        raise config.ConfigError(f"usv.deck_height: {cfg['usv']['deck_height']} lies outside area.z {area['z']}: "
                                 f"uav_mpc rejects a USV goal outside the operating area")
    return {**_static(cfg, "uav"), "u_ref": cfg["uav"]["input_reference"],
            "flare": [cfg["landing"]["touchdown_speed"], cfg["landing"]["flare_time"]]}


def _usv_static(cfg: dict) -> dict[str, Any]:
    return {**_static(cfg, "usv"), "R_thrust": cfg["usv"]["R_thrust"]}


def _uav_state_bounds(cfg: dict) -> tuple[list[float], list[float]]:
    return _symmetric(get_definition("uav").state_names, dict(zip(("vx", "vy", "vz"), cfg["uav"]["speed_bounds"])))


def _uav_input_bounds(cfg: dict) -> tuple[list[float], list[float]]:
    u = cfg["uav"]
    lower, upper = _symmetric(get_definition("uav").input_names, dict(zip(("wx", "wy", "wz"), u["body_rate_bounds"])))
    thrust = get_definition("uav").input_names.index("thrust")
    lower[thrust], upper[thrust] = u["thrust_bounds"]
    return lower, upper


def _usv_propeller_bounds(cfg: dict) -> tuple[list[float], list[float]]:
    lo, hi = cfg["usv"]["propeller_bounds"]
    rounding = 0.01  # rad/s: the reference quotes the limits to two decimals
    if lo < otter.PARAMS.n_min - rounding or hi > otter.PARAMS.n_max + rounding:
        raise config.ConfigError(f"usv.propeller_bounds: {[lo, hi]} exceeds the Otter's propeller "
                                 f"limits [{otter.PARAMS.n_min}, {otter.PARAMS.n_max}] rad/s")
    return [lo] * otter.NU, [hi] * otter.NU


def _usv_state_bounds(cfg: dict) -> tuple[list[float], list[float]]:
    return _symmetric(get_definition("usv").state_names, {"r": cfg["usv"]["yaw_rate_bound"]})


@dataclass(frozen=True)
class VehicleTable:
    """A vehicle's rows: those of the struct both controllers share, with this vehicle's values, and its own."""

    controller: tuple[Setting, ...]
    own: tuple[Setting, ...]


def _params_row(static: Callable[[dict], dict]) -> Setting:
    return derived("param", "params", "per block", "see the OCP definition's blocks", static)


UAV = VehicleTable(controller=(
    derived("input_guess", "numbers", "m/s^2, rad/s", "uav.input_reference", lambda cfg: cfg["uav"]["input_reference"],
            size="nu"),
    _params_row(_uav_static),
    derived("bounds.x", "bounds", "m/s on the speeds", "uav.speed_bounds", _uav_state_bounds, size="nx"),
    derived("bounds.u", "bounds", "m/s^2, rad/s", "uav.thrust_bounds, uav.body_rate_bounds", _uav_input_bounds,
            size="nu"),
), own=(
    scenario("deck_track.enabled", "camera.enabled"),
    scenario("deck_track.acceleration_std", "camera.track_acceleration"),
    scenario("deck_track.initial_speed_std", "camera.track_initial_speed"),
    scenario("landing.h_d"),
    scenario("landing.touchdown_hold_height"),
    scenario("landing.eps2"),
    scenario("landing.eps3"),
    scenario("landing.hold_time"),
    scenario("landing.lambda_m"),
    scenario("landing.clear_heave"),
    scenario("landing.goal_z_rate"),
    scenario("landing.abort_deck_speed"),
    scenario("landing.guard_height"),
    scenario("landing.search_height"),
    scenario("landing.guard_confidence"),
    scenario("landing.footprint_margin", "touchdown.footprint_margin"),
    derived("landing.forecast_timing", "flag", "-", "usv.strategy, wave_model", forecast_timing),
    scenario("landing.wait_height"),
    derived("landing.quiescent_tilt", "number", "rad", "landing.quiescent_tilt (deg)",
            lambda cfg: math.radians(cfg["landing"]["quiescent_tilt"]), lo=0, lo_open=True),
    scenario("landing.quiescent_window"),
    scenario("landing.quiescent_confidence"),
    derived("landing.abort_tilt", "number", "rad", "landing.abort_tilt (deg)",
            lambda cfg: math.radians(cfg["landing"]["abort_tilt"]), lo=0, lo_open=True),
    derived("landing.deck_length", "number", "m", "the Otter's L: the pad's length, bow to stern",
            lambda cfg: otter.PARAMS.L, lo=0, lo_open=True),
    derived("landing.deck_width", "number", "m", "the Otter's B: the pad's width", lambda cfg: otter.PARAMS.B, lo=0,
            lo_open=True),
    scenario("failsafe.height"),
    derived("failsafe.climb_speed", "number", "m/s", "uav.speed_bounds[2]: it climbs as gently as it descends",
            lambda cfg: cfg["uav"]["speed_bounds"][2], lo=0, lo_open=True),
))

USV = VehicleTable(controller=(
    derived("input_guess", "numbers", "rad/s", "-: the propellers at rest", lambda cfg: [0.0] * otter.NU, size="nu"),
    _params_row(_usv_static),
    derived("bounds.x", "bounds", "rad/s on the yaw rate", "usv.yaw_rate_bound", _usv_state_bounds, size="nx"),
    derived("bounds.u", "bounds", "rad/s", "usv.propeller_bounds", _usv_propeller_bounds, size="nu"),
), own=(
    scenario("deck_height", "usv.deck_height"),
    scenario("landing.eps1"),
    derived("landing.commit_tilt", "number", "rad^2", "touchdown.max_deck_tilt, learning.commit_risk",
            field_commit_tilt, lo=0, lo_open=True),
    scenario("field_exploration", "learning.exploration"),
    scenario("field_search_time", "learning.search_time"),
    scenario("strategy", "usv.strategy", enum="UsvStrategy"),
    derived("forecast_timing", "flag", "-", "usv.strategy, wave_model", forecast_timing),
    scenario("tilt.lambda_s", "usv.lambda_s"),
    derived("tilt.period", "number", "s", "wave", lambda cfg: wave.wave_map_period(wave.params(cfg)), lo=0,
            lo_open=True),
    scenario("tilt.samples", "usv.calm_samples"),
    scenario("heave_window", "learning.heave_window"),
    scenario("deck_forecast.order", "learning.deck_forecast_order"),
    scenario("deck_forecast.span", "learning.deck_forecast_span"),
    derived("forecast.enabled", "flag", "-", "wave_model: sea", lambda cfg: cfg["wave_model"] == "sea"),
    scenario("forecast.lags"),
    derived("forecast.lag_stride", "integer", "USV periods", "forecast.lag_spacing",
            lambda cfg: _usv_steps(cfg, cfg["forecast"]["lag_spacing"]), lo=1),
    derived("forecast.horizon_steps", "integer", "USV periods", "forecast.horizon",
            lambda cfg: _usv_steps(cfg, cfg["forecast"]["horizon"]), lo=1),
    scenario("forecast.memory"),
    scenario("forecast.warmup"),
    scenario("forecast.ridge"),
    scenario("forecast.verify_memory"),
    scenario("forecast.min_verified"),
    scenario("forecast.min_skill"),
    derived("forecast.send_stride", "integer", "USV periods", "forecast.send_spacing",
            lambda cfg: _usv_steps(cfg, cfg["forecast"]["send_spacing"]), lo=1),
))

TABLES = {"uav": UAV, "usv": USV}


def table(vehicle: str) -> tuple[Setting, ...]:
    """Every row of `vehicle`'s controller: the shared struct's first."""
    return common(vehicle) + TABLES[vehicle].controller + TABLES[vehicle].own


def _shared_rows() -> tuple[Setting, ...]:
    """The rows of the shared struct, which must have the same key, kind and size for each vehicle."""
    shapes = {v: [(r.key, r.kind, r.size) for r in common(v) + t.controller] for v, t in TABLES.items()}
    if len({tuple(rows) for rows in shapes.values()}) != 1:
        raise RuntimeError(f"the vehicles' shared rows differ: {shapes}")
    return common("uav") + UAV.controller


# --- the C++ side -------------------------------------------------------------------------------

STRUCTS = {"controller": "ControllerSettings", "uav": "UavSettings", "usv": "UsvSettings"}


def _cpp_number(v: float | None, missing: str) -> str:
    return missing if v is None else repr(float(v))


def _read_call(s: Setting) -> str:
    size = f"r.ocp().{s.size}" if isinstance(s.size, str) else str(s.size)
    lo, hi = _cpp_number(s.lo, "-kUnbounded"), _cpp_number(s.hi, "kUnbounded")
    key = f'"{s.key}"'
    if s.kind in ("number", "integer"):
        return f"r.{s.kind}({key}, {{{lo}, {hi}, {str(s.lo_open).lower()}}})"
    if s.kind == "numbers":
        return f"r.numbers({key}, {size}, {{{lo}, {hi}, false}})"
    if s.kind == "bounds":
        return f"r.bounds({key}, {size})"
    if s.kind == "choice":
        pairs = ", ".join(f'{{"{c}", {s.enum}::{c}}}' for c in s.choices)
        return f"r.choice<{s.enum}>({key}, {{{pairs}}})"
    return f"r.{s.kind}({key})"  # flag, vehicle, params, options


def _members(rows: tuple[Setting, ...], indent: str) -> list[str]:
    """Struct members of the rows, a nested struct per key prefix (`landing.h_d`: `landing` holds `h_d`)."""
    lines, groups = [], {}
    for s in rows:
        if len(s.member) == 1:
            cpp = s.enum if s.kind == "choice" else CPP_TYPES[s.kind]
            lines.append(f"{indent}{cpp} {s.key}{{}};  // {s.unit}: {s.source}")
        else:
            groups.setdefault(s.member[0], []).append(dataclasses.replace(s, key=".".join(s.member[1:])))
    for name, members in groups.items():
        lines += [f"{indent}struct {name.capitalize()} {{", *_members(tuple(members), indent + "  "), f"{indent}}} {name};"]
    return lines


def _enums() -> list[str]:
    rows = {s.enum: s for v in TABLES for s in table(v) if s.kind == "choice"}
    lines = []
    for name, s in rows.items():
        cases = " ".join(f'case {name}::{c}: return "{c}";' for c in s.choices)
        lines += [f"enum class {name} {{ {', '.join(s.choices)} }};  // {s.source}",
                  f"inline const char* to_string({name} v) {{", f"  switch (v) {{ {cases} }}", '  return "";', "}"]
    return lines


def _reads(rows: tuple[Setting, ...]) -> list[str]:
    return [f"  s.{s.key} = {_read_call(s)};" for s in rows]


def cpp_header() -> str:
    """The settings structs and their readers (landing/controller_settings.hpp)."""
    controller = _shared_rows()
    base = STRUCTS["controller"]
    lines = [
        "// Generated by landing.run.settings from its tables: do not edit.",
        "// Each member is a row of a table; its comment gives the unit and the scenario keys.",
        "#pragma once", "", '#include "settings_reader.hpp"', "", "namespace landing {", "",
        *_enums(), "",
        "// Both controllers' settings (the scenario keys named are uav_mpc's; usv_mpc's are the same under usv).",
        f"struct {base} {{", *_members(controller, "  "), "};", "",
    ]
    for v, t in TABLES.items():
        lines += [f"struct {STRUCTS[v]} {{", f"  {base} controller;", *_members(t.own, "  "), "};", ""]
    lines += [f"inline {base} read_controller_settings(SettingsReader& r) {{", f"  {base} s;", *_reads(controller),
              "  return s;", "}", ""]
    for v, t in TABLES.items():
        lines += [
            f"// Reads every row of {v}_mpc's file, and only those; throws ParamsError naming the file and the key.",
            f"inline {STRUCTS[v]} read_{v}_settings(ParamsFile& file, const landing_ocp_descriptor& ocp) {{",
            "  SettingsReader r(file, ocp);", f"  {STRUCTS[v]} s;", "  s.controller = read_controller_settings(r);",
            *_reads(t.own), "  file.finish();", "  return s;", "}", "",
        ]
    lines += ["}  // namespace landing", ""]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description="Write the controllers' settings structs and readers.")
    parser.add_argument("--cpp-header", type=Path, required=True, help="header to write (only if it changed)")
    args = parser.parse_args()
    text = cpp_header()
    if not args.cpp_header.exists() or args.cpp_header.read_text() != text:
        args.cpp_header.parent.mkdir(parents=True, exist_ok=True)
        args.cpp_header.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
