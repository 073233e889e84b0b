"""Run the simulator process by hand: python -m landing.sim --scenario FILE --lcm-url URL."""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys

from landing import config
from landing.sim.simulator import ControllerLost, Simulator


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m landing.sim", description=__doc__)
    parser.add_argument("--scenario", required=True, help="scenario name or file (.toml, or the resolved .json of a run)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key")
    parser.add_argument("--lcm-url", required=True, help="LCM URL shared with the controllers")
    parser.add_argument("--realtime", action="store_true", help="pace by the wall clock instead of lockstep")
    args = parser.parse_args(argv)
    try:
        cfg = config.load(args.scenario, args.set)
    except config.ConfigError as exc:
        print(f"simulator: {exc}", file=sys.stderr)
        return 2
    try:
        end = Simulator(cfg, args.lcm_url, args.realtime).run()
    except ControllerLost as exc:
        print(f"simulator: {exc}", file=sys.stderr)
        return 3
    print(json.dumps(dataclasses.asdict(end)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
