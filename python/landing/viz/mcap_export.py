"""A run's log as an MCAP file for Foxglove: every event of log.lcm once, on the topic of its
channel, and the scene derived from them (landing.viz.stream), in the order of simulation time."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import foxglove

from landing.viz import lcm_log
from landing.viz.sink import Topics
from landing.viz.stream import Stream


@dataclass(frozen=True)
class Exported:
    events: int  # of the log
    messages: int  # written, the derived ones included
    topics: int


def export(log: Path, out: Path, cfg: dict) -> Exported:
    """Write the MCAP file `out` of the log `log` of a run of the resolved scenario `cfg`.
    Raises lcm_log.MalformedLog, before writing anything, if the log is damaged."""
    events = list(lcm_log.events(log))
    stream = Stream(cfg)
    messages = [m for e in events for m in stream.message(e.channel, e.data, e.timestamp)]
    # The bus delivers a message after the state it answers, a relayed goal after its sending:
    # ordered by their simulation times (stably), so that a reader in time order sees the run.
    messages.sort(key=lambda m: m.time_ns)
    context = foxglove.Context()
    topics = Topics(context)
    with foxglove.open_mcap(out, allow_overwrite=True, context=context):
        for m in messages:
            topics.log(m)
    return Exported(len(events), len(messages), len({m.topic for m in messages}))
