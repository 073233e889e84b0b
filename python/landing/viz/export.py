"""Write a run's log as an MCAP file for Foxglove, from its log.lcm alone.

`landing export runs/calm-<time>/` writes runs/calm-<time>/log.mcap: every message of the log once,
on a topic named after its channel (its fields as JSON, for plots), and the 3-D scene drawn from
them with Foxglove's schemas: the vehicles' transforms and models, both goals, the predicted
trajectories, the sea's surface about the USV, the calm line, and the simulator's events as log
lines. Open it in Foxglove with docs/foxglove/landing_layout.json (docs/visualising.md).
A log that is not whole ends the export with exit status 2 and the byte where it breaks.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from landing import config
from landing.viz import lcm_log
from landing.viz.mcap_export import export

LOG = "log.lcm"
SCENARIO = "scenario.json"  # the resolved scenario `landing run` writes beside the log


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("runs", type=Path, nargs="+", metavar="RUN_DIR_OR_LOG",
                        help=f"a run folder, or its {LOG}; several are exported one after another")
    parser.add_argument("--mcap", type=Path, metavar="OUT",
                        help="the MCAP file to write, of a single run (default: log.mcap beside each log; "
                             "overwritten)")
    parser.add_argument("--scenario", metavar="SCENARIO",
                        help=f"the run's scenario, for its water and sizes (default: the {SCENARIO} beside the log)")


def _scenario(log: Path, name: str | None) -> dict:
    if name is not None:
        return config.load(name, [])
    resolved = log.parent / SCENARIO
    if not resolved.is_file():
        raise config.ConfigError(f"no {resolved}: name the run's scenario with --scenario")
    return json.loads(resolved.read_text())


def main(args: argparse.Namespace) -> int:
    if args.mcap and len(args.runs) > 1:
        print("landing export: --mcap names the file of a single run", file=sys.stderr)
        return 2
    for run in args.runs:
        status = _export(run, args.mcap, args.scenario)
        if status:
            return status
    return 0


def _export(run: Path, mcap: Path | None, scenario: str | None) -> int:
    log = run / LOG if run.is_dir() else run
    if not log.is_file():
        print(f"landing export: no log at {log}", file=sys.stderr)
        return 2
    try:
        cfg = _scenario(log, scenario)
    except config.ConfigError as exc:
        print(f"landing export: {exc}", file=sys.stderr)
        return 2
    out = mcap or log.with_suffix(".mcap")
    start = time.monotonic()
    try:
        done = export(log, out, cfg)
    except lcm_log.MalformedLog as exc:
        print(f"landing export: malformed log: {exc}", file=sys.stderr)
        return 2
    print(f"{out}: {done.events} log events, {done.messages} messages on {done.topics} topics, "
          f"{out.stat().st_size / 1e6:.1f} MB in {time.monotonic() - start:.1f} s")
    return 0
