"""The events of an LCM log file (LCM's log format, as landing_logger writes it), read strictly.

lcm.EventLog stops quietly at a damaged event; an export must instead say where the file is
broken. Each event is a 28-byte header (big-endian: the sync word, the event number, the
timestamp in us, the channel's length, the data's length), then the channel's name and the data.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

SYNC = 0xEDA1DA01
_HEADER = struct.Struct(">IqqII")
MAX_CHANNEL = 256  # bytes: LCM's own bound on a channel's name


class MalformedLog(ValueError):
    """The log is not LCM's log format from `offset` (bytes) on."""

    def __init__(self, path: Path, offset: int, problem: str):
        super().__init__(f"{path}: byte {offset}: {problem}")
        self.path, self.offset = path, offset


@dataclass(frozen=True)
class Event:
    offset: int  # bytes, where its header starts
    number: int
    timestamp: int  # us, the logger's clock when it received the message
    channel: str
    data: bytes


def events(path: Path) -> Iterator[Event]:
    """Each event of the log at `path` in file order; MalformedLog at the first one that is not whole."""
    blob = path.read_bytes()
    offset = 0
    while offset < len(blob):
        if len(blob) - offset < _HEADER.size:
            raise MalformedLog(path, offset, f"truncated event header ({len(blob) - offset} of {_HEADER.size} bytes)")
        sync, number, timestamp, channel_length, data_length = _HEADER.unpack_from(blob, offset)
        if sync != SYNC:
            raise MalformedLog(path, offset, f"no LCM sync word (0x{sync:08X}, not 0x{SYNC:08X})")
        if channel_length > MAX_CHANNEL:
            raise MalformedLog(path, offset, f"channel name of {channel_length} bytes (at most {MAX_CHANNEL})")
        start = offset + _HEADER.size
        end = start + channel_length + data_length
        if end > len(blob):
            raise MalformedLog(path, offset, f"truncated event {number}: it needs {end - offset} bytes, "
                                             f"the file holds {len(blob) - offset} from here")
        try:
            channel = blob[start:start + channel_length].decode("ascii")
        except UnicodeDecodeError:
            raise MalformedLog(path, offset, "channel name is not ASCII") from None
        yield Event(offset, number, timestamp, channel, blob[start + channel_length:end])
        offset = end
