"""`landing`: the project's command line."""
from __future__ import annotations

import argparse
import importlib
import sys

# subcommand -> (module with add_arguments(parser) and main(args) -> int, one-line help).
# Modules load only when their subcommand runs, so `landing --help` works before a build.
SUBCOMMANDS = {
    "run": ("landing.run.launch", "run one scenario: logger, both controllers and the simulator"),
    "plot": ("landing.run.plots", "redraw a run's figures from its log"),
    "export": ("landing.viz.export", "write a run's log as an MCAP file for Foxglove (3-D scene, plots, events)"),
    "experiments": ("landing.analysis.experiments", "rerun the paper's studies (Figs. 2-6) and tabulate them"),
    "campaign": ("landing.campaign.cli", "many seeded runs over a grid of overrides on Dask: success rates with intervals"),
    "bench": ("landing.analysis.bench", "closed-loop solve times of both controllers against an nlpsol baseline"),
    "sim-bench": ("landing.analysis.sim_bench", "the simulator's cost per tick and a lockstep run's wall time, paper's wave against the sea"),
    "compare-solvers": ("landing.analysis.solver_pairs", "a campaign's runs with each solver, pair by pair: "
                        "outcome, consensus, touchdown and its speed against Ipopt's"),
    "realtime": ("landing.analysis.realtime", "the real-time runs one after another, and their page of control periods"),
    "spy": ("landing.bus.spy", "watch the live LCM traffic in lcm-spy with the project's types"),
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="landing", description="Cooperative multirotor-USV landing by distributed MPC.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    chosen = next((a for a in argv if not a.startswith("-")), None)
    module = None
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text)
        if name == chosen:
            module = importlib.import_module(module_name)
            sp.description = module.__doc__
            sp.formatter_class = argparse.RawDescriptionHelpFormatter
            module.add_arguments(sp)
    args = parser.parse_args(argv)
    return int(module.main(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
