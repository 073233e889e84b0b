"""An animated side view of a run from its log alone: `landing plot DIR_OR_LOG --animate`.

The world's x-z plane (x north, z up) seen from the side, in two panels. The top one holds
all the frames' span: both vehicles, the multirotor's path so far, both artificial goals,
the water along x at the USV's y, and the clock. The bottom one follows the USV, centred on its deck, with equal
axes: the hull's side outline tilted by its attitude on the water, the multirotor's arms
tilted by its quaternion, and the goals. A touchdown or water contact (SIM_EVENT) is
marked from the moment it happens.

The frames are `fps` a wall second, `speed` simulated seconds a wall second, from t_first
to t_last: t_last is the time of the log's last multirotor state or of its touchdown or water
contact, whichever is later (the touchdown's event comes after the last state); t_first is
that of the log's first multirotor state, or `window` s before t_last if later. So
    frames = floor((t_last - t_first) * fps / speed) + 1
counted back from t_last, so that the last frame shows the end.
Each frame shows each channel's latest message at or before its time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.patches import Polygon

from landing.bus import logs
from landing.bus.messages import sim_event_t
from landing.models import multirotor, otter, wave
from landing.run.plots import UAV_COLOUR, USV_COLOUR
from landing.sim import waters

# The multirotor as landing.models.multirotor draws it (m: centre to rotor, rotor radius), each
# rotor this far above its arm's end.
ARM, ROTOR, ROTOR_RISE = multirotor.DRAWN_ARM, multirotor.DRAWN_ROTOR_DIAMETER / 2, 0.04
# The hull's side outline about the deck's centre, body axes (x forward, z down), m: the
# Otter's length, its bow raked, to the depth of its pontoons.
HALF_L = otter.PARAMS.L / 2
HULL = np.array([[-HALF_L, 0.0, 0.0], [HALF_L, 0.0, 0.0], [HALF_L - 0.25, 0.0, 0.35], [-HALF_L + 0.05, 0.0, 0.35]])
# The bottom panel: m about the deck's centre along x, and about its median height over the frames
# along z (the paper's wave heaves the deck by up to 2 m far from its calm line).
CLOSE_HALF_WIDTH, CLOSE_BELOW, CLOSE_ABOVE = 6.0, 2.2, 3.0
WATER_POINTS = 200  # samples of the surface across each panel
EVENTS = {sim_event_t.TOUCHDOWN: "touchdown", sim_event_t.WATER_CONTACT: "water contact"}
WATER_COLOUR = "tab:blue"
FIGSIZE, DPI = (6.4, 5.2), 72  # in, dots per inch: 461 x 374 pixels, a small GIF


def frame_times(t_first: float, t_last: float, fps: float, speed: float) -> np.ndarray:
    """The simulated time (s) of each frame, by the rule above; the 1e-9 keeps a span of whole
    frame steps from losing its first frame to rounding."""
    step = speed / fps
    return t_last - step * np.arange(math.floor((t_last - t_first) / step + 1e-9), -1, -1)


def _latest(t: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Index of the latest sample at or before each time of `at`, -1 where there is none."""
    return np.searchsorted(t, at, side="right") - 1


def _held(series: logs.Series, name: str, at: np.ndarray) -> np.ndarray:
    """Field `name` of `series` as it stood at each time of `at`: NaN before its first message."""
    i = _latest(series.t, at)
    values = series[name][np.maximum(i, 0)] if len(series) else np.zeros((len(at), 3))
    return np.where((i >= 0)[:, None], values, np.nan)


@dataclass
class Scene:
    """What the frames draw, as plain arrays, a row a frame (positions m, world frame)."""

    t: np.ndarray  # s
    uav: np.ndarray  # the multirotor's position
    uav_rotation: np.ndarray  # its attitude, body (FLU) to world, 3 x 3
    deck: np.ndarray  # the deck's centre: the USV's x, y, and the deck height
    hull_rotation: np.ndarray  # the hull's attitude on the water, body to NED, 3 x 3
    uav_goal: np.ndarray
    usv_goal: np.ndarray  # z: the nominal deck height
    events: list  # (t, label, position) of each touchdown and water contact
    overview_x: np.ndarray  # the top panel's x range, WATER_POINTS samples of it
    overview_water: np.ndarray  # the water's height at them, a row a frame
    close_x: np.ndarray  # the bottom panel's x range in each frame (it follows the deck), sampled
    close_water: np.ndarray


