"""The same runs with each solver, run by run: does `sqp_rti` fly as `ipopt` does?

    landing compare-solvers CAMPAIGN_DIR [--out PAGE]

Reads a campaign's runs.csv whose case labels end in the solver, "<what>, ipopt" and
"<what>, <other>" (the specs solvers and faults_solvers), pairs each run of another solver with the
ipopt run of the same what, scenario and seed, and tabulates per what and solver the pairs' agreement
against the targets of the same behaviour: the same outcome, consensus within 0.3 s, touchdown within
0.5 m (horizontal distance of the two contacts), touchdown vertical speed within 0.1 m/s.
"""
from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

REFERENCE = "ipopt"
CONSENSUS_S, TOUCHDOWN_M, SPEED_M_S = 0.3, 0.5, 0.1  # the targets of the same behaviour


def _number(text: str) -> float | None:
    return float(text) if text not in ("", "None") else None


def _split(case: str) -> tuple[str, str]:
    what, _, solver = case.rpartition(", ")
    return what, solver


def pairs(rows: list[dict]) -> dict[tuple[str, str, str], list[tuple[dict, dict]]]:
    """(scenario, what, solver) -> [(ipopt's run, the solver's run)] at each seed both ran."""
    reference = {(r["scenario"], _split(r["case"])[0], r["seed"]): r for r in rows if _split(r["case"])[1] == REFERENCE}
    out: dict[tuple[str, str, str], list] = {}
    for r in rows:
        what, solver = _split(r["case"])
        base = reference.get((r["scenario"], what, r["seed"]))
        if solver and solver != REFERENCE and base is not None:
            out.setdefault((r["scenario"], what, solver), []).append((base, r))
    return out


def agreement(matched: list[tuple[dict, dict]]) -> dict:
    """Per pair: the same outcome; the consensus, touchdown and speed differences where both have them."""
    same = sum(a["outcome"] == b["outcome"] for a, b in matched)
    consensus, distance, speed = [], [], []
    for a, b in matched:
        ca, cb = _number(a["consensus_time"]), _number(b["consensus_time"])
        if ca is not None and cb is not None:
            consensus.append(abs(ca - cb))
        xa, ya, xb, yb = (_number(r[k]) for r in (a, b) for k in ("touchdown.x", "touchdown.y"))
        if None not in (xa, ya, xb, yb):
            distance.append(math.hypot(xa - xb, ya - yb))
            speed.append(abs(_number(a["touchdown.v_rel_z"]) - _number(b["touchdown.v_rel_z"])))
    return {"pairs": len(matched), "same_outcome": same, "consensus": consensus, "distance": distance, "speed": speed}


def _cell(values: list[float], limit: float, fmt: str) -> str:
    if not values:
        return "-"
    within = sum(v <= limit for v in values)
    return f"{fmt.format(sorted(values)[len(values) // 2])} / {fmt.format(max(values))} ({within}/{len(values)})"


def page(rows: list[dict], stamp: str) -> str:
    lines = [stamp, "",
             f"Each run against the `{REFERENCE}` run of the same case, scenario and seed: median / max of the "
             f"differences, and in brackets the pairs within the target (consensus {CONSENSUS_S} s, touchdown "
             f"{TOUCHDOWN_M} m, vertical touchdown speed {SPEED_M_S} m/s).", "",
             "| scenario | case | solver | pairs | same outcome | consensus time difference (s) | "
             "touchdown distance (m) | touchdown speed difference (m/s) |", "|---|---|---|---|---|---|---|---|"]
    for (scenario, what, solver), matched in pairs(rows).items():
        a = agreement(matched)
        lines.append(f"| {scenario} | {what} | {solver} | {a['pairs']} | {a['same_outcome']}/{a['pairs']} | "
                     f"{_cell(a['consensus'], CONSENSUS_S, '{:.2f}')} | {_cell(a['distance'], TOUCHDOWN_M, '{:.2f}')} | "
                     f"{_cell(a['speed'], SPEED_M_S, '{:.3f}')} |")
    return "\n".join(lines) + "\n"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("campaign", type=Path, metavar="CAMPAIGN_DIR", help="a campaign's folder (its runs.csv)")
    parser.add_argument("--out", type=Path, help="the page to write (default: CAMPAIGN_DIR/solver_pairs.md)")


def main(args: argparse.Namespace) -> int:
    table = args.campaign / "runs.csv"
    report = args.campaign / "report.md"
    if not table.is_file() or not report.is_file():
        print(f"landing compare-solvers: {args.campaign} holds no campaign (runs.csv and report.md)", file=sys.stderr)
        return 2
    with table.open() as f:
        rows = list(csv.DictReader(f))
    stamp = next((line for line in report.read_text().splitlines() if line.startswith("Measured by")), "")
    if not pairs(rows):
        print(f"landing compare-solvers: no case of {table} pairs with an '<case>, {REFERENCE}' run", file=sys.stderr)
        return 2
    text = page(rows, stamp)
    out = args.out or args.campaign / "solver_pairs.md"
    out.write_text(text)
    print(text)
    return 0
