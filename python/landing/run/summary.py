"""The metrics of a run, computed from its log alone (summary.json)."""
from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np

from landing import touchdown as judge
from landing.bus import channels, logs, rules
from landing.bus.run_end import RunEnd, VehicleEnd
from landing.bus.messages import controller_status_t, sim_event_t, wave_map_t
from landing.models.otter import world_xy
from landing.ocp import VEHICLES
from landing.models.sea import Sea
from landing.run import deck_forecast, deck_track, map_quality
from landing.wavemap import field as field_map, kernel

CONSENSUS_TOLERANCE = 0.1  # m, |x_G^m - x_G^s| below which the goals agree
SEA_SAMPLE_STEP = 0.05  # s between the samples of the surface that hs_measured is taken from
DECK_PREDICTION_WINDOW = 1.0  # s before contact over which the deck's predicted motion is scored


def _latest_at(t_query: np.ndarray, t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """values[i] of the last sample with t[i] <= t_query (NaN before the first)."""
    idx = np.searchsorted(t, t_query, side="right") - 1
    out = np.where(idx >= 0, values[np.clip(idx, 0, None)], np.nan)
    return out


def consensus(run: logs.RunLog, tol: float = CONSENSUS_TOLERANCE) -> tuple[float, float] | tuple[None, None]:
    """First time (s) the two published goals' x differ by less than `tol`, and
    the x (m) they meet at (their mean then)."""
    uav, usv = run["UAV_GOAL"], run["USV_GOAL"]
    if not len(uav) or not len(usv):
        return None, None
    t = np.union1d(uav.t, usv.t)
    x_uav, x_usv = _latest_at(t, uav.t, uav["position"][:, 0]), _latest_at(t, usv.t, usv["position"][:, 0])
    hits = np.flatnonzero(np.abs(x_uav - x_usv) < tol)
    if not hits.size:
        return None, None
    return float(t[hits[0]]), float((x_uav[hits[0]] + x_usv[hits[0]]) / 2)


def distance_from_consensus(run: logs.RunLog, t_consensus: float | None, td: dict | None) -> float | None:
    """m, horizontal: the touchdown from the USV's goal at the consensus time."""
    goals = run["USV_GOAL"]
    if t_consensus is None or td is None or not len(goals):
        return None
    goal = goals["position"][max(0, np.searchsorted(goals.t, t_consensus, side="right") - 1)]
    return float(np.hypot(td["x"] - goal[0], td["y"] - goal[1]))


def arrival(run: logs.RunLog, tol: float = CONSENSUS_TOLERANCE) -> float | None:
    """First time (s) the goals' x agree within `tol` and each vehicle is within `tol` of its own
    goal horizontally: both have arrived where they agreed to meet (at the USV's 10 Hz)."""
    uav, usv, goal_m, goal_s = run["UAV_STATE"], run["USV_STATE"], run["UAV_GOAL"], run["USV_GOAL"]
    if not all(len(s) for s in (uav, usv, goal_m, goal_s)):
        return None
    t = usv.t
    g_m = np.column_stack([_latest_at(t, goal_m.t, goal_m["position"][:, i]) for i in (0, 1)])
    g_s = np.column_stack([_latest_at(t, goal_s.t, goal_s["position"][:, i]) for i in (0, 1)])
    p_m = np.column_stack([_latest_at(t, uav.t, uav["position"][:, i]) for i in (0, 1)])
    p_s = np.column_stack(world_xy(usv["eta"][:, 0], usv["eta"][:, 1]))
    near = ((np.abs(g_m[:, 0] - g_s[:, 0]) < tol) & (np.linalg.norm(p_m - g_m, axis=1) < tol)
            & (np.linalg.norm(p_s - g_s, axis=1) < tol))
    hits = np.flatnonzero(near)
    return float(t[hits[0]]) if hits.size else None


PERCENTILES = {"median": 50, "p99": 99, "max": 100}


def percentiles(values: np.ndarray, which: dict[str, float] = PERCENTILES) -> dict:
    """name -> percentile of `values` for each of `which` (name -> percent); None for no values."""
    return {name: float(np.percentile(values, q)) if values.size else None for name, q in which.items()}


SOLVING = (controller_status_t.MODE_RUNNING, controller_status_t.MODE_HOLD_PREVIOUS, controller_status_t.MODE_FAILSAFE)
PERIODS = ("periods", "on_time", "late", "deadline_misses")  # how the simulator saw each state answered


def controller_metrics(status: logs.Series, periods: VehicleEnd | None) -> dict:
    """A controller's solves (its statuses) and its control periods as the simulator counted them in
    RUN_END (landing.sim.deadlines: periods = on_time + late + deadline_misses; None without RUN_END)."""
    solving = np.isin(status["mode"], SOLVING) if len(status) else np.array([], bool)
    solve_ms = status["solve_time_us"][solving] / 1000.0 if len(status) else np.array([])
    iterations = status["iterations"][solving] if len(status) else np.array([])
    ages = status["peer_goal_age"][status["peer_goal_age"] >= 0] if len(status) else np.array([])  # -1: none yet
    return {
        "solves": int(solving.sum()),
        "solve_ms": percentiles(solve_ms),
        "iterations_median": float(np.median(iterations)) if iterations.size else None,
        **{k: getattr(periods, k) if periods else None for k in PERIODS},
        "failures": int(status["failures"][solving][-1]) if solving.any() else 0,
        # stopped at the iteration budget or the wall-time cap; of those, the ones whose iterate was applied
        "capped": int(status["capped"][solving].sum()) if len(status) else 0,
        "capped_applied": int((status["capped"] & (status["mode"] == controller_status_t.MODE_RUNNING)).sum())
        if len(status) else 0,
        # block_ldl's counts so far, in its last solve's status
        **{k: int(status[k][solving][-1]) if solving.any() else 0
           for k in ("linear_solver_fallbacks", "inertia_checks", "inertia_mismatches", "singular_mismatches")},
        "peer_goal_age_max": float(ages.max()) if ages.size else None,
        # the process's peak resident memory, as its last status has it (a restarted one: the largest)
        "peak_rss_mb": float(status["peak_rss_kb"].max()) / 1024.0 if len(status) else None,
    }


def link_metrics(end: RunEnd | None) -> dict | None:
    """The goal relay's statistics, from the simulator's RUN_END (None without it): goal counts,
    with sent = delivered + dropped + lost + in_flight, and the delay (s) applied to the delivered goals."""
    if end is None:
        return None
    link = end.link
    return {"sent": link.sent, "delivered": link.delivered, "dropped": link.dropped, "lost": link.lost,
            "in_flight": link.in_flight, "delay": {"min": link.delay_min, "mean": link.delay_mean, "max": link.delay_max}}


def controller_losses(run: logs.RunLog) -> list[dict]:
    """Each time the simulator lost a controller: which vehicle, when (s), and when it rejoined (s, or None)."""
    out: list[dict] = []
    for e in run.events:
        values = dict(zip(e.value_names, e.values))
        if e.kind not in (sim_event_t.CONTROLLER_LOST, sim_event_t.CONTROLLER_REJOINED) or "vehicle" not in values:
            continue
        vehicle = rules.VEHICLE_OF_SENDER[int(values["vehicle"])]
        t = e.utime * logs.SECONDS_PER_US
        if e.kind == sim_event_t.CONTROLLER_LOST:
            out.append({"vehicle": vehicle, "lost": t, "rejoined": None})
        else:
            open_loss = next((x for x in reversed(out) if x["vehicle"] == vehicle and x["rejoined"] is None), None)
            if open_loss is not None:
                open_loss["rejoined"] = t
    return out


def rejections(run: logs.RunLog, end: RunEnd | None) -> dict:
    """The messages each process rejected (landing.bus.rules), by reason, as it last reported:
    the controllers in their last status, the simulator (also by channel) in RUN_END; and
    what the log reader left out of the metrics (by channel)."""
    def controller(status: logs.Series) -> dict:
        last = status.messages[-1] if len(status) else None
        return {r: int(n) for r, n in zip(last.rejection_reasons, last.rejections) if n} if last else {}

    return {"uav_mpc": controller(run["UAV_STATUS"]), "usv_mpc": controller(run["USV_STATUS"]),
            "simulator": end.rejected if end else {}, "log": run.rejected}


def path_length(xy: np.ndarray) -> float:
    return float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))) if len(xy) > 1 else 0.0


