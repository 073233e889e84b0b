"""`landing`: the project's command line (run, plot, spy)."""
from __future__ import annotations

import argparse
import importlib
import sys

# subcommand -> module providing add_arguments(parser) and main(args) -> int
SUBCOMMANDS = {
    "run": "landing.launch",
    "plot": "landing.plots",
    "spy": "landing.spy",
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="landing", description="Cooperative multirotor-USV landing by distributed MPC.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    modules = {}
    for name, module_name in SUBCOMMANDS.items():
        module = importlib.import_module(module_name)
        doc = (module.__doc__ or "").strip().splitlines()[0]
        sp = sub.add_parser(name, help=doc, description=module.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(sp)
        modules[name] = module
    args = parser.parse_args(argv)
    return int(modules[args.command].main(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
