"""Foxglove channels for the scene's messages (landing.viz.scene.Out), made on first use in one
context: the same for an MCAP file (landing.viz.mcap_export) and a live server (landing.viz.live)."""
from __future__ import annotations

import foxglove
from foxglove.channels import FrameTransformChannel, LogChannel, SceneUpdateChannel
from foxglove.messages import FrameTransform, Log, SceneUpdate

from landing.viz.scene import Out

_TYPED = {FrameTransform: FrameTransformChannel, SceneUpdate: SceneUpdateChannel, Log: LogChannel}


class Topics:
    """A channel per topic in `context`, of the Foxglove schema its first message has, or JSON."""

    def __init__(self, context: foxglove.Context):
        self.context = context
        self._channels: dict[str, object] = {}

    def log(self, out: Out) -> None:
        channel = self._channels.get(out.topic)
        if channel is None:
            kind = _TYPED.get(type(out.message))
            channel = (kind(out.topic, context=self.context) if kind
                       else foxglove.Channel(out.topic, schema=out.schema, context=self.context))
            self._channels[out.topic] = channel
        channel.log(out.message, log_time=out.time_ns)
