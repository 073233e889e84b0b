"""The reference NLP: definition.py's four functions stacked in SX over N stages.

`build_nlp(definition, N, n_samples, sample_group)` gives the multiple-shooting NLP exactly as
`landing.ocp.definition` states it, for CasADi's own `nlpsol`, with the full
parameter vector

    P = [p, x_init, s_0, ..., s_{N-1}, t_0, ..., t_{S-1}, weight_0, ..., weight_{S-1}]

`build_stagewise_nlp` gives the same NLP, from the same terms and with the same P, in the
stage-wise form that FATROP (nlpsol('fatrop')) needs (`StagewiseNlp` says how and why).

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
class _Nlp:
    """An NLP of `definition` over a horizon: decision vector w, parameters P, objective f, rows g."""

    definition: OcpDefinition
    horizon: int
    w: ca.SX
    P: ca.SX
    f: ca.SX
    g: ca.SX
    lbg: np.ndarray
    ubg: np.ndarray

    def nlp(self) -> dict:
        return {"x": self.w, "p": self.P, "f": self.f, "g": self.g}


@dataclass
class ShootingNlp(_Nlp):
    """The NLP of `definition` for a horizon and a number of samples."""

    n_samples: int
    sample_group: str
    costs: dict[str, ca.SX]  # track, coop, tilt

    def state_slice(self, k: int) -> slice:
        return _state_slice(self.definition, k)

    def input_slice(self, k: int) -> slice:
        return _input_slice(self.definition, k)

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


# w = [goal, x_0, u_0, ..., x_{N-1}, u_{N-1}, x_N], as NlpLayout in the C++ core
def _state_slice(d: OcpDefinition, k: int) -> slice:
    start = d.ngoal + k * (d.nx + d.nu)
    return slice(start, start + d.nx)


def _input_slice(d: OcpDefinition, k: int) -> slice:
    start = d.ngoal + k * (d.nx + d.nu) + d.nx
    return slice(start, start + d.nu)


@dataclass
class _Symbols:
    """The NLP's symbols apart from the goal: states, inputs and the blocks of P."""

    xs: list[ca.SX]
    us: list[ca.SX]
    p: ca.SX
    x_init: ca.SX
    s: list[ca.SX]
    times: ca.SX
    weights: ca.SX

    @staticmethod
    def make(d: OcpDefinition, horizon: int, n_samples: int) -> "_Symbols":
        return _Symbols(xs=[ca.SX.sym(f"x_{k}", d.nx) for k in range(horizon + 1)],
                        us=[ca.SX.sym(f"u_{k}", d.nu) for k in range(horizon)],
                        p=ca.SX.sym("p", d.np), x_init=ca.SX.sym("x_init", d.nx),
                        s=[ca.SX.sym(f"s_{k}", d.ns) for k in range(horizon)],
                        times=ca.SX.sym("t", n_samples), weights=ca.SX.sym("weight", n_samples))

    @property
    def P(self) -> ca.SX:
        return ca.vertcat(self.p, self.x_init, *self.s, self.times, self.weights)


@dataclass
class _Terms:
    """The definition's functions over the horizon: (l, f, h) per stage, terminal (l, h), goal (l, h), tilt."""

    stages: list[tuple[ca.SX, ca.SX, ca.SX]]
    terminal: tuple[ca.SX, ca.SX]
    goal: tuple[ca.SX, ca.SX]
    tilt: ca.SX

    def costs(self) -> dict[str, ca.SX]:
        track = sum((l for l, _, _ in self.stages), ca.SX(0)) + self.terminal[0]
        return {"track": track, "coop": self.goal[0], "tilt": self.tilt}


def _terms(d: OcpDefinition, sym: _Symbols, goals: list[ca.SX], sample_group: str) -> _Terms:
    """The terms with stage k's goal `goals[k]`; the terminal, goal and tilt terms take the last one."""
    horizon = len(sym.us)
    stages = [d.stage(sym.xs[k], sym.us[k], goals[k], sym.p, sym.s[k]) for k in range(horizon)]
    sample = d.tilt_function(sample_group)
    tilt = sum((sym.weights[j] * sample(goals[horizon], sym.p, sym.times[j]) for j in range(sym.times.numel())),
               ca.SX(0))
    return _Terms(stages=stages, terminal=d.terminal(sym.xs[horizon], goals[horizon], sym.p),
                  goal=d.goal(goals[horizon], sym.p), tilt=tilt)


def build_nlp(d: OcpDefinition, horizon: int, n_samples: int, sample_group: str = tilt_group("known")) -> ShootingNlp:
    """Stack the stage functions of `d` into the NLP of definition.py; the
    samples use the definition's tilt term `sample_group`."""
    sym, goal = _Symbols.make(d, horizon, n_samples), ca.SX.sym("goal", d.ngoal)
    terms = _terms(d, sym, [goal] * (horizon + 1), sample_group)
    xs = sym.xs
    equality, g = [True] * d.nx, [xs[0] - sym.x_init]
    for k, (_, f, h) in enumerate(terms.stages):
        g += [f - xs[k + 1], h]
        equality += [True] * d.nx + [False] * d.nh_stage
    g += [terms.terminal[1], terms.goal[1]]
    equality += [False] * (d.nh_terminal + d.nh_goal)
    costs = terms.costs()
    equality = np.array(equality)
    return ShootingNlp(
        definition=d,
        horizon=horizon,
        n_samples=n_samples,
        sample_group=sample_group,
        w=ca.vertcat(goal, *[ca.vertcat(xs[k], sym.us[k]) for k in range(horizon)], xs[horizon]),
        P=sym.P,
        f=costs["track"] + costs["coop"] + costs["tilt"],
        g=ca.vertcat(*g),
        lbg=np.zeros(len(equality)),
        ubg=np.where(equality, 0.0, np.inf),
        costs=costs,
    )


