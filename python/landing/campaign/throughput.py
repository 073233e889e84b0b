"""How many runs a minute the campaign engine makes on this machine, against the same runs made
one after another without it.

    python -m landing.campaign.throughput SPEC.toml [--workers 1 2] [--out DIR]

The spec's runs are made three ways, each from scratch: one after another as plain
`landing run` processes (the baseline, no Dask), then by `landing campaign --fresh`
on a LocalCluster of each --workers count. For each: the wall time, runs per minute,
and for the campaigns the engine's overhead per run (1 worker: its wall time less the
baseline's, over the runs; it holds the cluster's start). Writes throughput.json and
throughput.md (stamped) into --out. Metrics only: nothing here asserts a rate.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from landing import paths, provenance
from landing.campaign import engine, spec as campaign_spec
from landing.campaign.cli import spec_path


def _timed(cmd: list[str]) -> float:
    start = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=paths.REPO_ROOT)
    return time.monotonic() - start


def one_after_another(planned: list[campaign_spec.PlannedRun], out: Path) -> float:
    """Wall time (s) of the runs as plain `landing run` processes, one after another."""
    start = time.monotonic()
    for p in planned:
        subprocess.run(engine.run_command(p.scenario, out / p.key, p.overrides), check=False,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - start


def page(results: dict) -> str:
    m, n = results["machine"], results["runs"]
    lines = [f"Measured by `{results['command']}` at commit {results['commit']}, on {m['cores']} x {m['cpu']}.", "",
             f"{n} runs of `{results['spec']}`, each way from scratch:", "",
             "| how | wall s | runs per minute | overhead per run s |", "|---|---|---|---|"]
    base = results["one_after_another_s"]
    lines.append(f"| one after another (`landing run`, no Dask) | {base:.1f} | {60 * n / base:.2f} | - |")
    for workers, wall in results["campaign_s"].items():
        overhead = f"{(wall - base) / n:.2f}" if workers == "1" else "-"
        lines.append(f"| `landing campaign --workers {workers}` | {wall:.1f} | {60 * n / wall:.2f} | {overhead} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("spec", type=Path)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "throughput")
    args = parser.parse_args(argv)
    try:
        planned = campaign_spec.load(spec_path(args.spec)).runs(provenance.code_fingerprint())
    except campaign_spec.SpecError as exc:
        print(f"throughput: invalid spec: {exc}", file=sys.stderr)
        return 2
    distinct = list({p.key: p for p in planned}.values())
    args.out.mkdir(parents=True, exist_ok=True)
    results = {"command": f"python -m landing.campaign.throughput {args.spec} --workers "
                          + " ".join(map(str, args.workers)),
               "machine": provenance.machine(), "commit": provenance.commit(), "spec": str(args.spec),
               "runs": len(distinct), "one_after_another_s": one_after_another(distinct, args.out / "plain"),
               "campaign_s": {}}
    for w in args.workers:
        results["campaign_s"][str(w)] = _timed([sys.executable, "-m", "landing.cli", "campaign", str(args.spec),
                                                "--out", str(args.out / f"workers{w}"), "--workers", str(w),
                                                "--fresh"])
    (args.out / "throughput.json").write_text(json.dumps(results, indent=2) + "\n")
    (args.out / "throughput.md").write_text(page(results))
    print(page(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
