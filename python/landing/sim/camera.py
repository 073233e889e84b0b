"""The multirotor's downward camera: what it sees of the USV's landing pad ([camera]).

The camera is fixed to the multirotor's body and looks along its -z axis, so its view tilts
with the body. At `rate` it takes an image; the pad (the deck's centre, with the hull's
attitude) is detected in it when
  - it lies within the cone of `field_of_view` about the down axis, at most `range` away, or
    the down axis meets the deck's L x B pad (the pad fills the image: its nested markers' inner
    ones give its pose up close, as on the landing pads of the field);
  - the line of sight (to the centre, or the view's axis where it meets the pad) is at most
    `max_incidence` from the pad's normal (a pad seen edge-on is no pad);
  - the image is outside every `dropouts` window, and the detection is not lost (each with
    `drop_probability`).
A detection carries the pad's position in the camera frame with Gaussian noise of std
`noise` + `noise_per_m` x range per coordinate, its attitude with a small random rotation of
std `attitude_noise` per axis, and the image's time; it is published `latency` after the
image. The random stream is its own under the run's seed (sim.seed, STREAM), so that turning
the camera on changes no other draw.
"""
from __future__ import annotations

from collections import deque

import casadi as ca
import numpy as np

from landing.bus.messages import deck_detection_t
from landing.bus.wave_map import US_PER_SECOND
from landing.models import multirotor, otter

STREAM = 4  # this sensor's random stream under the run's seed (tilt sensor 1, sea 2, wind 3)
# NED body axes (x bow, y starboard, z down) -> pad axes (x bow, y port, z up); the same flip
# takes NED to the world frame (x north, y west, z up)
_FLIP = np.diag([1.0, -1.0, -1.0])


def _rotations() -> tuple[ca.Function, ca.Function]:
    """The models' rotations as compiled functions: on numbers, each is a call instead of a walk
    through CasADi's matrix arithmetic (the camera looks every other tick)."""
    q, roll, pitch, yaw = ca.SX.sym("q", 4), ca.SX.sym("roll"), ca.SX.sym("pitch"), ca.SX.sym("yaw")
    return (ca.Function("body_to_world", [q], [multirotor.rotation(q / ca.norm_2(q))]),
            ca.Function("hull_to_ned", [roll, pitch, yaw], [otter.rotation(roll, pitch, yaw)]))


_BODY_TO_WORLD, _HULL_TO_NED = _rotations()


def quaternion_to_matrix(q) -> np.ndarray:
    """The rotation matrix of the quaternion q = [qw, qx, qy, qz], normalised: the multirotor
    model's body-to-world rotation (multirotor.rotation)."""
    return _BODY_TO_WORLD(np.asarray(q, dtype=float)).full()


def matrix_to_quaternion(r: np.ndarray) -> np.ndarray:
    """The unit quaternion [qw, qx, qy, qz] of the rotation matrix r, with qw >= 0."""
    k = np.array([[r[0, 0] - r[1, 1] - r[2, 2], r[1, 0] + r[0, 1], r[2, 0] + r[0, 2], r[2, 1] - r[1, 2]],
                  [r[1, 0] + r[0, 1], r[1, 1] - r[0, 0] - r[2, 2], r[2, 1] + r[1, 2], r[0, 2] - r[2, 0]],
                  [r[2, 0] + r[0, 2], r[2, 1] + r[1, 2], r[2, 2] - r[0, 0] - r[1, 1], r[1, 0] - r[0, 1]],
                  [r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1], r[0, 0] + r[1, 1] + r[2, 2]]]) / 3
    _, vectors = np.linalg.eigh(k)
    x, y, z, w = vectors[:, -1]  # Bar-Itzhack: the eigenvector of the largest eigenvalue
    q = np.array([w, x, y, z])
    return q if w >= 0 else -q


def pad_rotation(eta, roll_pitch) -> np.ndarray:
    """Pad axes to world axes, for the hull at the NED pose eta with the attitude roll_pitch (rad)
    that the water gives it (its IMU's, noise-free)."""
    return _FLIP @ _HULL_TO_NED(roll_pitch[0], roll_pitch[1], eta[5]).full() @ _FLIP


def _small_rotation(rotvec: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(rotvec))
    if angle == 0.0:
        return np.eye(3)
    kx, ky, kz = rotvec / angle
    skew = np.array([[0, -kz, ky], [kz, 0, -kx], [-ky, kx, 0]])
    return np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew


