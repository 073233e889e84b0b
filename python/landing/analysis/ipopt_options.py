"""Ipopt's options measured against the scenario's own: which bring the controllers nearer their
speed targets (landing.analysis.bench.SPEED_TARGETS).

    python -m landing.analysis.ipopt_options [--scenarios calm cooperative] [--rounds 3] [--repeats 2] [--out DIR]

For each scenario, one lockstep run records every problem both controllers solve with Ipopt's
start point (`ocp.record_problems`). Every option variant then solves those very problems again
with `ocp_tool replay` (landing.ocp.replay: one solver per vehicle, the problems in order, each
from its recorded start), the variants in turn `--rounds` times so that the machine's drift falls
on all alike; each problem is solved twice a round and the second solve is timed. The metrics:
Ipopt's iterations, the per-solve time (median over problems, the median of the rounds and their
spread), failures, and how far u_0 moves from the defaults' on the same problem. A solve stopped
after 0 iterations gives the fixed cost of a solve. Then the closed loop: each variant in
`landing run` `--repeats` times, in turn, with the solve statistics of both controllers and the
run's outcome and touchdown, compared with the defaults' run of the same repeat.

Whether `hessian_constant` may be used: the Lagrangian Hessian of each OCP at two recorded start
points, with the same multipliers. Metrics only: nothing here asserts a time. Writes
ipopt_options.json and ipopt_options.md (stamped with the commit and the machine) into --out.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from landing import config, paths, provenance
from landing.analysis.bench import VEHICLES, speed_metrics
from landing.ocp import replay
from landing.ocp.nlp import run_ocp_tool
from landing.run import launch
from landing.run.summary import percentiles

# Each variant's options over the scenario's, for both vehicles. mehrotra_algorithm needs mu_strategy adaptive and
# accept_every_trial_step yes (Ipopt refuses every solve otherwise, the scenario setting both).
VARIANTS: dict[str, dict] = {
    "defaults": {},
    "nlp_scaling_method none": {"nlp_scaling_method": "none"},
    "fixed_variable_treatment make_parameter_nodual": {"fixed_variable_treatment": "make_parameter_nodual"},
    "fixed_variable_treatment make_constraint": {"fixed_variable_treatment": "make_constraint"},
    "fixed_variable_treatment relax_bounds": {"fixed_variable_treatment": "relax_bounds"},
    "bound_relax_factor 0": {"bound_relax_factor": 0.0},
    "mehrotra_algorithm yes (mu_strategy adaptive, accept_every_trial_step yes)": {
        "mehrotra_algorithm": "yes", "mu_strategy": "adaptive", "accept_every_trial_step": "yes"},
    "accept_every_trial_step yes": {"accept_every_trial_step": "yes"},
}
FIXED_COST = ("defaults", "nlp_scaling_method none")  # also replayed with max_iter 0
MS_PERCENTILES = {"median": 50, "p99": 99, "max": 100}
TOUCHDOWN_KEYS = ("x", "v_rel_z", "v_rel_xy", "deck_tilt_deg", "edge_margin")
TIMED_SOLVES = 1  # per problem and round, after the solve that gives its result


def _rotated(names: list[str], r: int) -> list[str]:
    return names[r % len(names):] + names[:r % len(names)]


def _replayed(rounds: list[dict], reference: dict | None) -> dict:
    """One variant's metrics on one vehicle's problems from its rounds of replays."""
    first = rounds[0]
    per_round = [percentiles(np.array(r["solve_time_us"]) / 1000.0, MS_PERCENTILES) for r in rounds]
    ms = {k: {"median": float(np.median([p[k] for p in per_round])), "spread": [min(p[k] for p in per_round),
                                                                              max(p[k] for p in per_round)]}
          for k in MS_PERCENTILES}
    du = None if reference is None else float(np.max(np.abs(first["u0"] - reference["u0"])))
    return {"problems": int(first["iterations"].size), "iterations": {"median": float(np.median(first["iterations"])),
                                                                     "max": int(first["iterations"].max())},
            "ms": ms, "failures": int(first["failures"][0]), "u0_max_difference": du}


def recorded_metrics(log, cfg: dict, rounds: int, folder: Path) -> dict:
    """Every variant (and the fixed cost) on every recorded problem of both vehicles."""
    jobs = dict(VARIANTS)
    jobs.update({f"{name}, max_iter 0": {**VARIANTS[name], "max_iter": 0} for name in FIXED_COST})
    files = {(name, v): replay.write_problems(log.messages(f"{v.upper()}_PROBLEM"), {**cfg[v]["ipopt"], **options},
                                              folder / name / v, TIMED_SOLVES)
             for name, options in jobs.items() for v in VEHICLES}
    runs: dict[tuple[str, str], list[dict]] = {key: [] for key in files}
    for r in range(rounds):
        for name in _rotated(list(jobs), r):
            print(f"ipopt_options: replaying {name}, round {r + 1} of {rounds}", file=sys.stderr)
            for v in VEHICLES:
                runs[(name, v)].append(replay.replay(files[(name, v)]))
    return {name: {v: _replayed(runs[(name, v)], runs[("defaults", v)][0] if name in VARIANTS else None)
                   for v in VEHICLES} for name in jobs}


def hessian_change(log, cfg: dict, folder: Path) -> dict:
    """max |H(w_b) - H(w_a)| / max |H(w_a)|: a problem's Lagrangian Hessian at its start w_a and a later start w_b."""
    change = {}
    for v in VEHICLES:
        problems = log.messages(f"{v.upper()}_PROBLEM")
        a, b = problems[1], problems[len(problems) // 2]
        hess = []
        for w in (a.w_start, b.w_start):
            path = folder / f"hessian_{v}.txt"
            path.write_text(replay.instance(a, cfg[v]["ipopt"]).to_text(point=w, obj_factor=1.0,
                                                                        **{"lambda": a.lambda_start}))
            hess.append(run_ocp_tool("eval", path)["hess_values"])
        change[v] = float(np.max(np.abs(hess[1] - hess[0])) / np.max(np.abs(hess[0])))
    return change


def _closed_entry(summary: dict, log, cfg: dict) -> dict:
    entry = {"outcome": summary["outcome"], "t_touchdown": summary["t_touchdown"],
             "touchdown": {k: summary["touchdown"][k] for k in TOUCHDOWN_KEYS} if summary["touchdown"] else None,
             "wall_time_s": summary["wall_time"], "controllers": {}}
    for v in VEHICLES:
        speed = speed_metrics(log[f"{v.upper()}_STATUS"], 1.0 / cfg[v]["control_rate"])
        entry["controllers"][v] = {"solves": speed["solves"], "iterations": speed["iterations"],
                                   "ms": {k: speed["warm_ms"][k] for k in ("median", "p99", "max")},
                                   "failures": summary["controllers"][v]["failures"]}
    return entry


def closed_loop(scenario: str, repeats: int, out: Path) -> dict:
    """Every variant in a lockstep run, `repeats` times in turn."""
    runs: dict[str, list[dict]] = {name: [] for name in VARIANTS}
    for r in range(repeats):
        for name in _rotated(list(VARIANTS), r):
            print(f"ipopt_options: {scenario}, {name}, closed loop {r + 1} of {repeats}", file=sys.stderr)
            overrides = [f"{v}.ipopt.{k}={value}" for v in VEHICLES for k, value in VARIANTS[name].items()]
            summary, run_dir, log = launch.run(scenario, overrides, out / f"{name.replace(' ', '_')}_{r + 1}",
                                               realtime=False, figures=False)
            runs[name].append(_closed_entry(summary, log, config.load(str(run_dir / "scenario.json"))))
    for name, entries in runs.items():
        for entry, reference in zip(entries, runs["defaults"]):
            entry["touchdown_difference"] = _touchdown_difference(entry, reference)
    return runs


def _touchdown_difference(entry: dict, reference: dict) -> float | None:
    """The largest difference of the touchdown's time and metrics from the reference run's; None if either has none."""
    if entry["touchdown"] is None or reference["touchdown"] is None:
        return None
    return max(abs(entry["t_touchdown"] - reference["t_touchdown"]),
               *(abs(entry["touchdown"][k] - reference["touchdown"][k]) for k in TOUCHDOWN_KEYS))


def measure(scenario: str, rounds: int, repeats: int, out: Path) -> dict:
    summary, run_dir, log = launch.run(scenario, ["ocp.record_problems=true"], out / scenario / "recorded",
                                       realtime=False, figures=False)
    cfg = config.load(str(run_dir / "scenario.json"))
    with tempfile.TemporaryDirectory() as folder:
        recorded = recorded_metrics(log, cfg, rounds, Path(folder))
        hessian = hessian_change(log, cfg, Path(folder))
    return {"recorded_outcome": summary["outcome"], "recorded": recorded, "hessian_change": hessian,
            "closed_loop": closed_loop(scenario, repeats, out / scenario / "closed_loop")}


def _ms(cell: dict) -> str:
    return f"{cell['median']:.2f} ({cell['spread'][0]:.2f}-{cell['spread'][1]:.2f})"


def _recorded_table(recorded: dict) -> list[str]:
    lines = ["| options | controller | problems | iterations median/max | median ms (rounds) | p99 ms | max ms | "
             "failures | u_0 max difference from the defaults' |", "|---|---|---|---|---|---|---|---|---|"]
    for name, per_vehicle in recorded.items():
        for v, c in per_vehicle.items():
            du = "-" if c["u0_max_difference"] is None else f"{c['u0_max_difference']:.2g}"
            iterations = f"{c['iterations']['median']:g}/{c['iterations']['max']}"
            ms = " | ".join(_ms(c["ms"][k]) for k in MS_PERCENTILES)
            lines.append(f"| {name} | {v}_mpc | {c['problems']} | {iterations} | {ms} | {c['failures']} | {du} |")
    return lines


def _closed_table(runs: dict) -> list[str]:
    lines = ["| options | run | outcome | touchdown t s, v_rel_z m/s | touchdown's difference from the defaults' | "
             + " | ".join(f"{v}_mpc iterations median/max | {v}_mpc ms median/p99/max | {v}_mpc failures"
                          for v in VEHICLES) + " |", "|---" * (5 + 3 * len(VEHICLES)) + "|"]
    for name, entries in runs.items():
        for r, e in enumerate(entries):
            td = "-" if e["touchdown"] is None else f"{e['t_touchdown']:.2f}, {e['touchdown']['v_rel_z']:.3f}"
            cells = []
            for v in VEHICLES:
                c = e["controllers"][v]
                cells += [f"{c['iterations']['median']:g}/{c['iterations']['max']}",
                          f"{c['ms']['median']:.2f}/{c['ms']['p99']:.2f}/{c['ms']['max']:.2f}", str(c["failures"])]
            diff = "-" if e["touchdown_difference"] is None else f"{e['touchdown_difference']:.2g}"
            lines.append(f"| {name} | {r + 1} | {e['outcome']} | {td} | {diff} | "
                         + " | ".join(cells) + " |")
    return lines


def page(results: dict) -> str:
    """ipopt_options.md: the stamp, then per scenario the recorded problems, the Hessian and the closed loop."""
    m = results["machine"]
    lines = [f"Measured by `{results['command']}` at commit {results['commit']}, on {m['cores']} x {m['cpu']}.", ""]
    for scenario, s in results["scenarios"].items():
        h = ", ".join(f"{v} {c:.2g}" for v, c in s["hessian_change"].items())
        lines += [f"## {scenario}", "",
                  f"The problems of one recorded run (outcome: {s['recorded_outcome']}), solved again by each variant "
                  f"({results['rounds']} rounds; ms: the median over the problems, the median of the rounds and "
                  "their range; `max_iter 0`: the fixed cost of a solve):", "", *_recorded_table(s["recorded"]), "",
                  f"`hessian_constant`: the Lagrangian Hessian at a later recorded start differs from the one at the "
                  f"first, relative to its largest entry, by {h}: it is not constant, so the option does not hold.", "",
                  f"Closed loop ({results['repeats']} lockstep runs per variant, in turn; ms and iterations of the "
                  "warm solves; the difference over the touchdown's time (s), position, speeds (m/s), tilt (deg) and "
                  "edge margin (m), from the defaults' run of the same repeat):", "",
                  *_closed_table(s["closed_loop"]), ""]
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenarios", nargs="+", default=["calm", "cooperative"], help="default: calm cooperative")
    parser.add_argument("--rounds", type=int, default=3, help="replays of every variant, in turn (default: 3)")
    parser.add_argument("--repeats", type=int, default=2, help="closed-loop runs of every variant (default: 2)")
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "ipopt_options", help="output folder")


def main(args: argparse.Namespace) -> int:
    if args.rounds < 1 or args.repeats < 1:
        print("ipopt_options: --rounds and --repeats must be positive", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    done, status = launch.guarded("ipopt_options", lambda: {s: measure(s, args.rounds, args.repeats, args.out)
                                                            for s in args.scenarios})
    if done is None:
        return status
    command = (f"python -m landing.analysis.ipopt_options --scenarios {' '.join(args.scenarios)} "
               f"--rounds {args.rounds} --repeats {args.repeats}")
    results = {"command": command, "machine": provenance.machine(), "commit": provenance.commit(),
               "rounds": args.rounds, "repeats": args.repeats, "scenarios": done}
    (args.out / "ipopt_options.json").write_text(json.dumps(results, indent=2) + "\n")
    (args.out / "ipopt_options.md").write_text(page(results))
    print(page(results))
    return 0


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    sys.exit(main(parser.parse_args()))
