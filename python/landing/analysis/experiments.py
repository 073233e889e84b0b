"""Rerun the paper's studies from scratch: `landing experiments [--only NAMES] [--jobs N] [--out DIR]`.

fig2  the three USV strategies' x-t trajectories and goals
fig3  a lambda_s sweep: f_W at touchdown against the USV's distance travelled
fig4  the Calm strategy with a 10 s loss of the goal link from 0.02 s and from 5 s
fig5  multirotor altitude over time for several lambda_m
fig6  a lambda_m sweep over three latch phases: f_W at touchdown against the time to land
wavemap  Calm with the wave map known, learned online (landing.wavemap) and none, on the
         paper's wave and on a second one (another calm line and period), and the learned
         map against the true f_W at a few times
touchdown  how each run meets the deck, judged by [touchdown]: the strategies, Calm with
         each wave map, and Calm through the link faults (Fig. 4's losses, drops, delay)
rougher  Calm at half its lambda_s, landing in rougher water: lambda_m = 0 and 1e4 without the
         abort, lambda_m = 0 with it
readings the three strategies under each reading of the paper's costs (which terms count per
         stage, what R_s weighs, the Ride-the-Wave weight, eps_1), against the paper's four
         numbers

Every run is an ordinary `landing run` in its own folder, on its own LCM port,
named by a hash of its resolved scenario and of the code; a folder whose
summary is complete is reused when the command is repeated with the same
settings and code (--fresh reruns everything). The command writes one PNG per figure, results.json
(each experiment's rows and the stamp of the commit and machine that measured them), results.md
(every run's figures) and one page per experiment (NAME.md, landing.analysis.results_pages) into
--out. With --docs DIR it also writes the pages and their rows (experiments.json) into DIR, the
committed results pages (docs/results); `python -m landing.analysis.results_pages` rewrites them
from those rows without running anything.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from landing import config, paths, provenance  # plots selects the Agg backend before pyplot loads
from landing.bus import logs
from landing.analysis import plots, results_pages
import matplotlib.pyplot as plt  # noqa: E402,I001

LOSS = 10.0  # s, the link outage of Fig. 4


@dataclass(frozen=True)
class Run:
    label: str
    scenario: str
    overrides: tuple[str, ...] = ()

    def resolved(self) -> dict:
        return config.load(self.scenario, list(self.overrides))

    def key(self) -> str:
        text = json.dumps(self.resolved(), sort_keys=True) + provenance.code_fingerprint()
        return hashlib.sha256(text.encode()).hexdigest()[:12]


def _sweep(scenario: str, key: str, values, label: str) -> list[Run]:
    return [Run(f"{label}={v:g}", scenario, (f"{key}={v!r}",)) for v in values]


LAMBDA_S = (0.0, 1e2, 1e3, 1e4, 1e5, 1e6)
LAMBDA_M_ALTITUDE = (0.0, 3e3, 1e4, 2e4)
LAMBDA_M_SWEEP = (0.0, 1e3, 3e3, 6e3, 1e4, 1.3e4, 2e4, 3e4)
# s, landing.hold_time: when J_M^tilt switches on relative to the wave. What
# lambda_m changes is the wait from that moment, so Fig. 6 samples three
# phases of f_W's 5 s period; Fig. 5 shows the middle one.
LATCH_HOLD_TIMES = (1.5, 3.0, 4.5)


# The second wave of the wave-map study: the calm line at x = 15 m, between the USV's start
# and the multirotor's (the paper's is beyond both), and f_W's period 3.9 s instead of 5 s.
OTHER_WAVE = ("wave.calm_x=15.0", "wave.omega=0.8", "wave.wavenumber=1.0")
WAVES = {"paper wave": (), "calm at 15 m, 3.9 s": OTHER_WAVE}
WAVE_MAPS = ("known", "learned", "none")
# The learned map depends on the tilt sensor's noise: it runs once per seed (the other two
# do not use the sensor, and the link is ideal: their runs are the same for any seed).
LEARNED_SEEDS = (1, 2, 3, 4)


def _wave_map_runs() -> list[Run]:
    runs = []
    for name, overrides in WAVES.items():
        for kind in WAVE_MAPS:
            seeds = LEARNED_SEEDS if kind == "learned" else (None,)
            runs += [Run(f"{name}, {kind}" + (f", seed {seed}" if seed else ""), "calm",
                         (*overrides, f"wave_map={kind}", *((f"sim.seed={seed}",) if seed else ()))) for seed in seeds]
    return runs


def _lambda_m_runs(values, hold_times) -> list[Run]:
    return [Run(f"lambda_m={v:g}, latch +{h:g} s", "calm", (f"landing.lambda_m={v!r}", f"landing.hold_time={h!r}"))
            for h in hold_times for v in values]


# Readings of the paper's costs: overrides for all three strategies, and for one of them only.
# Scaled goal terms stand for the tracking sums' integral (each stage cost times dt = 0.1 s):
# only the costs' ratios matter. A Ride-the-Wave weight per sample is lambda_s / (N_W + 1).
ONCE = ("ocp.goal_costs_per_stage=false",)
ON_SPEEDS = ("usv.R=[0.1,0.1]", "usv.R_thrust=[0.0,0.0]")
INTEGRAL = (*ONCE, "uav.W=[10000.0,10000.0,1000.0]", "usv.W=[10000.0,0.0]")
READINGS: dict[str, tuple[tuple[str, ...], dict[str, tuple[str, ...]]]] = {
    "as written: goal terms once, R_s on the propeller speeds": ((*ONCE, *ON_SPEEDS), {}),
    "goal terms per stage, R_s on the speeds (the default before)": (ON_SPEEDS, {}),
    "integral: goal terms x 1/dt, R_s on the speeds": ((*INTEGRAL, *ON_SPEEDS), {"calm": ("usv.lambda_s=1e6",)}),
    "multirotor at 50 Hz (N = 100), goal terms once, R_s on the speeds":
        ((*ONCE, *ON_SPEEDS, "uav.horizon_steps=100"), {}),
    "goal terms once, R_s on the thrusts": (ONCE, {}),
    "goal terms per stage, R_s on the thrusts (the default)": ((), {}),
    "integral, R_s on the thrusts": (INTEGRAL, {"calm": ("usv.lambda_s=1e6",)}),
    "the default with eps_1 = 0.1 m": (("landing.eps1=0.1",), {}),
    "the default, Ride the Wave at lambda_s per sample": ((), {"ride_the_wave": ("usv.lambda_s=1.01e7",)}),
    "the default, Ride the Wave at weight 1 per sample (the sum as written)":
        ((), {"ride_the_wave": ("usv.lambda_s=101.0",)}),
    "per stage, R_s on the speeds in (rev/s)^2": (("usv.R=[0.002533,0.002533]", "usv.R_thrust=[0.0,0.0]"), {}),
}


def _reading_runs() -> list[Run]:
    return [Run(f"{name} | {scenario}", scenario, (*common, *only.get(scenario, ())))
            for name, (common, only) in READINGS.items() for scenario in results_pages.STRATEGIES]


# Calm with half its lambda_s lands in rougher water, where the moment of contact matters;
# without the abort (a deck speed no wave reaches), J_M^tilt alone times it, as in the paper.
ROUGHER = ("usv.lambda_s=5e4",)
NO_ABORT = ("landing.abort_deck_speed=100.0",)


# The strategies on the real sea (issue 15), each over seeds: the sea, its gusts and the IMU's
# noise all follow sim.seed.
SEA_SEEDS = tuple(range(1, 11))
SEA_CASES = {"Calm, known": (), "Calm, learned": ("wave_map=learned",), "Cooperative": ("usv.strategy=cooperative",),
             "Ride the Wave, known": ("usv.strategy=ride_the_wave",)}


# Calm on the real sea in a mean wind (issue 15 §3), over seeds: the gusts stay the sea scenario's.
WIND_SPEEDS = (0.0, 5.0, 10.0)  # m/s
WIND_SEEDS = (1, 2, 3)


EXPERIMENTS: dict[str, list[Run]] = {
    "fig2": [Run("Cooperative", "cooperative"), Run("Calm", "calm"), Run("Ride the Wave", "ride_the_wave")],
    "fig3": _sweep("calm", "usv.lambda_s", LAMBDA_S, "lambda_s"),
    "fig4": [
        Run("loss from 0.02 s", "calm", (f"link.loss_windows=[[0.02, {LOSS}]]",)),
        Run("loss from 5 s", "calm", (f"link.loss_windows=[[5.0, {LOSS}]]",)),
    ],
    "fig5": _lambda_m_runs(LAMBDA_M_ALTITUDE, LATCH_HOLD_TIMES[1:2]),
    "fig6": _lambda_m_runs(LAMBDA_M_SWEEP, LATCH_HOLD_TIMES),
    "wavemap": _wave_map_runs(),
    "touchdown": [
        Run("Cooperative", "cooperative"),
        Run("Calm", "calm"),
        Run("Calm, learned map (seed 1)", "calm", ("wave_map=learned",)),
        Run("Calm, no map", "calm", ("wave_map=none",)),
        Run("Ride the Wave", "ride_the_wave"),
        Run("Calm, loss from 0.02 s", "calm", (f"link.loss_windows=[[0.02, {LOSS}]]",)),
        Run("Calm, loss from 5 s", "calm", (f"link.loss_windows=[[5.0, {LOSS}]]",)),
        Run("Calm, 50 % of goals dropped", "calm", ("link.drop_probability=0.5",)),
        Run("Calm, 200 ms delay, 50 ms jitter", "calm", ("link.delay=0.2", "link.jitter=0.05")),
        Run("Ride the Wave, learned map (seed 1)", "ride_the_wave", ("wave_map=learned",)),
    ],
    "rougher": [
        Run("lambda_m=0, no abort", "calm", (*ROUGHER, *NO_ABORT, "landing.lambda_m=0.0")),
        Run("lambda_m=10000 (the default), no abort", "calm", (*ROUGHER, *NO_ABORT)),
        Run("lambda_m=0, abort on", "calm", (*ROUGHER, "landing.lambda_m=0.0")),
    ],
    "readings": _reading_runs(),
    "sea": [Run(f"{case} | seed {seed}", "sea", (*overrides, f"sim.seed={seed}"))
            for case, overrides in SEA_CASES.items() for seed in SEA_SEEDS],
    "wind": [Run(f"wind {speed:g} m/s | seed {seed}", "sea", (f"wind.speed={speed}", f"sim.seed={seed}"))
             for speed in WIND_SPEEDS for seed in WIND_SEEDS],
}


# --- running ------------------------------------------------------------------
class Progress:
    """A one-line progress bar on stderr."""

    def __init__(self, total: int):
        self.total, self.done, self._lock = total, 0, threading.Lock()
        self._draw()

    def step(self, note: str) -> None:
        with self._lock:
            self.done += 1
            self._draw(note)

    def _draw(self, note: str = "") -> None:
        width = 30
        filled = width * self.done // max(self.total, 1)
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} runs {note[:50]:<50}")
        if self.done == self.total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _complete(run_dir: Path) -> bool:
    path = run_dir / "summary.json"
    return path.exists() and json.loads(path.read_text()).get("complete") is True


def execute(run: Run, run_dir: Path, fresh: bool) -> dict:
    """The summary of `run`, from its folder if already complete there."""
    if fresh or not _complete(run_dir):
        cmd = [sys.executable, "-m", "landing.cli", "run", "--scenario", run.scenario, "--out", str(run_dir)]
        for override in run.overrides:
            cmd += ["--set", override]
        env = {**os.environ, "PYTHONPATH": str(paths.REPO_ROOT / "python")}
        with open(run_dir.parent / f"{run_dir.name}.out", "w") as out:
            subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT, env=env, check=False)
    if not (run_dir / "summary.json").exists():
        raise RuntimeError(f"run {run.label} ({run_dir}) left no summary; see {run_dir}.out")
    return json.loads((run_dir / "summary.json").read_text())


def run_all(names: list[str], out: Path, jobs: int, fresh: bool) -> dict[str, list[tuple[Run, Path, dict]]]:
    runs = {name: [(r, out / "runs" / r.key()) for r in EXPERIMENTS[name]] for name in names}  # shared runs once
    unique = {d: r for pairs in runs.values() for r, d in pairs}
    for d in unique:
        d.mkdir(parents=True, exist_ok=True)
    progress = Progress(len(unique))

    def job(item):
        run_dir, run = item
        summary = execute(run, run_dir, fresh)
        progress.step(run.label)
        return run_dir, summary

    with ThreadPoolExecutor(max_workers=jobs) as pool:
        summaries = dict(pool.map(job, unique.items()))
    return {name: [(r, d, summaries[d]) for r, d in pairs] for name, pairs in runs.items()}


# --- figures -----------------------------------------------------------------
def _panels(results, path: Path, suptitle: str) -> None:
    fig, axes = plt.subplots(len(results), 1, figsize=(7, 3 * len(results)), squeeze=False)
    for ax, (run, run_dir, _) in zip(axes[:, 0], results):
        plots.draw_x(ax, logs.read(run_dir))
        ax.set(title=run.label, xlabel="t (s)", ylabel="x (m)")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8, loc="best")
    fig.suptitle(suptitle)
    plots.save(fig, path)


def _scatter(results, x_key, y_key, xlabel, ylabel, path: Path, title: str, log_y: bool = False) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    for run, _, s in results:
        x, y = x_key(s), y_key(s)
        if x is not None and y is not None:
            ax.plot(x, y, "o", color="tab:blue")
            ax.annotate(run.label, (x, y), fontsize=7, xytext=(4, 4), textcoords="offset points")
    ax.set(xlabel=xlabel, ylabel=ylabel, title=title, yscale="log" if log_y else "linear")
    ax.grid(alpha=0.3)
    plots.save(fig, path)


def _altitudes(results, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    longest = None  # the deck of the longest run spans every touchdown
    for (run, run_dir, _), colour in zip(results, plt.cm.viridis(np.linspace(0, 0.9, len(results)))):
        log = logs.read(run_dir)
        ax.plot(log["UAV_STATE"].t, log["UAV_STATE"]["position"][:, 2], color=colour, label=run.label)
        if longest is None or len(log["USV_STATE"]) > len(longest["USV_STATE"]):
            longest = log
    ax.plot(longest["USV_STATE"].t, longest["USV_STATE"]["deck_height"], color="tab:gray", lw=0.8, label="deck")
    latches = [s["tilt_active_time"] for _, _, s in results if s["tilt_active_time"] is not None]
    if latches:  # the landing is what lambda_m changes
        ax.set_xlim(left=min(latches) - 5.0)
    ax.set(xlabel="t (s)", ylabel="z (m)", title="Multirotor altitude for several lambda_m (Calm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    plots.save(fig, path)


def _f_w(s):
    return s["touchdown"]["f_w"] if s["touchdown"] else None


def _lambda_m_tradeoff(results, path: Path) -> None:
    """Fig. 6: f_W at touchdown against the time from the latch to touchdown,
    one colour per lambda_m, one point per latch phase, the mean over phases joined."""
    by_lambda: dict[float, list[tuple[float, float]]] = {}
    for run, _, s in results:
        weight = run.resolved()["landing"]["lambda_m"]
        if s["time_to_land"] is not None:
            by_lambda.setdefault(weight, []).append((s["time_to_land"], _f_w(s)))
    fig, ax = plt.subplots(figsize=(6, 4))
    means = []
    for (weight, points), colour in zip(sorted(by_lambda.items()), plt.cm.viridis(np.linspace(0, 0.9, len(by_lambda)))):
        t, f = np.array(points).T
        ax.plot(t, f, "o", color=colour, alpha=0.45)
        means.append((t.mean(), f.mean()))
        ax.plot(*means[-1], "s", color=colour, ms=8, label=f"lambda_m = {weight:g} (mean of {len(t)})")
    if means:
        ax.plot(*np.array(means).T, "-", color="tab:gray", lw=0.8)
    ax.set(xlabel="time from the landing latch to touchdown (s)", ylabel="f_W at touchdown (m^2/s^2)",
           title="lambda_m trade-off over three latch phases (paper Fig. 6)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    plots.save(fig, path)


def _wave_map_comparison(results, path: Path) -> None:
    """The mean f_W over a period at the touchdown spot (how calm the water is where it
    lands) against the time to touchdown, per wave (panel) and wave map (marker), with the
    USV's distance travelled beside each point."""
    fig, axes = plt.subplots(1, len(WAVES), figsize=(5 * len(WAVES), 4), squeeze=False)
    markers = dict(zip(WAVE_MAPS, ("o", "s", "^")))  # learned: one point per seed
    for ax, name in zip(axes[0], WAVES):
        for kind, colour in zip(WAVE_MAPS, ("tab:blue", "tab:orange", "tab:green")):
            for i, (run, _, s) in enumerate(r for r in results if r[0].label.startswith(f"{name}, {kind}")):
                if s["touchdown"] is None:
                    continue
                point = (s["t_touchdown"], s["mean_f_w_at_touchdown"])
                ax.plot(*point, markers[kind], ms=8, color=colour, label=kind if i == 0 else None)
                ax.annotate(f"{s['usv_distance']:.1f} m", point, fontsize=7, xytext=(5, 4), textcoords="offset points")
        ax.set(xlabel="time to touchdown (s)", ylabel="mean f_W at the touchdown spot (m^2/s^2)",
               title=f"Calm, {name}", yscale="log")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    plots.save(fig, path)


