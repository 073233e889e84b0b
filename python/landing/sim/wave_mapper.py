"""The simulator's USV side of the learned wave map (wave_map = learned).

At each USV state it turns the measured roll and pitch into a tilt
observation phi^2 at the hull's (x, y, t) (eq. (5)), feeds the learner, and
every `learning.publish_interval` publishes the learner's posterior mean as a
WAVE_MAP message, before that tick's states, so that both controllers solve
with it in the same tick.
"""
from __future__ import annotations

import numpy as np

from landing import channels
from landing.messages import wave_map_t
from landing.wavemap import gp

US_PER_SECOND = 1_000_000


def to_message(estimate: gp.WaveMapEstimate, utime: int) -> wave_map_t:
    msg = wave_map_t()
    msg.utime = utime
    msg.n_support = len(estimate.weights)
    msg.support = [list(map(float, row)) for row in estimate.support]
    msg.weight = [float(w) for w in estimate.weights]
    msg.prior_mean = float(estimate.prior_mean)
    msg.n_hyper = len(estimate.hyper)
    msg.hyper = [float(h) for h in estimate.hyper]
    msg.period = float(estimate.hyper[gp.PERIOD_INDEX])
    msg.n_observations = int(estimate.n_observations)
    msg.fitted_utime = round(estimate.fitted_at * US_PER_SECOND)
    return msg


class WaveMapper:
    def __init__(self, learning: dict, usv_period: float):
        self.learner = gp.WaveMapLearner(learning["observation_interval"], learning["refit_interval"],
                                         tuple(learning["period_bounds"]))
        self.publish_every = round(learning["publish_interval"] / usv_period)  # USV states
        self._states = 0

    def observe(self, usv_eta: np.ndarray, measured_attitude: np.ndarray, t: float) -> None:
        roll, pitch = measured_attitude
        self.learner.observe(float(usv_eta[0]), float(-usv_eta[1]), t, float(gp.tilt_squared(pitch, roll)))

    def due(self) -> bool:
        """Counts a USV state; True on those after which a map is published."""
        self._states += 1
        return self._states % self.publish_every == 0

    def publish(self, lc, t: float) -> None:
        lc.publish(channels.channel("WAVE_MAP"), to_message(self.learner.estimate(t), round(t * US_PER_SECOND)).encode())
