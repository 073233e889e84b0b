"""A vehicle's OCP in acados's form, from the same definition as every other solver of it.

acados solves an OCP stage by stage: states x_k, inputs u_k, one parameter vector per stage,
discrete dynamics x_{k+1} = phi(x_k, u_k, p_k), a stage cost, bounds and nonlinear rows
lh <= h(x_k, u_k, p_k) <= uh, and their terminal counterparts. definition.py's OCP takes that
form as `build_stagewise_nlp` does for FATROP:
- the goal is carried as extra states (goal_{k+1} = goal_k), so every stage sees its own copy;
- stage k's parameters are [p, s_k, t_0..t_{S-1}, weight_0..weight_{S-1}]; the stages read p and
  s_k, the terminal stage p and the samples;
- the terminal cost is the terminal term, the goal's own cost and the tilt samples, all of which
  take the goal; the goal's bounds and rows sit on the terminal stage too;
- x_0 is pinned to x_init and goal_0 is free, as build_nlp leaves the goal.
acados scales each stage's cost by its time step; the grid is one unit per stage, so the cost is
definition.py's own (the model's time step dt is a parameter of the dynamics, not acados's).

The Hessian is the exact one of the Lagrangian, made positive definite stage by stage by
`regularize_method` (PROJECT: each stage block's eigenvalues below `reg_epsilon` raised to it),
so that every QP is convex; a converged SQP still solves the original KKT conditions, since the
regularisation changes only the step.
"""
from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import fcntl
import hashlib
import io
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from landing import paths
from landing.ocp.definition import OcpDefinition

# HPIPM, as this acados passes it, has no one-sided rows: h >= 0 is 0 <= h <= ROW_UPPER, and a
# bound is clipped to +-BOUND. A side much larger leaves the QP a slack whose complementarity
# never meets its tolerance (acados's own infinity, 1e9, is such a side); these are beyond any
# value the rows (m, m/s) and the coordinates (m, landing.config.AREA) take.
ROW_UPPER = 1e3
BOUND = 1e4
_LIBRARIES = ("libblasfeo.so", "libhpipm.so", "libqpOASES_e.so", "libacados.so")  # dependencies first


def acados_root() -> Path:
    """acados as `make acados` installs it in the build tree; raises if it is missing or cannot run here."""
    root = paths.build_dir() / "acados" / "acados"
    if not (root / "install" / "lib" / "libacados.so").is_file():
        raise FileNotFoundError(f"acados is not installed in {root}: run make build (or make acados)")
    if "avx2" not in Path("/proc/cpuinfo").read_text():
        raise RuntimeError("this acados is built for X64_INTEL_HASWELL (AVX2, FMA) and this CPU has no AVX2: "
                           "use solver = \"ipopt\"")
    return root


def load_acados() -> Path:
    """Make acados_template importable and its libraries loadable; returns the acados root."""
    root = acados_root()
    lib = root / "install" / "lib"
    os.environ.setdefault("ACADOS_SOURCE_DIR", str(root / "install"))
    os.environ.setdefault("ACADOS_PYTHON_INTERFACE_PATH", str(root / "acados_template"))
    os.environ.setdefault("TERA_PATH", str(root / "install" / "bin" / "t_renderer"))
    for name in _LIBRARIES:  # the generated solver finds them by soname once they are loaded
        ctypes.CDLL(str(lib / name), mode=ctypes.RTLD_GLOBAL)
    if str(root) not in sys.path:
        sys.path.append(str(root))
    return root


@dataclass(frozen=True)
class AcadosSettings:
    """The options of acados's SQP that the OCP's form does not fix."""

    nlp_solver_type: str = "SQP_RTI"  # or "SQP": iterate to tol
    max_iter: int = 1  # SQP iterations (an RTI takes one)
    tol: float = 1e-8  # SQP stationarity, equality, inequality and complementarity tolerance
    qp_tol: float = 1e-10
    qp_max_iter: int = 100
    hpipm_mode: str = "BALANCE"
    cost_scale: float = 1.0  # acados minimises this times the OCP's objective (HPIPM's tolerances are absolute)
    condense: int = 1  # stages per block of HPIPM's partially condensed QP (1: none)
    reg_epsilon: float = 1e-4
    dynamics_hessian: bool = True  # the dynamics' second derivatives in the Hessian (else Gauss-Newton in them)
    slack_penalty: float = 0.0  # the terminal rows' and the goal bounds' slacks, objective per unit (0: hard)

    @staticmethod
    def of(rti: dict) -> "AcadosSettings":
        """A real-time iteration's settings from a scenario's [uav.rti] or [usv.rti] table."""
        return AcadosSettings(qp_tol=rti["qp_tol"], qp_max_iter=rti["qp_max_iter"], reg_epsilon=rti["reg_epsilon"],
                              hpipm_mode=rti["hpipm_mode"], cost_scale=rti["cost_scale"], condense=rti["condense"],
                              dynamics_hessian=rti["dynamics_hessian"], slack_penalty=rti["slack_penalty"])


