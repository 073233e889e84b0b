"""`landing campaign`: the spec read strictly, the Wilson interval, and campaigns on the real
engine: a LocalCluster, and a `dask scheduler` with two `dask worker` processes of which one is
killed mid-run (its run is retried once, nothing is lost or counted twice)."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from landing.campaign import report, spec as campaign_spec
from landing.campaign.table import wilson
from landing.paths import REPO_ROOT

DASK = Path(sys.executable).with_name("dask")
# Cooperative lands at about 9 s; a deck tilt limit of 0.01 deg judges every touchdown hard, one of
# 90 deg with loose speed limits lands it: two cells whose success rates differ.
SHORT = textwrap.dedent("""\
    name = "short"
    description = "Cooperative judged by two tilt limits"
    scenarios = ["cooperative"]
    seeds = [1, 2]
    set = ["sim.duration=12.0", "touchdown.max_v_rel_z=20.0", "touchdown.max_v_rel_xy=20.0"]
    [grid]
    "touchdown.max_deck_tilt" = [0.01, 90.0]
    """)
# The campaigns run: one run a cell (the paper's wave has nothing random for a seed to change).
ONE_SEED = SHORT.replace("seeds = [1, 2]", "seeds = [1]")


def _spec(tmp_path: Path, text: str, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _campaign(*args, timeout=600, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "landing.cli", "campaign", *map(str, args)], cwd=REPO_ROOT,
                          capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})})


@pytest.mark.parametrize("edit, named", [
    (lambda s: "colour = 'blue'\n" + s, "spec.toml: colour: unknown key"),
    (lambda s: s.replace('description = "Cooperative judged by two tilt limits"\n', ""), "description: missing"),
    (lambda s: s.replace('"touchdown.max_deck_tilt" = [0.01, 90.0]', ""), "[grid] is empty"),
    (lambda s: s.replace('"touchdown.max_deck_tilt" = [0.01, 90.0]', '"touchdown.max_tilt" = [1.0]'),
     "grid.touchdown.max_tilt: --set touchdown.max_tilt: unknown key"),
    (lambda s: s.replace("[0.01, 90.0]", "[]"), "grid.touchdown.max_deck_tilt: no values"),
    (lambda s: s.replace("[0.01, 90.0]", "[0.01, 120.0]"), "touchdown.max_deck_tilt"),
    (lambda s: s.replace("seeds = [1, 2]", "seeds = [1, 1]"), "seeds: [1, 1] repeats a seed"),
    (lambda s: s.replace("seeds = [1, 2]", "seeds = 0"), "seeds: empty"),
    (lambda s: s.replace('scenarios = ["cooperative"]', 'scenarios = ["nowhere"]'), "no scenario named 'nowhere'"),
    (lambda s: s.replace('"sim.duration=12.0"', '"sim.durations=12.0"'), "set: --set sim.durations: unknown key"),
    (lambda s: 'baseline = "Calm"\n' + s, "baseline: 'Calm' is not the label of one of its cases"),
])
def test_a_malformed_spec_is_refused_by_name(tmp_path, edit, named):
    path = _spec(tmp_path, edit(SHORT))
    with pytest.raises(campaign_spec.SpecError) as err:
        campaign_spec.load(path).runs("code")
    assert str(err.value).startswith(str(path)) and named in str(err.value)


def test_the_command_exits_2_on_a_bad_spec_before_any_run(tmp_path):
    path = _spec(tmp_path, "colour = 'blue'\n" + SHORT)
    done = _campaign(path, "--out", tmp_path / "out", timeout=60)
    assert done.returncode == 2 and f"{path}: colour: unknown key" in done.stderr
    assert not (tmp_path / "out").exists()


def test_the_product_of_scenarios_grid_cases_and_seeds(tmp_path):
    text = SHORT.replace('scenarios = ["cooperative"]', 'scenarios = ["cooperative", "calm"]') + textwrap.dedent("""\
        [[case]]
        label = "ideal link"
        set = []
        [[case]]
        label = "lossy link"
        set = ["link.drop_probability=0.5"]
        """)
    runs = campaign_spec.load(_spec(tmp_path, text)).runs("code")
    assert len(runs) == 2 * 2 * 2 * 2 and len({r.key for r in runs}) == 16
    assert runs[0].cell == "cooperative | touchdown.max_deck_tilt=0.01 | ideal link"
    assert runs[0].label == "ideal link | cooperative | touchdown.max_deck_tilt=0.01 | seed 1"
    assert len({r.label for r in runs}) == len(runs)  # each run named once
    assert runs[0].overrides[-2:] == ("touchdown.max_deck_tilt=0.01", "sim.seed=1")
    assert runs[3].overrides[-2:] == ("touchdown.max_deck_tilt=90.0", "sim.seed=2")  # cases outermost, seeds inner
    assert runs[8].cell == "cooperative | touchdown.max_deck_tilt=0.01 | lossy link"
    assert runs[8].overrides[-2:] == ("link.drop_probability=0.5", "sim.seed=1")
    # the key is the resolved scenario's and the code's: another code, other keys
    assert {r.key for r in campaign_spec.load(_spec(tmp_path, text)).runs("other")}.isdisjoint({r.key for r in runs})


def test_cases_of_their_own_scenario_and_no_seeds_keep_each_scenario_s_seed(tmp_path):
    """How `landing experiments` names its studies' runs: a case per run on its own scenario."""
    text = textwrap.dedent("""\
        name = "own"
        description = "cases on their own scenarios, no seeds"
        [[case]]
        label = "Calm"
        scenario = "calm"
        set = []
        [[case]]
        label = "Cooperative, lossy"
        scenario = "cooperative"
        set = ["link.drop_probability=0.5"]
        """)
    runs = campaign_spec.load(_spec(tmp_path, text)).runs("code")
    assert [(r.label, r.scenario, r.overrides) for r in runs] == [
        ("Calm", "calm", ()), ("Cooperative, lossy", "cooperative", ("link.drop_probability=0.5",))]
    assert runs[0].seed == runs[0].resolved()["sim"]["seed"]
    no_scenario = text.replace('scenario = "calm"\n', "")
    with pytest.raises(campaign_spec.SpecError, match="scenarios: missing"):
        campaign_spec.load(_spec(tmp_path, no_scenario, "other.toml"))


