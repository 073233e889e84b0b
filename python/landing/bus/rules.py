"""What a subscriber accepts from the bus: the rule of each channel.

LCM has no authentication: anyone who reaches the run's multicast group can
publish anything on any channel. So every process checks what it reads: the
controllers in C++ (cpp/apps/lcm_translate.cpp, mpc_controller.cpp), the
simulator and the log reader here. A rejected message changes nothing and is
counted, by channel and reason. The checks run in this order; the first that
fails names the reason (landing.bus.channels.REJECTIONS; a relayed goal is only
decoded and compared with the goals sent):

  fingerprint  not of the channel's type: fewer than 8 bytes, or another fingerprint
  malformed    the right fingerprint, but the rest does not decode (truncated, or
               array lengths the message cannot hold)
  non_finite   a NaN or infinite field (statuses: peer_goal_age and prediction_dt,
               which a failed solve's costs and predictions are not held to)
  quaternion   a multirotor's or a detected pad's quaternion whose norm is off 1 by more than
               QUATERNION_TOLERANCE
  sender       a goal or status naming another vehicle than its channel's
  field        another field outside its domain: a negative heave amplitude or frequency, a
               goal's tilt forecast of more than MAX_TILT_FORECAST points, without a positive step
               or with a negative std (a deck forecast's likewise, or more usable points than it has;
               a landing decision neither COMMIT nor ABORT), an
               unknown status mode or event kind, a negative sent count in a status, a
               touchdown event without the contact's metrics, a wave map of an unknown model,
               whose size is not the OCPs' or with a hyperparameter that is not positive, a
               deck detection whose std is not positive, whose range is negative or whose image
               is not in [0, utime]
  area         a goal outside the scenario's [area] (x, y and z)
  stale        not newer than the last message accepted on the channel (statuses
               and events: older than it, since heartbeats repeat a time; a READY
               heartbeat at time 0 is never stale: a restarted controller sends it)
  future       later than the receiver's clock allows, see below
  unsent       a relayed goal that is not a copy of a goal sent (the log reader only)

A vehicle's clock is the time of the last state accepted on its state channel
(by the simulator: published). The clock rules:
  states    newer than the last, and at most MAX_LEAD_US after a clock that each
            accepted state sets to at least its time and that runs on with the
            receive time in between (the simulation never outruns the wall clock
            while a controller does not answer: lockstep waits for it or flies
            its lost vehicle at the wall clock's pace; real time is the wall
            clock). The first may carry any time >= 0, so that a controller
            started mid-run joins there;
  commands  answer a state already published: utime and state_utime at most the clock;
  goals     sent in answer to a state: utime at most the sender's clock;
  statuses  utime at most the vehicle's clock (0 before its first state: heartbeats);
            deck forecasts and landing decisions likewise, never older than the last;
  events    at most MAX_LEAD_US after the multirotor's clock (they follow a tick);
  wave maps newer than the last, and at most MAX_LEAD_US after the USV's clock (one is sent just
            before a USV state; the controllers hold it to their own clock);
  deck detections newer than the last, and at most MAX_LEAD_US after the multirotor's clock
            (one is sent just before a multirotor state);
  peer goals (the controllers) newer than the last accepted, by time then sequence,
            and at most MAX_LEAD_US after the receiver's clock (0 before its first state).
A well-formed message that passes them all (a plausible state, command or goal
at the right time) is taken for the real one: that is what "no authentication" means.
"""
from __future__ import annotations

import copy
import io
import math
import struct
from collections import Counter

from landing import touchdown
from landing.bus import channels, messages
from landing.bus.channels import MAX_LEAD_US, QUATERNION_TOLERANCE
from landing.wavemap import field, kernel

