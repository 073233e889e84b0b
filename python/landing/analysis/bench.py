"""Closed-loop speed of the controllers against CasADi's own Ipopt interface.

    landing bench [--scenario calm] [--horizon-steps 20 50 100] [--out DIR] [--no-baseline]

Each horizon N (over the scenario's fixed look-ahead, both vehicles) is one
ordinary lockstep `landing run`, and the first N runs once more with the wave
map learned online (wave_map = learned), reported as its own row. For each controller the bench reports its
solves, the cold first solve, the median, p95, p99 and max of the warm solves,
Ipopt's iterations, the share of the solve time spent in the generated
functions (the rest is Ipopt's own work, the linear solver above all), the
solves longer than the control period (what real time would miss), the peak
resident memory of the process, and the run's wall time.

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
show the C++ port's share and the linear solver's apart. The ratio baseline /
controller is printed for the median and the p99, and the difference of the
first inputs (median and max) shows both solve the same problem. Figures
only: nothing here asserts a time.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np

from landing import config, paths, provenance  # plots selects the Agg backend
from landing.run import launch
from landing.bus import logs
from landing.analysis import plots
from landing.run.summary import SOLVING, percentiles
from landing.ocp import get_definition
from landing.ocp.nlp import build_nlp
import matplotlib.pyplot as plt  # noqa: E402,I001

VEHICLES = ("uav", "usv")


SPEED_PERCENTILES = {"median": 50, "p95": 95, "p99": 99, "max": 100}


def speed_figures(status: logs.Series, period_s: float) -> dict:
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
    }


class _Baseline:
    """nlpsol('ipopt') of one vehicle's OCP, one solver per number of samples, sample group and start (cold, warm)."""

    def __init__(self, vehicle: str, horizon: int, options: dict):
        self.definition = get_definition(vehicle)
        self.horizon = horizon
        self.options = {k: v for k, v in options.items() if k != "max_wall_time"}  # lockstep: no wall cap
        self._solvers: dict[tuple[int, str, bool], tuple] = {}

    def _solver(self, n_samples: int, sample_group: str, warm: bool) -> tuple:
        """(solver, nlp, new): `new` the first time this solver is asked for."""
        key = (n_samples, sample_group, warm)
        new = key not in self._solvers
        if new:
            nlp = build_nlp(self.definition, self.horizon, n_samples, sample_group)
            ipopt = {**self.options, "linear_solver": "mumps", "sb": "yes"}
            if warm:
                ipopt["warm_start_init_point"] = "yes"
            solver = ca.nlpsol("baseline", "ipopt", nlp.nlp(), {"ipopt": ipopt, "print_time": False})
            self._solvers[key] = (solver, nlp)
        return (*self._solvers[key], new)

    def solve(self, m) -> tuple[float, int, np.ndarray]:
        """(wall ms, iterations, u_0) of one recorded problem."""
        solver, nlp, new = self._solver(m.n_samples, m.sample_group, bool(m.warm))
        parameters = np.concatenate([m.p, m.x_init, m.stage_params, m.sample_times, m.sample_weights])
        args = {"x0": m.w_start, "p": parameters, "lbx": m.w_lower, "ubx": m.w_upper, "lbg": nlp.lbg, "ubg": nlp.ubg}
        if m.warm:
            args["lam_x0"] = np.array(m.z_upper_start) - np.array(m.z_lower_start)
            args["lam_g0"] = m.lambda_start
        if new:
            solver(**args)  # untimed: the first call of an nlpsol object allocates its workspace
        start = time.perf_counter()
        solution = solver(**args)
        wall_ms = (time.perf_counter() - start) * 1000.0
        w = np.array(solution["x"]).ravel()
        u0 = w[nlp.input_slice(0)]
        return wall_ms, int(solver.stats()["iter_count"]), u0


def baseline_figures(log: logs.RunLog, vehicle: str, cfg: dict) -> dict:
    """Solve every recorded problem of `vehicle` again with nlpsol; compare with the controller's."""
    problems = log.messages(f"{vehicle.upper()}_PROBLEM")
    if not problems:
        return {"solves": 0}
    baseline = _Baseline(vehicle, cfg[vehicle]["horizon_steps"], cfg[vehicle]["ipopt"])
    status = log[f"{vehicle.upper()}_STATUS"]
    applied = {m.state_utime: m.predicted_inputs[0] for m in status.messages if m.n_inputs}
    ms, iterations, du = [], [], []
    for m in problems:
        wall, it, u0 = baseline.solve(m)
        ms.append(wall)
        iterations.append(it)
        if m.utime in applied:
            du.append(float(np.max(np.abs(u0 - np.array(applied[m.utime])))))
    ms = np.array(ms)
    return {"solves": len(problems), "cold_ms": float(ms[0]), "warm_ms": percentiles(ms[1:], SPEED_PERCENTILES),
            "iterations": {"median": float(np.median(iterations[1:])), "max": int(max(iterations[1:]))},
            "u0_difference": {"median": float(np.median(du)), "max": float(np.max(du))} if du else None}


def _overrides(n: int, record: bool) -> list[str]:
    return [f"uav.horizon_steps={n}", f"usv.horizon_steps={n}", f"ocp.record_problems={'true' if record else 'false'}"]