def test_the_wilson_interval_is_scipys():
    stats = pytest.importorskip("scipy.stats")
    for k, n in ((0, 1), (0, 20), (7, 20), (19, 20), (20, 20), (50, 500)):
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)


def test_the_difference_of_two_rates_has_newcombes_interval_and_a_median_difference_a_bootstrap_one():
    # Newcombe (1998), Statistics in Medicine 17, table II, example (a): 56/70 against 48/80
    d, low, high = report.rate_difference(56, 70, 48, 80)
    assert (d, low, high) == pytest.approx((0.2, 0.0524, 0.3339), abs=1e-4)
    # paired differences 1 apart everywhere: the median and every resample's median are 1
    assert report.median_difference([(3.0, 2.0)] * 9) == pytest.approx((1.0, 1.0, 1.0))
    assert report.median_difference([]) is None


def test_the_success_rate_figure_draws_a_cell_that_always_landed(tmp_path):
    """40 of 40: the Wilson interval's upper end rounds to just below the rate."""
    cells = {f"cell {k}": {"runs": 40, "landed": k, "rate": k / 40, "interval": wilson(k, 40)} for k in (40, 39, 0)}
    report.success_rate_figure(cells, tmp_path / "rate.png")
    assert (tmp_path / "rate.png").stat().st_size > 0


def _rows(out: Path) -> list[dict]:
    with (out / "runs.csv").open() as f:
        return list(csv.DictReader(f))


def _check_against_summaries(out: Path, rows: list[dict]) -> None:
    """Each row says what its run's own summary says; the report's rates are those of the rows."""
    report = (out / "report.md").read_text()
    by_cell: dict[str, list[bool]] = {}
    for r in rows:
        summary = json.loads((out / r["folder"] / "summary.json").read_text())
        assert r["status"] == "ok" and r["outcome"] == summary["outcome"]
        assert float(r["touchdown.v_rel_z"]) == summary["touchdown"]["v_rel_z"]
        assert summary["overrides"][-1] == f"sim.seed={r['seed']}"
        by_cell.setdefault(r["cell"], []).append(summary["outcome"] == "landed")
    for cell, landed in by_cell.items():
        name = cell.replace("|", "\\|")  # a markdown table cell
        assert f"| {name} | {len(landed)} | {sum(landed)} | {sum(landed) / len(landed):.2f} |" in report
    assert {sum(v) for v in by_cell.values()} == {0, 1}  # the tilt limit of 0.01 deg lands none, 90 deg its run
    for png in ("success_rate.png", "touchdown_cdf.png", "distributions.png"):
        assert (out / png).stat().st_size > 0