def scene(run: logs.RunLog, fps: float, speed: float, window: float | None = None) -> Scene:
    """The frames of `run`; ValueError if its log holds no states of one of the vehicles."""
    uav, usv = run["UAV_STATE"], run["USV_STATE"]
    for series, name in ((uav, "the multirotor"), (usv, "the USV")):
        if not len(series):
            raise ValueError(f"{run.path} holds no states of {name}: nothing to animate")
    events = [(e.utime * logs.SECONDS_PER_US, EVENTS[e.kind], np.array(e.position)) for e in run.events
              if e.kind in EVENTS]
    t_last = max([float(uav.t[-1]), *(t for t, _, _ in events)])
    t_first = max(float(uav.t[0]), t_last - window) if window else float(uav.t[0])
    t = frame_times(t_first, t_last, fps, speed)
    i, j = np.maximum(_latest(uav.t, t), 0), np.maximum(_latest(usv.t, t), 0)
    eta = usv["eta"][j]
    deck = np.column_stack([*otter.world_xy(eta[:, 0], eta[:, 1]), usv["deck_height"][j]])
    uav_position = uav["position"][i]
    xs = np.concatenate([uav_position[:, 0], deck[:, 0] - CLOSE_HALF_WIDTH, deck[:, 0] + CLOSE_HALF_WIDTH])
    overview_x = np.linspace(xs.min(), xs.max(), WATER_POINTS)
    close_x = deck[:, :1] + np.linspace(-CLOSE_HALF_WIDTH, CLOSE_HALF_WIDTH, WATER_POINTS)
    if run.scenario:
        water, w = waters.water(run.scenario), wave.params(run.scenario)
        attitude = np.array([water.attitude(e, s) for e, s in zip(eta, t)])

        def heights(x: np.ndarray) -> np.ndarray:
            """The water's height (m) at x, a row a frame, at the USV's y: where the side view cuts it."""
            return np.array([np.ravel(water.elevation(row[None, :], y, s, w)) for row, y, s in zip(x, deck[:, 1], t)])

        overview_water, close_water = heights(np.broadcast_to(overview_x, close_x.shape)), heights(close_x)
    else:  # without its scenario the run's water is unknown: the hull as its IMU read it, still water
        attitude = usv["measured_attitude"][j]
        overview_water, close_water = np.zeros_like(close_x), np.zeros_like(close_x)
    return Scene(
        t=t, uav=uav_position,
        uav_rotation=np.array([np.array(multirotor.rotation(q)) for q in uav["quaternion"][i]]),
        deck=deck, hull_rotation=np.array([np.array(otter.rotation(a[0], a[1], e[5])) for a, e in zip(attitude, eta)]),
        uav_goal=_held(run["UAV_GOAL"], "position", t), usv_goal=_held(run["USV_GOAL"], "position", t),
        events=events, overview_x=overview_x, overview_water=overview_water, close_x=close_x,
        close_water=close_water)


def _hull_xz(scene_: Scene, k: int) -> np.ndarray:
    """The hull's outline in frame k, world x and z (m)."""
    ned = HULL @ scene_.hull_rotation[k].T
    return scene_.deck[k, [0, 2]] + np.column_stack([ned[:, 0], -ned[:, 2]])


def _multirotor_xz(scene_: Scene, k: int) -> np.ndarray:
    """The multirotor's arms and rotors in frame k, world x and z (m), NaN between the strokes."""
    gap = np.full(3, np.nan)
    strokes = []
    for axis in (0, 1):
        tip = np.eye(3)[axis] * ARM
        strokes += [-tip, tip, gap]
        for end in (tip, -tip):  # each rotor's disc, edge on
            hub = end + [0.0, 0.0, ROTOR_RISE]
            strokes += [hub - [ROTOR, 0, 0], hub + [ROTOR, 0, 0], gap]
    world = scene_.uav[k] + np.array(strokes) @ scene_.uav_rotation[k].T
    return world[:, [0, 2]]


@dataclass
class _Panel:
    """The artists of one panel, which each frame moves."""

    water: Polygon
    hull: Polygon
    deck: object
    uav: object
    uav_goal: object
    usv_goal: object
    events: object
    bottom: float


