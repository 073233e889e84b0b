"""Hostile traffic on every channel during a real lockstep run (landing.bus.rules).

While `landing run --scenario cooperative` runs, a thread on the run's bus
publishes thousands of random and mutated messages on every channel of
landing.bus.channels: random bytes, truncated messages, other types' fingerprints,
valid encodings with a NaN or an infinity, stale and far-future times, goals
outside the operating area, non-unit quaternions, goals and statuses naming the
wrong vehicle, negative heave amplitudes and frequencies, unknown status modes, negative sent counts and
unknown event kinds,
wave maps of the wrong size or with a hyperparameter that is not positive, deck forecasts with more
usable points than they have and landing decisions of an unknown kind.
Each is made from the newest real message of its channel and breaks exactly one
rule. The run must still touch down softly with consensus; every process must count what it
rejected; the log reader must leave out exactly the fuzz, each message for the
reason it was made for; and what it keeps must equal an unfuzzed run's to the bit.
"""
from __future__ import annotations

import json
import math
import random
import struct
import threading
import time
from collections import Counter

import lcm
import numpy as np
import pytest

from conftest import assert_soft_touchdown, finished, landing_run
from landing import config, touchdown
from landing.bus import channels, logs, messages, rules
from landing.run import summary
from landing.bus.channels import MAX_LEAD_US

SEED = 20240604
RATE = 750  # fuzz messages per second of simulated time (paced by the run, however fast it goes)
# fuzz starts once every channel has a template (the camera sees the pad only near it) and ends
# here, before the touchdown (14.6 s), so that none is in flight when the run ends and its logger stops
FUZZ_UNTIL_US = 8_000_000
FUTURE_MARGIN_US = 1_000_000  # beyond the bounds, for the simulated time that passes while a message is on its way
FAR = 10**12  # us, how far stale and future times may go
INT8 = range(-128, 128)

CHANNEL_NAMES = list(channels.CHANNELS)
TYPES = {name: getattr(messages, msg_type) for name, (_, msg_type, _, _) in channels.CHANNELS.items()}
DOUBLES = {  # the fields each channel's rule holds finite
    "multirotor_state_t": ("position", "velocity", "quaternion"),
    "usv_state_t": ("eta", "nu", "propeller_speed", "deck_height"),
    "multirotor_command_t": ("thrust", "body_rate"),
    "usv_command_t": ("propeller_speed",),
    "artificial_goal_t": ("position", "heave_amplitude", "heave_frequency", "heave_phase"),
    "controller_status_t": ("peer_goal_age", "prediction_dt"),
    "sim_event_t": ("position", "f_w", "v_rel"),
    "ocp_problem_t": ("x_init", "p", "w_start", "lambda_start"),
    "wave_map_t": ("weight", "prior_mean", "hyper", "field_weight", "field_prior", "field_hyper"),
    "deck_detection_t": ("position", "quaternion", "position_std", "range"),
    "deck_forecast_t": ("step", "heave", "roll", "pitch", "heave_std", "roll_std", "pitch_std"),
    "landing_decision_t": ("window_start", "window_end", "tilt_limit", "confidence", "tilt_bound"),
}
# channels the run may carry nothing on (the forecast and its decisions: a sea's), whose fuzz starts
# from a message made here until a real one comes
MADE_HERE = ("SIM_EVENT", "USV_DECK_FORECAST", "UAV_LANDING_DECISION")
# both runs record the controllers' problems, learn the wave map (which the Cooperative strategy
# does not use) and fly the camera, so that their channels carry traffic to fuzz too
RUN_ARGS = ("--set", "ocp.record_problems=true", "--set", "wave_map=learned", "--set", "camera.enabled=true")
# the reason each mutation is made for; relayed goals are copies of goals sent or "unsent" for the log reader
REASON = {"random_bytes": "fingerprint", "other_type": "fingerprint", "truncated": "malformed"}
# who subscribes to each channel during the run, and must count what it rejects there
RECEIVER = {"UAV_STATE": ("uav_mpc",), "USV_GOAL_RELAYED": ("uav_mpc",), "USV_STATE": ("usv_mpc",),
            "UAV_GOAL_RELAYED": ("usv_mpc",), "UAV_COMMAND": ("simulator",), "USV_COMMAND": ("simulator",),
            "UAV_GOAL": ("simulator",), "USV_GOAL": ("simulator",), "WAVE_MAP": ("uav_mpc", "usv_mpc"),
            "DECK_DETECTION": ("uav_mpc",)}
