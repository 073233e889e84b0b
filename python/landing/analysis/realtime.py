"""The real-time runs, one after another, and their page: `landing realtime [--out DIR]`.

Calm, Cooperative, and Calm with the learned map, each `landing run --realtime`
alone on the machine (real time cannot share it), then `realtime.md`: per run
its outcome and how each controller's control periods ended (on time, late,
missed; landing.sim.deadlines) with its capped solves, stamped with the commit
and the machine.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from landing import config, paths, provenance
from landing.run import launch

RUNS = {  # name -> (scenario, overrides)
    "calm": ("calm", []),
    "cooperative": ("cooperative", []),
    "calm_learned": ("calm", ["wave_map=learned"]),
}


def _command(scenario: str, overrides: list[str]) -> str:
    return " ".join(["landing run --scenario", scenario, "--realtime", *(f"--set {o}" for o in overrides)])


def _periods(c: dict) -> str:
    return f"{c['periods']}: {c['on_time']} / {c['late']} / {c['deadline_misses']}, {c['capped']} capped"


def page(summaries: dict[str, dict]) -> str:
    lines = [provenance.stamp("landing realtime") + " Each run alone on the machine: both controllers, the "
             "simulator and the logger share its cores.", "",
             "| run | outcome | touchdown | `uav_mpc` periods: on time / late / missed | `usv_mpc` periods: "
             "on time / late / missed | uav solve median / p99 (ms) | log complete |",
             "|---|---|---|---|---|---|---|"]
    for name, s in summaries.items():
        td = s["touchdown"]
        where = (f"{s['t_touchdown']:.1f} s, x = {td['x']:.1f} m, v_rel,z {td['v_rel_z']:.2f} m/s, tilt "
                 f"{td['deck_tilt_deg']:.1f}°" if td else "-")
        uav, usv = s["controllers"]["uav"], s["controllers"]["usv"]
        lines.append(f"| `{_command(*RUNS[name])}` | `{s['outcome']}` | {where} | {_periods(uav)} | {_periods(usv)} | "
                     f"{uav['solve_ms']['median']:.2f} / {uav['solve_ms']['p99']:.2f} | {s['log_complete']} |")
    return "\n".join(lines) + "\n"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "realtime", help="output folder")


def main(args: argparse.Namespace) -> int:
    args.out.mkdir(parents=True, exist_ok=True)
    summaries = {}
    try:
        for name, (scenario, overrides) in RUNS.items():
            print(f"landing realtime: {_command(scenario, overrides)}", file=sys.stderr)
            summaries[name], _, _ = launch.run(scenario, overrides, args.out / name, realtime=True)
    except (config.ConfigError, launch.LaunchError) as exc:
        print(f"landing realtime: {exc}", file=sys.stderr)
        return 1
    (args.out / "realtime.json").write_text(json.dumps(summaries, indent=2) + "\n")
    text = page(summaries)
    (args.out / "realtime.md").write_text(text)
    print(text)
    return 0
