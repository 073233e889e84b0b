"""A run's LCM messages, one at a time as they come, into what Foxglove shows: each message once on
the topic of its channel (`/UAV_STATE`, ... as plain JSON), and the scene's messages derived from it.

Each message passes its channel's rule first (landing.bus.rules, as the log reader and every
process apply them), so that hostile traffic never moves the scene. A message that fails is kept
all the same, once, on `/rejected/<channel>`, with the reason: the export holds every event of the
log. Unlike the log reader, a message is judged once, in the order it came (a live view cannot
wait for what UDP delivers late), so a controller's answer recorded before the state it answers is
shown as rejected (`future`).
"""
from __future__ import annotations

import base64

from landing.bus import rules
from landing.viz import plain
from landing.viz.scene import NS_PER_US, Out, Scene

REJECTED_SCHEMA = {
    "title": "rejected_message", "type": "object",
    "properties": {"reason": {"type": "string"}, "bytes": {"type": "integer"}, "data_base64": {"type": "string"}},
}
UNKNOWN_CHANNEL = "unknown_channel"  # a reason beyond the bus's own: no rule, no type
_SCHEMAS = {channel: plain.schema(msg_type) for channel, msg_type in rules.TYPES.items()}


def topic(channel: str) -> str:
    return "/" + channel


def rejected_topic(channel: str) -> str:
    return "/rejected/" + channel


class Stream:
    """The messages for Foxglove of each LCM message of a run (resolved scenario `cfg`), in bus order."""

    def __init__(self, cfg: dict):
        self.gate = rules.Gate(cfg["area"], relayed=True, usv_goal_offset=cfg["link"].get("usv_goal_offset",
                                                                                           (0.0, 0.0)))
        self.scene = Scene(cfg)
        self.clock_ns = 0  # the newest simulation time accepted: the time of what has none to trust

    def message(self, channel: str, data: bytes, received_us: int) -> list[Out]:
        """What the message `data` on `channel`, received at `received_us` (us, any steady clock), shows."""
        if channel not in rules.TYPES:
            return [self._rejected(channel, data, UNKNOWN_CHANNEL)]
        try:
            msg = self.gate.check(channel, data, received_us)
        except rules.Rejected as rejected:
            return [self._rejected(channel, data, rejected.reason)]
        time_ns = msg.utime * NS_PER_US
        self.clock_ns = max(self.clock_ns, time_ns)
        return [Out(topic(channel), plain.message(msg), time_ns, _SCHEMAS[channel]),
                *self.scene.message(channel, msg)]

    def _rejected(self, channel: str, data: bytes, reason: str) -> Out:
        return Out(rejected_topic(channel), {"reason": reason, "bytes": len(data),
                                             "data_base64": base64.b64encode(data).decode("ascii")},
                   self.clock_ns, REJECTED_SCHEMA)