@dataclass
class StagewiseNlp(_Nlp):
    """The NLP of `build_nlp` in the stage-wise form a structure-exploiting solver (FATROP) needs.

    Each stage k holds z_k = (x_k, goal_k) and u_k (none at N), in the order
    z_0, u_0, z_1, u_1, ..., z_N; the constraints, stage by stage, are the dynamics
    z_{k+1} - (f(x_k, u_k, goal_k), goal_k) = 0 (that sign: FATROP's gap-closing rows), then the
    stage's own rows (x_0 - x_init at k = 0, h_k), and last the terminal and goal rows.

    Why the goal is N + 1 copies: build_nlp's goal is one variable shared by every stage, so its
    row and column in the Jacobian and Hessian couple all stages, which a stage-wise (Riccati)
    factorisation cannot take. Carried as extra states with goal_{k+1} = goal_k, every copy equals
    the one goal, and each term sees its own stage's copy: the same problem, with the same
    solutions. The goal's own cost, its rows, the tilt samples and its bounds go to the last stage
    (with the terminal term, which takes the goal too), so no bound or row is repeated.
    """

    origin: np.ndarray  # where each variable is in build_nlp's w (a goal copy: the goal)
    bounded: np.ndarray  # the variables that take build_nlp's bounds (the goal only on its last copy)
    structure: dict[str, object]  # FATROP's N, nx, nu, ng (structure_detection = manual)

    def from_shooting(self, values: np.ndarray) -> np.ndarray:
        """A vector in build_nlp's layout (a start point) in this one's."""
        return np.asarray(values, dtype=float)[self.origin]

    def bounds(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """build_nlp's bounds in this layout, the goal's on its last copy only."""
        free = np.full(len(self.origin), np.inf)
        return (np.where(self.bounded, self.from_shooting(lower), -free),
                np.where(self.bounded, self.from_shooting(upper), free))

    def input_slice(self, k: int) -> slice:
        d = self.definition
        start = k * (d.nx + d.ngoal + d.nu) + d.nx + d.ngoal
        return slice(start, start + d.nu)


def build_stagewise_nlp(d: OcpDefinition, horizon: int, n_samples: int,
                        sample_group: str = tilt_group("known")) -> StagewiseNlp:
    """The NLP of `build_nlp`, the same terms, in the stage-wise form of `StagewiseNlp`."""
    sym = _Symbols.make(d, horizon, n_samples)
    goals = [ca.SX.sym(f"goal_{k}", d.ngoal) for k in range(horizon + 1)]
    terms = _terms(d, sym, goals, sample_group)
    g, equality, w, origin = [], [], [], []
    for k, (_, f, h) in enumerate(terms.stages):
        g += [sym.xs[k + 1] - f, goals[k + 1] - goals[k], *([sym.xs[0] - sym.x_init] if k == 0 else []), h]
        equality += [True] * (d.nx + d.ngoal + (d.nx if k == 0 else 0)) + [False] * d.nh_stage
        w += [sym.xs[k], goals[k], sym.us[k]]
        origin += [_indices(_state_slice(d, k)), np.arange(d.ngoal), _indices(_input_slice(d, k))]
    g += [terms.terminal[1], terms.goal[1]]
    equality += [False] * (d.nh_terminal + d.nh_goal)
    w += [sym.xs[horizon], goals[horizon]]
    origin += [_indices(_state_slice(d, horizon)), np.arange(d.ngoal)]
    origin = np.concatenate(origin)
    costs = terms.costs()
    equality = np.array(equality)
    bounded = np.ones(len(origin), dtype=bool)
    bounded[: -d.ngoal] = origin[: -d.ngoal] >= d.ngoal
    nh_stage = [d.nx + d.nh_stage] + [d.nh_stage] * (horizon - 1) + [d.nh_terminal + d.nh_goal]
    return StagewiseNlp(
        definition=d, horizon=horizon, w=ca.vertcat(*w), P=sym.P,
        f=costs["track"] + costs["coop"] + costs["tilt"], g=ca.vertcat(*g),
        lbg=np.zeros(len(equality)), ubg=np.where(equality, 0.0, np.inf), origin=origin, bounded=bounded,
        structure={"N": horizon, "nx": [d.nx + d.ngoal] * (horizon + 1), "nu": [d.nu] * horizon + [0],
                   "ng": nh_stage},
    )


def _indices(s: slice) -> np.ndarray:
    return np.arange(s.start, s.stop)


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