def _learned_against_true(results, path: Path, label: str) -> None:
    """The first run whose label starts with `label` drawn as `landing plot` draws a learned run."""
    _, run_dir, _ = next(r for r in results if r[0].label.startswith(label))
    plots.plot_wave_map(logs.read(run_dir), path)


def _wave_map_figures(results, out: Path) -> None:
    _wave_map_comparison(results, out / "wavemap_comparison.png")
    _learned_against_true(results, out / "wavemap_learned.png", f"{next(iter(WAVES))}, learned")


def _sea_figures(results, out: Path) -> None:
    _touchdown_figure(results, out / "sea.png")
    _learned_against_true(results, out / "sea_wave_map.png", f"Calm, learned | seed {SEA_SEEDS[0]}")


FIGURES = {
    "fig2": lambda res, out: _panels(res, out / "fig2_strategies.png", "USV strategies (paper Fig. 2)"),
    "fig3": lambda res, out: _scatter(res, lambda s: s["usv_distance"], lambda s: s["mean_f_w_at_touchdown"],
                                      "USV distance travelled (m)", "mean f_W at the touchdown spot (m^2/s^2)",
                                      out / "fig3_lambda_s.png", "lambda_s trade-off (paper Fig. 3)", log_y=True),
    "fig4": lambda res, out: _panels(res, out / "fig4_link_loss.png", f"Calm with a {LOSS:g} s goal-link loss (paper Fig. 4)"),
    "fig5": lambda res, out: _altitudes(res, out / "fig5_altitude.png"),
    "fig6": lambda res, out: _lambda_m_tradeoff(res, out / "fig6_lambda_m.png"),
    "wavemap": _wave_map_figures,
    "touchdown": lambda res, out: _touchdown_figure(res, out / "touchdown.png"),
    "rougher": lambda res, out: _touchdown_figure(res, out / "rougher.png"),
    "sea": _sea_figures,
    "wind": lambda res, out: _touchdown_figure(res, out / "wind.png"),
}  # readings: a table only, its page


