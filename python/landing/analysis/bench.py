"""Closed-loop speed of the controllers against CasADi's own Ipopt and FATROP, and against their speed targets.

    landing bench [--scenarios calm cooperative | --scenario NAME] [--horizon-steps 20 50 100] [--out DIR]
                  [--no-baseline] [--no-fatrop] [--no-realtime] [--budget ITERATIONS] [--kkt-periods N]

Each horizon N (over the scenario's fixed look-ahead, both vehicles) of the
first scenario is one ordinary lockstep `landing run`, and the first N runs once
more with the wave map learned online (wave_map = learned), reported as its own
row; every other scenario runs the first N only. For each controller the bench
reports its solves, the cold first solve, the median, p95, p99 and max of the
warm solves, Ipopt's iterations, the share of the solve time spent in the
generated functions (the rest is Ipopt's own work, the linear solver above
all), the solves longer than the control period (what real time would miss),
the peak resident memory of the process, and the run's wall time.

The baseline is the same OCP solved by CasADi's Python `nlpsol('ipopt')`: in
the first horizon's run the controllers record every problem they solve with
the point Ipopt started from (`ocp.record_problems`), and the bench solves
each again from that very point with the scenario's Ipopt options and MUMPS,
timed around the call, after one untimed solve of each new nlpsol object. It
runs after the closed-loop run, alone in the bench's process. nlpsol takes one
bound multiplier per variable (lam_x0; it starts z_L = max(0, -lam_x0) and
z_U = max(0, lam_x0)), so a warm start passes z_U - z_L, and a variable bounded
on both sides starts with one of its two multipliers; the controller's Ipopt
gets both. The first horizon runs once more with MUMPS in the controllers
(`linear_solver = mumps`, the very problems to rounding), so that the ratios
show the C++ port's share and the linear solver's apart. It runs once more
with the casadi wheel's OpenBLAS preloaded into the controllers, in place of
the reference BLAS that cpp/blas gives them: the same trajectory, so the
memory and the solve times compare the two BLAS alone.

The FATROP reference solves the same recorded problems with `nlpsol('fatrop')`,
the structure-exploiting interior-point solver in the casadi wheel, timed the
same way. FATROP needs the stage-wise form of the OCP, which
`landing.ocp.nlp.build_stagewise_nlp` makes from the same definition (the
shared goal carried as states; see there why). It gets the scenario's tol,
acceptable_tol, acceptable_iter, max_iter and mu_init. Its warm start is the
recorded primal point with FATROP's warm_start_init_point: casadi's FATROP
interface passes no multipliers (lam_g0 and lam_x0 change nothing), so it
starts without the controller's duals. FATROP's iterations are its Hessian
evaluations (casadi 3.7.2 reports 0 iterations when it stops at max_iter).
Its failed solves are counted in its row; its first inputs are compared with
the controller's over its successful solves only.

For each replay the ratio replay / controller is printed for the median and
the p99, and the difference of the first inputs (median and max) and of the
objectives (relative to the controller's: min, median, max) shows both solve
the same problem. The baseline takes Ipopt's very iterates; FATROP takes its own
path and its own convergence test (Ipopt tests the problem it scales by its
gradients, which casadi's FATROP interface offers not), so at the same tol it
stops at another point near the solution, its objective above or below; on the
non-convex OCP it may also end at another local optimum.

Every scenario runs once more at the first horizon with the per-period iteration
budget (`--budget`, 2 by default: `realtime.max_iterations` for both
controllers), which the paper's scenarios do not set: its rows and its targets
stand beside those without it.

With the baseline, the sqp_rti run of the first scenario and horizon sets the KKT residual of
`--kkt-periods` of its periods, evenly spaced, against that of Ipopt's per-period budget from the
same start (landing.analysis.rti_kkt says how): how near a KKT point one real-time iteration ends.

The targets table sets the metrics against the speed targets (SPEED_TARGETS:
solve times at N = 20 and N = 100 in each scenario, lockstep; RSS_TARGET_MB:
peak resident memory over the lockstep runs; no deadline miss in one `landing
run --scenario calm --realtime --controller-cpus 0`, both controllers pinned to
core 0 as on an onboard computer, after the rest): met, missed, or not run. Metrics only: nothing here asserts a
time.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from landing import config, paths, provenance
from landing.analysis import rti_kkt
from landing.bus import logs
from landing.bus.messages import controller_status_t
from landing.ocp import VEHICLES, get_definition
from landing.ocp.nlp import build_nlp, build_stagewise_nlp
from landing.ocp.replay import problem_parameters, unbounded
from landing.run import launch, plots
from landing.run.summary import PERIODS, SOLVING, percentiles
import matplotlib.pyplot as plt  # noqa: E402,I001 - after landing.run.plots, which selects the Agg backend


SPEED_PERCENTILES = {"median": 50, "p95": 95, "p99": 99, "max": 100}


def speed_metrics(status: logs.Series, period_s: float) -> dict:
    """The speed of one controller over a run, from its status messages."""
    solving = np.isin(status["mode"], SOLVING)
    ms = status["solve_time_us"][solving] / 1000.0
    iterations = status["iterations"][solving]
    eval_ms = np.array([m.eval_time_us for m, s in zip(status.messages, solving) if s]) / 1000.0
    peak = float(status["peak_rss_kb"].max()) if len(status) else 0.0
    return {
        "solves": int(solving.sum()),
        "cold_ms": float(ms[0]) if ms.size else None,
        "cold_iterations": int(iterations[0]) if ms.size else None,
        "warm_ms": percentiles(ms[1:], SPEED_PERCENTILES),
        "iterations": {"median": float(np.median(iterations[1:])) if ms.size > 1 else None,
                       "max": int(iterations[1:].max()) if ms.size > 1 else None},
        "eval_share": float(eval_ms.sum() / ms.sum()) if ms.sum() > 0 else None,
        "over_period": int((ms > period_s * 1000.0).sum()),
        "period_ms": period_s * 1000.0,
        "peak_rss_mb": peak / 1024.0,
        **rti_metrics(status, solving),
    }


def rti_metrics(status: logs.Series, solving: np.ndarray) -> dict:
    """With solver = sqp_rti, its real-time iterations apart: preparation, feedback, their sum, HPIPM's iterations."""
    rti = solving & (status["solver"] == controller_status_t.SOLVER_SQP_RTI)
    if not rti.any():
        return {}
    total = status["solve_time_us"][rti] / 1000.0
    preparation = status["preparation_time_us"][rti] / 1000.0
    qp = status["iterations"][rti]
    return {"rti": {"steps": int(rti.sum()), "ipopt_solves": int((solving & ~rti).sum()),
                    "preparation_ms": percentiles(preparation, SPEED_PERCENTILES),
                    "feedback_ms": percentiles(total - preparation, SPEED_PERCENTILES),
                    "total_ms": percentiles(total, SPEED_PERCENTILES),
                    "qp_iterations": {"median": float(np.median(qp)), "max": int(qp.max())}}}


