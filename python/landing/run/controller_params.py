"""The run-time parameter file of each C++ controller, resolved from a scenario.

The controllers read no TOML: `landing run` (or `python -m landing.run.controller_params`)
writes one flat file per controller, `key = v1 v2 ...` per line, a line for each row
of the controller's table in `landing.run.settings` (from which the build also
generates the controller's strict reader). The OCP's static parameter blocks appear
as `param.<block>`; this module checks it writes exactly the blocks the OCP
definition declares, so the two cannot drift.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from landing import config
from landing.ocp import VEHICLES, get_definition
from landing.run import settings

INF = math.inf


def _fmt(value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    values = value if isinstance(value, (list, tuple)) else [value]
    return " ".join("inf" if v == INF else "-inf" if v == -INF else repr(float(v)) for v in values)


def _lines(setting: settings.Setting, value) -> dict:
    """The file's keys and values of one row."""
    if setting.kind == "params":
        return {f"{setting.key}.{block}": v for block, v in value.items()}
    if setting.kind == "options":
        return {f"{setting.key}.{name}": v for name, v in value.items()}
    if setting.kind == "bounds":
        return {f"{setting.key}_lower": value[0], f"{setting.key}_upper": value[1]}
    return {setting.key: value}


def resolve(cfg: dict, vehicle: str) -> dict:
    """The controller parameters of `vehicle` as an ordered key -> value dict, one row of its table after another."""
    params: dict = {}
    for row in settings.table(vehicle):
        params.update(_lines(row, row.value(cfg)))
    declared = {b.name for b in get_definition(vehicle).params if not b.live}
    written = {k.split(".", 1)[1] for k in params if k.startswith("param.")}
    if declared != written:
        raise RuntimeError(f"{vehicle}: parameter file blocks {sorted(written)} != OCP static blocks {sorted(declared)}")
    return params


def render(cfg: dict, vehicle: str, source: str) -> str:
    lines = [f"# {vehicle}_mpc parameters resolved from {source}; regenerate, do not edit"]
    lines += [f"{key} = {_fmt(value)}" for key, value in resolve(cfg, vehicle).items()]
    return "\n".join(lines) + "\n"


def write(cfg: dict, vehicle: str, path: Path, source: str) -> Path:
    path.write_text(render(cfg, vehicle, source))
    return path


def main() -> int:
    parser = argparse.ArgumentParser(description="Write a controller's parameter file from a scenario.")
    parser.add_argument("--scenario", required=True, help="scenario name or file")
    parser.add_argument("--vehicle", required=True, choices=VEHICLES)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key")
    parser.add_argument("--out", type=Path, required=True, help="file to write")
    args = parser.parse_args()
    try:
        cfg = config.load(args.scenario, args.set)
    except config.ConfigError as exc:
        parser.exit(2, f"error: {exc}\n")
    write(cfg, args.vehicle, args.out, args.scenario)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
