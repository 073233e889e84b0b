"""How well the USV forecast its deck's motion, and what the multirotor decided on it: summary.json's
`deck_forecast` and `landing_decisions`, from the log and the scenario alone (None on the paper's
wave, where the USV makes no forecast).

`deck_forecast` verifies every forecast the USV issued (USV_DECK_FORECAST) once the hull has settled
(from learning.field_settle s) against the hull's true motion then (USV_STATE: its deck height less
usv.deck_height, and Fossen's roll and pitch, not the IMU's noisy reading). At each horizon of
HORIZONS (s) it gives the RMSE of heave (m), roll and pitch (deg), and the skill 1 - MSE / MSE_ref
against two references:
  persistence   the motion at the forecast's time, held;
  climatology   the motion's mean over the verified times (its MSE is the motion's variance).
`usable_horizon` is how far ahead the USV let its goal carry the forecast (s): its median over the
verified forecasts, and the last one.

`landing_decisions` lists the multirotor's commits and aborts (UAV_LANDING_DECISION), each with the
bound it was judged by.
"""
from __future__ import annotations

import math

import numpy as np

from landing.bus import logs, messages
from landing.run.settings import forecast_timing

HORIZONS = tuple(round(0.5 * k, 1) for k in range(1, 11))  # s
OUTPUTS = ("heave", "roll", "pitch")
DECISIONS = {messages.landing_decision_t.COMMIT: "commit", messages.landing_decision_t.ABORT: "abort"}


def _truth(run: logs.RunLog) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and [heave m, roll deg, pitch deg] of the hull as it truly moved."""
    usv = run["USV_STATE"]
    deck = run.scenario["usv"]["deck_height"]
    motion = np.column_stack([usv["deck_height"] - deck, np.degrees(usv["eta"][:, 3]), np.degrees(usv["eta"][:, 4])])
    return usv.t, motion


def deck_forecast_metrics(run: logs.RunLog) -> dict | None:
    forecasts = run["USV_DECK_FORECAST"]
    if not len(forecasts):
        return None
    t, truth = _truth(run)
    settle = run.scenario["learning"]["field_settle"]
    issued = forecasts.t >= settle
    step = float(forecasts["step"][0])
    predicted = np.stack([forecasts[name] for name in OUTPUTS], axis=-1)[issued]  # (forecasts, points, 3)
    predicted[..., 1:] = np.degrees(predicted[..., 1:])
    at = forecasts.t[issued]
    now = np.searchsorted(t, at - 1e-9)
    out = {"from": settle, "forecasts": int(at.size), "horizons": list(HORIZONS),
           "rmse": {k: [] for k in OUTPUTS}, "skill_persistence": {k: [] for k in OUTPUTS},
           "skill_climatology": {k: [] for k in OUTPUTS}}
    for horizon in HORIZONS:
        k = round(horizon / step) - 1
        later = np.searchsorted(t, at + horizon - 1e-9)
        valid = (0 <= k < predicted.shape[1]) & (later < t.size) & (now < t.size)
        for o, name in enumerate(OUTPUTS):
            if not np.any(valid):
                for key in ("rmse", "skill_persistence", "skill_climatology"):
                    out[key][name].append(None)
                continue
            actual = truth[later[valid], o]
            mse = float(np.mean((predicted[valid, k, o] - actual) ** 2))
            persistence = float(np.mean((truth[now[valid], o] - actual) ** 2))
            climatology = float(np.var(actual))
            out["rmse"][name].append(math.sqrt(mse))
            out["skill_persistence"][name].append(1.0 - mse / persistence if persistence > 0 else None)
            out["skill_climatology"][name].append(1.0 - mse / climatology if climatology > 0 else None)
    usable = forecasts["usable"][issued] * step
    out["usable_horizon"] = {"median": float(np.median(usable)) if usable.size else None,
                             "last": float(usable[-1]) if usable.size else None}
    return out


def landing_decisions(run: logs.RunLog) -> dict | None:
    """The multirotor's forecast-timed decisions (None unless it timed by the forecast)."""
    if not forecast_timing(run.scenario):
        return None
    decisions = [{"t": m.utime * logs.SECONDS_PER_US, "decision": DECISIONS.get(m.decision, str(m.decision)),
                  "forecast_age": (m.utime - m.forecast_utime) * logs.SECONDS_PER_US,
                  "window": [m.window_start, m.window_end], "tilt_limit_deg": m.tilt_limit,
                  "max_tilt_bound_deg": m.max_tilt_bound}
                 for m in run["UAV_LANDING_DECISION"].messages]
    commits = [d["t"] for d in decisions if d["decision"] == "commit"]
    return {"commits": len(commits), "aborts": sum(d["decision"] == "abort" for d in decisions),
            "first_commit": commits[0] if commits else None, "decisions": decisions}
