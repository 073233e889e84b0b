"""How well the multirotor saw and tracked the USV's pad during its final approach: summary.json's
`deck_track`, from the log and the scenario alone (None without the camera, camera.enabled).

The final approach runs from the landing latch (the first tilt_active status) to the touchdown,
or to the run's end without one (the whole run without a latch). Over it:
  in_view          the fraction of the camera's images that gave a detection (camera.rate);
  rms_error        m, the RMS distance from uav_mpc's tracked pad to the true one (the hull's
                   logged position and deck height, interpolated to each status), while the
                   track holds the pad (deck_track_held: what the flare and the guard take);
  dropouts         gaps between detections longer than two image periods, and the longest (s).
"""
from __future__ import annotations

import numpy as np

from landing.bus import logs
from landing.models.otter import world_xy


def deck_track_metrics(run: logs.RunLog, t_latch: float | None, t_end: float | None) -> dict | None:
    camera = run.scenario["camera"]
    if not camera["enabled"]:
        return None
    seen, status, usv = run["DECK_DETECTION"], run["UAV_STATUS"], run["USV_STATE"]
    start = t_latch if t_latch is not None else 0.0
    end = t_end if t_end is not None else (float(usv.t[-1]) if len(usv) else start)
    images = seen["image_utime"] * logs.SECONDS_PER_US if len(seen) else np.zeros(0)
    images = images[(images >= start) & (images <= end)]
    period = 1.0 / camera["rate"]
    expected = max(1, int(np.floor((end - start) / period)))
    gaps = np.diff(np.concatenate([[start], images, [end]]))
    tracked = (status.t >= start) & (status.t <= end) & status["deck_track_held"].astype(bool) if len(status) else []
    error = None
    if np.any(tracked) and len(usv):
        t = status.t[tracked]
        x, y = world_xy(np.interp(t, usv.t, usv["eta"][:, 0]), np.interp(t, usv.t, usv["eta"][:, 1]))
        truth = np.column_stack([x, y, np.interp(t, usv.t, usv["deck_height"])])
        error = float(np.sqrt(np.mean(np.sum((status["deck_track_position"][tracked] - truth) ** 2, axis=1))))
    return {"from": start, "to": end, "in_view": min(1.0, len(images) / expected), "rms_error": error,
            "dropouts": int(np.sum(gaps > 2 * period)), "longest_dropout": float(gaps.max())}
