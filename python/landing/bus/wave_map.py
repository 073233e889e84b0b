"""The WAVE_MAP message (wave_map_t.lcm) <-> the learned map it carries (landing.wavemap.gp.WaveMapEstimate)."""
from __future__ import annotations

import numpy as np

from landing.bus.messages import wave_map_t
from landing.wavemap.gp import WaveMapEstimate

US_PER_SECOND = 1_000_000


def to_message(estimate: WaveMapEstimate, utime: int) -> wave_map_t:
    msg = wave_map_t()
    msg.utime = utime
    msg.n_support = len(estimate.weights)
    msg.support = [[float(v) for v in row] for row in estimate.support]
    msg.weight = [float(w) for w in estimate.weights]
    msg.prior_mean = float(estimate.prior_mean)
    msg.n_hyper = len(estimate.hyper)
    msg.hyper = [float(h) for h in estimate.hyper]
    msg.n_observations = int(estimate.n_observations)
    msg.fitted_utime = round(estimate.fitted_at * US_PER_SECOND)
    return msg


def from_message(msg: wave_map_t) -> WaveMapEstimate:
    """The map a message carries (its noise std is not sent: NaN)."""
    return WaveMapEstimate(np.array(msg.support, dtype=float).reshape(-1, 3), np.array(msg.weight, dtype=float),
                           msg.prior_mean, np.array(msg.hyper, dtype=float), float("nan"), msg.n_observations,
                           msg.fitted_utime / US_PER_SECOND)
