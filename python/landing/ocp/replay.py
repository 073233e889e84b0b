"""Recorded problems solved again by the C++ solver.

With `ocp.record_problems` each controller publishes every problem it solves with the point Ipopt
started from (`ocp_problem_t`). `problem_text` turns one into an `ocp_tool` problem file (with
`start_*` entries), and `replay` solves a vehicle's problems in order with one solver, as its
controller did, each from its recorded start: with the run's own options it repeats the run's
iterations; with other options it shows what they change on the very same problems.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from landing.bus.rules import VEHICLE_OF_SENDER
from landing.ocp import get_definition
from landing.ocp.definition import OcpDefinition
from landing.ocp.nlp import Instance, run_ocp_tool

_definition = functools.cache(get_definition)  # building a definition takes about 0.1 s


def _blocks(d: OcpDefinition, m) -> dict[str, tuple[list[float], list[float]]]:
    """Per-block bounds from the recorded w bounds (the same at every stage; x_0 has none)."""
    slices = {"goal": slice(0, d.ngoal), "state": slice(d.ngoal + d.nx + d.nu, d.ngoal + 2 * d.nx + d.nu),
              "input": slice(d.ngoal + d.nx, d.ngoal + d.nx + d.nu)}
    lower, upper = np.array(m.w_lower), np.array(m.w_upper)
    return {name: (list(lower[s]), list(upper[s])) for name, s in slices.items()}


def instance(m, options: dict) -> Instance:
    """The problem of message `m` with Ipopt `options` for every solve (as the controllers pass theirs)."""
    d = _definition(VEHICLE_OF_SENDER[m.vehicle])
    p = np.array(m.p)
    params = {b.name: list(p[d.param_offset(b.name):d.param_offset(b.name) + b.size]) for b in d.params}
    stage = np.array(m.stage_params).reshape(m.horizon, d.ns)
    return Instance(vehicle=d.name, horizon=m.horizon, params=params,
                    stage_params={name: list(stage[:, i]) for i, name in enumerate(d.stage_params)},
                    x_init=list(m.x_init), cold_input=[0.0] * d.nu, cold_goal=[0.0] * d.ngoal,
                    samples=list(zip(m.sample_times, m.sample_weights)), sample_group=m.sample_group,
                    bounds=_blocks(d, m), options=options, warm_options=options)


NO_BOUND = 1e19  # Ipopt's nlp_upper_bound_inf: the recorded +-1e20 are no bound


def unbounded(bounds) -> np.ndarray:
    """The bounds with +-inf where they are none (a recorded problem's +-1e20)."""
    b = np.asarray(bounds, dtype=float)
    return np.where(b >= NO_BOUND, np.inf, np.where(b <= -NO_BOUND, -np.inf, b))


def problem_parameters(m) -> np.ndarray:
    """build_nlp's parameter vector P of message `m`."""
    return np.concatenate([m.p, m.x_init, m.stage_params, m.sample_times, m.sample_weights])


def problem_text(m, options: dict, repeats: int) -> str:
    """The problem file of message `m`: its instance, its start, `repeats` timed solves more."""
    return instance(m, options).to_text(start_w=m.w_start, start_z_lower=m.z_lower_start,
                                        start_z_upper=m.z_upper_start, start_lambda=m.lambda_start,
                                        start_warm=int(m.warm), repeats=repeats)


def write_problems(messages: list, options: dict, folder: Path, repeats: int) -> list[Path]:
    """One problem file per message, numbered in order."""
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for i, m in enumerate(messages):
        files.append(folder / f"{i:05d}.txt")
        files[-1].write_text(problem_text(m, options, repeats))
    return files


def replay(files: list[Path]) -> dict[str, np.ndarray]:
    """`ocp_tool replay` over `files`: per problem its status, iterations, solve time (us) and u_0 (rows)."""
    out = run_ocp_tool("replay", *files)
    nu = _definition(Path(files[0]).read_text().split()[1]).nu
    out["u0"] = out["u0"].reshape(len(files), nu)
    return out