def landing_attempts(status: logs.Series) -> dict:
    """The multirotor's landings begun (latches of (21)-(23)) and stopped, in all and by reason
    (landing.bus.channels.ABORT_REASONS, those that happened), as its last solve's status counts them."""
    solving = np.flatnonzero(np.isin(status["mode"], SOLVING)) if len(status) else np.array([], int)
    if not solving.size:
        return {"landing_attempts": 0, "aborts": 0, "abort_reasons": {}}
    last = status.messages[solving[-1]]
    return {"landing_attempts": int(last.landing_attempts), "aborts": int(last.aborts),
            "abort_reasons": {r: int(n) for r, n in zip(last.abort_reasons, last.aborts_by_reason) if n}}


def first_time(series: logs.Series, flag: str) -> float | None:
    """Time of the first message whose boolean field `flag` is set (s)."""
    hits = np.flatnonzero(series[flag]) if len(series) else np.array([])
    return float(series.t[hits[0]]) if hits.size else None


def first_contact(run: logs.RunLog) -> str | None:
    """What the multirotor touched first: "deck", "water" or None."""
    contacts = {sim_event_t.TOUCHDOWN: "deck", sim_event_t.WATER_CONTACT: "water"}
    return next((contacts[e.kind] for e in run.events if e.kind in contacts), None)


