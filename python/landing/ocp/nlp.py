"""The reference NLP: definition.py's four functions stacked in SX over N stages.

`build_nlp(definition, N, n_samples, sample_group)` gives the multiple-shooting NLP exactly as
`landing.ocp.definition` states it, for CasADi's own `nlpsol`, with the full
parameter vector

    P = [p, x_init, s_0, ..., s_{N-1}, t_0, ..., t_{S-1}, weight_0, ..., weight_{S-1}]

`Instance` describes one problem (parameters by block, stage parameters,
samples, bounds, cold start, Ipopt options); it fills P, the bounds and the
cold initial guess here, and writes the text file that the C++ tool
`ocp_tool` reads (cpp/tools/problem_file.hpp), so both solve the same problem.
"""
from __future__ import annotations

import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from landing import paths
from landing.ocp.definition import OcpDefinition, tilt_group


@dataclass
class Instance:
    """One OCP instance; bounds per block as (lower, upper), missing blocks unbounded."""

    vehicle: str
    horizon: int
    params: dict[str, list[float]]
    stage_params: dict[str, list[float]]
    x_init: list[float]
    cold_input: list[float]
    cold_goal: list[float]
    samples: list[tuple[float, float]] = field(default_factory=list)  # (t_j, weight_j)
    # the definition's tilt term the samples use (definition.tilt_group)
    sample_group: str = tilt_group("known")
    bounds: dict[str, tuple[list[float], list[float]]] = field(default_factory=dict)
    options: dict[str, object] = field(default_factory=dict)
    warm_options: dict[str, object] = field(default_factory=dict)  # in addition, for warm solves only

    def to_text(self, **extra) -> str:
        """The problem file of `ocp_tool`; `extra` adds entries (point=..., obj_factor=...)."""

        def line(key, *values):
            return " ".join([key] + [v if isinstance(v, str) else repr(float(v)) for v in values])

        lines = [f"vehicle {self.vehicle}", f"horizon {self.horizon}"]
        lines += [line(f"param {name}", *v) for name, v in self.params.items()]
        lines += [line(f"stage_param {name}", *v) for name, v in self.stage_params.items()]
        lines += [line("sample", t, w) for t, w in self.samples]
        lines += [f"sample_group {self.sample_group}"]
        lines += [line("x_init", *self.x_init), line("cold_input", *self.cold_input), line("cold_goal", *self.cold_goal)]
        for block, (lower, upper) in self.bounds.items():
            lines += [line(f"lower {block}", *lower), line(f"upper {block}", *upper)]
        lines += [f"option {name} {value}" for name, value in self.options.items()]
        lines += [f"warm_option {name} {value}" for name, value in self.warm_options.items()]
        lines += [line(key, *np.atleast_1d(value)) for key, value in extra.items()]
        return "\n".join(lines) + "\n"


@dataclass
class ShootingNlp:
    """The NLP of `definition` for a horizon and a number of samples."""

    definition: OcpDefinition
    horizon: int
    n_samples: int
    sample_group: str
    w: ca.SX
    P: ca.SX
    f: ca.SX
    g: ca.SX
    lbg: np.ndarray
    ubg: np.ndarray
    costs: dict[str, ca.SX]  # track, coop, tilt

    def nlp(self) -> dict:
        return {"x": self.w, "p": self.P, "f": self.f, "g": self.g}

    # w = [goal, x_0, u_0, ..., x_{N-1}, u_{N-1}, x_N], as NlpLayout in the C++ core
    def state_slice(self, k: int) -> slice:
        d = self.definition
        start = d.ngoal + k * (d.nx + d.nu)
        return slice(start, start + d.nx)

    def input_slice(self, k: int) -> slice:
        d = self.definition
        start = d.ngoal + k * (d.nx + d.nu) + d.nx
        return slice(start, start + d.nu)

    def parameters(self, inst: Instance) -> np.ndarray:
        d = self.definition
        p = np.zeros(d.np)
        for name, values in inst.params.items():
            offset = d.param_offset(name)
            p[offset : offset + d.param_block(name).size] = values
        stage = np.array([inst.stage_params[name] for name in d.stage_params]).T.reshape(-1)
        times = [t for t, _ in inst.samples]
        weights = [w for _, w in inst.samples]
        return np.concatenate([p, inst.x_init, stage, times, weights])

    def bounds(self, inst: Instance) -> tuple[np.ndarray, np.ndarray]:
        """lbx, ubx from the per-block bounds of `inst` (none on x_0, as in the C++ core)."""
        d = self.definition
        sizes = {"state": d.nx, "input": d.nu, "goal": d.ngoal}
        per_block = {b: inst.bounds.get(b, ([-np.inf] * n, [np.inf] * n)) for b, n in sizes.items()}
        free_state = {0: [-np.inf] * d.nx, 1: [np.inf] * d.nx}  # x_0 is pinned by x_0 = x_init
        lbx, ubx = [], []
        for side, out in ((0, lbx), (1, ubx)):
            out.append(per_block["goal"][side])
            for k in range(self.horizon):
                out += [free_state[side] if k == 0 else per_block["state"][side], per_block["input"][side]]
            out.append(per_block["state"][side])
        return np.concatenate(lbx), np.concatenate(ubx)

    def cold_guess(self, inst: Instance) -> np.ndarray:
        """x_k = x_init, u_k = the cold input, goal = the cold goal (as the C++ core)."""
        stages = [np.concatenate([inst.x_init, inst.cold_input])] * self.horizon
        return np.concatenate([inst.cold_goal, *stages, inst.x_init])