COMPARED = ["UAV_STATE", "USV_STATE", "UAV_COMMAND", "USV_COMMAND", "UAV_GOAL", "USV_GOAL", "UAV_GOAL_RELAYED",
            "USV_GOAL_RELAYED", "WAVE_MAP", "DECK_DETECTION"]


def _copy(msg):
    out = type(msg)()
    for name in msg.__slots__:
        value = getattr(msg, name)
        setattr(out, name, list(value) if isinstance(value, (list, tuple)) else value)
    return out


def _kind(name: str) -> str:
    return {"SIM_EVENT": "EVENT", "WAVE_MAP": "MAP", "DECK_DETECTION": "DETECTION"}.get(name) or name.split("_", 1)[1]


class Fuzzer(threading.Thread):
    """Publishes fuzz on the run's bus from the newest real message of each channel."""

    def __init__(self, url: str, area: dict, seed: int):
        super().__init__(daemon=True)
        self.lc = lcm.LCM(url)
        self.area = area
        self.rng = random.Random(seed)
        self.stop = threading.Event()
        self.latest: dict[str, object] = {}  # channel -> newest real message heard
        self.sent: Counter = Counter()  # (channel, mutation) -> messages published
        self._own: Counter = Counter()  # bytes published and not heard back yet
        self.error: BaseException | None = None
        for name in CHANNEL_NAMES:
            self.lc.subscribe(channels.channel(name), self._heard)

    def _heard(self, channel: str, data: bytes) -> None:
        if self._own[data]:
            self._own[data] -= 1
            return
        msg = self.latest[channel] = TYPES[channel].decode(data)
        if channel == channels.channel("SIM_EVENT") and msg.kind == messages.sim_event_t.RUN_END:
            self.stop.set()  # the simulation is over: what follows would not reach the log

    def _clock(self, vehicle: str) -> int:
        state = self.latest.get(f"{vehicle}_STATE")
        return state.utime if state is not None else 0

    def run(self) -> None:
        try:
            # until both controllers have answered a state and every channel but SIM_EVENT has a template
            while set(CHANNEL_NAMES) - self.latest.keys() - set(MADE_HERE) and not self.stop.is_set():
                self.lc.handle_timeout(10)
            start_us, published = self._clock("UAV"), 0
            while not self.stop.is_set():
                self.lc.handle_timeout(1)
                due = RATE * (min(self._clock("UAV"), FUZZ_UNTIL_US) - start_us) / 1e6
                while published < due and not self.stop.is_set():
                    self._publish_one()
                    published += 1
        except BaseException as exc:  # noqa: BLE001 - reported by the test
            self.error = exc

    def _publish_one(self) -> None:
        name = self.rng.choice(CHANNEL_NAMES)
        template = self._made_here(name) if name in MADE_HERE else self.latest[name]
        mutations = ["random_bytes", "other_type", "truncated", "non_finite", "future", *self._content(name)]
        if name not in MADE_HERE or template.utime:  # a stale message needs a real one before it
            mutations.append("stale")
        mutation = self.rng.choice(mutations)
        data = self._make(name, template, mutation)
        self._own[data] += 1
        self.lc.publish(channels.channel(name), data)
        self.sent[name, mutation] += 1

    def _made_here(self, name: str):
        real = self.latest.get(name)
        if real is not None:
            return _copy(real)
        if name == "USV_DECK_FORECAST":
            forecast = messages.deck_forecast_t()
            forecast.step, forecast.count, forecast.usable = 0.1, 2, 1
            forecast.heave = forecast.roll = forecast.pitch = [0.0, 0.0]
            forecast.heave_std, forecast.roll_std, forecast.pitch_std = [0.01, 0.02], [0.01, 0.02], [0.01, 0.02]
            return forecast
        if name == "UAV_LANDING_DECISION":
            decision = messages.landing_decision_t()
            decision.decision, decision.window_end, decision.tilt_limit = messages.landing_decision_t.COMMIT, 0.7, 7.0
            decision.count, decision.tilt_bound, decision.max_tilt_bound = 2, [5.0, 6.0], 6.0
            return decision
        event = messages.sim_event_t()
        event.utime, event.kind, event.description = 0, messages.sim_event_t.TOUCHDOWN, "fuzz"
        # a valid touchdown carries its contact's metrics: without them every mutation would be a "field"
        event.value_names = list(touchdown.CONTACT_METRICS)
        event.values = [0.0] * len(event.value_names)
        event.n_values = len(event.values)
        return event

    @staticmethod
    def _content(name: str) -> list[str]:
        kind = _kind(name)
        if kind == "STATE":
            return ["quaternion"] if name == "UAV_STATE" else []
        if kind in ("GOAL", "GOAL_RELAYED"):
            return ["area", "sender", "field"]
        if kind in ("STATUS", "EVENT"):
            return ["sender", "field"] if kind == "STATUS" else ["field"]
        if kind == "MAP":
            return ["field"]
        if kind == "DETECTION":
            return ["quaternion", "field"]
        if kind in ("DECK_FORECAST", "LANDING_DECISION"):
            return ["field"]
        return ["sender"] if kind == "PROBLEM" else []

    def _make(self, name: str, template, mutation: str) -> bytes:
        rng = self.rng
        msg_type = TYPES[name]
        if mutation == "random_bytes":
            return rng.randbytes(rng.randrange(0, 256))
        if mutation == "other_type":
            return rng.choice([t for t in set(TYPES.values()) if t is not msg_type])().encode()
        if mutation == "truncated":
            data = template.encode()
            return data[:rng.randrange(8, len(data))]
        m = _copy(template)
        vehicle, kind = name[:3], _kind(name)
        if mutation == "non_finite":
            field = rng.choice(DOUBLES[msg_type.__name__])
            bad = rng.choice([math.nan, math.inf, -math.inf])
            value = getattr(m, field)
            if isinstance(value, list):
                value[rng.randrange(len(value))] = bad
            else:
                setattr(m, field, bad)
        elif mutation == "quaternion":
            factor = rng.choice([rng.uniform(0.0, 0.99), rng.uniform(1.01, 10.0)])
            m.quaternion = [factor * q for q in m.quaternion]
        elif mutation == "area":
            axes = "xy" if name == "UAV_GOAL_RELAYED" else "xyz"  # usv_mpc's goal is planar: it checks x, y
            axis = rng.randrange(len(axes))
            lo, hi = self.area[axes[axis]]
            m.position[axis] = rng.choice([lo - rng.uniform(1e-6, 1e6), hi + rng.uniform(1e-6, 1e6)])
            m.sequence += rng.randrange(1, 1000)
        elif mutation == "sender":
            own = m.sender if kind not in ("STATUS", "PROBLEM") else m.vehicle
            wrong = rng.choice([v for v in INT8 if v != own])
            if kind in ("STATUS", "PROBLEM"):
                m.vehicle = wrong
            else:
                m.sender = wrong
        elif mutation == "field":
            if kind == "STATUS" and rng.random() < 0.5 and m.n_sent_channels:
                m.sent[rng.randrange(m.n_sent_channels)] = -rng.randrange(1, 2**31)
            elif kind == "STATUS":
                m.mode = rng.choice([v for v in INT8 if v not in rules.MODES])
            elif kind == "EVENT":
                m.kind = rng.choice([v for v in INT8 if v not in rules.EVENT_KINDS])
            elif kind == "MAP" and rng.random() < 0.5:  # one support point too few or too many
                m.n_support += rng.choice([-1, 1])
                m.support = m.support[:m.n_support] + [[0.0, 0.0, 0.0]] * (m.n_support - len(m.support))
                m.weight = m.weight[:m.n_support] + [0.0] * (m.n_support - len(m.weight))
            elif kind == "MAP":
                m.hyper[rng.randrange(m.n_hyper)] = -rng.uniform(0.0, 1e3)
            elif kind == "DETECTION" and rng.random() < 0.5:
                m.position_std = -rng.uniform(0.0, 1e3)
            elif kind == "DETECTION":  # an image after its detection
                m.image_utime = m.utime + rng.randint(1, FAR)
            elif kind == "DECK_FORECAST" and rng.random() < 0.5:  # more usable points than it has
                m.usable = m.count + rng.randint(1, 1000)
            elif kind == "DECK_FORECAST":
                m.roll_std[rng.randrange(m.count)] = -rng.uniform(1e-3, 1e3)
            elif kind == "LANDING_DECISION":
                m.decision = rng.choice([v for v in INT8 if v not in (1, 2)])
            elif rng.random() < 0.5:
                m.heave_amplitude = -rng.uniform(1e-9, 1e3)
            else:
                m.heave_frequency = -rng.uniform(1e-9, 1e3)
        elif mutation == "stale":
            self._stale(m, kind)
        elif mutation == "future":
            self._future(m, vehicle, kind)
        return m.encode()

    def _stale(self, m, kind: str) -> None:
        rng = self.rng
        if kind == "COMMAND":
            m.state_utime = m.utime = rng.randint(-FAR, m.state_utime)
        elif kind in ("STATE", "GOAL", "PROBLEM"):
            m.utime = rng.randint(-FAR, m.utime)  # not newer than the newest: stale
        elif kind == "DETECTION":  # not newer, of an image at most then (else its field is wrong)
            m.utime = rng.randint(0, m.utime)
            m.image_utime = min(m.image_utime, m.utime)
        else:  # relayed goals (same sequence), statuses and events: strictly older
            m.utime = rng.randint(-FAR, m.utime - 1)

    def _future(self, m, vehicle: str, kind: str) -> None:
        ahead = FUTURE_MARGIN_US + self.rng.randint(0, FAR)
        if kind == "COMMAND":
            m.state_utime = m.utime = self._clock(vehicle) + ahead
        elif kind in ("GOAL", "STATUS", "PROBLEM"):
            m.utime = self._clock(vehicle) + ahead
        elif kind == "GOAL_RELAYED":  # newer than the last, and beyond the receiver's lead
            receiver = "USV" if vehicle == "UAV" else "UAV"
            m.utime = self._clock(receiver) + MAX_LEAD_US + ahead
            m.sequence += self.rng.randrange(1, 1000)
        elif kind == "STATE":
            m.utime = m.utime + MAX_LEAD_US + ahead
        else:
            m.utime = self._clock("UAV") + MAX_LEAD_US + ahead