def touchdown_metrics(event) -> dict:
    """The contact the TOUCHDOWN event measured: where (m), f_W there (m^2/s^2), the speeds
    relative to the deck and the deck's own vertical speed (m/s), its tilt (deg), and how far
    inside its edge (m)."""
    values = dict(zip(event.value_names, event.values))
    return {
        "x": event.position[0],
        "y": event.position[1],
        "f_w": event.f_w,
        "v_rel_z": event.v_rel[2],
        "v_rel_xy": float(np.hypot(event.v_rel[0], event.v_rel[1])),
        "deck_v_z": values["deck_v_z"],
        "deck_tilt_deg": values["deck_tilt_deg"],
        "edge_margin": values["edge_margin"],
    }


def summarize(run: logs.RunLog) -> dict:
    """The run's metrics; its outcome is judged by the [touchdown] limits of the scenario beside the log."""
    if run.scenario is None:
        raise ValueError(f"{run.path}: no scenario.json beside the log, so no touchdown limits to judge it by")
    end_event = run.event(sim_event_t.RUN_END)
    end = RunEnd.from_values(end_event.value_names, end_event.values) if end_event else None
    touchdown = run.event(sim_event_t.TOUCHDOWN)
    touchdown_values = dict(zip(touchdown.value_names, touchdown.values)) if touchdown else {}
    contact = first_contact(run)
    td = touchdown_metrics(touchdown) if touchdown else None
    broken = judge.violations(td, run.scenario["touchdown"]) if contact == "deck" else []
    outcome = judge.outcome(contact, broken, complete=end is not None)
    t_consensus, x_consensus = consensus(run)
    usv = run["USV_STATE"]
    usv_xy = np.column_stack(world_xy(usv["eta"][:, 0], usv["eta"][:, 1])) if len(usv) else np.zeros((0, 2))
    goals = {k: run[f"{k.upper()}_GOAL"] for k in VEHICLES}

    t_touchdown = touchdown.utime * logs.SECONDS_PER_US if touchdown else None
    t_tilt = first_time(run["UAV_STATUS"], "tilt_active")
    return {
        "outcome": outcome,
        "violations": broken,
        "landed": outcome == "landed",
        "t_touchdown": t_touchdown,
        "touchdown": td,
        "water_contact": run.event(sim_event_t.WATER_CONTACT) is not None,
        "usv_distance": path_length(usv_xy),
        # how far the USV went to find its water: its path up to the landing latch (all of it without one)
        "exploration": path_length(usv_xy[usv.t <= t_tilt] if t_tilt is not None else usv_xy),
        "mean_f_w_at_touchdown": touchdown_values.get("mean_f_w"),
        "consensus_time": t_consensus,
        "consensus_x": x_consensus,
        "arrival_time": arrival(run),
        "tilt_active_time": t_tilt,
        **landing_attempts(run["UAV_STATUS"]),
        # s from the landing latch to touchdown: what lambda_m trades against f_W (Fig. 6)
        "time_to_land": t_touchdown - t_tilt if t_touchdown is not None and t_tilt is not None else None,
        # from where and when the goals first agreed to the touchdown: s, and m (horizontal, from the
        # USV's goal then)
        "consensus_to_touchdown": (t_touchdown - t_consensus
                                   if t_touchdown is not None and t_consensus is not None else None),
        "touchdown_from_consensus": distance_from_consensus(run, t_consensus, td),
        "final_goals": {k: list(map(float, g["position"][-1])) if len(g) else None for k, g in goals.items()},
        "complete": end is not None,
        "sim_time": end.sim_time if end else None,
        "wall_time": end.wall_time if end else None,
        "controllers": {
            v: controller_metrics(run[f"{v.upper()}_STATUS"], getattr(end, v) if end else None) for v in VEHICLES
        },
        **log_metrics(run, end),
        "link": link_metrics(end),
        "wave_map": wave_map_metrics(run, end, t_touchdown),
        "sea": sea_metrics(run.scenario, td, usv_xy, end.sim_time if end else None),
        "deck_prediction": deck_prediction_metrics(run, t_touchdown),
        "deck_track": deck_track.deck_track_metrics(run, t_tilt, t_touchdown),
        "deck_forecast": deck_forecast.deck_forecast_metrics(run),
        "landing_decisions": deck_forecast.landing_decisions(run),
        "uav_prediction_error": prediction_error_metrics(run, t_touchdown),
        "controller_losses": controller_losses(run),
        "rejected": rejections(run, end),
    }