@dataclass(frozen=True)
class SampleSlot:
    """Room in the parameters for the samples of one tilt group: `capacity` times and weights (a
    shorter list of samples leaves the rest at weight 0)."""

    group: str
    capacity: int


def tilt_groups(d: OcpDefinition, wave_map: str, wave_model: str, learning: str) -> list:
    """The tilt groups a controller with these scenario choices gives samples, as
    MpcController::tilt_group picks them: at the sample times, then for a period's mean, each the
    map's group of its learning model on this wave model if it has one, else on any."""
    chosen = []
    for period_mean in (False, True):
        matching = [g for g, _ in d.tilt if g.wave_map == wave_map and g.period_mean == period_mean
                    and g.learning in (None, learning) and g.wave_model in (None, wave_model)]
        own = [g for g in matching if g.wave_model == wave_model]
        chosen += (own or matching)[:1]
    return chosen


def sample_slots(groups: list, capacity: int) -> tuple:
    """A slot for each of those groups: a period mean takes one sample, the other `capacity`."""
    return tuple(SampleSlot(g.name, 1 if g.period_mean else capacity) for g in groups)


def stage_parameters(d: OcpDefinition, slots: tuple, p: np.ndarray, s: np.ndarray, group: str, times,
                     weights) -> np.ndarray:
    """acados's parameters of one stage: [p, s_k, then per slot its times and weights], the samples
    in `group`'s slot."""
    out = [np.asarray(p, float), np.asarray(s, float)]
    for slot in slots:
        t, w = np.zeros(slot.capacity), np.zeros(slot.capacity)
        if slot.group == group:
            t[:len(times)], w[:len(weights)] = times, weights
        out += [t, w]
    return np.concatenate(out)


