"""A campaign's report: report.md and its figures, from the cells' metrics (landing.campaign.table).

success_rate.png: each cell's success rate (outcome landed) with its Wilson 95 % interval;
touchdown_cdf.png: per cell, the CDFs of |v_rel,z| and of the deck tilt at touchdown, with the
touchdown limits; distributions.png: box plots of the time to land, the USV's travel and each
controller's solve p99 per cell.
"""
from __future__ import annotations

import math
from collections import Counter

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from landing.run import plots  # selects the Agg backend
from landing.campaign.table import DISTRIBUTIONS, wilson

BOOTSTRAP_RESAMPLES = 10000  # of the seeds, for the interval of a median paired difference
BOOTSTRAP_SEED = 0

CDFS = ("|v_rel,z| at touchdown (m/s)", "deck tilt at touchdown (deg)")
LIMIT_OF = {"|v_rel,z| at touchdown (m/s)": "max_v_rel_z", "deck tilt at touchdown (deg)": "max_deck_tilt"}
BOXES = ("time to land (s)", "USV travel (m)", "uav_mpc solve p99 (ms)", "usv_mpc solve p99 (ms)")


def success_rate_figure(cells: dict, path: Path) -> None:
    names = list(cells)
    rate = np.array([cells[c]["rate"] for c in names])
    low, high = np.array([cells[c]["interval"] for c in names]).T
    fig, ax = plt.subplots(figsize=(7, 0.5 * len(names) + 1.5))
    y = np.arange(len(names))
    ax.barh(y, rate, color="tab:green", alpha=0.7)
    # the Wilson interval of k = n ends at the rate itself, up to rounding either side of it
    ax.errorbar(rate, y, xerr=np.clip([rate - low, high - rate], 0, None), fmt="none", ecolor="k", capsize=4)
    for i, c in enumerate(names):
        ax.annotate(f"{cells[c]['landed']}/{cells[c]['runs']}", (1.01, i), va="center", fontsize=8,
                    xycoords=("axes fraction", "data"))
    ax.set(yticks=y, yticklabels=names, xlim=(0, 1), xlabel="landed within the limits (Wilson 95 % interval)",
           title="Success rate per cell")
    ax.invert_yaxis()
    ax.grid(alpha=0.3, axis="x")
    plots.save(fig, path)


def touchdown_cdf_figure(cells: dict, limits: dict, path: Path) -> None:
    fig, axes = plt.subplots(1, len(CDFS), figsize=(6 * len(CDFS), 4))
    for ax, name in zip(axes, CDFS):
        for c, colour in zip(cells, plt.cm.tab10(np.arange(len(cells)) % 10)):
            v = np.sort(cells[c]["values"][name])
            if v.size:
                ax.step(v, np.arange(1, v.size + 1) / v.size, where="post", color=colour, label=c)
        if limits.get(LIMIT_OF[name]) is not None:
            ax.axvline(limits[LIMIT_OF[name]], color="k", ls="--", lw=0.8, label=f"touchdown.{LIMIT_OF[name]}")
        ax.set(xlabel=name, ylabel="fraction of touchdowns", ylim=(0, 1.02))
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Touchdowns per cell (every contact with the deck, landed or not)")
    plots.save(fig, path)


def distributions_figure(cells: dict, path: Path) -> None:
    fig, axes = plt.subplots(len(BOXES), 1, figsize=(7, 2.4 * len(BOXES)), sharex=True)
    names = list(cells)
    for ax, name in zip(axes, BOXES):
        data = [cells[c]["values"][name] for c in names]
        present = [i for i, d in enumerate(data) if d]
        if present:
            ax.boxplot([data[i] for i in present], positions=present, vert=True, widths=0.5)
        ax.set(ylabel=name)
        ax.grid(alpha=0.3, axis="y")
    axes[-1].set_xticks(range(len(names)), names, rotation=20, ha="right", fontsize=7)
    plots.save(fig, path)


def _md(text) -> str:
    """Text for a markdown table cell: a cell's name holds '|'."""
    return str(text).replace("|", "\\|")


def _fmt(stats: dict | None, digits: int) -> str:
    return "-" if stats is None else f"{stats['median']:.{digits}f} / {stats['p90']:.{digits}f} / {stats['max']:.{digits}f}"


def _counts(counts: dict) -> str:
    return ", ".join(f"{k} {n}" for k, n in counts.items()) or "-"


def _outcomes(not_landed: list[dict]) -> str:
    """How the runs that did not land ended, e.g. 'hard_landing 2, no_touchdown 1'."""
    return _counts(dict(sorted(Counter(m["outcome"] for m in not_landed).items())))


def rate_difference(landed: int, n: int, landed_0: int, n_0: int) -> tuple[float, float, float]:
    """p - p_0 of two success rates and Newcombe's 95 % interval of it, from the two Wilson intervals
    (his method 10, for independent samples: at the same seeds it is conservative)."""
    p, p0 = landed / n, landed_0 / n_0
    (low, high), (low0, high0) = wilson(landed, n), wilson(landed_0, n_0)
    d = p - p0
    return d, d - math.hypot(p - low, high0 - p0), d + math.hypot(high - p, p0 - low0)


