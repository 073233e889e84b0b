"""A campaign's runs as a table (runs.csv), and the metrics counted over each cell."""
from __future__ import annotations

import csv
import json
import math
from dataclasses import replace
from pathlib import Path
from statistics import NormalDist

import numpy as np

from landing.campaign.engine import RunRecord
from landing.campaign.spec import PlannedRun

Z95 = NormalDist().inv_cdf(0.975)  # 1.96: the two-sided 95 % normal quantile
LEAD = ("cell", "scenario", "case", "seed", "folder", "key", "status", "failure", "attempts", "reused")


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default); (0, 1) for no runs."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def _flat(prefix: str, value, out: dict) -> None:
    """Nested dicts as dotted columns; lists as JSON text."""
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(f"{prefix}.{k}" if prefix else k, v, out)
    else:
        out[prefix] = json.dumps(value) if isinstance(value, list) else value


def _folder(record: RunRecord, base: Path) -> str:
    """The run's folder, relative to the campaign's when inside it."""
    return str(record.folder.relative_to(base)) if record.folder.is_relative_to(base) else str(record.folder)


def row(record: RunRecord, base: Path) -> dict:
    """One run's row: who it is, how it went, its grid values and every metric of its summary."""
    p = record.planned
    out = {"cell": p.cell, "scenario": p.scenario, "case": p.case, "seed": p.seed, "folder": _folder(record, base),
           "key": p.key, "status": record.status, "failure": record.failure, "attempts": record.attempts,
           "reused": record.reused}
    for key, value in p.grid:
        out[f"grid.{key}"] = json.dumps(value) if isinstance(value, list) else value
    summary = dict(record.summary or {})
    summary.pop("overrides", None)  # the row's own columns say them
    _flat("", summary, out)
    return out


def read_csv(planned: list[PlannedRun], out: Path) -> list[RunRecord]:
    """The records of a finished campaign folder, from its runs.csv (in the plan's order) and the
    run folders it lists, for the plan of the same spec: each row must be its planned run's
    (scenario, case, seed). The row's key is kept: it is the key the run was made under."""
    path = out / "runs.csv"
    if not path.exists():
        raise ValueError(f"{out}: no runs.csv to tabulate")
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != len(planned):
        raise ValueError(f"{path}: {len(rows)} rows, the spec plans {len(planned)} runs")
    records = []
    for p, r in zip(planned, rows):
        if (r["scenario"], r["case"], int(r["seed"])) != (p.scenario, p.case, p.seed):
            raise ValueError(f"{path}: row {r['cell']} seed {r['seed']} is not the spec's run {p.cell} seed {p.seed}")
        folder = Path(r["folder"]) if Path(r["folder"]).is_absolute() else out / r["folder"]
        summary_path = folder / "summary.json"
        summary = json.loads(summary_path.read_text()) if summary_path.exists() else None
        records.append(RunRecord(replace(p, key=r["key"]), folder, r["status"], r["failure"], int(r["attempts"]),
                                 r["reused"] == "True", summary))
    return records


def write_csv(records: list[RunRecord], path: Path) -> list[dict]:
    """runs.csv: one row per run, the columns every row has first, then the union of the rest."""
    rows = [row(r, path.parent) for r in records]
    grid = [c for r in rows for c in r if c.startswith("grid.")]
    columns = list(dict.fromkeys([*LEAD, *grid, *(c for r in rows for c in r)]))
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns, restval="")
        writer.writeheader()
        writer.writerows(rows)
    return rows


# name -> how a cell's metric is read from a record's summary (None where the run has none)
def _touchdown(key: str):
    return lambda s: abs(s["touchdown"][key]) if s.get("touchdown") else None


def _forecast_skill(name: str, horizon: float):
    """The deck forecast's skill against the climatology at `horizon` s (summary deck_forecast)."""
    def read(s):
        f = s.get("deck_forecast")
        return f["skill_climatology"][name][f["horizons"].index(horizon)] if f and horizon in f["horizons"] else None
    return read


def _solve_p99(vehicle: str):
    return lambda s: s["controllers"][vehicle]["solve_ms"]["p99"] if s.get("controllers") else None


DISTRIBUTIONS = {
    "|v_rel,z| at touchdown (m/s)": _touchdown("v_rel_z"),
    "deck tilt at touchdown (deg)": _touchdown("deck_tilt_deg"),
    "time to land (s)": lambda s: s.get("time_to_land"),
    "consensus to touchdown (s)": lambda s: s.get("consensus_to_touchdown"),
    "touchdown from the consensus (m)": lambda s: s.get("touchdown_from_consensus"),
    "deck forecast skill at 1 s, roll (-)": _forecast_skill("roll", 1.0),
    "deck forecast skill at 1 s, pitch (-)": _forecast_skill("pitch", 1.0),
    "deck forecast skill at 2 s, roll (-)": _forecast_skill("roll", 2.0),
    "deck forecast skill at 2 s, pitch (-)": _forecast_skill("pitch", 2.0),
    "USV travel (m)": lambda s: s.get("usv_distance"),
    "USV travel before the landing latch (m)": lambda s: s.get("exploration"),
    "learned map: truth within ±2 sigma (-)": lambda s: ((s.get("wave_map") or {}).get("quality") or {}).get("coverage"),
    "uav_mpc solve p99 (ms)": _solve_p99("uav"),
    "usv_mpc solve p99 (ms)": _solve_p99("usv"),
}


def cells(records: list[RunRecord], base: Path) -> dict[str, dict]:
    """Per cell, in the plan's order: its runs, how many landed, the rate and its Wilson interval,
    each distribution's values, the runs that did not land (their outcome, the multirotor's
    aborts by reason, folders relative to `base`), its case, and by seed whether it landed and
    the deck's tilt at its touchdown."""
    out: dict[str, dict] = {}
    for r in records:
        c = out.setdefault(r.planned.cell, {"runs": 0, "landed": 0, "values": {k: [] for k in DISTRIBUTIONS},
                                            "not_landed": [], "case": r.planned.case, "by_seed": {}})
        c["runs"] += 1
        s = r.summary if r.status == "ok" else None
        c["by_seed"][r.planned.seed] = {"landed": bool(s and s.get("outcome") == "landed"),
                                        "tilt": _touchdown("deck_tilt_deg")(s) if s else None}
        if s is not None and s.get("outcome") == "landed":
            c["landed"] += 1
        else:
            outcome = s.get("outcome") if s else "failed"
            c["not_landed"].append({"seed": r.planned.seed, "outcome": outcome, "failure": r.failure,
                                    "aborts": (s or {}).get("abort_reasons") or {}, "folder": _folder(r, base)})
        for name, read in DISTRIBUTIONS.items():
            value = read(s) if s else None
            if value is not None:
                c["values"][name].append(float(value))
    for c in out.values():
        c["rate"] = c["landed"] / c["runs"]
        c["interval"] = wilson(c["landed"], c["runs"])
        c["stats"] = {name: _stats(v) for name, v in c["values"].items()}
    return out


def _stats(values: list[float]) -> dict | None:
    if not values:
        return None
    v = np.array(values)
    return {"n": int(v.size), "median": float(np.median(v)), "p90": float(np.percentile(v, 90)), "max": float(v.max())}
