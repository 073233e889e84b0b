"""Redraw a run's figures from its log alone: `landing plot DIR_OR_LOG`.

x_t.png: x over time of both vehicles and both goals (as the paper's Fig. 2);
altitude.png: multirotor altitude with the deck height (as Fig. 5), and where the descent guard
held it up (with the camera);
solve_times.png: each controller's solve time per control step;
wave_map.png: with a learned wave map only, the map along y = 0 at three times (against
the true f_W when the run's scenario.json is beside the log);
deck_track.png: with the camera only, uav_mpc's tracked pad with its ±2 sigma band against the
true pad (the hull's position and deck height), each coordinate, and when images were detected.
With --animate, animation.gif instead: the run's side view moving (landing.run.animate).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import numpy as np  # noqa: E402

from landing.bus import logs  # noqa: E402
from landing.models.otter import world_xy  # noqa: E402
from landing.sim import waters  # noqa: E402
from landing.bus.messages import sim_event_t  # noqa: E402
from landing.bus.wave_map import from_message  # noqa: E402
from landing.wavemap.field import FieldEstimate  # noqa: E402

UAV_COLOUR, USV_COLOUR = "tab:red", "goldenrod"


def _touchdown_marker(ax, run: logs.RunLog) -> None:
    td = run.event(sim_event_t.TOUCHDOWN)
    if td is not None:
        ax.axvline(td.utime * logs.SECONDS_PER_US, color="k", lw=0.8, ls=":", label="touchdown")


def save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _finish(fig, ax, path: Path, **labels) -> None:
    ax.set(**labels)
    ax.grid(alpha=0.3, which="both")
    if ax.get_legend_handles_labels()[0]:  # an empty log has nothing to label
        ax.legend(loc="best", fontsize=8)
    save(fig, path)


def draw_x(ax, run: logs.RunLog) -> None:
    """x over time of both vehicles (solid) and both goals (dashed), as the paper's Fig. 2."""
    uav, usv = run["UAV_STATE"], run["USV_STATE"]
    ax.plot(uav.t, uav["position"][:, 0], color=UAV_COLOUR, label="multirotor")
    ax.plot(run["UAV_GOAL"].t, run["UAV_GOAL"]["position"][:, 0], "--", color=UAV_COLOUR, label="multirotor goal")
    ax.plot(usv.t, usv["eta"][:, 0], color=USV_COLOUR, label="USV")
    ax.plot(run["USV_GOAL"].t, run["USV_GOAL"]["position"][:, 0], "--", color=USV_COLOUR, label="USV goal")
    _touchdown_marker(ax, run)


