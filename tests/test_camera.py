"""The multirotor's downward camera (landing.sim.camera) without the simulator, and the bus's rule
for its detections (DECK_DETECTION)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from landing import config
from landing.bus import channels, rules
from landing.bus.messages import multirotor_state_t
from landing.sim import camera

CFG = config.load("sea")["camera"]
LEVEL = [1.0, 0.0, 0.0, 0.0]  # body axes on the world's
PAD = np.array([20.0, 3.0, 0.5])  # m, world
FLAT = np.eye(3)  # a level deck heading north


def uav_at(position, quaternion=LEVEL) -> np.ndarray:
    return np.array([*position, 0.0, 0.0, 0.0, *quaternion])


def about_y(angle: float) -> list[float]:
    """The quaternion of a rotation by angle (rad) about the world y axis."""
    return [math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0]


def test_the_quaternion_helpers_are_scipys():
    rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    rng = np.random.default_rng(0)
    for q in rng.normal(size=(50, 4)):
        q /= np.linalg.norm(q)
        ours = camera.quaternion_to_matrix(q)
        np.testing.assert_allclose(ours, rotation.from_quat(q, scalar_first=True).as_matrix(), atol=1e-12)
        back = camera.matrix_to_quaternion(ours)
        np.testing.assert_allclose(back, q if q[0] >= 0 else -q, atol=1e-9)


def test_the_pad_rotation_is_the_hulls_attitude_in_the_world_frame():
    # a hull heading north-east (NED yaw +45 deg) heads towards world x and -y; rolled to starboard,
    # its port side (pad y) rises
    r = camera.pad_rotation([0, 0, 0, 0, 0, math.pi / 4], [0.1, 0.0])
    np.testing.assert_allclose(r[:, 0], [math.sqrt(0.5), -math.sqrt(0.5), 0.0], atol=1e-12)
    assert r[2, 1] > 0 and r[2, 2] == pytest.approx(math.cos(0.1))


def test_a_level_multirotor_above_the_pad_sees_it_below_with_noise_growing_with_range():
    cam = camera.Camera(CFG, seed=1)
    view = cam.observe(uav_at(PAD + [0.0, 0.0, 5.0]), PAD, FLAT)
    assert view is not None
    np.testing.assert_allclose(view[0], [0.0, 0.0, -5.0], atol=1e-12)
    np.testing.assert_allclose(view[1], FLAT, atol=1e-12)
    near, far = (camera.Camera(CFG, seed=1)._detection(0.0, np.array([0.0, 0.0, -h]), FLAT) for h in (1.0, 10.0))
    assert near.position_std == pytest.approx(CFG["noise"] + CFG["noise_per_m"] * 1.0)
    assert far.position_std == pytest.approx(CFG["noise"] + CFG["noise_per_m"] * 10.0)
    errors = np.array([camera.Camera(CFG, seed=s)._detection(0.0, np.array([0.0, 0.0, -10.0]), FLAT).position
                       for s in range(400)]) - [0.0, 0.0, -10.0]
    assert errors.std(axis=0) == pytest.approx([far.position_std] * 3, rel=0.15)


def test_the_view_is_a_cone_about_the_body_down_axis_that_tilts_with_the_body():
    cam = camera.Camera(CFG, seed=1)
    aside = PAD + [-4.0, 0.0, 2.0]  # 4 m short of the pad, 2 m above it: 63 deg off the level down axis
    assert cam.observe(uav_at(aside), PAD, FLAT) is None
    pitched = uav_at(aside, about_y(math.radians(-60)))  # tilted towards it: the down axis turns to +x
    seen, _ = cam.observe(pitched, PAD, FLAT)
    assert math.degrees(math.acos(-seen[2] / np.linalg.norm(seen))) < CFG["field_of_view"] / 2


def test_up_close_the_pad_is_seen_while_the_view_s_axis_meets_it_though_its_centre_is_out_of_the_cone():
    cam = camera.Camera(CFG, seed=1)
    low = 0.2  # m above the pad, 0.6 m behind its centre: 72 deg off the axis, over the pad
    assert cam.observe(uav_at(PAD + [-0.6, 0.0, low]), PAD, FLAT) is not None
    turned = camera.pad_rotation([0, 0, 0, 0, 0, math.pi / 2], [0.0, 0.0])  # heading east: bow along world -y
    assert cam.observe(uav_at(PAD + [-0.6, 0.0, low]), PAD, turned) is None  # across it: beside the pad
    assert cam.observe(uav_at(PAD + [0.0, -0.6, low]), PAD, turned) is not None
    assert cam.observe(uav_at(PAD + [-1.1, 0.0, low]), PAD, FLAT) is None  # beyond its end


def test_a_pad_too_far_or_too_steep_to_the_line_of_sight_is_not_seen():
    cam = camera.Camera(CFG, seed=1)
    assert cam.observe(uav_at(PAD + [0.0, 0.0, CFG["range"] + 0.1]), PAD, FLAT) is None
    steep = math.radians(CFG["max_incidence"] + 5)
    rolled = camera.pad_rotation([0, 0, 0, 0, 0, 0], [steep, 0.0])
    assert cam.observe(uav_at(PAD + [0.0, 0.0, 3.0]), PAD, rolled) is None
    assert cam.observe(uav_at(PAD + [0.0, 0.0, 3.0]), PAD, camera.pad_rotation([0] * 6, [0.2, 0.0])) is not None


def fly(cfg: dict, seconds: float, seed: int = 1, tick: float = 0.02):
    """A level multirotor hovering 3 m above the pad: every detection published, by tick time."""
    cam = camera.Camera(cfg, seed)
    out = []
    for i in range(round(seconds / tick)):
        out += cam.step(i * tick, uav_at(PAD + [0.0, 0.0, 3.0]), lambda: (PAD, FLAT))
    return cam, out


def test_images_come_at_the_rate_and_detections_a_latency_later():
    cfg = {**CFG, "drop_probability": 0.0}
    cam, seen = fly(cfg, 2.0)
    assert cam.images == round(2.0 * cfg["rate"]) and len(seen) == cam.detections
    image_times = np.array([m.image_utime for m in seen]) / 1e6
    np.testing.assert_allclose(np.diff(image_times), 1.0 / cfg["rate"], atol=1e-9)
    latency = np.array([m.utime - m.image_utime for m in seen]) / 1e6
    np.testing.assert_allclose(latency, cfg["latency"], atol=1e-9)


def test_detections_are_lost_with_their_probability_and_in_dropouts_alike_for_a_seed():
    cfg = {**CFG, "drop_probability": 0.3, "dropouts": [[1.0, 0.5]]}
    cam, seen = fly(cfg, 20.0)
    image_times = np.array([m.image_utime for m in seen]) / 1e6
    assert not ((image_times >= 1.0) & (image_times < 1.5)).any()
    kept = len(seen) / cam.seen
    assert abs(kept - 0.7) < 3 * math.sqrt(0.3 * 0.7 / cam.seen)  # 3 sigma of a binomial
    _, again = fly(cfg, 20.0)
    assert [m.encode() for m in again] == [m.encode() for m in seen]
    _, other = fly(cfg, 20.0, seed=2)
    assert [m.encode() for m in other] != [m.encode() for m in seen]


def gate_at(uav_utime: int) -> rules.Gate:
    gate = rules.Gate()
    state = multirotor_state_t()
    state.utime, state.quaternion = uav_utime, LEVEL
    assert gate.accept(channels.channel("UAV_STATE"), state.encode()) is not None
    return gate


@pytest.mark.parametrize("edit, reason", [
    (lambda m: setattr(m, "position", [0.0, math.nan, -3.0]), "non_finite"),
    (lambda m: setattr(m, "range", math.inf), "non_finite"),
    (lambda m: setattr(m, "quaternion", [0.9, 0.0, 0.0, 0.0]), "quaternion"),
    (lambda m: setattr(m, "position_std", 0.0), "field"),
    (lambda m: setattr(m, "image_utime", m.utime + 1), "field"),
    (lambda m: setattr(m, "utime", 1_000_000 + channels.MAX_LEAD_US + 20_000), "future"),
])
def test_a_detection_with_a_nan_a_bad_field_or_from_the_future_is_rejected_by_name(edit, reason):
    _, seen = fly({**CFG, "drop_probability": 0.0}, 0.2)
    good, bad = seen[0], seen[1]
    gate = gate_at(1_000_000)
    channel = channels.channel("DECK_DETECTION")
    assert gate.accept(channel, good.encode()) is not None
    bad.utime = max(bad.utime, good.utime + 1)
    edit(bad)
    assert gate.accept(channel, bad.encode()) is None
    assert gate.rejected == {(channel, reason): 1}
    assert gate.accept(channel, good.encode()) is None and gate.rejected[channel, "stale"] == 1
