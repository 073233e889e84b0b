"""The simulator's cost on each water: the paper's wave against the real sea.

    landing sim-bench [--paper calm] [--sea sea] [--ticks 1500] [--duration 60] [--repeats 3] [--out DIR]

Two metrics, for a scenario on the paper's wave and its twin on the sea:
- the plants' cost per simulator tick: `Plants.advance` alone (both plants,
  their RK4 substeps and the water under them), timed tick by tick in this
  process with the multirotor hovering and the USV idle;
- a lockstep run's wall time over `--duration` simulated seconds (the run goes on
  past its touchdown), the two scenarios in turn `--repeats` times, so that the
  machine's drift falls on both alike; the ratio is taken repeat by repeat.
Metrics only: nothing here asserts a time. Writes sim_bench.json and
sim_bench.md (stamped with the commit and the machine) into --out.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from landing import config, paths, provenance
from landing.models import otter
from landing.run import launch
from landing.run.summary import percentiles
from landing.sim.plants import Plants

TICK_PERCENTILES = {"median": 50, "p99": 99, "max": 100}


def tick_cost(scenario: str, ticks: int) -> dict:
    """Per-tick wall time (us) of Plants.advance on the scenario's water, after 10 untimed ticks."""
    cfg = config.load(scenario, ["sim.stop_at_touchdown=false"])
    plants = Plants(cfg)
    hover, idle = np.array(cfg["uav"]["input_reference"]), np.zeros(otter.NU)
    times = []
    for i in range(ticks + 10):
        start = time.perf_counter()
        plants.advance(hover, idle, stop_at_water=False, stop_at_deck=False)
        if i >= 10:
            times.append((time.perf_counter() - start) * 1e6)
    return {"wave_model": cfg["wave_model"], "ticks": ticks, "us": percentiles(np.array(times), TICK_PERCENTILES)}


def wall_times(scenarios: tuple[str, str], duration: float, repeats: int, out: Path) -> dict:
    """Wall time (s) of each scenario's lockstep run over `duration`, the two in turn."""
    overrides = [f"sim.duration={duration}", "sim.stop_at_touchdown=false"]
    walls: dict[str, list[float]] = {s: [] for s in scenarios}
    for r in range(repeats):
        for s in scenarios:
            print(f"landing sim-bench: {s}, {duration:g} s lockstep, repeat {r + 1} of {repeats}", file=sys.stderr)
            summary, _, _ = launch.run(s, overrides, out / f"{Path(s).stem}_{r + 1}", realtime=False, figures=False)
            walls[s].append(summary["wall_time"])
    paper, sea = scenarios
    ratios = [b / a for a, b in zip(walls[paper], walls[sea])]
    return {"duration_s": duration, "wall_s": walls, "ratio": ratios, "ratio_median": float(np.median(ratios))}


def page(results: dict) -> str:
    """sim_bench.md: the stamp, the tick costs, the wall times."""
    m, paper, sea = results["machine"], results["paper"], results["sea"]
    ticks, runs = results["ticks"], results["runs"]
    lines = [f"Measured by `{results['command']}` at commit {results['commit']}, on {m['cores']} x {m['cpu']}.", "",
             f"`Plants.advance` per simulator tick ({ticks[paper]['ticks']} ticks of "
             f"{1e3 * results['tick_s']:.0f} ms, the multirotor hovering, the USV idle):", "",
             "| scenario | water | median us | p99 us | max us |", "|---|---|---|---|---|"]
    for s in (paper, sea):
        us = ticks[s]["us"]
        lines.append(f"| {s} | {ticks[s]['wave_model']} | {us['median']:.0f} | {us['p99']:.0f} | {us['max']:.0f} |")
    lines += ["", f"Lockstep runs of {runs['duration_s']:g} s simulated (the two in turn, {len(runs['ratio'])} times):", "",
              "| repeat | " + f"{paper} wall s | {sea} wall s | {sea} / {paper} |", "|---|---|---|---|"]
    for r, ratio in enumerate(runs["ratio"]):
        lines.append(f"| {r + 1} | {runs['wall_s'][paper][r]:.1f} | {runs['wall_s'][sea][r]:.1f} | {ratio:.2f} |")
    lines += ["", f"Median ratio {runs['ratio_median']:.2f} (target: at most 2).", ""]
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--paper", default="calm", help="scenario on the paper's wave (default: calm)")
    parser.add_argument("--sea", default="sea", help="its twin on the sea (default: sea)")
    parser.add_argument("--ticks", type=int, default=1500, help="timed ticks of Plants.advance (default: 1500)")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated s of each lockstep run (default: 60)")
    parser.add_argument("--repeats", type=int, default=3, help="lockstep runs of each scenario (default: 3)")
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "sim_bench", help="output folder")


def main(args: argparse.Namespace) -> int:
    if args.ticks < 1 or args.repeats < 1 or args.duration <= 0:
        print("landing sim-bench: --ticks and --repeats must be positive, --duration above 0", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    scenarios = (args.paper, args.sea)
    measured_at = provenance.commit()  # before the runs: the tree may change while they go on

    def measure():
        cfg = config.load(args.paper)
        return cfg, {s: tick_cost(s, args.ticks) for s in scenarios}, wall_times(scenarios, args.duration,
                                                                                 args.repeats, args.out)

    done, status = launch.guarded("sim-bench", measure)
    if done is None:
        return status
    cfg, ticks, runs = done
    command = (f"landing sim-bench --paper {args.paper} --sea {args.sea} --ticks {args.ticks} "
               f"--duration {args.duration:g} --repeats {args.repeats}")
    results = {"command": command, "machine": provenance.machine(), "commit": measured_at,
               "paper": args.paper, "sea": args.sea, "tick_s": 1.0 / cfg["uav"]["control_rate"],
               "ticks": ticks, "runs": runs}
    (args.out / "sim_bench.json").write_text(json.dumps(results, indent=2) + "\n")
    (args.out / "sim_bench.md").write_text(page(results))
    print(page(results))
    return 0