_goal, _status, _event = messages.artificial_goal_t, messages.controller_status_t, messages.sim_event_t
_wave_map = messages.wave_map_t
SENDERS = {"UAV": _goal.SENDER_UAV, "USV": _goal.SENDER_USV}  # by channel prefix
VEHICLE_OF_SENDER = {sender: vehicle.lower() for vehicle, sender in SENDERS.items()}
MODES = {v for k, v in vars(_status).items() if k.startswith("MODE_")}
EVENT_KINDS = {v for k, v in vars(_event).items() if k.isupper() and isinstance(v, int)}
TYPES = {chan: getattr(messages, msg_type) for chan, msg_type, _, _ in channels.CHANNELS.values()}
# lcm-gen's Python decoder reads once per array element, even an empty one: a message whose
# counts would take more reads than it has bytes (plus its own few empty arrays) cannot be
# real, and without this bound a status claiming 2^31 empty rows would be decoded for minutes.
_SPARE_READS = 64


class Rejected(Exception):
    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class _BoundedReads(io.BytesIO):
    def __init__(self, data: bytes):
        super().__init__(data)
        self._reads_left = len(data) + _SPARE_READS

    def read(self, size: int = -1) -> bytes:
        self._reads_left -= 1
        if self._reads_left < 0:
            raise Rejected("malformed")
        return super().read(size)


def decode(msg_type, data: bytes):
    """The message `data` encodes, or Rejected(fingerprint | malformed)."""
    if data[:8] != msg_type._get_packed_fingerprint():
        raise Rejected("fingerprint")
    try:
        return msg_type.decode(_BoundedReads(data))
    except (ValueError, struct.error):
        raise Rejected("malformed") from None


def _finite(*values) -> None:
    for v in values:
        if not all(math.isfinite(x) for x in (v if isinstance(v, (list, tuple)) else [v])):
            raise Rejected("non_finite")


def _not_after(utime: int, limit: int) -> None:
    if utime > limit:
        raise Rejected("future")


def _unit_quaternion(q) -> None:
    if abs(math.sqrt(sum(v * v for v in q)) - 1.0) > QUATERNION_TOLERANCE:
        raise Rejected("quaternion")


def relayed_goal(channel: str, msg, data: bytes, usv_goal_offset) -> bytes:
    """What the link carries of the goal `msg` (encoded: `data`) accepted on `channel`: the USV's
    moved by usv_goal_offset (m, world x, y; link.usv_goal_offset), every other as it came."""
    if channel != channels.channel("USV_GOAL") or not any(usv_goal_offset):
        return data
    moved = copy.copy(msg)
    moved.position = [msg.position[0] + usv_goal_offset[0], msg.position[1] + usv_goal_offset[1], msg.position[2]]
    return moved.encode()