@dataclass
class _Replayed:
    """One recorded problem solved again."""

    wall_ms: float
    iterations: int
    u0: np.ndarray
    objective: float
    success: bool


class _Replay(ABC):
    """An nlpsol of one vehicle's OCP that solves its recorded problems again: one solver per
    number of samples, sample group and start (cold, warm), each called once untimed when new."""

    def __init__(self, vehicle: str, horizon: int, options: dict):
        self.definition = get_definition(vehicle)
        self.horizon = horizon
        self.options = {k: v for k, v in options.items() if k != "max_wall_time"}  # lockstep: no wall cap
        self._solvers: dict[tuple[int, str, bool], tuple] = {}

    @abstractmethod
    def _build(self, n_samples: int, sample_group: str, warm: bool) -> tuple[ca.Function, object]:
        """(solver, its NLP) for one key."""

    @abstractmethod
    def _arguments(self, m, nlp) -> dict:
        """The solver's arguments for recorded problem `m`."""

    def _iterations(self, solver: ca.Function) -> int:
        return int(solver.stats()["iter_count"])

    def solve(self, m) -> _Replayed:
        key = (m.n_samples, m.sample_group, bool(m.warm))
        new = key not in self._solvers
        if new:
            self._solvers[key] = self._build(*key)
        solver, nlp = self._solvers[key]
        args = self._arguments(m, nlp)
        if new:
            solver(**args)  # untimed: the first call of an nlpsol object allocates its workspace
        start = time.perf_counter()
        solution = solver(**args)
        wall_ms = (time.perf_counter() - start) * 1000.0
        w = np.array(solution["x"]).ravel()
        return _Replayed(wall_ms, self._iterations(solver), w[nlp.input_slice(0)], float(solution["f"]),
                         bool(solver.stats()["success"]))


class _Baseline(_Replay):
    """nlpsol('ipopt') on build_nlp, with the scenario's Ipopt options and MUMPS."""

    def _build(self, n_samples: int, sample_group: str, warm: bool) -> tuple[ca.Function, object]:
        nlp = build_nlp(self.definition, self.horizon, n_samples, sample_group)
        ipopt = {**self.options, "linear_solver": "mumps", "sb": "yes"}
        if warm:
            ipopt["warm_start_init_point"] = "yes"
        return ca.nlpsol("baseline", "ipopt", nlp.nlp(), {"ipopt": ipopt, "print_time": False}), nlp

    def _arguments(self, m, nlp) -> dict:
        args = {"x0": m.w_start, "p": problem_parameters(m), "lbx": m.w_lower, "ubx": m.w_upper, "lbg": nlp.lbg, "ubg": nlp.ubg}
        if m.warm:
            args["lam_x0"] = np.array(m.z_upper_start) - np.array(m.z_lower_start)
            args["lam_g0"] = m.lambda_start
        return args


# The scenario's Ipopt options that FATROP has too; its bound pushes stay at FATROP's defaults
# (Ipopt's warm-start pushes of 1e-6 cost FATROP iterations and solves).
FATROP_OPTIONS = ("tol", "acceptable_tol", "acceptable_iter", "max_iter", "mu_init")


