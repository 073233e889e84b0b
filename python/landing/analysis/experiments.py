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
sea      each strategy on the real sea (scenario sea) over 10 seeds, and the learned map
         against the hull's true expected tilt
wind     Calm on the real sea in a mean wind of 0, 5 and 10 m/s over 3 seeds

Each study is a campaign spec shipped with the package (landing/campaign/specs/<name>.toml,
a case per run) and runs through the campaign engine (landing.campaign.engine: a
LocalCluster of --jobs workers), as `landing campaign` runs it: every run an ordinary
`landing run` in its own folder, on its own LCM port, named by a hash of its resolved
scenario and of the code; a folder whose summary is complete is reused when the command
is repeated with the same settings and code (--fresh reruns everything). The command writes one PNG per figure, results.json
(each experiment's rows and the stamp of the commit and machine that measured them), results.md
(every run's metrics) and one page per experiment (NAME.md, landing.analysis.results_pages) into
--out. With --docs DIR it also writes the pages and their rows (experiments.json) into DIR, the
committed results pages (docs/results); `python -m landing.analysis.results_pages` rewrites them
from those rows without running anything.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np

from landing import paths, provenance
from landing.analysis import results_pages
from landing.bus import logs
from landing.campaign import cli as campaign_cli, engine, spec as campaign_spec
from landing.campaign.spec import PlannedRun
from landing.run import deck_forecast, plots
import matplotlib.pyplot as plt  # noqa: E402,I001 - after landing.run.plots, which selects the Agg backend

SPEC_DIR = Path(__file__).resolve().parent.parent / "campaign" / "specs"
# The studies, in the order they run and are tabulated: each is the campaign spec of its name.
STUDIES = ("fig2", "fig3", "fig4", "fig5", "fig6", "wavemap", "touchdown", "rougher", "readings", "sea", "wind",
           "iteration_budget")
EXPERIMENTS = {name: campaign_spec.load(SPEC_DIR / f"{name}.toml") for name in STUDIES}
WAVE_MAPS = ("known", "learned", "none")


def run_all(names: list[str], out: Path, jobs: int, fresh: bool) -> dict[str, list[tuple[PlannedRun, Path, dict]]]:
    """The studies' runs on a LocalCluster of `jobs` workers, as `landing campaign` runs them; a run
    two studies share runs once, and one whose folder out/runs/<key> holds a complete summary is
    reused (unless `fresh`)."""
    fingerprint = provenance.code_fingerprint()
    planned = {name: EXPERIMENTS[name].runs(fingerprint) for name in names}
    every = [p for runs in planned.values() for p in runs]

    def reusable(p: PlannedRun) -> Path | None:
        folder = out / "runs" / p.key
        return folder if not fresh and engine.complete(folder) else None

    progress = campaign_cli.Progress(len({p.key for p in every}))
    try:
        with engine.client(jobs, None) as client:
            records = {r.planned.key: r for r in engine.run_all(client, every, out / "runs", reusable, progress)}
    finally:
        progress.close()
    missing = [r for r in records.values() if r.summary is None]
    if missing:
        r = missing[0]
        raise RuntimeError(f"run {r.planned.label} ({r.folder}) left no summary: {r.failure}")
    return {name: [(p, records[p.key].folder, records[p.key].summary) for p in runs] for name, runs in planned.items()}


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
    waves = _waves(results)
    fig, axes = plt.subplots(1, len(waves), figsize=(5 * len(waves), 4), squeeze=False)
    markers = dict(zip(WAVE_MAPS, ("o", "s", "^")))  # learned: one point per seed
    for ax, name in zip(axes[0], waves):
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


def _waves(results) -> list[str]:
    """The waves of the wave-map study, in its order: what its labels hold before ", <wave map>"."""
    return list(dict.fromkeys(run.label.split(", ")[0] for run, _, _ in results))


def _learned_against_true(results, path: Path, label: str) -> None:
    """The first run whose label starts with `label` drawn as `landing plot` draws a learned run."""
    _, run_dir, _ = next(r for r in results if r[0].label.startswith(label))
    plots.plot_wave_map(logs.read(run_dir), path)


def _wave_map_figures(results, out: Path) -> None:
    _wave_map_comparison(results, out / "wavemap_comparison.png")
    _learned_against_true(results, out / "wavemap_learned.png", f"{_waves(results)[0]}, learned")


def _sea_figures(results, out: Path) -> None:
    _touchdown_figure(results, out / "sea.png")
    _learned_against_true(results, out / "sea_wave_map.png", "Calm, learned | seed")
    _forecast_skill_figure(results, out / "sea_forecast_skill.png")


def _forecast_skill_figure(results, path: Path) -> None:
    """The USV's deck-motion forecast against the horizon, over every run (summary deck_forecast):
    the skill against the climatology and against persistence, the median over the runs and the
    band between their 10th and 90th percentiles."""
    forecasts = [s["deck_forecast"] for _, _, s in results if s.get("deck_forecast")]
    if not forecasts:
        return
    horizons = forecasts[0]["horizons"]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), sharey=True)
    for ax, name in zip(axes, deck_forecast.OUTPUTS):
        for key, label, color in (("skill_climatology", "against the climatology", "tab:blue"),
                                  ("skill_persistence", "against persistence", "tab:orange")):
            values = np.array([[np.nan if v is None else v for v in f[key][name]] for f in forecasts])
            low, median, high = np.nanpercentile(values, [10, 50, 90], axis=0)
            ax.plot(horizons, median, "o-", color=color, ms=3, label=f"{label}: median")
            ax.fill_between(horizons, low, high, color=color, alpha=0.2, label=f"{label}: 10-90 %")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set(title=name, xlabel="horizon (s)", ylim=(-1.0, 1.0))
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("skill 1 - MSE / MSE_reference")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"The USV's deck-motion forecast over {len(forecasts)} runs on the sea")
    plots.save(fig, path)


def _loss(results) -> float:
    """How long (s) Fig. 4's goal link is lost: its first run's loss window."""
    return results[0][0].resolved()["link"]["loss_windows"][0][1]


FIGURES = {
    "fig2": lambda res, out: _panels(res, out / "fig2_strategies.png", "USV strategies (paper Fig. 2)"),
    "fig3": lambda res, out: _scatter(res, lambda s: s["usv_distance"], lambda s: s["mean_f_w_at_touchdown"],
                                      "USV distance travelled (m)", "mean f_W at the touchdown spot (m^2/s^2)",
                                      out / "fig3_lambda_s.png", "lambda_s trade-off (paper Fig. 3)", log_y=True),
    "fig4": lambda res, out: _panels(res, out / "fig4_link_loss.png",
                                     f"Calm with a {_loss(res):g} s goal-link loss (paper Fig. 4)"),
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
    """A run's metrics in results.json, as its summary.json gives them."""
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
                            "max_ms": c["solve_ms"]["max"], "solves": c["solves"],
                            "iterations_median": c["iterations_median"], "failures": c["failures"],
                            "capped": c["capped"], "capped_applied": c["capped_applied"]}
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
    except (campaign_spec.SpecError, RuntimeError) as exc:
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