def _touchdown_figure(results, path: Path) -> None:
    """Each run's touchdown against the limits: vertical speed relative to the deck and the
    deck's tilt, one marker per outcome, the [touchdown] limits as lines."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    limits = results[0][0].resolved()["touchdown"]
    markers = {"landed": "o", "hard_landing": "X", "off_deck": "s"}
    for run, _, s in results:
        td = s["touchdown"]
        if td is None or s["outcome"] not in markers:
            continue
        point = (abs(td["v_rel_z"]), td["deck_tilt_deg"])
        ax.plot(*point, markers[s["outcome"]], ms=8, color="tab:green" if s["landed"] else "tab:red")
        ax.annotate(run.label, point, fontsize=7, xytext=(5, 3), textcoords="offset points")
    ax.axvline(limits["max_v_rel_z"], color="k", lw=0.8, ls="--", label="touchdown.max_v_rel_z")
    ax.axhline(limits["max_deck_tilt"], color="k", lw=0.8, ls=":", label="touchdown.max_deck_tilt")
    ax.set(xlabel="|v_rel,z| at contact (m/s)", ylabel="deck tilt at contact (deg)",
           title="Touchdowns against the limits (green: landed; red: a limit broken)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    plots.save(fig, path)


def _row(s: dict) -> dict:
    """A run's figures in results.json, as its summary.json gives them."""
    td = s.get("touchdown") or {}
    return {
        "outcome": s["outcome"],
        "violations": s["violations"],
        "landed": s["landed"],
        "t_touchdown": s["t_touchdown"],
        **{k: td.get(k) for k in ("x", "v_rel_z", "v_rel_xy", "deck_v_z", "deck_tilt_deg", "f_w")},
        **{k: s.get(k) for k in ("landing_attempts", "aborts", "usv_distance", "mean_f_w_at_touchdown",
                                 "consensus_time", "consensus_x", "arrival_time", "tilt_active_time",
                                 "time_to_land", "sim_time", "wall_time", "complete")},
        "uav_prediction_rms_m": (s.get("uav_prediction_error") or {}).get("rms_m"),
        **{f"deck_{k}": (s.get("deck_prediction") or {}).get(k)
           for k in ("rmse_height", "rmse_v_z", "rmse_height_still", "rmse_v_z_still")},
        "controllers": {v: {"median_ms": c["solve_ms"]["median"], "p99_ms": c["solve_ms"]["p99"],
                            "iterations_median": c["iterations_median"], "failures": c["failures"]}
                        for v, c in s["controllers"].items()},
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--only", nargs="+", choices=sorted(EXPERIMENTS), metavar="NAME",
                        help=f"experiments to run (default all: {', '.join(EXPERIMENTS)})")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="runs in parallel (default: cores)")
    parser.add_argument("--out", type=Path, default=paths.REPO_ROOT / "runs" / "experiments", help="output folder")
    parser.add_argument("--fresh", action="store_true", help="rerun even where a complete run exists")
    parser.add_argument("--docs", type=Path, nargs="?", const=results_pages.DEFAULT_DOCS, metavar="DIR",
                        help="also write the results pages and their rows into DIR (default: docs/results)")