def prediction_error_metrics(run: logs.RunLog, t_end: float | None) -> dict | None:
    """How far (m) the multirotor was from where each successful solve predicted it one prediction
    step on (x_1 of the plan against the state the simulator sent at that time): what the model the
    MPC predicts with does not know (a wind, above all). Up to t_end (the touchdown) if given."""
    states = run["UAV_STATE"]
    position = {round(t * 1e6): p for t, p in zip(states.t, states["position"])}
    errors = []
    for msg in run["UAV_STATUS"].messages:
        if msg.mode != controller_status_t.MODE_RUNNING or msg.outcome != controller_status_t.OUTCOME_SOLVED or msg.n_predicted < 2:
            continue
        at = msg.state_utime + round(msg.prediction_dt * 1e6)
        if (t_end is None or at * logs.SECONDS_PER_US <= t_end) and at in position:
            errors.append(np.linalg.norm(np.asarray(msg.predicted_states[1][0:3]) - position[at]))
    if not errors:
        return None
    errors = np.array(errors)
    return {"samples": int(errors.size), "rms_m": float(np.sqrt(np.mean(errors**2))), "max_m": float(errors.max())}


def deck_prediction_metrics(run: logs.RunLog, t_contact: float | None) -> dict | None:
    """How well the deck's motion the multirotor held (the USV's heave harmonic, as relayed to it,
    carried on to each time) matched the deck over the last DECK_PREDICTION_WINDOW s before
    contact: RMSE of height (m) and of vertical velocity (m/s, the measured one by differences
    of the USV's states), beside those of a deck standing still at its still-water height. None
    without a contact or a goal in the window."""
    usv, goals = run["USV_STATE"], run["USV_GOAL_RELAYED"]
    if t_contact is None or not len(usv) or not len(goals):
        return None
    inside = (usv.t >= t_contact - DECK_PREDICTION_WINDOW) & (usv.t <= t_contact)
    t, height = usv.t[inside], usv["deck_height"][inside]
    latest = np.searchsorted(goals.t, t, side="right") - 1
    if t.size < 2 or latest.min() < 0:
        return None
    ahead = t - goals.t[latest]
    amplitude, frequency, phase = (goals[k][latest] for k in ("heave_amplitude", "heave_frequency", "heave_phase"))
    angle = frequency * ahead + phase
    predicted = goals["position"][latest, 2] + amplitude * np.sin(angle)
    predicted_v = amplitude * frequency * np.cos(angle)
    measured_v = np.gradient(height, t)
    def rmse(a, b):
        return float(np.sqrt(np.mean((a - b) ** 2)))

    still = goals["position"][latest, 2]  # the baseline: a deck standing at its still-water height
    return {"window": DECK_PREDICTION_WINDOW, "samples": int(t.size),
            "rmse_height": rmse(predicted, height), "rmse_v_z": rmse(predicted_v, measured_v),
            "rmse_height_still": rmse(still, height), "rmse_v_z_still": rmse(0.0, measured_v)}


