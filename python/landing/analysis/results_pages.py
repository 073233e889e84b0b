"""The results pages of `landing experiments`: one Markdown page per experiment, from its rows.

    python -m landing.analysis.results_pages [--docs DIR]

rewrites the pages in DIR (default docs/results) from DIR/experiments.json alone, without
running anything: `landing experiments --docs DIR` writes both, and a test checks that the
committed pages are what this module makes of the committed rows. Each page carries the stamp
(commit and machine) its experiment was measured with; the reasoning around the numbers is
hand-written in docs/results.md and the pages it links to.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import Counter
from collections.abc import Callable
from pathlib import Path

from landing import paths
from landing.touchdown import describe

ROWS_FILE = "experiments.json"
DEFAULT_DOCS = paths.REPO_ROOT / "docs" / "results"

Cell = Callable[[dict], str]


# --- cells ---------------------------------------------------------------------
def _num(v, fmt: str, unit: str = "") -> str:
    return "-" if v is None else f"{v:{fmt}}{unit}"


def _outcome(r: dict) -> str:
    return " ".join([f"`{r['outcome']}`", *(f"({describe(v)})" for v in r["violations"])])


def _attempts(r: dict) -> str:
    return f"{r['landing_attempts']} ({r['aborts']})"


def _touchdown_at(r: dict) -> str:
    return "-" if r["t_touchdown"] is None else f"t = {r['t_touchdown']:.2f} s, x = {r['x']:.1f} m"


def _deck_at_contact(r: dict) -> str:
    if r["deck_v_z"] is None:
        return "-"
    return f"heaving at {r['deck_v_z']:+.2f} m/s, tilted {r['deck_tilt_deg']:.1f}°"


def _consensus(r: dict) -> str:
    return "-" if r["consensus_time"] is None else f"t = {r['consensus_time']:.2f} s, x = {r['consensus_x']:.1f} m"


def _of_controller(vehicle: str, text: Callable[[dict], str]) -> Cell:
    """A cell of one controller's metrics in a row."""
    return lambda r: text(r["controllers"][vehicle])


def _solves(vehicle: str) -> Cell:
    return _of_controller(vehicle, lambda c: f"median {_num(c['median_ms'], '.2f', ' ms')}, "
                          f"p99 {_num(c['p99_ms'], '.1f', ' ms')}; {_num(c['iterations_median'], 'g')} iterations "
                          f"(median); {c['failures']} failures")


def _wall(r: dict) -> str:
    return f"{_num(r['wall_time'], '.1f', ' s')} for {_num(r['sim_time'], '.1f', ' s')} simulated"


def _field(key: str, fmt: str, unit: str = "") -> Cell:
    return lambda r: _num(r[key], fmt, unit)


F_W = _field("mean_f_w_at_touchdown", ".2g")
DECK_TILT = _field("deck_tilt_deg", ".1f")


