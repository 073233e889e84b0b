"""How well a run's learned tilt field (learning.model = field) knew the water: summary.json's
`wave_map.quality`, from the log and the scenario alone.

The truth is the hull's expected squared tilt where it was (`waters.expected_tilt`: on the sea its
linear response to the sea's components, on the paper's wave f_W's period mean, each on the hull's
trim), which is what the USV's IMU measures there in the long run. The map is judged where it had
data: along the path the USV had sailed by the map's time.
"""
from __future__ import annotations

import numpy as np

from landing.bus import logs
from landing.bus.messages import wave_map_t
from landing.bus.wave_map import from_message
from landing.models.otter import world_xy
from landing.sim import waters

PATH_SPACING = 2.0  # m of the USV's path between the points the band is checked at
MAP_SPACING = 5.0  # s between the maps the band is checked on
BAND = 2.0  # sigmas either side of the mean: the band whose coverage is reported


def _path_points(usv: logs.Series) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, world xy, heading) of the USV every PATH_SPACING m of its path."""
    xy = np.column_stack(world_xy(usv["eta"][:, 0], usv["eta"][:, 1]))
    along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    keep = np.searchsorted(along, np.arange(0.0, along[-1] + 1e-9, PATH_SPACING))
    return usv.t[keep], xy[keep], usv["eta"][keep, 5]


def field_quality(run: logs.RunLog, t_touchdown: float | None) -> dict | None:
    """The ±BAND sigma band's coverage of the truth along the path sailed, the median |log error|
    there, and the map at the touchdown spot; None if the run's maps carry no field."""
    maps = [m for m in run.messages("WAVE_MAP") if m.model == wave_map_t.MODEL_FIELD]
    usv = run["USV_STATE"]
    if not maps or run.scenario is None or not len(usv):
        return None
    water = waters.water(run.scenario)
    t_path, xy, heading = _path_points(usv)
    truth = np.log([water.expected_tilt(x, y, h) for (x, y), h in zip(xy, heading)])
    covered, errors, next_at = [], [], 0.0
    for msg in maps:
        t = msg.utime * logs.SECONDS_PER_US
        sailed = t_path <= t
        if t < next_at or not sailed.any():
            continue
        next_at = t + MAP_SPACING
        mu, sigma = from_message(msg).log_mean_and_std(xy[sailed])
        covered += list(np.abs(mu - truth[sailed]) <= BAND * sigma)
        errors += list(np.abs(mu - truth[sailed]))
    return {"band_sigmas": BAND, "coverage": float(np.mean(covered)) if covered else None,
            "median_log_error": float(np.median(errors)) if errors else None,
            "at_touchdown": _at_touchdown(run, maps, water, t_touchdown)}


def _at_touchdown(run: logs.RunLog, maps: list, water, t_touchdown: float | None) -> dict | None:
    """The last map before the touchdown at the USV's spot then: its median, its cautious bound, the truth."""
    before = [m for m in maps if t_touchdown is not None and m.utime * logs.SECONDS_PER_US <= t_touchdown]
    if not before:
        return None
    usv = run["USV_STATE"]
    i = int(np.searchsorted(usv.t, t_touchdown, side="right")) - 1
    x, y = world_xy(usv["eta"][i, 0], usv["eta"][i, 1])
    mu, sigma = (float(v[0]) for v in from_message(before[-1]).log_mean_and_std([[x, y]]))
    kappa = run.scenario["learning"]["confidence"]
    true = water.expected_tilt(float(x), float(y), float(usv["eta"][i, 5]))
    return {"median": float(np.exp(mu)), "upper": float(np.exp(mu + kappa * sigma)), "true": true,
            "log_error": mu - float(np.log(true)), "within_band": bool(abs(mu - np.log(true)) <= BAND * sigma)}