def sea_metrics(scenario: dict, td: dict | None, usv_xy: np.ndarray, sim_time: float | None) -> dict | None:
    """On a real sea: the Hs and Tp asked for, the Hs the shelter field gives at the touchdown spot
    (the USV's last position without a touchdown), and the Hs measured there: 4 standard
    deviations of the simulated surface over the run. None on the paper's wave."""
    if scenario.get("wave_model") != "sea" or not sim_time:
        return None
    sea = Sea.from_config(scenario)
    x, y = (td["x"], td["y"]) if td else (usv_xy[-1] if len(usv_xy) else (0.0, 0.0))
    eta = sea.elevation(x, y, np.arange(0.0, sim_time, SEA_SAMPLE_STEP))
    return {"hs": scenario["sea"]["hs"], "tp": scenario["sea"]["tp"], "hs_local": float(sea.local_hs(x, y)),
            "hs_measured": 4.0 * float(np.std(eta)), "at": [float(x), float(y)]}


def sent_by_controller(statuses: list, status_channel: str) -> dict[str, int]:
    """What a controller sent, by channel, from its statuses: each carries its process's counts so
    far; a restarted process counts from 0 again (its status count falls), so each process's last
    counts are added up."""
    total: Counter = Counter()
    last: dict[str, int] = {}
    for status in statuses:
        counts = dict(zip(status.sent_channels, status.sent))
        if counts.get(status_channel, 0) <= last.get(status_channel, 0):
            total.update(last)  # a new process: the one before it is done
        last = counts
    total.update(last)
    return dict(total)


def log_metrics(run: logs.RunLog, end: RunEnd | None) -> dict:
    """Per channel, the messages its publisher counted as sent (the simulator in RUN_END, each
    controller in its statuses) and those the log holds (that pass the channel's rule: fuzz is not
    counted); log_complete is whether every one was recorded, None when the simulator's counts are
    missing (no RUN_END)."""
    sent = dict(end.sent) if end else {}
    for vehicle in ("UAV", "USV"):
        status_channel = channels.channel(f"{vehicle}_STATUS")
        for channel, n in sent_by_controller(run.messages(f"{vehicle}_STATUS"), status_channel).items():
            sent[channel] = sent.get(channel, 0) + n
    log = {channels.channel(key): {"sent": sent.get(channels.channel(key), 0) if end else None,
                                   "recorded": len(run.messages(key))} for key in channels.CHANNELS}
    complete = all(c["sent"] == c["recorded"] for c in log.values()) if end else None
    return {"log": log, "log_complete": complete}


def wave_map_metrics(run: logs.RunLog, end: RunEnd | None, t_touchdown: float | None) -> dict | None:
    """The learned wave map's messages (None without any: wave_map = known or none), and with the
    tilt field how well it knew the water (map_quality)."""
    maps = run.messages("WAVE_MAP")
    if not maps:
        return None
    last = maps[-1]
    field = last.model == wave_map_t.MODEL_FIELD
    names, hyper = (field_map.HYPER_NAMES, last.field_hyper) if field else (kernel.HYPER_NAMES, last.hyper)
    return {
        "model": "field" if field else "periodic",
        "maps": len(maps),
        "fits": len({m.fitted_utime for m in maps if m.fitted_utime > 0}),
        "observations": last.n_observations,
        "final_hyper": dict(zip(names, map(float, hyper))),
        "update_ms": {"median": end.wave_map_update_ms_median if end else None,
                      "max": end.wave_map_update_ms_max if end else None},
        "quality": map_quality.field_quality(run, t_touchdown) if field else None,
    }


