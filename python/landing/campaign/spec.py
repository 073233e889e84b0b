"""A campaign's spec: a TOML file, read as strictly as a scenario.

    name = "maps"                          # the campaign's name (its default folder: campaigns/<name>-<time>)
    description = "Calm and Cooperative with the known and the learned map"
    scenarios = ["calm", "cooperative"]    # base scenarios: names in landing/scenarios or files
    seeds = 20                             # optional: a count (seeds 1..20) or a list ([1, 5, 9]): sim.seed
    set = ["sim.duration=60"]              # optional: overrides every run takes
    [grid]                                 # optional: each a scenario key and the values it takes
    wave_map = ["known", "learned"]
    "usv.lambda_s" = [1e4, 1e5]

    baseline = "Cooperative"               # optional: a case's label; the report compares the others with it
    [[case]]                               # optional: named sets of overrides, one axis of the product
    label = "50 % of goals dropped"
    set = ["link.drop_probability=0.5"]
    scenario = "calm"                      # optional: this case on this scenario only

The campaign is the product cases x scenarios x grid x seeds (without seeds, each run
keeps its scenario's sim.seed; `scenarios` may be left out when every case names
its own). A run's label is its case's, with its scenario when the case runs on several and
its grid values (else its cell), with " | seed N" when the
spec has seeds: the names the studies of `landing experiments` go by. Every run's scenario
is resolved here, before any run starts, so that a key the schema does not know or
a value out of its range is refused by name (SpecError: exit 2).
"""
from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from landing import config

TOP_KEYS = {"name": str, "description": str, "scenarios": list, "seeds": (int, list), "set": list, "grid": dict,
            "case": list, "baseline": str}
REQUIRED = ("name", "description")
CASE_KEYS = {"label": str, "set": list, "scenario": str}
CASE_REQUIRED = ("label", "set")
MAX_SEED = 2147483647  # sim.seed's range


class SpecError(ValueError):
    """A malformed campaign spec; the message names the file and the key."""


@dataclass(frozen=True)
class PlannedRun:
    """One run of the campaign: its cell, its seed and the `landing run` that makes it."""

    cell: str  # "scenario | key=value | ... | case": the runs a success rate is counted over
    label: str  # the case's label and grid values (else the cell), with " | seed N" when the spec has seeds
    scenario: str
    grid: tuple[tuple[str, Any], ...]  # (key, value) of each grid key, in the spec's order
    case: str  # the case's label, "" without cases
    seed: int  # sim.seed of the resolved scenario
    overrides: tuple[str, ...]  # --set texts, the spec's seed last
    key: str  # hash of the resolved scenario and the code: the run's cache key and folder name

    def resolved(self) -> dict:
        return config.load(self.scenario, list(self.overrides))


@dataclass(frozen=True)
class Case:
    label: str  # "" for the one case of a spec without cases
    overrides: tuple[str, ...]
    scenario: str | None  # None: the spec's scenarios


@dataclass(frozen=True)
class CampaignSpec:
    path: Path
    name: str
    description: str
    scenarios: tuple[str, ...]
    seeds: tuple[int, ...] | None  # None: each scenario's own sim.seed
    fixed: tuple[str, ...]
    grid: tuple[tuple[str, tuple[Any, ...]], ...]
    cases: tuple[Case, ...] = field(default=(Case("", (), None),))
    baseline: str = ""  # a case's label: the report compares every other case with it, seed for seed

    def runs(self, fingerprint: str) -> list[PlannedRun]:
        """Every run, in the order case, scenario, grid (last key fastest), seed."""
        keys = [k for k, _ in self.grid]
        planned = []
        for case in self.cases:
            scenarios = (case.scenario,) if case.scenario else self.scenarios
            for scenario in scenarios:
                spans = [scenario] if len(scenarios) > 1 else []  # a case on several scenarios names each
                for values in itertools.product(*(v for _, v in self.grid)):
                    grid = tuple(zip(keys, values))
                    cell_values = [f"{k}={_shown(v)}" for k, v in grid]
                    cell = " | ".join([scenario, *cell_values, *([case.label] if case.label else [])])
                    base = (*self.fixed, *(f"{k}={_text(v)}" for k, v in grid), *case.overrides)
                    for seed in self.seeds or (None,):
                        overrides = (*base, f"sim.seed={seed}") if seed is not None else base
                        cfg = _resolve(self.path, scenario, overrides)
                        label = " | ".join([case.label, *spans, *cell_values]) if case.label else cell
                        text = json.dumps(cfg, sort_keys=True) + fingerprint
                        planned.append(PlannedRun(cell, f"{label} | seed {seed}" if seed is not None else label,
                                                  scenario, grid, case.label, cfg["sim"]["seed"], overrides,
                                                  hashlib.sha256(text.encode()).hexdigest()[:12]))
        return planned


def _text(value: Any) -> str:
    """A value as the TOML text `--set` reads back."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return repr(value)


def _shown(value: Any) -> str:
    """A value as a cell's name shows it: strings bare."""
    return value if isinstance(value, str) else _text(value)


def _resolve(path: Path, scenario: str, overrides: tuple[str, ...]) -> dict:
    try:
        return config.load(scenario, list(overrides))
    except config.ConfigError as exc:
        raise SpecError(f"{path}: a run of scenario {scenario!r} with {' '.join(overrides)} is invalid:\n  {exc}") from None