class _Fatrop(_Replay):
    """nlpsol('fatrop') on build_stagewise_nlp: the same OCP, stage by stage (see its docstring)."""

    def _build(self, n_samples: int, sample_group: str, warm: bool) -> tuple[ca.Function, object]:
        nlp = build_stagewise_nlp(self.definition, self.horizon, n_samples, sample_group)
        fatrop = {k: v for k, v in self.options.items() if k in FATROP_OPTIONS} | {"print_level": 0}
        if warm:
            fatrop["warm_start_init_point"] = True
        options = {"structure_detection": "manual", **nlp.structure, "fatrop": fatrop, "print_time": False}
        return ca.nlpsol("fatrop", "fatrop", nlp.nlp(), options), nlp

    def _arguments(self, m, nlp) -> dict:
        # +-inf for no bound: FATROP's interface makes any finite bound a constraint
        lower, upper = nlp.bounds(unbounded(m.w_lower), unbounded(m.w_upper))
        return {"x0": nlp.from_shooting(m.w_start), "p": problem_parameters(m), "lbx": lower, "ubx": upper,
                "lbg": nlp.lbg, "ubg": nlp.ubg}

    def _iterations(self, solver: ca.Function) -> int:
        # casadi 3.7.2 reports iter_count 0 when FATROP stops at max_iter; it evaluates one Hessian an iteration
        return int(solver.stats()["fatrop"]["eval_hess_count"])


REPLAYS = {"baseline": _Baseline, "fatrop": _Fatrop}
KKT = "kkt"  # the sqp_rti run's KKT residuals against Ipopt's (landing.analysis.rti_kkt)


def replay_metrics(log: logs.RunLog, vehicle: str, cfg: dict, replay: type[_Replay]) -> dict:
    """Solve every recorded problem of `vehicle` again with `replay`; compare its successful solves
    with the controller's first input and objective."""
    problems = log.messages(f"{vehicle.upper()}_PROBLEM")
    if not problems:
        return {"solves": 0}
    solver = replay(vehicle, cfg[vehicle]["horizon_steps"], cfg[vehicle]["ipopt"])
    status = log[f"{vehicle.upper()}_STATUS"]
    controller = {m.state_utime: (np.array(m.predicted_inputs[0]), sum(m.cost_values))
                  for m in status.messages if m.n_inputs}
    replayed = [solver.solve(m) for m in problems]
    compared = [(r, *controller[m.utime]) for m, r in zip(problems, replayed) if r.success and m.utime in controller]
    du = [float(np.max(np.abs(r.u0 - u))) for r, u, _ in compared]
    dj = [(r.objective - j) / max(1.0, abs(j)) for r, _, j in compared]
    ms = np.array([r.wall_ms for r in replayed])
    iterations = [r.iterations for r in replayed[1:]]
    return {"solves": len(problems), "failures": sum(not r.success for r in replayed), "cold_ms": float(ms[0]),
            "warm_ms": percentiles(ms[1:], SPEED_PERCENTILES),
            "iterations": {"median": float(np.median(iterations)) if iterations else None,
                           "max": max(iterations) if iterations else None},
            "u0_difference": {"median": float(np.median(du)), "max": float(np.max(du))} if du else None,
            "objective_difference": {"min": float(np.min(dj)), "median": float(np.median(dj)),
                                     "max": float(np.max(dj))} if dj else None}




def _bench_run(scenario: str, overrides: list[str], run_dir: Path, replays: list[str], what: str,
               controller_env: dict[str, str] | None = None, kkt_periods: int = rti_kkt.PERIODS_SAMPLED) -> dict:
    """One lockstep run and the metrics of both controllers, with the named replays of its recorded problems."""
    print(f"landing bench: {scenario}, {what}{' (recording problems for ' + ', '.join(replays) + ')' if replays else ''}",
          file=sys.stderr)
    summary, run_dir, log = launch.run(scenario, overrides, run_dir, realtime=False, controller_env=controller_env,
                                       figures=False)
    cfg = config.load(str(run_dir / "scenario.json"))
    entry = {"run": str(run_dir), "wall_time_s": summary["wall_time"], "sim_time_s": summary["sim_time"],
             "outcome": summary["outcome"], "wave_map": cfg["wave_map"], "controllers": {}}
    for v in VEHICLES:
        entry["controllers"][v] = speed_metrics(log[f"{v.upper()}_STATUS"], 1.0 / cfg[v]["control_rate"])
        for name in replays:
            entry["controllers"][v][name] = (rti_kkt.kkt_metrics(log, v, cfg, kkt_periods) if name == KKT
                                             else replay_metrics(log, v, cfg, REPLAYS[name]))
    return entry


WHEEL_OPENBLAS = Path(ca.__file__).parent / "libcasadi-tp-openblas.so.0"  # what the controllers load without cpp/blas
REALTIME_SCENARIO = "calm"  # the target's real-time run
PINNED_CPUS = "0"  # both controllers on one core, as on an onboard computer