def write(summary: dict, out_dir: Path) -> Path:
    path = out_dir / "summary.json"
    path.write_text(json.dumps(summary, indent=2) + "\n")
    return path


def format_text(summary: dict) -> str:
    """A few lines for the terminal."""
    lines = [f"outcome: {summary['outcome']}" + "".join(f"; {judge.describe(v)}" for v in summary["violations"])]
    td = summary["touchdown"]
    if td is not None:
        lines.append(f"touchdown at t = {summary['t_touchdown']:.2f} s, x = {td['x']:.2f} m, f_W = {td['f_w']:.4f}, "
                     f"v_rel_z = {td['v_rel_z']:.3f} m/s, v_rel_xy = {td['v_rel_xy']:.3f} m/s, "
                     f"deck tilt {td['deck_tilt_deg']:.1f} deg, {td['edge_margin']:.2f} m inside the deck's edge")
    if summary["landing_attempts"]:
        reasons = ", ".join(f"{r} {n}" for r, n in summary["abort_reasons"].items())
        lines.append(f"landing attempts {summary['landing_attempts']}, aborted {summary['aborts']}"
                     + (f" ({reasons})" if reasons else ""))
    ct = summary["consensus_time"]
    lines.append(f"consensus (|dx| < {CONSENSUS_TOLERANCE} m) at t = {ct:.2f} s" if ct is not None else "no consensus")
    lines.append(f"USV travelled {summary['usv_distance']:.2f} m; final goals {summary['final_goals']}")
    for v, c in summary["controllers"].items():
        ms = c["solve_ms"]
        if ms["median"] is None:
            lines.append(f"{v}_mpc: no solves")
            continue
        lines.append(f"{v}_mpc: {c['solves']} solves, median {ms['median']:.2f} ms, p99 {ms['p99']:.2f} ms, "
                     f"max {ms['max']:.2f} ms, iterations {c['iterations_median']:.0f}, "
                     f"failures {c['failures']}, capped {c['capped']} ({c['capped_applied']} applied); "
                     f"periods {c['periods']}: {c['on_time']} on time, "
                     f"{c['late']} late, {c['deadline_misses']} missed")
    link = summary["link"]
    if link is not None:
        delay = link["delay"]
        delays = f"; delay mean {delay['mean']:.3f} s, max {delay['max']:.3f} s" if delay["mean"] is not None else ""
        lines.append(f"link: {link['sent']} goals sent, {link['delivered']} delivered, {link['dropped']} dropped, "
                     f"{link['lost']} lost in windows{delays}")
    wave_map = summary["wave_map"]
    if wave_map is not None:
        ms = wave_map["update_ms"]
        cost = f"; {ms['median']:.2f} ms median, {ms['max']:.1f} ms max per USV state" if ms["median"] is not None else ""
        quality = wave_map["quality"]
        if quality is None:
            learned = f"period {wave_map['final_hyper']['P']:.2f} s at the end"
        else:
            learned = f"{wave_map['observations']} windows, the truth within ±2 sigma at {quality['coverage']:.0%} of the path"
        lines.append(f"wave map ({wave_map['model']}): {wave_map['maps']} learned maps from the USV's tilt, "
                     f"{wave_map['fits']} fits, {learned}{cost}")
    if summary["log_complete"] is False:
        missing = [f"{ch} {c['recorded']} of {c['sent']}" for ch, c in summary["log"].items() if c["sent"] != c["recorded"]]
        lines.append("LOG INCOMPLETE: recorded of sent: " + ", ".join(missing))
    elif summary["log_complete"]:
        lines.append(f"log: all {sum(c['sent'] for c in summary['log'].values())} messages sent were recorded")
    lines.append("complete" if summary["complete"] else "INCOMPLETE run")
    return "\n".join(lines)
