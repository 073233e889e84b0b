"""Read a run's log (LCM's log format, written by landing_logger) into plain numpy arrays, channel by channel.

The logger records whatever was on the bus, hostile traffic included: each
message is kept only if it passes its channel's rule (landing.bus.rules), and what
is left out is counted by channel and reason.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import lcm
import numpy as np

from landing.bus import channels, rules

SECONDS_PER_US = 1e-6  # utime is in microseconds


@dataclass
class Series:
    """The messages of one channel: time (s, from utime) and named fields."""

    t: np.ndarray
    fields: dict[str, np.ndarray]
    messages: list = field(repr=False, default_factory=list)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.fields[name]

    def __len__(self) -> int:
        return len(self.t)


# a controller's status (controller_status_t), either vehicle's
STATUS_FIELDS = ("state_utime", "mode", "solver", "outcome", "solve_time_us", "preparation_time_us", "iterations",
                 "return_status", "capped",
                 "constraint_violation", "failures",
                 "rejected_messages", "tilt_active", "landing_attempts", "aborts", "peer_goal_age",
                 "linear_solver_fallbacks", "inertia_checks", "inertia_mismatches", "singular_mismatches",
                 "deck_tracked", "deck_track_position", "deck_track_std", "deck_track_age", "deck_track_held",
                 "guard_holding",
                 "peak_rss_kb")
# channel key -> fields extracted as arrays
FIELDS = {
    "UAV_STATE": ("position", "velocity", "quaternion"),
    "USV_STATE": ("eta", "nu", "propeller_speed", "deck_height", "measured_attitude"),
    "UAV_COMMAND": ("state_utime", "thrust", "body_rate"),
    "USV_COMMAND": ("state_utime", "propeller_speed"),
    "UAV_GOAL": ("sequence", "position", "heave_amplitude", "heave_frequency", "heave_phase", "landing_possible"),
    "USV_GOAL": ("sequence", "position", "heave_amplitude", "heave_frequency", "heave_phase", "landing_possible"),
    "UAV_GOAL_RELAYED": ("sequence", "position", "heave_amplitude", "heave_frequency", "heave_phase", "landing_possible"),
    "USV_GOAL_RELAYED": ("sequence", "position", "heave_amplitude", "heave_frequency", "heave_phase", "landing_possible"),
    "UAV_STATUS": STATUS_FIELDS,
    "USV_STATUS": STATUS_FIELDS,
    "WAVE_MAP": ("support", "weight", "prior_mean", "hyper", "n_observations", "fitted_utime"),
    "DECK_DETECTION": ("image_utime", "position", "quaternion", "position_std", "range"),
    "USV_DECK_FORECAST": ("step", "heave", "roll", "pitch", "heave_std", "roll_std", "pitch_std", "usable"),
    # the tilt bounds, one list per decision of its own length, are in the messages
    "UAV_LANDING_DECISION": ("decision", "forecast_utime", "forecast_sequence", "window_start", "window_end",
                             "tilt_limit", "confidence", "max_tilt_bound"),
}


@dataclass
class RunLog:
    path: Path
    series: dict[str, Series]
    events: list  # sim_event_t messages in log order
    rejected: dict[str, dict[str, int]]  # messages left out, {channel: {reason: count}}
    accepted: dict[str, list]  # channel -> every message that passed its rule, in log order
    scenario: dict | None = None  # the run's resolved scenario (scenario.json beside the log), if there

    def __getitem__(self, key: str) -> Series:
        return self.series[key]

    def messages(self, key: str) -> list:
        """The accepted messages of channel `key` of the channel table, e.g. UAV_PROBLEM."""
        return self.accepted[channels.channel(key)]

    @property
    def undecodable(self) -> int:
        """Messages on known channels that did not decode."""
        undecodable = ("fingerprint", "malformed")
        return sum(n for reasons in self.rejected.values() for r, n in reasons.items() if r in undecodable)

    def event(self, kind: int):
        """The first event of `kind`, or None."""
        return next((e for e in self.events if e.kind == kind), None)


def _series(msgs: list, names: tuple[str, ...], msg_type: type) -> Series:
    t = np.array([m.utime * SECONDS_PER_US for m in msgs])
    if not msgs:  # keep each field's shape, so that a log without a channel's messages still plots
        blank = msg_type()
        return Series(t, {n: np.zeros((0, *np.shape(getattr(blank, n)))) for n in names}, msgs)
    return Series(t, {n: np.array([getattr(m, n) for m in msgs]) for n in names}, msgs)


def _scenario(log: Path) -> dict | None:
    """The resolved scenario of the run the log belongs to (its scenario.json), None if unknown."""
    scenario = log.parent / "scenario.json"
    return json.loads(scenario.read_text()) if scenario.is_file() else None


# The log holds what reached the logger, in the order it came, and UDP may drop a datagram (a
# full receive buffer, see LCM_RECEIVE_BUFFER in landing.run.launch): a controller's answer can be
# recorded before or without the state it answers, a relayed goal before or without its original.
# Such a message fails as `future` or `unsent` only for what is missing before it, so it is offered
# again after each message accepted in the next REORDER_WINDOW events (a later state sets the
# clock it needs), and counts as rejected only if it never passes.
REORDER_WINDOW = 200  # events, some 50 ms of a lockstep run's traffic
EARLY = ("future", "unsent")


def read(path: Path | str) -> RunLog:
    """The messages of a run's log that pass their channel's rule, decoded by the channel table."""
    path = Path(path)
    if path.is_dir():
        path = path / "log.lcm"
    if not path.is_file():
        raise FileNotFoundError(f"no log at {path}")
    scenario = _scenario(path)
    gate = rules.Gate(scenario["area"] if scenario else None, relayed=True,
                      usv_goal_offset=scenario["link"].get("usv_goal_offset", (0.0, 0.0)) if scenario else (0.0, 0.0))
    by_channel: dict[str, list] = {chan: [] for chan in rules.TYPES}
    held: list[tuple[int, object, str]] = []  # (index, event, reason) of messages that may have come early

    def rejection(event) -> str | None:
        """Why the gate rejects `event`, or None once it has taken it."""
        try:
            by_channel[event.channel].append(gate.check(event.channel, event.data, event.timestamp))
        except rules.Rejected as rejected:
            return rejected.reason
        return None

    for i, event in enumerate(lcm.EventLog(str(path), "r")):
        if event.channel not in by_channel:
            continue
        reason = rejection(event)
        if reason in EARLY:
            held.append((i, event, reason))
        elif reason is not None:
            gate.rejected[event.channel, reason] += 1
        else:
            taken = True
            while taken:  # one message accepted may let a held one pass, and that one another
                taken = [h for h in held if rejection(h[1]) is None]
                held = [h for h in held if h not in taken]
        for _, late, why in (h for h in held if i - h[0] > REORDER_WINDOW):
            gate.rejected[late.channel, why] += 1
        held = [h for h in held if i - h[0] <= REORDER_WINDOW]
    for _, event, reason in held:
        gate.rejected[event.channel, reason] += 1
    series = {key: _series(by_channel[channels.channel(key)], names, rules.TYPES[channels.channel(key)])
              for key, names in FIELDS.items()}
    return RunLog(path, series, by_channel[channels.channel("SIM_EVENT")], rules.counts(gate.rejected), by_channel,
                  scenario)
