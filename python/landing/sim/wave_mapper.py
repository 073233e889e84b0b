"""The simulator's USV side of the learned wave map (wave_map = learned).

At each USV state it turns the measured roll and pitch into a tilt
observation phi^2 at the hull's (x, y, t) (eq. (5)), feeds the learner, and
every `learning.publish_interval` publishes the learner's posterior mean as a
WAVE_MAP message, before that state, so that both controllers solve with it
in the same tick.
"""
from __future__ import annotations

import numpy as np

from landing import channels
from landing.wavemap import gp
from landing.wavemap.message import US_PER_SECOND, to_message


class WaveMapper:
    def __init__(self, learning: dict, usv_period: float):
        self.learner = gp.WaveMapLearner(learning["observation_interval"], learning["refit_interval"],
                                         tuple(learning["period_bounds"]))
        self.publish_every = round(learning["publish_interval"] / usv_period)  # USV states
        self._states = 0

    def observe(self, usv_eta: np.ndarray, measured_attitude, t: float) -> None:
        """One USV state: its world (x, y) (NED y flipped) and measured [roll, pitch] (rad) at t (s)."""
        roll, pitch = measured_attitude
        self.learner.observe(float(usv_eta[0]), float(-usv_eta[1]), t, float(gp.tilt_squared(pitch, roll)))

    def due(self) -> bool:
        """Counts a USV state; True on those with which a map is published."""
        self._states += 1
        return self._states % self.publish_every == 0

    def publish(self, lc, t: float) -> None:
        msg = to_message(self.learner.estimate(t), round(t * US_PER_SECOND))
        lc.publish(channels.channel("WAVE_MAP"), msg.encode())