def _merged(path: Path, fresh: dict) -> dict:
    """The experiments in the results file `path`, those measured now replacing theirs, in EXPERIMENTS' order.
    An older file's bare lists of rows (no stamp) are dropped."""
    results = json.loads(path.read_text()) if path.exists() else {}
    results = {name: entry for name, entry in results.items() if isinstance(entry, dict)} | fresh
    return {name: results[name] for name in EXPERIMENTS if name in results}


def main(args: argparse.Namespace) -> int:
    names, jobs = args.only or list(EXPERIMENTS), max(1, args.jobs)
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        done = run_all(names, args.out, jobs, args.fresh)
    except (config.ConfigError, RuntimeError) as exc:
        print(f"landing experiments: {exc}", file=sys.stderr)
        return 1
    fresh = {}
    for name in names:
        if name in FIGURES:
            FIGURES[name](done[name], args.out)
        runs = [{"run": r.label, "scenario": r.scenario, "overrides": list(r.overrides),
                 "folder": str(d.relative_to(args.out)), **_row(s)} for r, d, s in done[name]]
        fresh[name] = {"stamp": provenance.stamp(f"landing experiments --only {name}"), "jobs": jobs, "runs": runs}
    # earlier --only runs keep their rows; the experiments measured now replace theirs
    results = _merged(args.out / "results.json", fresh)
    (args.out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (args.out / "results.md").write_text(results_pages.all_runs_page(results))
    results_pages.write(results, args.out)
    print(results_pages.all_runs_page(results))
    print(f"figures, results and pages in {args.out}")
    if args.docs:
        rows = _merged(args.docs / results_pages.ROWS_FILE, results_pages.docs_rows(fresh))
        args.docs.mkdir(parents=True, exist_ok=True)
        (args.docs / results_pages.ROWS_FILE).write_text(json.dumps(rows, indent=1) + "\n")
        results_pages.write(rows, args.docs)
        for name in fresh:
            for figure, _ in results_pages.PAGE_FIGURES.get(name, ()):
                shutil.copyfile(args.out / figure, args.docs / figure)
        print(f"results pages in {args.docs}")
    return 0