@pytest.mark.system
def test_a_local_cluster_runs_the_campaign_and_a_repeat_reuses_it(tmp_path):
    path, out = _spec(tmp_path, ONE_SEED), tmp_path / "short-1"
    done = _campaign(path, "--out", out, "--workers", 2)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Dask dashboard at http" in done.stderr
    rows = _rows(out)
    assert len(rows) == 2 and {r["attempts"] for r in rows} == {"1"} and {r["reused"] for r in rows} == {"False"}
    _check_against_summaries(out, rows)
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(r["key"] for r in rows)  # no partial left
    assert not list((out / "runs").glob("*/*.png"))  # a campaign's runs draw no figures
    # tabulated again without running: the same rows and rates
    before = (out / "report.md").read_text()
    again = _campaign(path, "--out", out, "--report-only", timeout=120)
    assert again.returncode == 0, again.stdout + again.stderr
    tabulated = (out / "report.md").read_text()
    assert _rows(out) == rows and "Tabulated again by `landing campaign" in tabulated
    assert "Measured by `landing campaign" in tabulated and "2 run now and 0 reused" in tabulated  # kept
    assert before.split("## Success rate")[1] == (out / "report.md").read_text().split("## Success rate")[1]
    # a new campaign folder of the same name beside it: every run found finished, none run again
    again = _campaign(path, "--out", tmp_path / "short-2", "--workers", 1)
    assert again.returncode == 0, again.stdout + again.stderr
    reused = _rows(tmp_path / "short-2")
    assert {r["reused"] for r in reused} == {"True"} and [r["folder"] for r in reused] == [
        str(out / r["folder"]) for r in rows]
    assert not (tmp_path / "short-2" / "runs").exists() or not any((tmp_path / "short-2" / "runs").iterdir())


def _wait_for(predicate, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        found = predicate()
        if found:
            return found
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.system
def test_a_scheduler_and_two_workers_finish_the_campaign_when_one_worker_is_killed(tmp_path):
    """The runs go to a `dask scheduler` started here with two `dask worker` processes. As soon as
    both workers hold a run, one worker is killed: its run is retried on the other, and the
    campaign's two rows are each run once to completion."""
    env = {**os.environ, "DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1"}
    scheduler_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", "0", "--dashboard-address", ":0",
                               "--scheduler-file", scheduler_file], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)]
    try:
        _wait_for(lambda: scheduler_file.exists() and scheduler_file.stat().st_size, 60, "the scheduler")
        address = json.loads(scheduler_file.read_text())["address"]
        workers = [subprocess.Popen([DASK, "worker", address, "--nthreads", "1", "--no-nanny", "--host", "127.0.0.1"],
                                    env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    start_new_session=True) for _ in range(2)]
        procs += workers
        path, out = _spec(tmp_path, ONE_SEED), tmp_path / "short-1"
        campaign = subprocess.Popen([sys.executable, "-m", "landing.cli", "campaign", path, "--out", out,
                                     "--scheduler", address], cwd=REPO_ROOT, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
        # both workers hold a run once two attempts run; kill the first worker
        _wait_for(lambda: len(list((out / "runs").glob("*.partial"))) >= 2 if (out / "runs").exists() else False,
                  120, "two runs in progress")
        time.sleep(1.0)
        os.killpg(workers[0].pid, signal.SIGKILL)
        stdout, stderr = campaign.communicate(timeout=600)
        assert campaign.returncode == 0, stdout + stderr
        rows = _rows(out)
        assert len(rows) == 2 and len({r["key"] for r in rows}) == 2
        assert sorted(r["attempts"] for r in rows) == ["1", "2"]  # the killed worker's run, retried once
        _check_against_summaries(out, rows)
        assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(r["key"] for r in rows)
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
                p.wait(timeout=30)



def test_every_shipped_spec_resolves_and_names_its_runs_once():
    """The shipped specs (the studies of `landing experiments` among them) resolve run by run,
    each study's labels are distinct (its page's rows), and the studies are the experiments'."""
    from landing.analysis.experiments import EXPERIMENTS, STUDIES
    from landing.campaign.cli import SPEC_DIR

    for path in sorted(SPEC_DIR.glob("*.toml")):
        runs = campaign_spec.load(path).runs("code")
        assert runs and len({r.label for r in runs}) == len(runs), path
    assert set(EXPERIMENTS) == set(STUDIES) and all((SPEC_DIR / f"{s}.toml").is_file() for s in STUDIES)