SQP_RTI = [f"{v}.solver=sqp_rti" for v in VEHICLES]
RTI_RATE_FACTOR = 4  # the pinned real-time run of sqp_rti: both controllers at four times their rates


def _rti_realtime_overrides(scenario: str) -> list[str]:
    """sqp_rti at RTI_RATE_FACTOR times the control rates, the plant's step dividing the shorter period."""
    cfg = config.load(scenario)
    tick = 1.0 / (RTI_RATE_FACTOR * cfg["uav"]["control_rate"])
    step = tick / np.ceil(tick / cfg["sim"]["step"] - 1e-9)
    return [*SQP_RTI, *(f"{v}.control_rate={RTI_RATE_FACTOR * cfg[v]['control_rate']:g}" for v in VEHICLES),
            f"sim.step={step:.9g}"]


def _pinned_realtime_run(run_dir: Path, overrides: list[str]) -> dict:
    """`landing run --realtime` of Calm with both controllers pinned to one core; its periods, or why it failed."""
    shown = "".join(f" --set {o}" for o in overrides if o in SQP_RTI or "control_rate" in o or "sim.step" in o)
    entry = {"command": f"landing run --scenario {REALTIME_SCENARIO} --realtime --controller-cpus {PINNED_CPUS}{shown}",
             "run": str(run_dir)}
    print(f"landing bench: {entry['command']}", file=sys.stderr)
    try:
        s, _, _ = launch.run(REALTIME_SCENARIO, overrides, run_dir, realtime=True, controller_cpus=PINNED_CPUS,
                             figures=False)
    except (launch.LaunchError, config.ConfigError) as exc:  # e.g. no taskset here
        return {**entry, "failure": str(exc)}
    return {**entry, "outcome": s["outcome"],
            "controllers": {v: {k: s["controllers"][v][k] for k in PERIODS} for v in VEHICLES}}


def budget_label(scenario: str, budget: int) -> str:
    return f"{scenario}, budget {budget} iterations"


def run_bench(command: str, scenarios: list[str], horizons: list[int], out: Path, replays: list[str],
              realtime: bool, budget: int = 0, overrides: tuple[str, ...] = (),
              kkt_periods: int = rti_kkt.PERIODS_SAMPLED) -> dict:
    """The first scenario's horizon sweep, then its first horizon with MUMPS and with the wave map
    learned online; the other scenarios at the first horizon; then the pinned real-time run. Every run
    takes `overrides` (scenario keys) first."""

    def _overrides(n: int, record: bool) -> list[str]:
        return [*overrides, f"uav.horizon_steps={n}", f"usv.horizon_steps={n}",
                f"ocp.record_problems={'true' if record else 'false'}"]

    scenario, n = scenarios[0], horizons[0]
    results = {"command": command, "scenario": scenario, "scenarios": scenarios, "machine": provenance.machine(),
               "commit": provenance.commit(), "horizons": {}}
    for i, h in enumerate(horizons):
        recorded = replays if i == 0 else []
        results["horizons"][str(h)] = _bench_run(scenario, _overrides(h, bool(recorded)), out / f"N{h}", recorded,
                                                 f"N = {h}")
    mumps = [f"{v}.ipopt.linear_solver=mumps" for v in VEHICLES]
    results["mumps"] = _bench_run(scenario, [*_overrides(n, False), *mumps], out / f"N{n}_mumps", [],
                                  f"N = {n}, linear_solver = mumps")
    results["learned_map"] = _bench_run(scenario, [*_overrides(n, bool(replays)), "wave_map=learned"],
                                        out / f"N{n}_learned", replays, f"N = {n}, wave_map = learned")
    # the comparison for cpp/blas: a preloaded library of the same soname meets libipopt's need
    results["openblas"] = _bench_run(scenario, _overrides(n, False), out / f"N{n}_openblas", [],
                                     f"N = {n}, the wheel's OpenBLAS", {"LD_PRELOAD": str(WHEEL_OPENBLAS)})
    for key in ("mumps", "learned_map", "openblas"):
        results[key]["horizon_steps"] = n
    results["more_scenarios"] = {s: {**_bench_run(s, _overrides(n, False), out / f"{Path(s).stem}_N{n}", [], f"N = {n}"),
                                     "horizon_steps": n} for s in scenarios[1:]}
    # every scenario once more with the per-period iteration budget, both controllers
    limit = [f"{v}.realtime.max_iterations={budget}" for v in VEHICLES]
    results["budget"] = {budget_label(s, budget): {
        **_bench_run(s, [*_overrides(n, False), *limit], out / f"{Path(s).stem}_N{n}_budget{budget}", [],
                     f"N = {n}, {budget} iterations a warm solve"), "horizon_steps": n}
        for s in (scenarios if budget else [])}
    # sqp_rti: the first scenario's horizons, the other scenarios at the first; at the first horizon
    # nlpsol solves every problem an iteration stepped on to convergence, as the reference of where it got
    rti = {f"{scenario}, N = {h}": (scenario, h) for h in horizons} | {f"{s}, N = {n}": (s, n) for s in scenarios[1:]}
    converged = ["baseline", KKT] if "baseline" in replays else []
    results["sqp_rti"] = {}
    for label, (s, h) in rti.items():
        compared = converged if (s, h) == (scenario, n) else []
        results["sqp_rti"][label] = {
            **_bench_run(s, [*_overrides(h, bool(compared)), *SQP_RTI], out / f"{Path(s).stem}_N{h}_rti", compared,
                         f"N = {h}, solver = sqp_rti", kkt_periods=kkt_periods), "scenario": s, "horizon_steps": h}
    results["realtime"] = _pinned_realtime_run(out / "realtime_pinned", list(overrides)) if realtime else None
    results["realtime_rti"] = (_pinned_realtime_run(out / "realtime_pinned_rti",
                                                    [*overrides, *_rti_realtime_overrides(REALTIME_SCENARIO)])
                               if realtime else None)
    return results