def _finite(bounds: tuple | None, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The indices of a block's finite bounds, and those bounds."""
    lower, upper = (np.full(n, -np.inf), np.full(n, np.inf)) if bounds is None else map(np.asarray, bounds)
    index = np.flatnonzero(np.isfinite(lower) | np.isfinite(upper))
    return index, np.maximum(lower[index], -BOUND), np.minimum(upper[index], BOUND)


def acados_ocp(d: OcpDefinition, horizon: int, slots: tuple, bounds: dict, settings: AcadosSettings, name: str):
    """The AcadosOcp of definition `d`; `bounds` per block (state, input, goal) as (lower, upper),
    a missing block or an infinite entry unbounded. Which entries are bounded is fixed here, their
    values and every parameter can be set per problem on the solver."""
    load_acados()
    from acados_template import AcadosModel, AcadosOcp

    x, u = ca.SX.sym("x", d.nx), ca.SX.sym("u", d.nu)
    goal, p, s = ca.SX.sym("goal", d.ngoal), ca.SX.sym("p", d.np), ca.SX.sym("s", d.ns)
    samples = [(ca.SX.sym(f"t_{slot.group}", slot.capacity), ca.SX.sym(f"weight_{slot.group}", slot.capacity))
               for slot in slots]
    l, f, h = d.stage(x, u, goal, p, s)
    l_terminal, h_terminal = d.terminal(x, goal, p)
    l_goal, h_goal = d.goal(goal, p)
    tilt = ca.SX(0)
    for slot, (times, weights) in zip(slots, samples):
        sample = d.tilt_function(slot.group)
        tilt += sum((weights[j] * sample(goal, p, times[j]) for j in range(slot.capacity)), ca.SX(0))

    model = AcadosModel()
    model.name = name
    model.x, model.u, model.p = ca.vertcat(x, goal), u, ca.vertcat(p, s, *[ca.vertcat(*ts) for ts in samples])
    model.disc_dyn_expr = ca.vertcat(f, goal)
    model.cost_expr_ext_cost = settings.cost_scale * l
    model.cost_expr_ext_cost_e = settings.cost_scale * (l_terminal + l_goal + tilt)
    rows_terminal = ca.vertcat(h_terminal, h_goal)

    ocp = AcadosOcp()
    ocp.model = model
    ocp.dims.N = horizon
    ocp.cost.cost_type = ocp.cost.cost_type_e = "EXTERNAL"
    if d.nh_stage:
        model.con_h_expr = h
        ocp.constraints.lh, ocp.constraints.uh = np.zeros(d.nh_stage), np.full(d.nh_stage, ROW_UPPER)
    if rows_terminal.numel():
        model.con_h_expr_e = rows_terminal
        n = rows_terminal.numel()
        ocp.constraints.lh_e, ocp.constraints.uh_e = np.zeros(n), np.full(n, ROW_UPPER)
    ocp.constraints.idxbx_0 = np.arange(d.nx)  # x_0 = x_init; goal_0 free
    ocp.constraints.lbx_0 = ocp.constraints.ubx_0 = np.zeros(d.nx)
    c = ocp.constraints
    c.idxbu, c.lbu, c.ubu = _finite(bounds.get("input"), d.nu)
    c.idxbx, c.lbx, c.ubx = _finite(bounds.get("state"), d.nx)
    goal_index, goal_lower, goal_upper = _finite(bounds.get("goal"), d.ngoal)
    c.idxbx_e = np.concatenate([c.idxbx, d.nx + goal_index]).astype(int)
    c.lbx_e, c.ubx_e = np.concatenate([c.lbx, goal_lower]), np.concatenate([c.ubx, goal_upper])
    if settings.slack_penalty > 0 and rows_terminal.numel() + len(goal_index):
        _soften(ocp, rows_terminal.numel(), len(c.idxbx), len(goal_index), settings)
    ocp.parameter_values = np.zeros(model.p.numel())

    o = ocp.solver_options
    o.tf = float(horizon)  # one unit per stage: acados's cost scaling is 1
    o.integrator_type = "DISCRETE"
    o.hessian_approx = "EXACT"
    o.exact_hess_dyn = int(settings.dynamics_hessian)
    o.regularize_method = "PROJECT"  # the module docstring's rule
    o.reg_epsilon = settings.reg_epsilon
    o.qp_solver = "PARTIAL_CONDENSING_HPIPM"
    o.qp_solver_cond_N = -(-horizon // settings.condense)
    o.qp_solver_tol_stat = o.qp_solver_tol_eq = o.qp_solver_tol_ineq = o.qp_solver_tol_comp = settings.qp_tol
    o.qp_solver_iter_max = settings.qp_max_iter
    o.hpipm_mode = settings.hpipm_mode
    o.nlp_solver_type = settings.nlp_solver_type
    o.nlp_solver_max_iter = settings.max_iter
    o.tol = settings.tol
    return ocp


def _soften(ocp, rows_terminal: int, state_bounds: int, goal_bounds: int, settings: AcadosSettings) -> None:
    """Slacks on the terminal stage's rows and on the goal's bounds: a step whose linearised rows
    there meet no point (the multirotor's goal held above the guard's floor while its landing rows
    close on the deck) takes the point of least violation, at `slack_penalty` per unit (L1, exact
    above those rows' multipliers) and a thousandth of it squared, instead of failing its QP. The
    stage rows stay hard: their slacks would cost HPIPM 40 % more time a step."""
    c, cost = ocp.constraints, ocp.cost
    linear, quadratic = settings.cost_scale * settings.slack_penalty, 1e-3 * settings.cost_scale * settings.slack_penalty
    c.idxsh_e = np.arange(rows_terminal)
    c.idxsbx_e = state_bounds + np.arange(goal_bounds)
    cost.zl_e = cost.zu_e = np.full(rows_terminal + goal_bounds, linear)
    cost.Zl_e = cost.Zu_e = np.full(rows_terminal + goal_bounds, quadratic)


def _solver_directory(name: str, key: dict) -> Path:
    """The build-tree folder of one generated solver, named by what it was generated from (this
    module's own text included: it decides what the generated code holds)."""
    text = json.dumps(key, sort_keys=True, default=str) + Path(__file__).read_text()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    return paths.build_dir() / "acados_solvers" / f"{name}_{digest}"


def model_name(vehicle: str) -> str:
    """The acados model's name: the prefix of its generated solver's functions (<name>_acados_solve ...)."""
    return f"landing_{vehicle}"


def generate_solver(d: OcpDefinition, horizon: int, slots: tuple, bounds: dict, settings: AcadosSettings
                    ) -> tuple[Path, Path]:
    """acados's solver of these shapes, generated and compiled into the build tree once (a later
    call with the same shapes finds it, and builds no model): (its folder, the solver library)."""
    name = model_name(d.name)
    key = {"vehicle": d.name, "horizon": horizon, "slots": [dataclasses.astuple(slot) for slot in slots],
           "bounded": {b: [list(map(bool, np.isfinite(side))) for side in v] for b, v in sorted(bounds.items())},
           "settings": dataclasses.asdict(settings)}
    folder = _solver_directory(name, key)
    code = folder / "c_generated_code"
    library = code / f"libacados_ocp_solver_{name}.so"
    folder.mkdir(parents=True, exist_ok=True)
    # runs started together (a campaign's workers, the tests' processes) may want the same solver
    with open(folder.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not library.is_file():
            _build(acados_ocp(d, horizon, slots, bounds, settings, name), folder, code)
    if not library.is_file():
        raise RuntimeError(f"acados's solver did not build in {code}: run make -C {code} shared_lib to see why")
    return folder, library


def _build(ocp, folder: Path, code: Path) -> None:
    """acados_template's code generation and build of `ocp` into `code`, its messages kept quiet."""
    from acados_template import AcadosOcpSolver

    ocp.code_export_directory = str(code)
    cwd = os.getcwd()
    try:  # acados_template builds in the folder it is run from, and prints as it goes
        os.chdir(folder)
        with contextlib.redirect_stdout(io.StringIO()):
            AcadosOcpSolver.generate(ocp, json_file=str(folder / "ocp.json"))
            AcadosOcpSolver.build(str(code), with_cython=False, verbose=False)
    finally:
        os.chdir(cwd)


@dataclass
class AcadosSolution:
    status: int  # acados's: 0 converged, 2 at max_iter, 4 QP failure ...
    iterations: int
    objective: float
    w: np.ndarray  # build_nlp's layout: [goal, x_0, u_0, ..., x_N], the goal from the last stage
    u0: np.ndarray

    @property
    def success(self) -> bool:
        return self.status == 0


class AcadosReference:
    """acados's solver of one `landing.ocp.nlp.Instance` shape, through acados_template's Python
    interface (the controllers load the same library, see cpp/ocp/sqp_rti_solver.hpp)."""

    def __init__(self, instance, settings: AcadosSettings):
        from landing.ocp import get_definition

        load_acados()
        from acados_template import AcadosOcpSolver

        self.settings = settings
        self.definition = d = get_definition(instance.vehicle)
        self.horizon = instance.horizon
        self.slots = (SampleSlot(instance.sample_group, len(instance.samples)),)
        folder, _ = generate_solver(d, instance.horizon, self.slots, instance.bounds, settings)
        ocp = acados_ocp(d, instance.horizon, self.slots, instance.bounds, settings, model_name(d.name))
        ocp.code_export_directory = str(folder / "c_generated_code")
        cwd = os.getcwd()
        try:
            os.chdir(folder)
            self.solver = AcadosOcpSolver(ocp, json_file=str(folder / "ocp.json"), build=False, generate=False,
                                          verbose=False)
        finally:
            os.chdir(cwd)

    def load(self, instance, start_w: np.ndarray) -> None:
        """Set `instance`'s parameters and x_init, and the plan `start_w` (build_nlp's layout); the
        multipliers stay as the last iteration left them (zero on a new solver)."""
        d, n, solver = self.definition, self.horizon, self.solver
        p = np.zeros(d.np)
        for name, values in instance.params.items():
            p[d.param_offset(name):d.param_offset(name) + d.param_block(name).size] = values
        stage = np.array([instance.stage_params[name] for name in d.stage_params]).T.reshape(n, d.ns)
        times = [t for t, _ in instance.samples]
        weights = [w for _, w in instance.samples]
        goal = start_w[:d.ngoal]
        for k in range(n + 1):
            s = stage[k] if k < n else np.zeros(d.ns)
            solver.set(k, "p", stage_parameters(d, self.slots, p, s, instance.sample_group, times, weights))
            x_k = start_w[d.ngoal + k * (d.nx + d.nu):][:d.nx]
            solver.set(k, "x", np.concatenate([x_k, goal]))
            if k < n:
                solver.set(k, "u", start_w[d.ngoal + k * (d.nx + d.nu) + d.nx:][:d.nu])
        solver.constraints_set(0, "lbx", np.asarray(instance.x_init, float))
        solver.constraints_set(0, "ubx", np.asarray(instance.x_init, float))

    def iterate(self) -> AcadosSolution:
        """acados's solve from what is loaded: its SQP to tol, or one real-time iteration."""
        d, n, solver = self.definition, self.horizon, self.solver
        status = solver.solve()
        xs = [solver.get(k, "x") for k in range(n + 1)]
        us = [solver.get(k, "u") for k in range(n)]
        w = np.concatenate([xs[n][d.nx:], *[np.concatenate([xs[k][:d.nx], us[k]]) for k in range(n)], xs[n][:d.nx]])
        return AcadosSolution(status=int(status), iterations=int(np.ravel(solver.get_stats("sqp_iter"))[0]),
                              objective=float(solver.get_cost()) / self.settings.cost_scale, w=w, u0=us[0])

    def solve(self, instance, start_w: np.ndarray) -> AcadosSolution:
        self.load(instance, start_w)
        return self.iterate()
