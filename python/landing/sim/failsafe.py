"""What a vehicle does on its own when its controller is lost.

The simulator plays each vehicle's autopilot: when a controller stops
answering, the vehicle falls back to a simple law that needs no optimiser.
- Multirotor: hold the horizontal position where the controller was lost and
  climb to a safe height above the deck's crest (never descend onto it blind).
  A PD law on position gives the wanted acceleration; the thrust is its
  component along the body z axis and the body rates turn that axis towards it.
- USV: stop the propellers.
"""
from __future__ import annotations

import numpy as np

from landing.models.multirotor import GRAVITY

# PD gains of the multirotor hold: critically damped, ~2 s to settle
POSITION_GAIN = 1.0  # 1/s^2
VELOCITY_GAIN = 2.0  # 1/s
ATTITUDE_GAIN = 4.0  # 1/s, body rate per radian of tilt error
MAX_TILT = np.radians(30.0)  # rad, of the wanted thrust axis from the vertical
CLIMB_SPEED = 1.0  # m/s, the MPC's own descent bound: the climb is as gentle


def _body_z(q: np.ndarray) -> np.ndarray:
    qw, qx, qy, qz = q
    return np.array([2 * (qw * qy + qx * qz), 2 * (qy * qz - qw * qx), 1 - 2 * qx**2 - 2 * qy**2])


def _to_body(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R(q)^T v: a world vector in the body frame."""
    qw, qx, qy, qz = q
    r = np.array([
        [1 - 2 * (qy**2 + qz**2), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)],
        [2 * (qx * qy + qw * qz), 1 - 2 * (qx**2 + qz**2), 2 * (qy * qz - qw * qx)],
        [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx**2 + qy**2)],
    ])
    return r.T @ v


def multirotor_hold(x: np.ndarray, hold: np.ndarray, thrust_bounds, rate_bound: float) -> np.ndarray:
    """[thrust, wx, wy, wz] that takes the multirotor state x = [p, v, q] to the point `hold`."""
    p, v, q = x[0:3], x[3:6], x[6:10] / np.linalg.norm(x[6:10])
    error = hold - p
    acc = POSITION_GAIN * error - VELOCITY_GAIN * v
    climb = np.clip(POSITION_GAIN / VELOCITY_GAIN * error[2], -CLIMB_SPEED, CLIMB_SPEED)  # m/s
    acc[2] = VELOCITY_GAIN * (climb - v[2])
    wanted = acc + np.array([0.0, 0.0, GRAVITY])
    horizontal = np.hypot(wanted[0], wanted[1])
    limit = wanted[2] * np.tan(MAX_TILT)
    if horizontal > limit:
        wanted[0:2] *= limit / horizontal
    axis = wanted / np.linalg.norm(wanted)
    b3 = _body_z(q)
    thrust = float(np.clip(wanted @ b3, *thrust_bounds))
    rates = np.clip(ATTITUDE_GAIN * _to_body(q, np.cross(b3, axis)), -rate_bound, rate_bound)
    return np.array([thrust, rates[0], rates[1], 0.0])


USV_STOP = np.zeros(2)  # rad/s, both propellers