# (what, vehicle, horizon steps, metric of warm_ms, limit in ms): lockstep, each scenario
SPEED_TARGETS = (
    ("uav_mpc p99", "uav", 20, "p99", 2.0),
    ("uav_mpc max", "uav", 20, "max", 5.0),
    ("usv_mpc p99", "usv", 20, "p99", 3.0),
    ("uav_mpc p99", "uav", 100, "p99", 10.0),
)
RSS_TARGET_MB = 40.0
# (what, vehicle, horizon steps, phase, metric, limit in ms): sqp_rti, lockstep, the first scenario
RTI_TARGETS = (
    ("uav_mpc sqp_rti feedback median", "uav", 20, "feedback_ms", "median", 0.3),
    ("uav_mpc sqp_rti total p99", "uav", 20, "total_ms", "p99", 1.0),
    ("uav_mpc sqp_rti total max", "uav", 20, "total_ms", "max", 3.0),
    ("usv_mpc sqp_rti total p99", "usv", 20, "total_ms", "p99", 1.0),
    ("uav_mpc sqp_rti total p99", "uav", 100, "total_ms", "p99", 4.0),
)


def _lockstep_runs(results: dict) -> dict[tuple[str, int], dict]:
    """(scenario, horizon steps) -> its ordinary lockstep run."""
    runs = {(results["scenario"], int(n)): entry for n, entry in results["horizons"].items()}
    runs.update({(s, e["horizon_steps"]): e for s, e in results["more_scenarios"].items()})
    runs.update({(label, e["horizon_steps"]): e for label, e in results["budget"].items()})
    return runs


def _target(target: str, scenario: str, measured: float | None, limit: float, unit: str,
            missing: str = "not run", failed: bool = False) -> dict:
    """One row: met when measured <= limit; with nothing measured `missing`, missed if its run failed."""
    shown = missing if measured is None else f"{measured:.2f} {unit}" if unit != "periods" else f"{measured}"
    return {"target": f"{target} <= {limit:g} {unit}", "scenario": scenario, "measured": measured, "shown": shown,
            "met": (False if failed else None) if measured is None else bool(measured <= limit)}


def targets(results: dict) -> list[dict]:
    """The speed targets against the bench's metrics: speed and memory lockstep, deadlines in real time."""
    runs = _lockstep_runs(results)
    budgets = list(results["budget"])  # at the first horizon only
    rows = [_target(f"{what} at N = {n}", s, runs[(s, n)]["controllers"][v]["warm_ms"][metric] if (s, n) in runs
                    else None, limit, "ms")
            for what, v, n, metric, limit in SPEED_TARGETS
            for s in [*results["scenarios"], *(b for b in budgets if (b, n) in runs)]]
    lockstep = [*runs.values(), results["mumps"], results["learned_map"], *results.get("sqp_rti", {}).values()]
    for v in VEHICLES:
        peak = max(e["controllers"][v]["peak_rss_mb"] for e in lockstep)
        rows.append(_target(f"{v}_mpc peak resident memory", "every lockstep run", peak, RSS_TARGET_MB, "MB"))
    rti = {(e["scenario"], e["horizon_steps"]): e for e in results.get("sqp_rti", {}).values()}
    for what, v, n, phase, metric, limit in RTI_TARGETS:
        entry = rti.get((results["scenario"], n))
        measured = entry["controllers"][v].get("rti", {}).get(phase, {}).get(metric) if entry else None
        rows.append(_target(f"{what} at N = {n}", results["scenario"], measured, limit, "ms"))
    for key, what in (("realtime", ""), ("realtime_rti", f", sqp_rti at {RTI_RATE_FACTOR}x the control rates")):
        realtime = results.get(key)
        missing = "not run (--no-realtime)" if realtime is None else f"run failed: {realtime.get('failure')}"
        for v in VEHICLES:
            misses = realtime["controllers"][v]["deadline_misses"] if realtime and "controllers" in realtime else None
            rows.append(_target(f"{v}_mpc deadline misses", f"{REALTIME_SCENARIO}, real time, controllers on core 0{what}",
                                misses, 0, "periods", missing, failed=bool(realtime and "failure" in realtime)))
    return rows