def median_difference(pairs: list[tuple[float, float]]) -> tuple[float, float, float] | None:
    """The median of the paired differences a - b and its 95 % bootstrap interval over the pairs
    (percentile method, a seeded generator); None without pairs."""
    if not pairs:
        return None
    d = np.array([a - b for a, b in pairs])
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    medians = np.median(d[rng.integers(0, d.size, (BOOTSTRAP_RESAMPLES, d.size))], axis=1)
    low, high = np.percentile(medians, [2.5, 97.5])
    return float(np.median(d)), float(low), float(high)


def comparison(spec, cells: dict) -> list[str]:
    """Each cell against its spec's baseline case in the same scenario and grid, at the seeds both ran."""
    if not spec.baseline:
        return []
    lines = ["", f"## Against {spec.baseline}", "",
             f"Each cell against the case `{spec.baseline}` of the same scenario and grid, at the seeds both ran: "
             "the difference in success rate with Newcombe's 95 % interval, and the median of the paired "
             "differences in the deck's tilt at touchdown (seeds where both touched down) with its 95 % bootstrap "
             f"interval ({BOOTSTRAP_RESAMPLES} resamples of the seeds).", "",
             "| cell | baseline | seeds | landed | baseline landed | success rate difference [95 %] | "
             "deck tilt difference (deg), median [95 %] |", "|---|---|---|---|---|---|---|"]
    for name, c in cells.items():
        if c["case"] == spec.baseline:
            continue
        base_name = name[: len(name) - len(c["case"])] + spec.baseline
        base = cells.get(base_name)
        if base is None:
            continue
        seeds = sorted(set(c["by_seed"]) & set(base["by_seed"]))
        landed = sum(c["by_seed"][k]["landed"] for k in seeds)
        landed_0 = sum(base["by_seed"][k]["landed"] for k in seeds)
        d, low, high = rate_difference(landed, len(seeds), landed_0, len(seeds))
        pairs = [(c["by_seed"][k]["tilt"], base["by_seed"][k]["tilt"]) for k in seeds
                 if c["by_seed"][k]["tilt"] is not None and base["by_seed"][k]["tilt"] is not None]
        tilt = median_difference(pairs)
        tilt_text = "-" if tilt is None else f"{tilt[0]:+.2f} [{tilt[1]:+.2f}, {tilt[2]:+.2f}] ({len(pairs)} seeds)"
        lines.append(f"| {_md(name)} | {_md(base_name)} | {len(seeds)} | {landed} | {landed_0} | "
                     f"{d:+.2f} [{low:+.2f}, {high:+.2f}] | {tilt_text} |")
    return lines


def markdown(spec, cells: dict, stamp: str, rows: list[dict], throughput: dict | None) -> str:
    """report.md: what was run, the success rates, the distributions and the runs that did not land."""
    failed = sum(1 for r in rows if r["status"] != "ok")
    how = (f"{throughput['ran']} run now and {throughput['reused']} reused, in {throughput['wall_s']:.0f} s "
           f"on {throughput['workers']} workers" if throughput else "tabulated again from the runs runs.csv lists")
    lines = [f"# Campaign `{spec.name}`", "", spec.description, "", stamp, "",
             f"{len(rows)} runs ({len({r['key'] for r in rows})} distinct), {failed} failed to run; {how}. "
             "Every run's metrics: `runs.csv`.", "",
             "## Success rate", "", "![success rate](success_rate.png)", "",
             "| cell | runs | landed | rate | Wilson 95 % | not landed |", "|---|---|---|---|---|---|"]
    for c, v in cells.items():
        low, high = v["interval"]
        lines.append(f"| {_md(c)} | {v['runs']} | {v['landed']} | {v['rate']:.2f} | [{low:.2f}, {high:.2f}] | "
                     f"{_outcomes(v['not_landed'])} |")
    lines += comparison(spec, cells)
    lines += ["", "## Distributions", "", "Median / p90 / max over the cell's runs that have the metric.", "",
              "![touchdown CDFs](touchdown_cdf.png)", "", "![distributions](distributions.png)", "",
              "| cell | " + " | ".join(map(_md, DISTRIBUTIONS)) + " |", "|---" * (len(DISTRIBUTIONS) + 1) + "|"]
    for c, v in cells.items():
        lines.append(f"| {_md(c)} | " + " | ".join(_fmt(v["stats"][name], 2) for name in DISTRIBUTIONS) + " |")
    lines += ["", "## Runs that did not land", ""]
    misses = [(c, m) for c, v in cells.items() for m in v["not_landed"]]
    if misses:
        lines += ["| cell | seed | outcome | aborts | failure | folder |", "|---|---|---|---|---|---|"]
        lines += [f"| {_md(c)} | {m['seed']} | {m['outcome']} | {_counts(m.get('aborts') or {})} | "
                  f"{_md(m['failure'] or '-')} | {m['folder']} |" for c, m in misses]
    else:
        lines.append("None.")
    return "\n".join(lines) + "\n"


def write(spec, cells: dict, limits: dict, stamp: str, rows: list[dict], throughput: dict | None,
          out: Path) -> Path:
    success_rate_figure(cells, out / "success_rate.png")
    touchdown_cdf_figure(cells, limits, out / "touchdown_cdf.png")
    distributions_figure(cells, out / "distributions.png")
    path = out / "report.md"
    path.write_text(markdown(spec, cells, stamp, rows, throughput))
    return path