def _panel(ax, bottom: float) -> _Panel:
    water = ax.add_patch(Polygon(np.zeros((3, 2)), closed=True, color=WATER_COLOUR, alpha=0.25, lw=0, zorder=3))
    hull = ax.add_patch(Polygon(np.zeros((4, 2)), closed=True, fc="0.55", ec="0.3", lw=0.8, zorder=2))
    deck, = ax.plot([], [], color=USV_COLOUR, lw=3, solid_capstyle="butt", zorder=4, label="USV deck")
    uav, = ax.plot([], [], color=UAV_COLOUR, lw=1.6, zorder=5, label="multirotor")
    uav_goal, = ax.plot([], [], "x", color=UAV_COLOUR, ms=8, mew=2, zorder=6, label="multirotor goal")
    usv_goal, = ax.plot([], [], "+", color=USV_COLOUR, ms=11, mew=2, zorder=6, label="USV goal")
    events, = ax.plot([], [], "*", color="k", ms=12, zorder=7, ls="none")
    return _Panel(water, hull, deck, uav, uav_goal, usv_goal, events, bottom)


def _draw_panel(panel: _Panel, scene_: Scene, k: int, x: np.ndarray, z: np.ndarray) -> None:
    """Frame k in one panel, its water `z` (m) at `x` (m)."""
    panel.water.set_xy(np.vstack([np.column_stack([x, z]), [[x[-1], panel.bottom], [x[0], panel.bottom]]]))
    hull = _hull_xz(scene_, k)
    panel.hull.set_xy(hull)
    panel.deck.set_data(hull[:2, 0], hull[:2, 1])
    arms = _multirotor_xz(scene_, k)
    panel.uav.set_data(arms[:, 0], arms[:, 1])
    panel.uav_goal.set_data([scene_.uav_goal[k, 0]], [scene_.uav_goal[k, 2]])
    panel.usv_goal.set_data([scene_.usv_goal[k, 0]], [scene_.usv_goal[k, 2]])
    happened = [p for s, _, p in scene_.events if s <= scene_.t[k]]
    panel.events.set_data([p[0] for p in happened], [p[2] for p in happened])


def animate(run: logs.RunLog, path: Path, fps: float, speed: float, window: float | None = None) -> int:
    """Write the run's animation to `path` (a GIF); the number of frames written."""
    s = scene(run, fps, speed, window)
    heights = np.concatenate([s.uav[:, 2], s.deck[:, 2]])
    z_low, z_high = float(heights.min()) - 1.0, float(heights.max()) + 0.8
    deck_level = float(np.median(s.deck[:, 2]))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=FIGSIZE, gridspec_kw={"height_ratios": (1.0, 1.5)})
    panels = (_panel(top, z_low), _panel(bottom, deck_level - CLOSE_BELOW))
    path_line, = top.plot([], [], color=UAV_COLOUR, lw=0.8, alpha=0.6, label="multirotor's path")
    uav_dot, = top.plot([], [], "o", color=UAV_COLOUR, ms=4)  # at the overview's scale the arms are a dash
    top.set(xlim=s.overview_x[[0, -1]], ylim=(z_low, z_high), ylabel="z (m)")
    clock = top.text(0.01, 0.95, "", transform=top.transAxes, va="top", family="monospace", fontsize=10)
    event_text = top.text(0.01, 0.05, "", transform=top.transAxes, fontsize=9)
    bottom.set(ylim=(deck_level - CLOSE_BELOW, deck_level + CLOSE_ABOVE), xlabel="x (m, world)", ylabel="z (m)",
               aspect="equal", title="following the USV", adjustable="box")
    bottom.title.set_fontsize(9)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.legend(*top.get_legend_handles_labels(), loc="lower center", ncol=5, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 1))

    def frame(k: int):
        _draw_panel(panels[0], s, k, s.overview_x, s.overview_water[k])
        bottom.set_xlim(s.close_x[k, [0, -1]])
        _draw_panel(panels[1], s, k, s.close_x[k], s.close_water[k])
        path_line.set_data(s.uav[: k + 1, 0], s.uav[: k + 1, 2])
        uav_dot.set_data(s.uav[k : k + 1, 0], s.uav[k : k + 1, 2])
        clock.set_text(f"t = {s.t[k]:5.1f} s")
        event_text.set_text("   ".join(f"{label} at {t:.2f} s" for t, label, _ in s.events if t <= s.t[k]))

    FuncAnimation(fig, frame, frames=len(s.t)).save(path, writer=PillowWriter(fps=fps), dpi=DPI)
    plt.close(fig)
    return len(s.t)