def target_table(results: dict) -> list[str]:
    """The targets table: target, where it was measured, measured value, met / missed."""
    commands = [r["command"] for r in (results["realtime"], results.get("realtime_rti")) if r]
    lines = ["Speed targets, lockstep" + "".join(f", and `{c}`" for c in commands) + ":", "",
             "| target | run | measured | |", "|---|---|---|---|"]
    for row in targets(results):
        verdict = {True: "met", False: "**missed**", None: "-"}[row["met"]]
        lines.append(f"| {row['target']} | {row['scenario']} | {row['shown']} | {verdict} |")
    return [*lines, ""]


def _percent(share: float | None) -> float | None:
    return None if share is None else 100.0 * share


def _cell(v, fmt="{:.2f}") -> str:
    return "-" if v is None else fmt.format(v)


REPLAY_LABELS = {"baseline": "nlpsol baseline", "fatrop": "FATROP reference"}


def _replay_rows(name: str, v: str, b: dict, w: dict, mumps_w: dict | None) -> list[str]:
    """The rows of one replay of controller `v`'s problems: its speed, the ratios to the controller and the
    difference of their first inputs; with the controller's MUMPS run on the same problems, that ratio too."""
    bw, du, dj = b["warm_ms"], b["u0_difference"] or {}, b["objective_difference"] or {}
    label = REPLAY_LABELS[name]
    rows = [f"| {label} ({v}) | {b['solves']} ({b['failures']} failed) | {_cell(b['cold_ms'])} | {_cell(bw['median'])} | "
            f"{_cell(bw['p95'])} | {_cell(bw['p99'])} | {_cell(bw['max'])} | "
            f"{_cell(b['iterations']['median'], '{:.0f}')}/{_cell(b['iterations']['max'], '{}')} | - | - | - |",
            f"| ratio {label} / {v}_mpc | | | {bw['median'] / w['median']:.2f}x | | {bw['p99'] / w['p99']:.2f}x | | "
            f"abs u_0 difference median {_cell(du.get('median'), '{:.1e}')}, max {_cell(du.get('max'), '{:.1e}')}; "
            f"objective relative to {v}_mpc's min {_cell(dj.get('min'), '{:.0e}')}, median "
            f"{_cell(dj.get('median'), '{:.0e}')}, max {_cell(dj.get('max'), '{:.0e}')} | | | |"]
    if mumps_w:
        rows.append(f"| ratio {label} / {v}_mpc with MUMPS | | | {bw['median'] / mumps_w['median']:.2f}x | | "
                    f"{bw['p99'] / mumps_w['p99']:.2f}x | | | | | |")
    return rows


