"""The radio link between the vehicles: it carries only the artificial goals.

The simulator plays the radio. Each goal a controller publishes at sim time t
(s) is, in this order:
  - lost if t falls in one of the loss windows [start, start + duration);
  - otherwise dropped with probability `drop_probability`, independently;
  - otherwise delivered to the other vehicle's controller at t + d, where
    d = max(0, delay + u) and u is uniform on [-jitter, jitter], drawn for each
    goal: so d never goes below 0, and with jitter <= delay it is uniform on
    [delay - jitter, delay + jitter].
Jitter can reorder goals; the controllers keep only a goal newer (by sequence)
than the last one they accepted. Drops and jitter come from one numpy Generator
seeded with the run's seed, so a run is reproducible.
"""
from __future__ import annotations

import heapq
import itertools

import numpy as np

from landing.bus.run_end import LinkEnd


class GoalRelay:
    def __init__(self, delay: float, jitter: float, drop_probability: float,
                 loss_windows: list[list[float]], seed: int):
        self.delay = delay
        self.jitter = jitter
        self.drop_probability = drop_probability
        self.loss_windows = [(start, start + duration) for start, duration in loss_windows]
        self._rng = np.random.default_rng(seed)
        # (delivery time, arrival order, channel, data, delay applied)
        self._queue: list[tuple[float, int, str, bytes, float]] = []
        self._order = itertools.count()
        self.sent = 0
        self.lost = 0  # in a loss window
        self.dropped = 0  # at random
        self.delays: list[float] = []  # s, applied to each goal delivered so far

    def push(self, sent_at: float, channel_out: str, data: bytes) -> None:
        """Queue `data` (an encoded goal) for `channel_out`, sent at sim time `sent_at` (s)."""
        self.sent += 1
        if any(start <= sent_at < end for start, end in self.loss_windows):
            self.lost += 1
            return
        if self._rng.random() < self.drop_probability:
            self.dropped += 1
            return
        delay = max(0.0, self.delay + self._rng.uniform(-self.jitter, self.jitter))
        heapq.heappush(self._queue, (sent_at + delay, next(self._order), channel_out, data, delay))

    def due(self, now: float, channel_out: str) -> list[bytes]:
        """Goals for `channel_out` whose delivery time has come, in order of delivery time."""
        keep, out = [], []
        while self._queue and self._queue[0][0] <= now + 1e-9:
            item = heapq.heappop(self._queue)
            (out if item[2] == channel_out else keep).append(item)
        for item in keep:
            heapq.heappush(self._queue, item)
        self.delays += [item[4] for item in out]
        return [item[3] for item in out]

    def metrics(self) -> LinkEnd:
        """The link's statistics so far; sent = delivered + dropped + lost + in flight.
        The delay metrics (s) are over the delivered goals, None before there is one."""
        out = LinkEnd(sent=self.sent, delivered=len(self.delays), dropped=self.dropped, lost=self.lost,
                      in_flight=len(self._queue))
        if self.delays:
            out.delay_min, out.delay_mean, out.delay_max = min(self.delays), float(np.mean(self.delays)), max(self.delays)
        return out