def test_a_status_claiming_2_31_empty_rows_is_rejected_at_once():
    """lcm-gen's decoder would loop 2^31 times (about 12 minutes, 17 GB) over rows of no bytes."""
    status = messages.controller_status_t()
    status.n_predicted, status.predicted_states = 1, [[]]
    data = bytearray(status.encode())
    offset = data.index(struct.pack(">ii", 1, 0))  # n_predicted, state_dim

    def claiming(rows: int) -> bytes:
        data[offset:offset + 4] = struct.pack(">i", rows)
        return bytes(data)

    assert messages.controller_status_t.decode(claiming(10**5)).n_predicted == 10**5  # what lcm-gen does
    for rows in (10**5, 2**31 - 1):
        start = time.monotonic()
        with pytest.raises(rules.Rejected) as rejected:
            rules.decode(messages.controller_status_t, claiming(rows))
        assert rejected.value.reason == "malformed" and time.monotonic() - start < 1.0
    status.n_predicted, status.predicted_states = 3, [[], [], []]
    assert rules.decode(messages.controller_status_t, status.encode()).n_predicted == 3  # real empty rows pass


def _fuzzed_run(out) -> Fuzzer:
    proc = landing_run(out, *RUN_ARGS)
    deadline = time.monotonic() + 60
    while not (out / "lcm_url").exists():
        assert time.monotonic() < deadline and proc.poll() is None, "the run has no bus"
        time.sleep(0.02)
    fuzzer = Fuzzer((out / "lcm_url").read_text().strip(), config.load("cooperative")["area"], SEED)
    fuzzer.start()
    try:
        code, stdout, stderr = finished(proc)
    finally:
        fuzzer.stop.set()
        fuzzer.join()
    assert code == 0, f"landing run failed under fuzz:\n{stdout}\n{stderr}"
    assert fuzzer.error is None, f"the fuzzer failed: {fuzzer.error!r}"
    return fuzzer


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """An unfuzzed and a fuzzed lockstep run of the cooperative scenario."""
    clean = tmp_path_factory.mktemp("clean")
    code, stdout, stderr = finished(landing_run(clean, *RUN_ARGS))
    assert code == 0, f"landing run failed:\n{stdout}\n{stderr}"
    fuzzed = tmp_path_factory.mktemp("fuzzed")
    fuzzer = _fuzzed_run(fuzzed)
    return clean, fuzzed, fuzzer.sent