def _run_table(title: str, entry: dict, mumps: dict | None) -> list[str]:
    """One run's table: each controller, then the replays of its problems."""
    lines = [f"{title}: {entry['sim_time_s']:.1f} s simulated in {entry['wall_time_s']:.1f} s of wall time"
             f" (outcome: {entry['outcome']})", "",
             "| controller | solves | cold ms | median ms | p95 ms | p99 ms | max ms | iterations median/max |"
             " in generated code | over period | peak RSS MB |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for v, c in entry["controllers"].items():
        w = c["warm_ms"]
        lines.append(f"| {v}_mpc | {c['solves']} | {_cell(c['cold_ms'])} | {_cell(w['median'])} | {_cell(w['p95'])} | "
                     f"{_cell(w['p99'])} | {_cell(w['max'])} | {_cell(c['iterations']['median'], '{:.0f}')}/"
                     f"{_cell(c['iterations']['max'], '{}')} | {_cell(_percent(c['eval_share']), '{:.0f}')} % |"
                     f" {c['over_period']} of {c['period_ms']:.0f} ms | {c['peak_rss_mb']:.0f} |")
        for name in REPLAYS:
            if c.get(name, {}).get("solves"):
                lines += _replay_rows(name, v, c[name], w, mumps["controllers"][v]["warm_ms"] if mumps else None)
    return [*lines, ""]


def tables(results: dict) -> str:
    """The bench's results page (bench.md): its stamp, the targets, then a table per run."""
    m = results["machine"]
    lines = [f"Measured by `{results['command']}` at commit {results['commit']}, on {m['cores']} x {m['cpu']}: each run "
             "lockstep, the controllers, simulator and logger sharing the cores; the nlpsol baseline and the FATROP "
             "reference afterwards, alone in the bench's process.", "", *target_table(results)]
    scenario, mumps, learned = results["scenario"], results["mumps"], results["learned_map"]
    first = str(mumps["horizon_steps"])
    for n, entry in results["horizons"].items():
        # the first horizon's problems, solved by the controllers with MUMPS too
        lines += _run_table(f"{scenario}, N = {n}, wave_map = {entry['wave_map']}", entry, mumps if n == first else None)
    lines += _run_table(f"{scenario}, N = {first}, linear_solver = mumps (the controllers with Ipopt's own MUMPS)",
                        mumps, None)
    lines += _run_table(f"{scenario}, N = {first}, wave_map = learned", learned, None)
    lines += _run_table(f"{scenario}, N = {first}, the controllers on the casadi wheel's OpenBLAS (preloaded) "
                        "instead of the reference BLAS of cpp/blas: the comparison for its memory and speed",
                        results["openblas"], None)
    for s, entry in results["more_scenarios"].items():
        lines += _run_table(f"{s}, N = {entry['horizon_steps']}, wave_map = {entry['wave_map']}", entry, None)
    for label, entry in results["budget"].items():
        lines += _run_table(f"{label} a warm solve (`realtime.max_iterations`), N = {entry['horizon_steps']}",
                            entry, None)
    if results.get("sqp_rti"):
        lines += rti_table(results)
    return "\n".join(lines)


def _ipopt_run(results: dict, scenario: str, n: int) -> dict | None:
    """The ordinary (Ipopt) lockstep run of `scenario` at N = n."""
    return _lockstep_runs(results).get((scenario, n))


def rti_table(results: dict) -> list[str]:
    """solver = sqp_rti: per run and controller its phases, their sum, HPIPM's iterations, and the ratios
    of Ipopt's warm solves (the run of the same scenario and N) and of the FATROP reference (the first
    horizon's replay of the recorded problems) to its total."""
    lines = ["solver = sqp_rti (acados's SQP real-time iteration, the first from the cold guess; the plan after a "
             "failed step from one cold Ipopt solve, counted under Ipopt solves):", "",
             "| run | controller | RTI steps (Ipopt solves) | preparation median/p99 ms | feedback median/p99 ms | "
             "total median/p99/max ms | QP iterations median/max | Ipopt / sqp_rti median, p99 | "
             "FATROP / sqp_rti median, p99 |", "|---|---|---|---|---|---|---|---|---|"]
    differences = []
    first = str(results["mumps"]["horizon_steps"])
    for label, entry in results["sqp_rti"].items():
        ipopt = _ipopt_run(results, entry["scenario"], entry["horizon_steps"])
        for v, c in entry["controllers"].items():
            r = c.get("rti")
            if not r:
                lines.append(f"| {label} | {v}_mpc | 0 ({c['solves']}) | - | - | - | - | - | - |")
                continue
            p, f, t = r["preparation_ms"], r["feedback_ms"], r["total_ms"]
            w = ipopt["controllers"][v]["warm_ms"] if ipopt else None
            fatrop = (results["horizons"][first]["controllers"][v].get("fatrop", {})
                      if entry["scenario"] == results["scenario"] and str(entry["horizon_steps"]) == first else {})
            fw = fatrop.get("warm_ms") if fatrop.get("solves") else None
            ratio = (lambda x: f"{x['median'] / t['median']:.1f}x, {x['p99'] / t['p99']:.1f}x" if x else "-")
            lines.append(f"| {label} | {v}_mpc | {r['steps']} ({r['ipopt_solves']}) | {_cell(p['median'], '{:.3f}')}/"
                         f"{_cell(p['p99'], '{:.3f}')} | {_cell(f['median'], '{:.3f}')}/{_cell(f['p99'], '{:.3f}')} | "
                         f"{_cell(t['median'], '{:.3f}')}/{_cell(t['p99'], '{:.3f}')}/{_cell(t['max'], '{:.3f}')} | "
                         f"{r['qp_iterations']['median']:.0f}/{r['qp_iterations']['max']} | {ratio(w)} | {ratio(fw)} |")
            b = c.get("baseline", {})
            if b.get("solves"):
                du, dj = b["u0_difference"] or {}, b["objective_difference"] or {}
                differences.append(
                    f"| {label} | {v}_mpc | {b['solves']} ({b['failures']} failed) | {_cell(du.get('median'), '{:.1e}')} | "
                    f"{_cell(du.get('max'), '{:.1e}')} | {_cell(dj.get('median'), '{:.1e}')} | "
                    f"{_cell(dj.get('min'), '{:.1e}')} .. {_cell(dj.get('max'), '{:.1e}')} |")
    kkt = [rti_kkt.kkt_row(label, v, c[KKT]) for label, entry in results["sqp_rti"].items()
           for v, c in entry["controllers"].items() if c.get(KKT, {}).get("periods")]
    if kkt:
        lines += ["", "How near a KKT point each period ends (landing.analysis.rti_kkt): over evenly spaced periods of "
                  "the iteration, the NLP's KKT residual (the largest of stationarity, complementarity and violation, "
                  "at the multipliers that fit the point best) at the plan it started from, at its end, and at the end "
                  f"of {rti_kkt.IPOPT_ITERATIONS} warm Ipopt iterations from the same start (its multipliers from "
                  "zero: the record holds none); median / p90 / max:", "",
                  "| run | controller | periods | residual at start | after the iteration | after Ipopt's "
                  f"{rti_kkt.IPOPT_ITERATIONS} | iteration / start | periods where the iteration ends at or below "
                  "Ipopt |", "|---|---|---|---|---|---|---|---|", *kkt]
    if differences:
        lines += ["", "Where one real-time iteration got against a converged solve of the same problem: every problem "
                  "an iteration stepped on (its state, parameters and starting plan), solved again by nlpsol Ipopt "
                  "from that plan to the scenario's tol; the difference of the iteration's first input and, "
                  "relative, of its objective ((converged - iteration) / max(1, |iteration|): below 0 where the "
                  "iteration's plan costs more):", "",
                  "| run | controller | problems (nlpsol failed) | abs u_0 difference median | max | "
                  "objective difference median | min .. max |", "|---|---|---|---|---|---|---|", *differences]
    return [*lines, ""]


def horizon_plot(results: dict, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    ns = [int(n) for n in results["horizons"]]
    for v, colour in zip(VEHICLES, (plots.UAV_COLOUR, plots.USV_COLOUR)):
        for key, style in (("median", "o-"), ("p99", "s--")):
            ax.plot(ns, [results["horizons"][str(n)]["controllers"][v]["warm_ms"][key] for n in ns], style,
                    color=colour, label=f"{v}_mpc {key}")
    period = results["horizons"][str(ns[0])]["controllers"]["uav"]["period_ms"]
    ax.axhline(period, color="tab:gray", lw=0.8, label=f"multirotor period ({period:.0f} ms)")
    ax.set(xlabel="horizon steps N (same look-ahead)", ylabel="warm solve time (ms)", yscale="log",
           title=f"Solve time against the horizon ({results['scenario']}, lockstep)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    plots.save(fig, path)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--scenario", help="one scenario name or file, alone")
    which.add_argument("--scenarios", nargs="+", default=["calm", "cooperative"], metavar="NAME",
                       help="scenarios: the first with the horizon sweep, the others at the first horizon only "
                            "(default: calm cooperative)")
    parser.add_argument("--horizon-steps", type=int, nargs="+", default=[20, 50, 100], metavar="N",
                        help="horizons to run, the first with the baseline and FATROP (default: 20 50 100)")
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "bench", help="output folder")
    parser.add_argument("--no-baseline", action="store_true", help="skip the nlpsol baseline")
    parser.add_argument("--no-fatrop", action="store_true", help="skip the FATROP reference")
    parser.add_argument("--no-realtime", action="store_true", help=f"skip the pinned real-time {REALTIME_SCENARIO} run")
    parser.add_argument("--budget", type=int, default=2, metavar="ITERATIONS",
                        help="run every scenario once more at the first horizon with this per-period iteration "
                             "budget (realtime.max_iterations) for both controllers; 0 skips it (default: 2)")
    parser.add_argument("--kkt-periods", type=int, default=rti_kkt.PERIODS_SAMPLED, metavar="N",
                        help="sqp_rti periods whose KKT residual is set against Ipopt's, evenly spaced over the "
                             f"baseline's run (default: {rti_kkt.PERIODS_SAMPLED}; with the baseline only)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key in every run, as landing run --set does, e.g. "
                             "--set sim.duration=5 for a short bench (repeatable)")


def _command(args: argparse.Namespace) -> str:
    """The command line of the page's stamp, without --out."""
    which = f"--scenario {args.scenario}" if args.scenario else f"--scenarios {' '.join(args.scenarios)}"
    flags = [f for f in ("--no-baseline", "--no-fatrop", "--no-realtime") if getattr(args, f[2:].replace("-", "_"))]
    return " ".join(["landing bench", which, "--horizon-steps", *map(str, args.horizon_steps), "--budget",
                     str(args.budget), "--kkt-periods", str(args.kkt_periods), *flags, *(f"--set {o}" for o in args.set)])


def main(args: argparse.Namespace) -> int:
    if any(n < 1 for n in args.horizon_steps):
        print("landing bench: --horizon-steps must be positive", file=sys.stderr)
        return 2
    if args.budget < 0:
        print("landing bench: --budget must be 0 (none) or more", file=sys.stderr)
        return 2
    if args.kkt_periods < 1:
        print("landing bench: --kkt-periods must be positive", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    scenarios = [args.scenario] if args.scenario else args.scenarios
    replays = [name for name, skip in (("baseline", args.no_baseline), ("fatrop", args.no_fatrop)) if not skip]
    results, status = launch.guarded("bench", lambda: run_bench(_command(args), scenarios, args.horizon_steps,
                                                                args.out, replays, not args.no_realtime, args.budget,
                                                                tuple(args.set), args.kkt_periods))
    if results is None:
        return status
    (args.out / "bench.json").write_text(json.dumps(results, indent=2) + "\n")
    horizon_plot(results, args.out / "horizon.png")
    page = tables(results)
    (args.out / "bench.md").write_text(page + "\n")
    print(page)
    print(f"bench.json, bench.md and horizon.png in {args.out}")
    return 0
