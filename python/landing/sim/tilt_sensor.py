"""The USV's attitude sensor: roll and pitch of a hull that the wave tilts, with seeded noise.

The wave tilts the hull by `landing.wave.hull_tilt` about the world y axis, on
top of the hull's own roll, pitch and yaw (Fossen's 6-DOF state). The sensor
reports the ZYX Euler roll and pitch of that attitude, each with Gaussian
noise, so that arccos(cos(roll) cos(pitch)) (eq. (5)) is the total tilt.
"""
from __future__ import annotations

import numpy as np

from landing import wave


def _euler_zyx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Body -> NED rotation of ZYX Euler angles (rad)."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def true_attitude(eta: np.ndarray, t: float, wave_params: np.ndarray) -> np.ndarray:
    """[roll, pitch] (rad) of the hull with NED pose `eta`, riding the wave at time t."""
    tilt = float(wave.HULL_TILT(eta[0], -eta[1], t, wave_params))
    about_y = np.array([[np.cos(tilt), 0, np.sin(tilt)], [0, 1, 0], [-np.sin(tilt), 0, np.cos(tilt)]])
    r = about_y @ _euler_zyx(eta[3], eta[4], eta[5])
    return np.array([np.arctan2(r[2, 1], r[2, 2]), -np.arcsin(np.clip(r[2, 0], -1.0, 1.0))])


class TiltSensor:
    """Measured [roll, pitch] (rad): the true attitude plus N(0, noise^2) per angle."""

    STREAM = 1  # this sensor's random stream under the run's seed (the relay has its own)

    def __init__(self, noise: float, seed: int):
        self.noise = noise
        self.rng = np.random.default_rng([seed, self.STREAM])

    def measure(self, eta: np.ndarray, t: float, wave_params: np.ndarray) -> np.ndarray:
        return true_attitude(eta, t, wave_params) + self.rng.normal(0.0, self.noise, 2)
