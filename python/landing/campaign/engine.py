"""A campaign's runs on Dask: each a normal `landing run` in a subprocess on a worker.

Each run has its own processes and its own LCM port (ttl=0: runs on one node
never hear each other), and writes its folder under the campaign's runs/: it
runs in `<key>.<random>.partial` and is renamed `<key>` when it ends, so that
an attempt a dead worker left behind never mixes with the retry. The scheduler
retries a run whose worker died once (distributed.scheduler.allowed-failures =
1 on a LocalCluster; a cluster started by hand sets it in its own config, see
docs/campaigns.md), then the run is recorded as failed with the reason. A run
that fails on its own (a controller died, an override the models refuse) is a
record with its failure, never an exception.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import uuid
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import dask
from distributed import Client, LocalCluster, as_completed
from distributed.client import FutureCancelledError
from distributed.scheduler import KilledWorker

from landing import paths
from landing.campaign.spec import PlannedRun

ALLOWED_FAILURES = 1  # deaths of a run's worker before the run counts as failed
RUN_LOG = "landing_run.out"  # the run's own stdout and stderr, in its folder
PARTIAL = ".partial"


@dataclass
class RunRecord:
    """A run's result as the campaign tabulates it."""

    planned: PlannedRun
    folder: Path
    status: str  # "ok" (its summary is complete) or "failed"
    failure: str  # why it failed; "" if it did not
    attempts: int  # how many times it was started (a dead worker's attempt counts)
    reused: bool  # finished by an earlier invocation: not run again
    summary: dict | None


def complete(folder: Path) -> bool:
    path = folder / "summary.json"
    if not path.exists():
        return False
    try:
        return json.loads(path.read_text()).get("complete") is True
    except json.JSONDecodeError:
        return False


def _reason(folder: Path, code: int) -> str:
    """The last line `landing run` printed about its failure, else its exit status."""
    log = folder / RUN_LOG
    lines = [line for line in (log.read_text(errors="replace").splitlines() if log.exists() else []) if line.strip()]
    failure = next((line for line in reversed(lines) if line.startswith("landing run:")), None)
    return failure or f"landing run exited with status {code}"


def execute_run(scenario: str, overrides: tuple[str, ...], key: str, runs_dir: str) -> dict:
    """On a worker: one `landing run` into runs_dir/<key>. Returns status, failure and attempts."""
    runs = Path(runs_dir)
    earlier = sorted(runs.glob(f"{key}.*{PARTIAL}"))  # what attempts on dead workers left
    partial = runs / f"{key}.{uuid.uuid4().hex[:8]}{PARTIAL}"
    partial.mkdir(parents=True)
    cmd = run_command(scenario, partial, overrides)
    env = {**os.environ, "PYTHONPATH": str(paths.REPO_ROOT / "python")}
    with open(partial / RUN_LOG, "w") as log:
        code = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, env=env, check=False).returncode
    final = runs / key
    if final.exists():
        shutil.rmtree(final)
    partial.rename(final)
    for stale in earlier:
        shutil.rmtree(stale, ignore_errors=True)
    ok = code == 0 and complete(final)
    return {"status": "ok" if ok else "failed", "failure": "" if ok else _reason(final, code),
            "attempts": len(earlier) + 1}


@contextmanager
def client(workers: int, scheduler: str | None) -> Iterator[Client]:
    """A client of the cluster at `scheduler`, or of a LocalCluster of `workers` one-thread
    processes that closes with it."""
    if scheduler:
        with Client(scheduler) as c:
            yield c
        return
    with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    with cluster, Client(cluster) as c:
        yield c


def run_command(scenario: str, out: Path, overrides: Iterable[str]) -> list[str]:
    """The `landing run` of one run into the folder `out`: its log and summary, no figures (a campaign
    reads its runs' summaries; `landing plot` draws a run's figures from its log)."""
    cmd = [sys.executable, "-m", "landing.cli", "run", "--scenario", scenario, "--out", str(out), "--no-figures"]
    for override in overrides:
        cmd += ["--set", override]
    return cmd


def _read(planned: PlannedRun, folder: Path, result: dict, reused: bool) -> RunRecord:
    summary = json.loads((folder / "summary.json").read_text()) if (folder / "summary.json").exists() else None
    return RunRecord(planned, folder, result["status"], result["failure"], result["attempts"], reused, summary)


def run_all(client: Client, planned: list[PlannedRun], runs_dir: Path, reusable: Callable[[PlannedRun], Path | None],
            on_done: Callable[[RunRecord], None]) -> list[RunRecord]:
    """Every planned run, in the plan's order: those `reusable` finds finished are read, not run.
    `on_done` sees each record as it comes (the progress bar)."""
    runs_dir.mkdir(parents=True, exist_ok=True)
    records: dict[str, RunRecord] = {}
    futures = {}
    for p in _unique(planned):
        found = reusable(p)
        if found is not None:
            records[p.key] = _read(p, found, {"status": "ok", "failure": "", "attempts": 0}, reused=True)
            on_done(records[p.key])
            continue
        future = client.submit(execute_run, p.scenario, p.overrides, p.key, str(runs_dir), key=f"run-{p.key}",
                               pure=False)
        futures[future] = p
    for future in as_completed(futures):
        p = futures[future]
        try:
            result = future.result()
        except (KilledWorker, FutureCancelledError) as exc:
            result = {"status": "failed", "failure": f"its worker died {ALLOWED_FAILURES + 1} times ({exc.__class__.__name__})",
                      "attempts": ALLOWED_FAILURES + 1}
        except Exception as exc:  # noqa: BLE001 - the campaign goes on and reports it
            result = {"status": "failed", "failure": f"{exc.__class__.__name__}: {exc}", "attempts": 1}
        records[p.key] = _read(p, runs_dir / p.key, result, reused=False)
        on_done(records[p.key])
    return [replace(records[p.key], planned=p) for p in planned]


def _unique(planned: Iterable[PlannedRun]) -> list[PlannedRun]:
    """One of each key: two cells that resolve to the same scenario share its run."""
    seen: dict[str, PlannedRun] = {}
    for p in planned:
        seen.setdefault(p.key, p)
    return list(seen.values())