def _axis_meets_pad(camera: np.ndarray, axis: np.ndarray, pad_position, pad_to_world: np.ndarray) -> bool:
    """Whether the view's axis (world direction `axis` from `camera`) meets the deck's L x B pad:
    then the pad fills the image, and its inner markers give its pose though its centre is out of
    the view's cone (the last decimetres, over the pad but off its centre)."""
    normal = pad_to_world[:, 2]
    towards = float(axis @ normal)
    if towards >= 0.0:
        return False
    hit = camera + axis * float((np.asarray(pad_position) - camera) @ normal) / towards
    along, across, _ = pad_to_world.T @ (hit - pad_position)
    return abs(along) <= otter.PARAMS.L / 2 and abs(across) <= otter.PARAMS.B / 2


class Camera:
    """Images at the camera's rate, detections published `latency` after their image."""

    def __init__(self, camera: dict, seed: int):
        self.cfg = camera
        self.rng = np.random.default_rng([seed, STREAM])
        self.period = 1.0 / camera["rate"]
        self._next_image = 0.0
        self._pending: deque[tuple[float, deck_detection_t]] = deque()
        self.images = 0  # taken
        self.seen = 0  # the pad in view and detectable
        self.detections = 0  # published

    def in_dropout(self, t: float) -> bool:
        return any(start <= t < start + length for start, length in self.cfg["dropouts"])

    def observe(self, uav: np.ndarray, pad_position: np.ndarray, pad_to_world: np.ndarray):
        """The pad as an ideal camera on the multirotor (state uav) sees it: (position m, rotation
        pad -> camera) in the camera frame, or None when the view does not allow a detection."""
        body_to_world = quaternion_to_matrix(uav[6:10])
        seen = body_to_world.T @ (np.asarray(pad_position, dtype=float) - uav[0:3])
        distance = float(np.linalg.norm(seen))
        if distance == 0.0 or distance > self.cfg["range"]:
            return None
        off_axis = np.degrees(np.arccos(np.clip(-seen[2] / distance, -1.0, 1.0)))
        to_camera = (uav[0:3] - pad_position) / distance  # world, from the pad
        incidence = np.degrees(np.arccos(np.clip(to_camera @ pad_to_world[:, 2], -1.0, 1.0)))
        centre_seen = off_axis <= self.cfg["field_of_view"] / 2 and incidence <= self.cfg["max_incidence"]
        axis = -body_to_world[:, 2]
        axis_incidence = np.degrees(np.arccos(np.clip(-axis @ pad_to_world[:, 2], -1.0, 1.0)))
        fills_view = (axis_incidence <= self.cfg["max_incidence"]
                      and _axis_meets_pad(uav[0:3], axis, pad_position, pad_to_world))
        if not (centre_seen or fills_view):
            return None
        return seen, body_to_world.T @ pad_to_world

    def step(self, t: float, uav: np.ndarray, pad):
        """One simulator tick at t (s): the image due now, if any, and the detections due for
        publishing (deck_detection_t, utime t). `pad()`: the pad's world position and its axes'
        rotation to the world now, asked for only when an image is taken."""
        if t + 1e-9 >= self._next_image:
            while self._next_image <= t + 1e-9:  # one image a tick at most, whatever the rate
                self._next_image += self.period
            self.images += 1
            view = None if self.in_dropout(t) else self.observe(uav, *pad())
            if view is not None:
                self.seen += 1
                lost = self.rng.random() < self.cfg["drop_probability"]
                if not lost:
                    self._pending.append((t + self.cfg["latency"], self._detection(t, *view)))
        due = []
        while self._pending and self._pending[0][0] <= t + 1e-9:
            msg = self._pending.popleft()[1]
            msg.utime = round(t * US_PER_SECOND)
            due.append(msg)
            self.detections += 1
        return due

    def _detection(self, t: float, seen: np.ndarray, pad_to_camera: np.ndarray) -> deck_detection_t:
        distance = float(np.linalg.norm(seen))
        std = self.cfg["noise"] + self.cfg["noise_per_m"] * distance
        turn = _small_rotation(self.rng.normal(0.0, self.cfg["attitude_noise"], 3))
        msg = deck_detection_t()
        msg.image_utime = round(t * US_PER_SECOND)
        msg.position = list(seen + self.rng.normal(0.0, std, 3))
        msg.quaternion = list(matrix_to_quaternion(turn @ pad_to_camera))
        msg.position_std = max(std, 1e-6)
        msg.range = distance
        return msg
