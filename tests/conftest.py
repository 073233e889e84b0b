"""Helpers shared by the tests that drive `landing run` as a user would."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import lcm
import pytest
from filelock import FileLock

from landing import config
from landing.bus import channels, logs
from landing.bus.messages import multirotor_state_t
from landing.paths import REPO_ROOT


# The `landing run` command of the tests. Its figures cost more than a short run (matplotlib's
# start-up and three PNGs): a run draws them only where a test looks at them.
LANDING_RUN = [sys.executable, "-m", "landing.cli", "run"]
NO_FIGURES = "--no-figures"


@dataclass(frozen=True)
class Run:
    """A `landing run` a test makes: what it is, its scenario, its overrides, and whether it draws its figures."""

    label: str
    scenario: str
    overrides: tuple[str, ...] = ()
    figures: bool = False

    def resolved(self) -> dict:
        return config.load(self.scenario, list(self.overrides))


def execute(run: Run, out) -> dict:
    """The summary of `run`, made by `landing run` into the folder `out` (its output beside it)."""
    cmd = [*LANDING_RUN, "--scenario", run.scenario, "--out", str(out), *([] if run.figures else [NO_FIGURES])]
    cmd += [a for o in run.overrides for a in ("--set", o)]
    with open(out.parent / f"{out.name}.out", "w") as printed:
        subprocess.run(cmd, stdout=printed, stderr=subprocess.STDOUT, cwd=REPO_ROOT, check=False)
    assert (out / "summary.json").exists(), f"run {run.label} left no summary; see {out}.out"
    return json.loads((out / "summary.json").read_text())


def execute_runs(runs: dict[str, Run], root, shared: SharedRuns | None = None, names: tuple[str, ...] = ()) -> dict:
    """name -> (summary, log) of each run, each in its own folder under root, and of the shared runs
    `names`: all of them two at a time."""

    def one(item):
        name, run = item
        if run is None:
            return name, shared[name][:2]
        out = root / name
        out.mkdir()
        return name, (execute(run, out), logs.read(out))

    with ThreadPoolExecutor(max_workers=2) as pool:
        return dict(pool.map(one, [*((n, None) for n in names), *runs.items()]))


# The runs that tests of several modules look at: each is made once per session, whichever test asks
# first, and shared by every pytest-xdist worker through a lock on its folder.
SHARED = {
    "cooperative": Run("cooperative", "cooperative", figures=True),
    # check_inertia factorises every KKT system with MUMPS too, and changes nothing else
    "calm": Run("calm, every KKT system's inertia checked against MUMPS", "calm", ("ocp.check_inertia=true",)),
    "calm_2s_recorded": Run("calm for 2 s, every problem recorded", "calm",
                            ("sim.duration=2", "ocp.record_problems=true")),
}


class SharedRuns:
    """name -> (summary, log, folder) of the SHARED runs, each made on first use."""

    def __init__(self, root: Path):
        self.root = root
        self._read: dict[str, tuple] = {}

    def __getitem__(self, name: str) -> tuple[dict, logs.RunLog, Path]:
        if name not in self._read:
            out = self.root / name
            with FileLock(str(out) + ".lock"):
                if not (out / "summary.json").exists():
                    out.mkdir(exist_ok=True)
                    execute(SHARED[name], out)
            self._read[name] = (json.loads((out / "summary.json").read_text()), logs.read(out), out)
        return self._read[name]


@pytest.fixture(scope="session")
def shared_runs(tmp_path_factory) -> SharedRuns:
    base = tmp_path_factory.getbasetemp()
    root = (base.parent if "PYTEST_XDIST_WORKER" in os.environ else base) / "shared_runs"  # one for all workers
    root.mkdir(exist_ok=True)
    return SharedRuns(root)


def completed(runs: dict, name: str) -> dict:
    """The summary of run `name` of execute_runs' result, which must have run to its end."""
    s = runs[name][0]
    assert s["complete"] and s["failure"] is None, f"{name} did not complete: {s['failure']}"
    return s


def assert_soft_touchdown(s: dict) -> None:
    """The run of summary `s` met the deck within every limit of [touchdown] but, perhaps, the deck's tilt:
    what the landing law guarantees whatever the strategy (the Cooperative one is blind to the waves' tilt)."""
    assert s["outcome"] in ("landed", "hard_landing"), s["outcome"]
    assert [v["limit"] for v in s["violations"]] in ([], ["touchdown.max_deck_tilt"]), s["violations"]


def landing_run(out, *args, figures: bool = False, **popen):
    """`landing run` of the cooperative scenario (unless `args` name another) into `out`, started."""
    cmd = [*LANDING_RUN, "--scenario", "cooperative", "--out", str(out), *([] if figures else [NO_FIGURES]), *args]
    return subprocess.Popen(cmd, cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **popen)


def finished(proc, timeout=600):
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def wait_for_child(out, name, timeout=60):
    """pid of the run's child `name` once it is up (its log file exists)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = subprocess.run(["pgrep", "-f", f"{name}.*{out}"], capture_output=True, text=True).stdout.split()
        if found and (out / "log.lcm").exists():
            return int(found[0])
        time.sleep(0.1)
    raise AssertionError(f"{name} did not start")


def no_process_left(out):
    assert subprocess.run(["pgrep", "-f", str(out)], capture_output=True).returncode == 1, "a child outlived the run"


def wait_for_sim_time(out, t, timeout=120):
    """Listen on the run's bus until the simulator publishes a multirotor state of time >= t (s)."""
    deadline = time.monotonic() + timeout
    while not (out / "lcm_url").exists():
        assert time.monotonic() < deadline, "the run has no bus"
        time.sleep(0.05)
    bus = lcm.LCM((out / "lcm_url").read_text().strip())
    seen = []
    sub = bus.subscribe(channels.channel("UAV_STATE"), lambda _, data: seen.append(multirotor_state_t.decode(data).utime))
    while not seen or seen[-1] < t * 1e6:
        assert time.monotonic() < deadline, f"the simulation did not reach t = {t} s"
        bus.handle_timeout(100)
    bus.unsubscribe(sub)