def plot_x(run: logs.RunLog, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    draw_x(ax, run)
    _finish(fig, ax, path, xlabel="t (s)", ylabel="x (m)", title="Positions and artificial goals along x")


def plot_altitude(run: logs.RunLog, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    uav, usv = run["UAV_STATE"], run["USV_STATE"]
    ax.plot(uav.t, uav["position"][:, 2], color=UAV_COLOUR, label="multirotor z")
    ax.plot(run["UAV_GOAL"].t, run["UAV_GOAL"]["position"][:, 2], "--", color=UAV_COLOUR, label="multirotor goal z")
    ax.plot(usv.t, usv["deck_height"], color="tab:blue", label="deck height")
    status = run["UAV_STATUS"]
    held = status["guard_holding"].astype(bool) if len(status) else np.zeros(0, bool)
    if held.any():  # with the camera: where the descent guard held the multirotor up
        ax.fill_between(status.t, 0, 1, where=held, transform=ax.get_xaxis_transform(), color="tab:red",
                        alpha=0.15, lw=0, label="descent guard holding")
    _touchdown_marker(ax, run)
    _finish(fig, ax, path, xlabel="t (s)", ylabel="z (m)", title="Multirotor altitude and deck height")


def plot_solve_times(run: logs.RunLog, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4))
    for vehicle, colour in (("uav", UAV_COLOUR), ("usv", USV_COLOUR)):
        status = run[f"{vehicle.upper()}_STATUS"]
        if len(status):
            ax.plot(status.t, status["solve_time_us"] / 1000.0, ".", ms=2, color=colour, label=f"{vehicle}_mpc")
    _finish(fig, ax, path, xlabel="t (s)", ylabel="solve time (ms)", title="Controller solve times", yscale="log")


MAP_SNAPSHOTS = (0.25, 0.5, 1.0)  # fractions of the run's maps drawn


def plot_wave_map(run: logs.RunLog, path: Path) -> None:
    """The learned map along y = 0 at a few times, with what it rests on, against the water's
    truth if the scenario is known: the periodic map's envelope (what Calm minimises) and the map
    at that instant against f_W; the tilt field's median with its ±2 sigma band against the hull's
    true expected squared tilt."""
    maps = run.messages("WAVE_MAP")
    water = waters.water(run.scenario) if run.scenario else None
    x = np.linspace(-5.0, 55.0, 121)
    fig, axes = plt.subplots(len(MAP_SNAPSHOTS), 1, figsize=(7, 2.6 * len(MAP_SNAPSHOTS)), sharex=True)
    for ax, fraction in zip(axes, MAP_SNAPSHOTS):
        msg = maps[min(len(maps) - 1, round(fraction * (len(maps) - 1)))]
        estimate, t = from_message(msg), msg.utime * logs.SECONDS_PER_US
        if isinstance(estimate, FieldEstimate):
            _draw_field(ax, estimate, water, x, t)
        else:
            _draw_periodic(ax, estimate, water, x, t)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("x (m), y = 0")
    save(fig, path)


def _draw_periodic(ax, estimate, water, x: np.ndarray, t: float) -> None:
    now = np.column_stack([x, np.zeros_like(x), np.full_like(x, t)])
    if isinstance(water, waters.PaperWater):
        ax.plot(x, [water.mean_f_w(v, 0.0) for v in x], color="k", label="true, period mean")
        ax.plot(x, [water.f_w(v, 0.0, t) for v in x], color="k", lw=0.6, alpha=0.5, label="true at that time")
    elif water is not None:
        ax.plot(x, [water.mean_f_w(v, 0.0) for v in x], color="k", label="the OCPs' known expected tilt^2")
    ax.plot(x, estimate.envelope(now[:, :2]), color="tab:blue", label="learned envelope (Calm's cost)")
    ax.plot(x, estimate.mean(now), color="tab:blue", lw=0.6, alpha=0.7, label="learned at that time")
    used = estimate.support[: estimate.n_observations]
    ax.plot(used[:, 0], np.zeros(len(used)), "|", color="tab:orange", ms=10, label="observations kept")
    unit = water.F_W_UNIT if water is not None else "m^2/s^2"
    ax.set(ylabel=f"f_W ({unit})", title=f"t = {t:.1f} s, {estimate.n_observations} observations")


def _draw_field(ax, estimate, water, x: np.ndarray, t: float) -> None:
    mu, sigma = estimate.log_mean_and_std(np.column_stack([x, np.zeros_like(x)]))
    if water is not None:
        ax.plot(x, [water.expected_tilt(v, 0.0) for v in x], color="k", label="true expected tilt^2 of the hull")
    ax.fill_between(x, np.exp(mu - 2 * sigma), np.exp(mu + 2 * sigma), color="tab:blue", alpha=0.2,
                    label="learned, ±2 sigma")
    ax.plot(x, np.exp(mu), color="tab:blue", label="learned median")
    used = estimate.support[: estimate.n_windows]
    bottom = float(np.exp(mu - 2 * sigma).min())
    ax.plot(used[:, 0], np.full(len(used), bottom), "|", color="tab:orange", ms=10, label="windows (y ignored)")
    ax.set(yscale="log", ylabel="E[tilt^2] (rad^2)", title=f"t = {t:.1f} s, {estimate.n_windows} windows")


def plot_deck_track(run: logs.RunLog, path: Path) -> None:
    status, usv, seen = run["UAV_STATUS"], run["USV_STATE"], run["DECK_DETECTION"]
    tracked = status["deck_tracked"].astype(bool)
    truth = (*world_xy(usv["eta"][:, 0], usv["eta"][:, 1]), usv["deck_height"])
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, ("x", "y", "z"))):
        ax.plot(usv.t, truth[i], color=USV_COLOUR, label="true pad")
        t, value, std = status.t[tracked], status["deck_track_position"][tracked, i], status["deck_track_std"][tracked]
        ax.plot(t, value, color=UAV_COLOUR, lw=0.8, label="tracked by uav_mpc")
        ax.fill_between(t, value - 2 * std, value + 2 * std, color=UAV_COLOUR, alpha=0.2, label="±2 sigma")
        if len(seen) and len(usv):
            ax.plot(seen["image_utime"] * logs.SECONDS_PER_US, np.full(len(seen), float(np.min(truth[i]))), "|",
                    color="tab:blue", ms=6, label="images with the pad")
        _touchdown_marker(ax, run)
        if len(usv):  # the true pad's range: a band that grows through a long dropout would hide it
            ax.set_ylim(float(np.min(truth[i])) - 2.0, float(np.max(truth[i])) + 2.0)
        ax.set(ylabel=f"{name} (m, world)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    save(fig, path)


FIGURES = {"x_t.png": plot_x, "altitude.png": plot_altitude, "solve_times.png": plot_solve_times}


def plot_run(run: logs.RunLog, out_dir: Path) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = {**FIGURES, **({"wave_map.png": plot_wave_map} if run.messages("WAVE_MAP") else {}),
               **({"deck_track.png": plot_deck_track} if run.messages("DECK_DETECTION") else {})}
    written = []
    for name, draw in figures.items():
        draw(run, out_dir / name)
        written.append(out_dir / name)
    return written


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", type=Path, metavar="DIR_OR_LOG", help="a run folder or its log.lcm")
    parser.add_argument("--out", type=Path, help="folder for the PNGs or the GIF (default: beside the log)")
    parser.add_argument("--animate", action="store_true",
                        help="write animation.gif, the run's side view moving, instead of the PNGs")
    parser.add_argument("--fps", type=_positive, default=10.0,
                        help="--animate: frames per second of the GIF (1/s, default 10; GIF delays are whole "
                             "hundredths of a second)")
    parser.add_argument("--speed", type=_positive, default=1.0,
                        help="--animate: simulated seconds per second of the GIF (s/s, default 1: real time)")
    parser.add_argument("--window", type=_positive, metavar="SECONDS",
                        help="--animate: only the last SECONDS of simulated time (s, default: the whole run)")


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, not {text}")
    return value


def main(args: argparse.Namespace) -> int:
    try:
        run = logs.read(args.source)
    except FileNotFoundError as exc:
        print(f"landing plot: {exc}")
        return 2
    out_dir = args.out or run.path.parent
    if not args.animate:
        for path in plot_run(run, out_dir):
            print(path)
        return 0
    from landing.run import animate  # it builds on this module's colours

    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        frames = animate.animate(run, out_dir / "animation.gif", args.fps, args.speed, args.window)
    except ValueError as exc:
        print(f"landing plot: {exc}")
        return 2
    print(f"{out_dir / 'animation.gif'}: {frames} frames")
    return 0