def build_nlp(d: OcpDefinition, horizon: int, n_samples: int, sample_group: str = tilt_group("known")) -> ShootingNlp:
    """Stack the stage functions of `d` into the NLP of definition.py; the
    samples use the definition's tilt term `sample_group`."""
    goal = ca.SX.sym("goal", d.ngoal)
    xs = [ca.SX.sym(f"x_{k}", d.nx) for k in range(horizon + 1)]
    us = [ca.SX.sym(f"u_{k}", d.nu) for k in range(horizon)]
    p, x_init = ca.SX.sym("p", d.np), ca.SX.sym("x_init", d.nx)
    s = [ca.SX.sym(f"s_{k}", d.ns) for k in range(horizon)]
    times, weights = ca.SX.sym("t", n_samples), ca.SX.sym("weight", n_samples)

    track, equality, g = 0, [True] * d.nx, [xs[0] - x_init]
    for k in range(horizon):
        l, f, h = d.stage(xs[k], us[k], goal, p, s[k])
        track += l
        g += [f - xs[k + 1], h]
        equality += [True] * d.nx + [False] * d.nh_stage
    l_terminal, h_terminal = d.terminal(xs[horizon], goal, p)
    coop, h_goal = d.goal(goal, p)
    g += [h_terminal, h_goal]
    equality += [False] * (d.nh_terminal + d.nh_goal)
    sample = d.tilt_function(sample_group)
    tilt = sum((weights[j] * sample(goal, p, times[j]) for j in range(n_samples)), ca.SX(0))
    costs = {"track": track + l_terminal, "coop": coop, "tilt": tilt}

    w = ca.vertcat(goal, *[ca.vertcat(xs[k], us[k]) for k in range(horizon)], xs[horizon])
    P = ca.vertcat(p, x_init, *s, times, weights)
    equality = np.array(equality)
    return ShootingNlp(
        definition=d,
        horizon=horizon,
        n_samples=n_samples,
        sample_group=sample_group,
        w=w,
        P=P,
        f=costs["track"] + costs["coop"] + costs["tilt"],
        g=ca.vertcat(*g),
        lbg=np.zeros(len(equality)),
        ubg=np.where(equality, 0.0, np.inf),
        costs=costs,
    )


def ocp_tool() -> Path:
    """The compiled `ocp_tool`; raises FileNotFoundError if it was not built."""
    tool = paths.build_dir() / "cpp" / "tools" / "ocp_tool"
    if not tool.exists():
        raise FileNotFoundError(f"{tool} does not exist: run make build")
    return tool


def run_ocp_tool(command: str, *files_and_flags: str | Path) -> dict[str, np.ndarray]:
    """Run `ocp_tool COMMAND FILE... [FLAGS]` and parse its `key values...` lines."""
    done = subprocess.run([str(ocp_tool()), command, *map(str, files_and_flags)], capture_output=True, text=True)
    if done.returncode not in (0, 1) or not done.stdout:
        raise RuntimeError(f"ocp_tool {command} failed ({done.returncode}): {done.stderr}")
    out = {}
    for row in done.stdout.splitlines():
        key, *values = row.split()
        out[key] = np.array([float(v) for v in values])
    return out