class Gate:
    """Applies the rule of each channel to messages in the order they arrive.

    `area` is the scenario's [area] ({"x": [min, max], ...}), None to skip that
    check. With `relayed`, every accepted goal is kept until its relayed copy
    comes, so that relayed goals can be checked (the log reader: the simulator
    relays only what it accepted, byte for byte, but for the scenario's
    link.usv_goal_offset, `usv_goal_offset`, see relayed_goal)."""

    def __init__(self, area: dict | None = None, relayed: bool = False, usv_goal_offset=(0.0, 0.0)):
        self.area = area
        self.usv_goal_offset = usv_goal_offset
        self.rejected: Counter = Counter()  # (channel, reason) -> messages
        self._last: dict[str, int] = {}  # channel -> time of its last accepted message
        self._state_clock: dict[str, tuple[int, int]] = {}  # state channel -> (clock, receive time) us
        self._in_flight: Counter | None = Counter() if relayed else None  # (relayed channel, bytes)

    def sent(self, channel: str, utime: int) -> None:
        """A state this process published itself: it sets that vehicle's clock."""
        self._last[channel] = utime

    def accept(self, channel: str, data: bytes, received_us: int = 0):
        """The decoded message if it passes its channel's rule, else None (and counted).
        `received_us`: when it arrived (us, any steady clock); only the state rule uses it."""
        try:
            return self.check(channel, data, received_us)
        except Rejected as rejected:
            self.rejected[channel, rejected.reason] += 1
            return None

    def check(self, channel: str, data: bytes, received_us: int = 0):
        """The decoded message if it passes its channel's rule (which then takes it in), else
        Rejected, uncounted and with nothing changed: the caller may offer it again."""
        msg = decode(TYPES[channel], data)
        self._check(channel, msg, data, received_us)
        return msg

    def _clock(self, vehicle: str) -> int:
        return self._last.get(f"{vehicle}_STATE", -1)

    def _newer(self, channel: str, utime: int, strictly: bool = True) -> None:
        last = self._last.get(channel)
        if last is not None and (utime <= last if strictly else utime < last):
            raise Rejected("stale")

    def _check(self, channel: str, msg, data: bytes, received_us: int) -> None:
        vehicle, _, kind = channel.partition("_")
        if channel == channels.channel("SIM_EVENT"):
            _finite(msg.position, msg.f_w, msg.v_rel)
            if msg.kind == _event.TOUCHDOWN:
                _finite(msg.values)
            if msg.kind not in EVENT_KINDS or (
                    msg.kind == _event.TOUCHDOWN and not set(touchdown.CONTACT_METRICS) <= set(msg.value_names)):
                raise Rejected("field")
            self._newer(channel, msg.utime, strictly=False)
            _not_after(msg.utime, self._clock("UAV") + MAX_LEAD_US)
            self._last[channel] = msg.utime
        elif channel == channels.channel("WAVE_MAP"):
            _finite([v for point in msg.support for v in point], msg.weight, msg.prior_mean, msg.hyper,
                    [v for point in msg.field_support for v in point], msg.field_weight, msg.field_prior,
                    msg.field_hyper, [v for row in msg.field_factor for v in row])
            sizes = ((msg.n_support, msg.n_hyper, msg.n_field, msg.n_field_hyper)
                     == (kernel.SUPPORT_POINTS, len(kernel.HYPER_NAMES), field.SUPPORT_POINTS, len(field.HYPER_NAMES)))
            if (not sizes or min(msg.hyper) <= 0 or min(msg.field_hyper) <= 0 or msg.n_observations < 0
                    or msg.model not in (_wave_map.MODEL_PERIODIC, _wave_map.MODEL_FIELD)):
                raise Rejected("field")
            self._newer(channel, msg.utime)
            _not_after(msg.utime, self._clock("USV") + MAX_LEAD_US)
            self._last[channel] = msg.utime
        elif channel == channels.channel("DECK_DETECTION"):
            _finite(msg.position, msg.quaternion, msg.position_std, msg.range)
            _unit_quaternion(msg.quaternion)
            if msg.position_std <= 0 or msg.range < 0 or not 0 <= msg.image_utime <= msg.utime:
                raise Rejected("field")
            self._newer(channel, msg.utime)
            _not_after(msg.utime, self._clock("UAV") + MAX_LEAD_US)
            self._last[channel] = msg.utime
        elif kind == "STATE":
            self._check_state(vehicle, msg)
            if msg.utime <= self._last.get(channel, -1):
                raise Rejected("stale")
            clock = None
            if channel in self._state_clock:
                clock, at = self._state_clock[channel]
                clock += max(0, received_us - at)
                _not_after(msg.utime, clock + MAX_LEAD_US)
            self._last[channel] = msg.utime
            self._state_clock[channel] = (max(clock or 0, msg.utime), received_us)
        elif kind == "COMMAND":
            _finite(*([msg.thrust, msg.body_rate] if vehicle == "UAV" else [msg.propeller_speed]))
            self._newer(channel, msg.state_utime)
            _not_after(max(msg.utime, msg.state_utime), self._clock(vehicle))
            self._last[channel] = msg.state_utime
        elif kind == "GOAL":
            self._check_goal(vehicle, msg)
            self._newer(channel, msg.utime)
            _not_after(msg.utime, self._clock(vehicle))
            self._last[channel] = msg.utime
            if self._in_flight is not None:
                self._in_flight[f"{channel}_RELAYED", relayed_goal(channel, msg, data, self.usv_goal_offset)] += 1
        elif kind == "GOAL_RELAYED":
            if not self._in_flight or not self._in_flight[channel, data]:
                raise Rejected("unsent")
            self._in_flight[channel, data] -= 1
        elif kind == "PROBLEM":
            _finite(msg.x_init, msg.p, msg.stage_params, msg.sample_times, msg.sample_weights, msg.w_start,
                    msg.z_lower_start, msg.z_upper_start, msg.lambda_start)
            if msg.vehicle != SENDERS[vehicle]:
                raise Rejected("sender")
            self._newer(channel, msg.utime)
            _not_after(msg.utime, max(self._clock(vehicle), 0))
            self._last[channel] = msg.utime
        elif kind in ("DECK_FORECAST", "LANDING_DECISION"):
            if kind == "DECK_FORECAST":
                _finite(msg.step, msg.heave, msg.roll, msg.pitch, msg.heave_std, msg.roll_std, msg.pitch_std)
                bad = (not msg.step > 0 or not 0 <= msg.usable <= msg.count
                       or min(msg.heave_std + msg.roll_std + msg.pitch_std, default=0) < 0)
            else:
                _finite(msg.window_start, msg.window_end, msg.tilt_limit, msg.confidence, msg.tilt_bound)
                bad = msg.decision not in (messages.landing_decision_t.COMMIT, messages.landing_decision_t.ABORT)
            if bad:
                raise Rejected("field")
            self._newer(channel, msg.utime, strictly=False)
            _not_after(msg.utime, max(self._clock(vehicle), 0))
            self._last[channel] = msg.utime
        elif kind == "STATUS":
            _finite(msg.peer_goal_age, msg.prediction_dt)
            if msg.vehicle != SENDERS[vehicle]:
                raise Rejected("sender")
            if msg.mode not in MODES or min(msg.sent, default=0) < 0:
                raise Rejected("field")
            if msg.mode == _status.MODE_READY and msg.utime == 0:
                return  # a heartbeat: a controller (re)started mid-run knows no time yet
            self._newer(channel, msg.utime, strictly=False)
            _not_after(msg.utime, max(self._clock(vehicle), 0))
            self._last[channel] = msg.utime
        else:
            raise AssertionError(f"no rule for channel {channel}")

    @staticmethod
    def _check_state(vehicle: str, msg) -> None:
        if vehicle == "UAV":
            _finite(msg.position, msg.velocity, msg.quaternion)
            _unit_quaternion(msg.quaternion)
        else:
            _finite(msg.eta, msg.nu, msg.propeller_speed, msg.deck_height, msg.measured_attitude)

    def _check_goal(self, vehicle: str, msg) -> None:
        _finite(msg.position, msg.heave_amplitude, msg.heave_frequency, msg.heave_phase, msg.tilt_forecast_step,
                msg.roll_forecast, msg.pitch_forecast, msg.roll_forecast_std, msg.pitch_forecast_std)
        if msg.sender != SENDERS[vehicle]:
            raise Rejected("sender")
        if (msg.heave_amplitude < 0 or msg.heave_frequency < 0
                or not 0 <= msg.tilt_forecast_count <= channels.MAX_TILT_FORECAST
                or (msg.tilt_forecast_count > 0 and not msg.tilt_forecast_step > 0)
                or min(msg.roll_forecast_std + msg.pitch_forecast_std, default=0) < 0):
            raise Rejected("field")
        if self.area is not None and not all(
            lo <= p <= hi for p, (lo, hi) in zip(msg.position, (self.area[a] for a in "xyz"))
        ):
            raise Rejected("area")


def counts(rejected: Counter) -> dict[str, dict[str, int]]:
    """{channel: {reason: messages}} of a Gate's rejections."""
    out: dict[str, dict[str, int]] = {}
    for (channel, reason), n in sorted(rejected.items()):
        out.setdefault(channel, {})[reason] = n
    return out