def _summary(out) -> dict:
    return json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def read(runs):
    """The clean and the fuzzed run's logs, as landing.bus.logs reads them."""
    clean, fuzzed, _ = runs
    return logs.read(clean), logs.read(fuzzed)


@pytest.mark.system
def test_thousands_of_fuzz_messages_reached_every_channel(runs):
    _, _, sent = runs
    per_channel = Counter()
    for (name, _), n in sent.items():
        per_channel[name] += n
    assert sum(per_channel.values()) >= 2000
    assert set(per_channel) == set(CHANNEL_NAMES)


@pytest.mark.system
def test_the_fuzzed_run_still_touches_down_softly_with_consensus(runs):
    _, fuzzed, _ = runs
    s = _summary(fuzzed)
    assert s["complete"] and s["failure"] is None
    assert_soft_touchdown(s)
    assert s["consensus_time"] is not None
    final = s["final_goals"]
    assert abs(final["uav"][0] - final["usv"][0]) < summary.CONSENSUS_TOLERANCE
    for vehicle in ("uav", "usv"):
        assert s["controllers"][vehicle]["failures"] == 0
    assert s["controller_losses"] == []


@pytest.mark.system
def test_every_process_counts_what_it_rejected_for_each_reason_it_was_sent(runs):
    _, fuzzed, sent = runs
    rejected = _summary(fuzzed)["rejected"]
    for process in ("uav_mpc", "usv_mpc", "simulator"):
        targeted = {name for name, receivers in RECEIVER.items() if process in receivers}
        # what the process rejects on a channel, for each mutation sent there
        expected = {(name, REASON.get(m, m)) for (name, m) in sent if name in targeted}
        if process == "simulator":
            counted = {(c, r): n for c, reasons in rejected["simulator"].items() for r, n in reasons.items()}
            assert set(counted) == expected, process
            for (name, reason), n in counted.items():
                assert 0 < n <= sum(v for (c, m), v in sent.items() if c == name and REASON.get(m, m) == reason)
        else:  # the controllers count by reason only
            counted = rejected[process]
            assert set(counted) == {reason for _, reason in expected}, process
            assert 0 < sum(counted.values()) <= sum(v for (c, _), v in sent.items() if c in targeted)