def _bench_run(scenario: str, overrides: list[str], run_dir: Path, record: bool, what: str) -> dict:
    """One lockstep run and the figures of both controllers (with the baseline if `record`)."""
    print(f"landing bench: {scenario}, {what}{' (recording problems for the baseline)' if record else ''}",
          file=sys.stderr)
    summary, run_dir, log = launch.run(scenario, overrides, run_dir, realtime=False)
    cfg = config.load(str(run_dir / "scenario.json"))
    entry = {"run": str(run_dir), "wall_time_s": summary["wall_time"], "sim_time_s": summary["sim_time"],
             "outcome": summary["outcome"], "wave_map": cfg["wave_map"], "controllers": {}}
    for v in VEHICLES:
        entry["controllers"][v] = speed_figures(log[f"{v.upper()}_STATUS"], 1.0 / cfg[v]["control_rate"])
        if record:
            entry["controllers"][v]["baseline"] = baseline_figures(log, v, cfg)
    return entry


def run_bench(scenario: str, horizons: list[int], out: Path, baseline: bool) -> dict:
    """The horizon sweep, then the first horizon again with the wave map learned online."""
    results = {"scenario": scenario, "machine": provenance.machine(), "commit": provenance.commit(), "horizons": {}}
    for i, n in enumerate(horizons):
        results["horizons"][str(n)] = _bench_run(scenario, _overrides(n, baseline and i == 0), out / f"N{n}",
                                                 baseline and i == 0, f"N = {n}")
    n = horizons[0]
    mumps = [f"{v}.ipopt.linear_solver=mumps" for v in VEHICLES]
    results["mumps"] = _bench_run(scenario, [*_overrides(n, False), *mumps], out / f"N{n}_mumps", False,
                                  f"N = {n}, linear_solver = mumps")
    results["mumps"]["horizon_steps"] = n
    results["learned_map"] = _bench_run(scenario, [*_overrides(n, baseline), "wave_map=learned"],
                                        out / f"N{n}_learned", baseline, f"N = {n}, wave_map = learned")
    results["learned_map"]["horizon_steps"] = n
    return results


def _percent(share: float | None) -> float | None:
    return None if share is None else 100.0 * share


def _cell(v, fmt="{:.2f}") -> str:
    return "-" if v is None else fmt.format(v)


def tables(results: dict) -> str:
    """The bench's results page (bench.md): its stamp, then a table per run."""
    m = results["machine"]
    lines = [f"Measured by `landing bench --scenario {results['scenario']}` at commit {results['commit']}, on "
             f"{m['cores']} x {m['cpu']}: each run lockstep, the controllers, simulator and logger sharing the cores; "
             "the nlpsol baseline afterwards, alone in the bench's process.", ""]
    runs = [(f"N = {n}, wave_map = {entry['wave_map']}", entry) for n, entry in results["horizons"].items()]
    mumps, learned = results["mumps"], results["learned_map"]
    runs.append((f"N = {mumps['horizon_steps']}, linear_solver = mumps (the controllers with Ipopt's own MUMPS)", mumps))
    runs.append((f"N = {learned['horizon_steps']}, wave_map = learned", learned))
    for title, entry in runs:
        lines += [f"{title}: {entry['sim_time_s']:.1f} s simulated in {entry['wall_time_s']:.1f} s of wall time"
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
            b = c.get("baseline")
            if b and b["solves"]:
                bw = b["warm_ms"]
                lines.append(f"| nlpsol baseline ({v}) | {b['solves']} | {_cell(b['cold_ms'])} | {_cell(bw['median'])} | "
                             f"{_cell(bw['p95'])} | {_cell(bw['p99'])} | {_cell(bw['max'])} | "
                             f"{_cell(b['iterations']['median'], '{:.0f}')}/{b['iterations']['max']} | - | - | - |")
                du = b["u0_difference"] or {}
                lines.append(f"| ratio baseline / {v}_mpc | | | {bw['median'] / w['median']:.2f}x | | "
                             f"{bw['p99'] / w['p99']:.2f}x | | abs u_0 difference median {_cell(du.get('median'), '{:.1e}')}, "
                             f"max {_cell(du.get('max'), '{:.1e}')} | | | |")
                if entry is results["horizons"][str(mumps["horizon_steps"])]:  # the same problems, MUMPS in C++
                    mw = mumps["controllers"][v]["warm_ms"]
                    lines.append(f"| ratio baseline / {v}_mpc with MUMPS | | | {bw['median'] / mw['median']:.2f}x | | "
                                 f"{bw['p99'] / mw['p99']:.2f}x | | | | | |")
        lines.append("")
    return "\n".join(lines)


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
    parser.add_argument("--scenario", default="calm", help="scenario name or file (default: calm)")
    parser.add_argument("--horizon-steps", type=int, nargs="+", default=[20, 50, 100], metavar="N",
                        help="horizons to run, the first with the baseline (default: 20 50 100)")
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "bench", help="output folder")
    parser.add_argument("--no-baseline", action="store_true", help="skip the nlpsol baseline")


def main(args: argparse.Namespace) -> int:
    if any(n < 1 for n in args.horizon_steps):
        print("landing bench: --horizon-steps must be positive", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    results, status = launch.guarded("bench", lambda: run_bench(args.scenario, args.horizon_steps, args.out,
                                                                not args.no_baseline))
    if results is None:
        return status
    (args.out / "bench.json").write_text(json.dumps(results, indent=2) + "\n")
    horizon_plot(results, args.out / "horizon.png")
    page = tables(results)
    (args.out / "bench.md").write_text(page + "\n")
    print(page)
    print(f"bench.json, bench.md and horizon.png in {args.out}")
    return 0
