"""The radio link between the vehicles: it carries only the artificial goals.

The simulator plays the radio: each goal a controller publishes is delivered
to the other vehicle's controller `delay` seconds (simulated) later, in order,
unless it was sent inside one of the loss windows [start, duration).
"""
from __future__ import annotations

import heapq
import itertools


class GoalRelay:
    def __init__(self, delay: float, loss_windows: list[list[float]] = ()):
        self.delay = delay
        self.loss_windows = [(start, start + duration) for start, duration in loss_windows]
        self.lost = 0
        self._queue: list[tuple[float, int, str, bytes]] = []
        self._order = itertools.count()
        self.sent = 0
        self.delivered = 0

    def push(self, sent_at: float, channel_out: str, data: bytes) -> None:
        """Queue `data` (an encoded goal) for `channel_out`, sent at sim time `sent_at` (s)."""
        if any(start <= sent_at < end for start, end in self.loss_windows):
            self.lost += 1
            return
        heapq.heappush(self._queue, (sent_at + self.delay, next(self._order), channel_out, data))
        self.sent += 1

    def due(self, now: float, channel_out: str) -> list[bytes]:
        """Goals for `channel_out` whose delivery time has come, oldest first."""
        keep, out = [], []
        while self._queue and self._queue[0][0] <= now + 1e-9:
            item = heapq.heappop(self._queue)
            (out if item[2] == channel_out else keep).append(item)
        for item in keep:
            heapq.heappush(self._queue, item)
        self.delivered += len(out)
        return [item[3] for item in out]
