"""Many seeded runs over a grid of scenario overrides, on Dask, with success rates and their intervals.

    landing campaign SPEC.toml [--out DIR] [--workers N] [--scheduler ADDRESS] [--fresh]

The spec (landing.campaign.spec) names base scenarios, a grid of overrides and the
seeds; the campaign is their product. Each run is a normal `landing run` on a Dask
worker (a LocalCluster of --workers processes, or the cluster at --scheduler),
cached by the hash of its resolved scenario and the code: a run finished in --out,
or in an earlier campaign folder of the same name beside it, is reused, so an
interrupted campaign resumes where it stopped (--fresh reruns everything). Writes
runs.csv (one row per run: its grid values, seed, folder, status and every metric
of its summary.json), report.md and its figures into --out (default
campaigns/<name>-<time>/). A malformed spec exits 2 before any run starts; a run
that fails is a row with its failure.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from datetime import datetime
from pathlib import Path

from tqdm import tqdm

from landing import config, paths, provenance
from landing.campaign import engine, report, spec as campaign_spec, table

CAMPAIGNS = paths.REPO_ROOT / "campaigns"
MEASURED = "campaign.json"  # in the campaign folder: the stamp and the timing of the campaign that made its runs
SPEC_DIR = Path(__file__).parent / "specs"  # the shipped specs, by name


def spec_path(arg: Path) -> Path:
    """A spec file, or the name of a shipped one (`maps`: landing/campaign/specs/maps.toml)."""
    shipped = SPEC_DIR / f"{arg}.toml"
    return shipped if not arg.exists() and shipped.is_file() else arg


def default_workers() -> int:
    return max(1, (os.cpu_count() or 1) // 2)


def reuse_finder(out: Path, name: str, fresh: bool):
    """PlannedRun -> the folder of its finished run in --out or an earlier campaign `name`-* beside it."""
    def find(p: campaign_spec.PlannedRun) -> Path | None:
        if fresh:
            return None
        for folder in (out / "runs" / p.key, *sorted(out.parent.glob(f"{name}-*/runs/{p.key}"))):
            if engine.complete(folder):
                return folder
        return None
    return find


class Progress:
    """tqdm over the distinct runs, with the failed ones counted beside."""

    def __init__(self, total: int):
        self.bar = tqdm(total=total, unit="run", desc="campaign", dynamic_ncols=True)
        self.failed = 0

    def __call__(self, record: engine.RunRecord) -> None:
        self.failed += record.status != "ok"
        self.bar.set_postfix(failed=self.failed, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", type=Path, help="the campaign's spec (TOML), or the name of a shipped one: "
                                                + ", ".join(sorted(p.stem for p in SPEC_DIR.glob("*.toml"))))
    parser.add_argument("--out", type=Path, help="campaign folder (default: campaigns/<name>-<time>)")
    parser.add_argument("--workers", type=int, default=default_workers(),
                        help=f"LocalCluster worker processes, one run each at a time (default: cores / 2 = "
                             f"{default_workers()})")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. tcp://host:8786, "
                                                               "instead of a LocalCluster")
    parser.add_argument("--fresh", action="store_true", help="rerun every run, finished or not")
    parser.add_argument("--report-only", action="store_true",
                        help="run nothing: tabulate the campaign folder --out again from its runs.csv and run folders "
                             "(after a change to the report)")


def main(args: argparse.Namespace) -> int:
    if args.workers < 1:
        print("landing campaign: --workers must be at least 1", file=sys.stderr)
        return 2
    try:
        spec = campaign_spec.load(spec_path(args.spec))
        planned = spec.runs(provenance.code_fingerprint())
    except campaign_spec.SpecError as exc:
        print(f"landing campaign: invalid spec: {exc}", file=sys.stderr)
        return 2
    if args.report_only:
        return report_only(args, spec, planned)
    out = args.out or CAMPAIGNS / f"{spec.name}-{datetime.now():%Y%m%d-%H%M%S}"
    out.mkdir(parents=True, exist_ok=True)
    distinct = len({p.key for p in planned})
    print(f"landing campaign: {spec.name}: {len(planned)} runs ({distinct} distinct) into {out}", file=sys.stderr)
    command = f"landing campaign {args.spec}" + (f" --scheduler {args.scheduler}" if args.scheduler else
                                                 f" --workers {args.workers}")
    stamp = provenance.stamp(command)  # the code the runs are made of: an edit while they run is not theirs
    start = time.monotonic()
    with engine.client(args.workers, args.scheduler) as client:
        workers = len(client.scheduler_info()["workers"])
        print(f"landing campaign: Dask dashboard at {client.dashboard_link} ({workers} workers)", file=sys.stderr)
        progress = Progress(distinct)
        try:
            records = engine.run_all(client, planned, out / "runs", reuse_finder(out, spec.name, args.fresh), progress)
        finally:
            progress.close()
    reused = len({r.planned.key for r in records if r.reused})
    throughput = {"wall_s": time.monotonic() - start, "workers": workers, "ran": distinct - reused, "reused": reused}
    (out / MEASURED).write_text(json.dumps({"stamp": stamp, "throughput": throughput}, indent=2) + "\n")
    return tabulate(spec, planned, records, out, stamp, throughput)


def tabulate(spec, planned, records, out: Path, stamp: str, throughput: dict | None) -> int:
    """runs.csv, report.md and its figures into `out`."""
    rows = table.write_csv(records, out / "runs.csv")
    cells = table.cells(records, out)
    limits = config.load(planned[0].scenario, list(planned[0].overrides))["touchdown"]
    path = report.write(spec, cells, limits, stamp, rows, throughput, out)
    failed = sum(r.status != "ok" for r in records)
    print(f"landing campaign: {len(records)} runs, {failed} failed; {out / 'runs.csv'}, {path}")
    return 0


def report_only(args: argparse.Namespace, spec, planned) -> int:
    if args.out is None:
        print("landing campaign: --report-only needs the campaign folder as --out", file=sys.stderr)
        return 2
    try:
        records = table.read_csv(planned, args.out)
    except ValueError as exc:
        print(f"landing campaign: {exc}", file=sys.stderr)
        return 2
    stamp = provenance.stamp(f"landing campaign {args.spec} --out {args.out} --report-only").replace(
        "Measured by", "Tabulated again by") + " The runs are those runs.csv lists, each as its summary.json has it."
    measured = json.loads((args.out / MEASURED).read_text()) if (args.out / MEASURED).exists() else {}
    return tabulate(spec, planned, records, args.out, " ".join(filter(None, [measured.get("stamp"), stamp])),
                    measured.get("throughput"))

