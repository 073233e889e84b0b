#!/usr/bin/env python3
"""Stress check of the recording: the link, fault and fuzz test runs, many rounds, a few at a time.

Each round runs those test files with pytest in its own folder; afterwards every
run's summary.json there says, per channel, what its publisher sent and what
log.lcm holds. Prints and writes (OUT/log_stress.json) the messages lost
(sent but not recorded) over all runs: the target is 0.

    .venv/bin/python scripts/log_stress.py --rounds 30 --jobs 2 --out runs/log_stress
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import Counter
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from landing import provenance  # the .venv's interpreter has the package

REPO = Path(__file__).resolve().parents[1]
TESTS = ["tests/test_link.py", "tests/test_faults.py", "tests/test_bus_fuzz.py"]


def run_round(out: Path, k: int) -> dict:
    folder = out / f"round-{k:03d}"
    start = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "pytest", *TESTS, "-q", "-p", "no:cacheprovider",
                           "--basetemp", str(folder)], cwd=REPO, capture_output=True, text=True)
    (folder / "pytest.txt").write_text(proc.stdout + proc.stderr)
    runs = []
    for path in sorted(folder.rglob("summary.json")):
        s = json.loads(path.read_text())
        log = s.get("log") or {}
        runs.append({"run": str(path.parent.relative_to(out)), "log_complete": s.get("log_complete"),
                     "complete": s.get("complete"),
                     "sent": sum(c["sent"] or 0 for c in log.values()),
                     "lost": {ch: c["sent"] - c["recorded"] for ch, c in log.items()
                              if c["sent"] is not None and c["sent"] > c["recorded"]},
                     "extra": {ch: c["recorded"] - c["sent"] for ch, c in log.items()
                               if c["sent"] is not None and c["recorded"] > c["sent"]}})
    return {"round": k, "tests_passed": proc.returncode == 0, "seconds": time.monotonic() - start,
            "pytest_tail": proc.stdout.strip().splitlines()[-1:] if proc.stdout.strip() else [],
            "failed_tests": [line.split()[1] for line in proc.stdout.splitlines() if line.startswith("FAILED ")],
            "runs": runs}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=30, help="how many times to run the test files (default 30)")
    parser.add_argument("--jobs", type=int, default=2, help="rounds at a time (default 2)")
    parser.add_argument("--out", type=Path, default=REPO / "runs" / "log_stress", help="folder for the rounds")
    args = parser.parse_args()
    if args.rounds < 1 or args.jobs < 1:
        parser.error("--rounds and --jobs must be at least 1")
    args.out.mkdir(parents=True, exist_ok=True)
    rounds = []
    with ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(run_round, args.out, k) for k in range(args.rounds)]
        for future in as_completed(futures):
            r = future.result()
            rounds.append(r)
            lost = sum(n for run in r["runs"] for n in run["lost"].values())
            print(f"round {r['round']:3d}: {len(r['runs'])} runs, {lost} messages lost, tests "
                  f"{'passed' if r['tests_passed'] else 'FAILED: ' + ' '.join(r['failed_tests'] or r['pytest_tail'])}, "
                  f"{r['seconds']:.0f} s",
                  flush=True)
    runs = [run for r in rounds for run in r["runs"]]
    report = {
        "commit": provenance.commit(), "machine": provenance.machine(),
        "rounds": len(rounds), "jobs": args.jobs, "runs": len(runs),
        "rounds_with_failed_tests": sorted(r["round"] for r in rounds if not r["tests_passed"]),
        "failed_tests": dict(Counter(t for r in rounds for t in r["failed_tests"]).most_common()),
        "messages_sent": sum(run["sent"] for run in runs),
        "messages_lost": sum(n for run in runs for n in run["lost"].values()),
        "runs_with_losses": [run for run in runs if run["lost"]],
        # recorded but not counted: a controller killed between publishing a message and the status that counts it
        "runs_with_uncounted_messages": [run for run in runs if run["extra"]],
        "rounds_detail": sorted(rounds, key=lambda r: r["round"]),
    }
    (args.out / "log_stress.json").write_text(json.dumps(report, indent=2) + "\n")
    print(f"{report['runs']} runs in {report['rounds']} rounds, {args.jobs} at a time: {report['messages_sent']} "
          f"messages sent, {report['messages_lost']} lost; {len(report['runs_with_losses'])} runs with losses; "
          f"rounds with failed tests: {report['rounds_with_failed_tests'] or 'none'}")
    return 0 if report["messages_lost"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