@pytest.mark.system
def test_the_log_reader_leaves_out_exactly_the_fuzz_each_for_its_reason(runs, read):
    _, fuzzed, sent = runs
    log = read[1]
    expected: dict[str, Counter] = {}
    for (name, mutation), n in sent.items():
        reason = REASON.get(mutation, mutation)
        if _kind(name) == "GOAL_RELAYED" and reason not in ("fingerprint", "malformed"):
            reason = "unsent"  # a copy of no goal sent
        expected.setdefault(name, Counter())[reason] += n
    assert log.rejected == {name: dict(reasons) for name, reasons in expected.items()}
    assert _summary(fuzzed)["rejected"]["log"] == log.rejected


@pytest.mark.system
@pytest.mark.parametrize("channel", COMPARED)
def test_what_the_log_keeps_equals_the_unfuzzed_run_to_the_last_bit(read, channel):
    a, b = (log[channel] for log in read)
    assert len(a) == len(b)
    assert np.array_equal(a.t, b.t)
    for name in a.fields:
        assert np.array_equal(a[name], b[name]), f"{channel}.{name} differs from the unfuzzed run"


@pytest.mark.system
def test_the_touchdown_equals_the_unfuzzed_run(runs):
    clean, fuzzed, _ = runs
    a, b = _summary(clean), _summary(fuzzed)
    assert a["rejected"] == {"uav_mpc": {}, "usv_mpc": {}, "simulator": {}, "log": {}}
    for key in ("t_touchdown", "touchdown", "consensus_time", "consensus_x", "final_goals", "usv_distance"):
        assert a[key] == b[key], key