# --- tables ----------------------------------------------------------------------
def _table(header: list[str], body: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|---" * len(header) + "|", *("| " + " | ".join(b) + " |" for b in body)]


def _per_run(rows: list[dict], columns: dict[str, Cell]) -> list[str]:
    """One line per run, one column per metric."""
    return _table(["run", *columns], [[r["run"], *(cell(r) for cell in columns.values())] for r in rows])


def _side_by_side(rows: list[dict], metrics: dict[str, Cell]) -> list[str]:
    """One column per run, one line per metric: a few runs compared in full."""
    body = [[name, *(cell(r) for r in rows)] for name, cell in metrics.items()]
    return _table(["metric", *(r["run"] for r in rows)], body)


FULL_RUN: dict[str, Cell] = {
    "outcome": _outcome,
    "goals agree (x within 0.1 m)": _consensus,
    "both vehicles at the agreed goals": _field("arrival_time", ".2f", " s"),
    "landing conditions (21)-(23) latched": _field("tilt_active_time", ".2f", " s"),
    "touchdown": _touchdown_at,
    "v_rel,z at contact": _field("v_rel_z", ".2f", " m/s"),
    "deck at contact": _deck_at_contact,
    "mean f_W over a wave period at the touchdown spot (m²/s²)": F_W,
    "USV distance travelled": _field("usv_distance", ".1f", " m"),
    "`uav_mpc` solves": _solves("uav"),
    "`usv_mpc` solves": _solves("usv"),
    "wall time": _wall,
}

TOUCHDOWN: dict[str, Cell] = {
    "outcome": _outcome,
    "v_rel,z (m/s)": _field("v_rel_z", ".2f"),
    "v_rel,xy (m/s)": _field("v_rel_xy", ".3f"),
    "deck tilt (deg)": DECK_TILT,
    "attempts (aborts)": _attempts,
    "time to land (s)": _field("time_to_land", ".2f"),
    "touchdown": _touchdown_at,
}

LAMBDA_S_TRADE: dict[str, Cell] = {
    "outcome": _outcome,
    "mean f_W at the touchdown spot (m²/s²)": F_W,
    "USV distance travelled (m)": _field("usv_distance", ".1f"),
    "deck tilt (deg)": DECK_TILT,
    "attempts (aborts)": _attempts,
    "touchdown": _touchdown_at,
}

def _budget(vehicle: str) -> Cell:
    return _of_controller(vehicle, lambda c: f"{c['capped']} ({c['capped_applied']}) of {c['solves']}; "
                          f"{c['failures']} failures; p99 {_num(c['p99_ms'], '.1f', ' ms')}, "
                          f"max {_num(c['max_ms'], '.1f', ' ms')}")


BUDGET: dict[str, Cell] = {
    "outcome": _outcome,
    "goals agree (x within 0.1 m)": _consensus,
    "touchdown": _touchdown_at,
    "v_rel,z (m/s)": _field("v_rel_z", ".2f"),
    "deck tilt (deg)": DECK_TILT,
    "`uav_mpc` capped (applied) of solves": _budget("uav"),
    "`usv_mpc` capped (applied) of solves": _budget("usv"),
}

LAMBDA_M_WAIT: dict[str, Cell] = {
    "outcome": _outcome,
    "latched (s)": _field("tilt_active_time", ".2f"),
    "time to land (s)": _field("time_to_land", ".2f"),
    "deck tilt (deg)": DECK_TILT,
    "f_W at the USV at contact (m²/s²)": _field("f_w", ".2g"),
    "attempts (aborts)": _attempts,
}


def _setting(r: dict, key: str) -> str:
    """The value a run's override gives `key`."""
    return next(o.split("=", 1)[1] for o in r["overrides"] if o.startswith(key + "="))


def _lambda_m_by_latch(rows: list[dict]) -> list[str]:
    """Fig. 6 as a grid: one line per lambda_m, one column per latch phase."""
    grid: dict[float, dict[float, dict]] = {}
    for r in rows:
        grid.setdefault(float(_setting(r, "landing.lambda_m")), {})[float(_setting(r, "landing.hold_time"))] = r
    latches = sorted({h for by_latch in grid.values() for h in by_latch})

    def cell(r: dict | None) -> str:
        if r is None:
            return "-"
        if r["t_touchdown"] is None:
            return f"`{r['outcome']}`"
        landed = "" if r["landed"] else f" `{r['outcome']}`"
        return f"{r['deck_tilt_deg']:.1f}°, {_num(r['time_to_land'], '.2f', ' s')}{landed}"

    header = ["λ_m", *(f"latch +{h:g} s: deck tilt, time to land" for h in latches)]
    return _table(header, [[f"{w:g}", *(cell(by_latch.get(h)) for h in latches)] for w, by_latch in sorted(grid.items())])


def _wave_maps(rows: list[dict]) -> list[str]:
    """One line per wave and map, the seeds of a learned map side by side in each cell."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for r in rows:
        kind = _setting(r, "wave_map")
        groups.setdefault((r["run"].split(f", {kind}")[0], kind), []).append(r)

    def joined(cell: Cell) -> Cell:
        return lambda runs: ", ".join(cell(r) for r in runs)

    columns = {"outcome": joined(lambda r: f"`{r['outcome']}`"), "touchdown (s)": joined(_field("t_touchdown", ".1f")),
               "x (m)": joined(_field("x", ".1f")), "mean f_W at the touchdown spot (m²/s²)": joined(F_W),
               "deck tilt (deg)": joined(DECK_TILT), "USV distance travelled (m)": joined(_field("usv_distance", ".1f")),
               "attempts (aborts)": joined(_attempts)}
    body = [[wave, f"{kind}" + (f", {len(runs)} seeds" if len(runs) > 1 else ""), *(c(runs) for c in columns.values())]
            for (wave, kind), runs in groups.items()]
    return _table(["wave", "map", *columns], body)


# The paper's four numbers (Section V), against which the readings are measured.
PAPER = {"cooperative consensus": "~5 s", "calm converges": "~36 m", "J_M^tilt on": "~15 s",
         "ride the wave consensus": "~4.9 m"}
STRATEGIES = ("cooperative", "calm", "ride_the_wave")


def _readings(rows: list[dict]) -> list[str]:
    """One line per reading of the paper's costs: the paper's four numbers as its three runs give them."""
    by_reading: dict[str, dict[str, dict]] = {}
    for r in rows:
        by_reading.setdefault(r["run"].split(" | ")[0], {})[r["scenario"]] = r

    def line(reading: str, runs: dict[str, dict]) -> list[str]:
        coop, calm, ride = (runs[name] for name in STRATEGIES)
        landed = (f"{calm['x']:.1f} m, {calm['t_touchdown']:.1f} s ({calm['outcome']})" if calm["x"] is not None
                  else calm["outcome"])
        failures = sum(c["failures"] for r in runs.values() for c in r["controllers"].values())
        return [reading, f"{_num(coop['consensus_time'], '.1f', ' s')} / {_num(coop['arrival_time'], '.1f', ' s')}",
                landed, _num(calm["tilt_active_time"], ".1f", " s"), _num(ride["consensus_x"], ".1f", " m"), str(failures)]

    header = ["reading", "Cooperative: goals agree / vehicles arrived", "Calm: lands at (x, t)", "J_M^tilt on",
              "Ride the Wave: goals agree at", "failed solves"]
    paper = ["the paper", PAPER["cooperative consensus"], PAPER["calm converges"], PAPER["J_M^tilt on"],
             PAPER["ride the wave consensus"], ""]
    return _table(header, [paper, *(line(reading, runs) for reading, runs in by_reading.items())])


def _median_worst(runs: list[dict], key: str, scale: Callable[[float], float] = abs, fmt: str = ".2f") -> str:
    """The median of a metric over runs, and its largest in brackets; - if no run has it."""
    values = [scale(r[key]) for r in runs if r.get(key) is not None]
    return f"{statistics.median(values):{fmt}} ({max(values):{fmt}})" if values else "-"


def _over_seeds(rows: list[dict], extra: dict[str, Callable[[list[dict]], str]] | None = None) -> list[str]:
    """One line per case (the label before " | "): its outcomes counted over its seeds, the median
    and worst of its touchdowns, and any `extra` columns of its runs."""
    cases: dict[str, list[dict]] = {}
    for r in rows:
        cases.setdefault(r["run"].split(" | ")[0], []).append(r)
    extra = extra or {}
    header = ["case", "runs", "outcomes", "\\|v_rel,z\\| (m/s): median (worst)", "deck tilt (deg): median (worst)",
              "time to land (s): median (longest)", "touchdown x (m): median", *extra]
    body = []
    for case, runs in cases.items():
        outcomes = Counter(r["outcome"] for r in runs)
        xs = [r["x"] for r in runs if r.get("x") is not None]
        body.append([case, str(len(runs)), ", ".join(f"{k} {n}" for k, n in outcomes.most_common()),
                     _median_worst(runs, "v_rel_z"), _median_worst(runs, "deck_tilt_deg"),
                     _median_worst(runs, "time_to_land", float), f"{statistics.median(xs):.1f}" if xs else "-",
                     *(column(runs) for column in extra.values())])
    return _table(header, body)


# How well the deck's motion the multirotor held predicted the deck over the last second before
# contact (summary.json deck_prediction), beside a deck standing at its still-water height.
DECK_FORECAST = {
    "deck forecast RMSE, height (m): median (worst)": lambda runs: _median_worst(runs, "deck_rmse_height", float, ".3f"),
    "standing deck, height (m)": lambda runs: _median_worst(runs, "deck_rmse_height_still", float, ".3f"),
    "deck forecast RMSE, v_z (m/s): median (worst)": lambda runs: _median_worst(runs, "deck_rmse_v_z", float, ".3f"),
    "standing deck, v_z (m/s)": lambda runs: _median_worst(runs, "deck_rmse_v_z_still", float, ".3f"),
}

# experiment -> the figures its page shows: (file, caption); `landing experiments --docs` copies them
PAGE_FIGURES: dict[str, tuple[tuple[str, str], ...]] = {
    "sea": (("sea_wave_map.png", "The learned tilt field of the first Calm, learned run along y = 0 (its median "
             "exp(mu) and its ±2 sigma band, with the windows it rests on) against the hull's true expected squared "
             "tilt on the sea, at a quarter, half and the whole of the run"),
            ("sea_forecast_skill.png", "The USV's forecast of its deck's heave, roll and pitch (summary.json "
             "deck_forecast) at each horizon, over every run of the page: its skill against the climatology and "
             "against persistence, the median over the runs and the band of their 10th to 90th percentiles. Each "
             "run's forecasts count from learning.field_settle on, its first forecast.warmup s forecasting the "
             "mean; the goal carries the forecast only as far as the USV's own verification finds it skilful"),),
}

# experiment -> (title, what its table shows, the table from its rows)
PAGES: dict[str, tuple[str, str, Callable[[list[dict]], list[str]]]] = {
    "fig2": ("The three strategies (paper Fig. 2)", "Each strategy's run in full.",
             lambda rows: _side_by_side(rows, FULL_RUN)),
    "fig3": ("The λ_s sweep (paper Fig. 3)",
             "Calm for each λ_s (`usv.lambda_s`): where it lands and how far the USV went.",
             lambda rows: _per_run(rows, LAMBDA_S_TRADE)),
    "fig4": ("A 10 s goal-link loss (paper Fig. 4)", "Calm with the goal link lost for 10 s, each run in full.",
             lambda rows: _side_by_side(rows, FULL_RUN)),
    "fig5": ("λ_m and the landing's timing (paper Fig. 5)", "Calm for each λ_m (`landing.lambda_m`), from the middle "
             "latch phase: when the landing conditions latched and how long the landing took from there.",
             lambda rows: _per_run(rows, LAMBDA_M_WAIT)),
    "fig6": ("The λ_m trade-off over three latch phases (paper Fig. 6)", "Calm for each λ_m and each latch phase "
             "(`landing.hold_time`): the deck's tilt at touchdown and the time from the latch to it.",
             _lambda_m_by_latch),
    "rougher": ("λ_m in rougher water", "Calm at half its λ_s, which lands in rougher water, with and without the "
                "abort (`landing.abort_deck_speed`), each touchdown against the limits.",
                lambda rows: _per_run(rows, TOUCHDOWN | {"latched (s)": _field("tilt_active_time", ".2f")})),
    "wavemap": ("Calm with each wave map", "Calm with the wave map known, learned online (one run per sensor seed) and "
                "none, on the paper's wave and on a second one.", _wave_maps),
    "touchdown": ("Touchdown in each run", "How each run met the deck, judged by the `[touchdown]` limits; "
                  "attempts and aborts of the landing law.", lambda rows: _per_run(rows, TOUCHDOWN)),
    "sea": ("The strategies on the real sea", "Each strategy on the scenario `sea` (an irregular JONSWAP sea the hull "
            "feels, calmer towards its calm line, gusts on the multirotor), over the seeds each label names "
            "(`sim.seed`: the sea, the gusts, the IMU's noise), judged by the `[touchdown]` limits.",
            lambda rows: _over_seeds(rows, DECK_FORECAST)),
    "wind": ("Calm on the real sea in wind", "Calm on the scenario `sea` in a mean wind (`wind.speed`) on top of its "
             "gusts, over the seeds each label names, judged by the `[touchdown]` limits; the multirotor's tracking error is how far "
             "it was from each solve's plan one prediction step on (`uav_prediction_error`: its still-air value is "
             "the re-planning within a prediction step, the rest is the wind its MPC does not know).",
             lambda rows: _over_seeds(rows, {"tracking error rms (mm): median (worst)": lambda runs: _median_worst(
                 runs, "uav_prediction_rms_m", lambda v: 1000 * v, ".1f")})),
    "iteration_budget": ("The real-time iteration budget", "Calm and Cooperative with at most that many Ipopt "
                         "iterations a warm solve (`uav.realtime.max_iterations`, `usv.realtime.max_iterations`), "
                         "each capped iterate carried into the next period's warm start and applied if within "
                         "`realtime.max_violation` of feasible: where the goals agreed, where and how the multirotor "
                         "touched down, and how many solves stopped at the budget (applied). The solve times are a "
                         "shared machine's; the bench measures them alone.", lambda rows: _per_run(rows, BUDGET)),
    "readings": ("The readings of the paper's costs", "The three strategies under each reading of the paper's costs, "
                 "against the paper's four numbers.", _readings),
}


def page(name: str, entry: dict) -> str:
    """The page of one experiment: its title, its stamp, what it shows and its table."""
    title, what, table = PAGES[name]
    lines = [f"# {title}", "", f"{entry['stamp']} Lockstep runs, {entry['jobs']} at a time on these cores, so the "
             "solve and wall times are those of a shared machine.", "", what, "", *table(entry["runs"])]
    for figure, caption in PAGE_FIGURES.get(name, ()):
        lines += ["", f"![{caption}]({figure})", "", caption + "."]
    return "\n".join(lines) + "\n"


def all_runs_page(results: dict) -> str:
    """Every run's metrics in one page (results.md beside results.json), whatever the experiment."""
    columns = {"outcome": _outcome, "attempts (aborts)": _attempts, "touchdown": _touchdown_at,
               "v_rel,z (m/s)": _field("v_rel_z", ".2f"), "deck tilt (deg)": DECK_TILT,
               "mean f_W (m²/s²)": F_W, "USV distance (m)": _field("usv_distance", ".1f"),
               "goals agree": _consensus, "latched (s)": _field("tilt_active_time", ".2f"),
               "time to land (s)": _field("time_to_land", ".2f")}
    lines = []
    for name, entry in results.items():
        lines += [f"### {name}", "", entry["stamp"], "", *_per_run(entry["runs"], columns), ""]
    return "\n".join(lines)


def docs_rows(results: dict) -> dict:
    """The rows the pages are made from, without the run folders (which stay on the measuring machine)."""
    return {name: {**entry, "runs": [{k: v for k, v in r.items() if k != "folder"} for r in entry["runs"]]}
            for name, entry in results.items()}


def write(results: dict, folder: Path) -> list[Path]:
    """Each experiment's page into `folder`; returns the pages written."""
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, entry in results.items():
        written.append(folder / f"{name}.md")
        written[-1].write_text(page(name, entry))
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--docs", type=Path, default=DEFAULT_DOCS, metavar="DIR",
                        help=f"the folder of the pages and of their {ROWS_FILE} (default: docs/results)")
    args = parser.parse_args(argv)
    rows = args.docs / ROWS_FILE
    if not rows.exists():
        print(f"results_pages: no {rows}; `landing experiments --docs {args.docs}` measures it", file=sys.stderr)
        return 1
    for path in write(json.loads(rows.read_text()), args.docs):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
