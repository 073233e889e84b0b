"""The USV's attitude sensor: roll and pitch of the hull, with seeded noise.

The sensor reports the ZYX Euler roll and pitch of the hull's attitude as the
water has it (landing.sim.waters), each with Gaussian noise, so that
arccos(cos(roll) cos(pitch)) (eq. (5)) is the total tilt. On the paper's wave
the hull never feels A_W, so its attitude is the proxy TRUE_ATTITUDE: the wave
tilts the hull by `landing.models.wave.hull_tilt` about the world y axis, on
top of the hull's own roll, pitch and yaw (Fossen's 6-DOF state). On a sea it is
the hull's own roll and pitch.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from landing.models import wave
from landing.models import otter


def _attitude_function() -> ca.Function:
    """(NED pose eta, t, wave) -> [roll, pitch] (rad) of the hull riding the wave."""
    eta, t, w = ca.SX.sym("eta", 6), ca.SX.sym("t"), ca.SX.sym("wave", len(wave.WAVE_PARAM_NAMES))
    tilted = otter.rotation(0, wave.hull_tilt(*otter.world_xy(eta[0], eta[1]), t, w), 0) @ otter.rotation(eta[3], eta[4], eta[5])
    sine_pitch = ca.fmin(1, ca.fmax(-1, -tilted[2, 0]))
    return ca.Function("hull_attitude", [eta, t, w], [ca.vertcat(ca.atan2(tilted[2, 1], tilted[2, 2]), ca.asin(sine_pitch))])


TRUE_ATTITUDE = _attitude_function()


class TiltSensor:
    """Measured [roll, pitch] (rad): the true attitude plus N(0, noise^2) per angle."""

    STREAM = 1  # this sensor's random stream under the run's seed (the relay has its own)

    def __init__(self, noise: float, seed: int, attitude):
        """`attitude(eta, t)`: the true [roll, pitch] (rad) of the hull at the NED pose eta at t (s)."""
        self.noise = noise
        self.rng = np.random.default_rng([seed, self.STREAM])
        self.attitude = attitude

    def measure(self, eta: np.ndarray, t: float) -> np.ndarray:
        return self.attitude(eta, t) + self.rng.normal(0.0, self.noise, 2)