def _check_type(path: Path, where: str, value: Any, kind) -> None:
    if not isinstance(value, kind) or isinstance(value, bool) and kind is int:
        want = " or ".join(k.__name__ for k in (kind if isinstance(kind, tuple) else (kind,)))
        raise SpecError(f"{path}: {where}: expected a {want}, got {value!r}")


def _check_table(path: Path, prefix: str, table: dict, known: dict, required: tuple[str, ...]) -> None:
    """Every key of `table` known (its type right), every required one there."""
    for key, value in table.items():
        if key not in known:
            raise SpecError(f"{path}: {prefix}{key}: unknown key (known: {', '.join(known)})")
        _check_type(path, prefix + key, value, known[key])
    for key in required:
        if key not in table:
            raise SpecError(f"{path}: {prefix}{key}: missing")


def _strings(path: Path, where: str, values: list, allow_empty: bool) -> tuple[str, ...]:
    if not values and not allow_empty:
        raise SpecError(f"{path}: {where}: empty; give at least one")
    for v in values:
        _check_type(path, where, v, str)
    return tuple(values)


def _overrides(path: Path, where: str, values: list) -> tuple[str, ...]:
    texts = _strings(path, where, values, allow_empty=True)
    for text in texts:
        try:
            config.parse_override(text)
        except config.ConfigError as exc:
            raise SpecError(f"{path}: {where}: {exc}") from None
    return texts


def _seeds(path: Path, value) -> tuple[int, ...]:
    _check_type(path, "seeds", value, (int, list))
    seeds = list(range(1, value + 1)) if isinstance(value, int) else value
    if not seeds:
        raise SpecError(f"{path}: seeds: empty; give a count of at least 1 or a list")
    for s in seeds:
        _check_type(path, "seeds", s, int)
        if not 0 <= s <= MAX_SEED:
            raise SpecError(f"{path}: seeds: {s} is outside sim.seed's range [0, {MAX_SEED}]")
    if len(set(seeds)) != len(seeds):
        raise SpecError(f"{path}: seeds: {seeds} repeats a seed")
    return tuple(seeds)


def _grid(path: Path, table: dict) -> tuple[tuple[str, tuple[Any, ...]], ...]:
    if not table:
        raise SpecError(f"{path}: [grid] is empty; give it a key and its values, or leave the table out")
    flat: dict[str, Any] = {}

    def walk(prefix: str, node: dict) -> None:  # [grid.usv] lambda_s = [...] is "usv.lambda_s"
        for k, v in node.items():
            if isinstance(v, dict):
                walk(f"{prefix}{k}.", v)
            else:
                flat[prefix + k] = v
    walk("", table)
    grid = []
    for key, values in flat.items():
        try:
            config.field(key)  # the schema knows the key (its values are checked with each run)
        except config.ConfigError as exc:
            raise SpecError(f"{path}: grid.{key}: {exc}") from None
        _check_type(path, f"grid.{key}", values, list)
        if not values:
            raise SpecError(f"{path}: grid.{key}: no values")
        grid.append((key, tuple(values)))
    return tuple(grid)


def _cases(path: Path, tables: list) -> tuple[Case, ...]:
    if not tables:
        raise SpecError(f"{path}: case: empty; give at least one [[case]] or leave it out")
    cases = []
    for i, table in enumerate(tables):
        where = f"case[{i}]"
        _check_type(path, where, table, dict)
        _check_table(path, f"{where}.", table, CASE_KEYS, CASE_REQUIRED)
        if not table["label"]:
            raise SpecError(f"{path}: {where}.label: empty")
        cases.append(Case(table["label"], _overrides(path, f"{where}.set", table["set"]), table.get("scenario")))
    labels = [(c.label, c.scenario) for c in cases]
    if len(set(labels)) != len(labels):
        raise SpecError(f"{path}: case: a label repeats on one scenario: {[c.label for c in cases]}")
    return tuple(cases)


def load(path: Path | str) -> CampaignSpec:
    """The spec at `path`, checked: every key known, every required key there, every type right,
    every grid key in the scenario schema. Each run's scenario is checked by CampaignSpec.runs."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SpecError(f"{path}: no such campaign spec") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{path}: not TOML: {exc}") from None
    _check_table(path, "", data, TOP_KEYS, REQUIRED)
    if not data["name"] or "/" in data["name"]:
        raise SpecError(f"{path}: name: {data['name']!r} must be a non-empty name without '/'")
    cases = _cases(path, data["case"]) if "case" in data else (Case("", (), None),)
    if "scenarios" not in data and any(c.scenario is None for c in cases):
        raise SpecError(f"{path}: scenarios: missing (a case names no scenario of its own)")
    baseline = data.get("baseline", "")
    if baseline and baseline not in {c.label for c in cases}:
        raise SpecError(f"{path}: baseline: {baseline!r} is not the label of one of its cases")
    return CampaignSpec(
        path=path, name=data["name"], description=data["description"],
        scenarios=_strings(path, "scenarios", data["scenarios"], allow_empty=False) if "scenarios" in data else (),
        seeds=_seeds(path, data["seeds"]) if "seeds" in data else None,
        fixed=_overrides(path, "set", data.get("set", [])),
        grid=_grid(path, data["grid"]) if "grid" in data else (), cases=cases, baseline=baseline)
