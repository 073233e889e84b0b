"""`landing export`: the MCAP file of a run's log, read back with the reference MCAP reader and
decoded with the schemas it carries (Foxglove's protobuf ones, and the JSON Schemas of the channels)."""
from __future__ import annotations

import base64
import dataclasses
import json
import subprocess
import sys
from collections import Counter

import lcm
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from conftest import Run, execute
from landing import config
from landing.bus import rules, wave_map
from landing.bus.messages import multirotor_state_t, usv_state_t
from landing.models import otter, wave
from landing.paths import REPO_ROOT
from landing.sim import waters
from landing.viz import plain, scene, stream
from landing.wavemap.gp import WaveMapEstimate

EXPORT = [sys.executable, "-m", "landing.cli", "export"]
SHORT = Run("calm for 3 s", "calm", ("sim.duration=3",))
TOL = 1e-9
SCENE_TOPICS = (scene.VEHICLES, scene.GOALS, scene.PLANS, scene.SEA, scene.CALM_LINE)
FRAMES = {scene.WORLD, scene.UAV, scene.USV, scene.DECK}


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """(run folder, every MCAP message as (topic, log time ns, decoded) in file order, the log's events)."""
    out = tmp_path_factory.mktemp("export") / "run"
    out.mkdir()
    summary = execute(SHORT, out)
    assert summary["complete"] and summary["failure"] is None, summary["failure"]
    done = subprocess.run([*EXPORT, str(out)], capture_output=True, text=True, cwd=REPO_ROOT)
    assert done.returncode == 0, done.stderr
    assert (out / "log.mcap").is_file() and "log events" in done.stdout
    with open(out / "log.mcap", "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        messages = [(channel.topic, message.log_time, schema, message.data, channel.message_encoding)
                    for schema, channel, message in reader.iter_messages(log_time_order=False)]
        factory = DecoderFactory()
        decoded = []
        for topic, log_time, schema, data, encoding in messages:
            value = json.loads(data) if encoding == "json" else factory.decoder_for(encoding, schema)(data)
            decoded.append((topic, log_time, value))
    events = [(e.channel, e.data) for e in lcm.EventLog(str(out / "log.lcm"), "r")]
    return out, decoded, events


def on(decoded, topic):
    return [(t, value) for name, t, value in decoded if name == topic]


@pytest.mark.system
def test_every_event_of_the_log_appears_once_in_time_order(exported):
    _, decoded, events = exported
    times = [t for _, t, _ in decoded]
    assert times == sorted(times), "the file is not in time order"
    raw = Counter()
    for topic, t, value in decoded:
        if topic.startswith("/rejected/"):
            raw[topic.removeprefix("/rejected/"), base64.b64decode(value["data_base64"])] += 1
        elif topic.removeprefix("/") in rules.TYPES:
            msg = rules.TYPES[topic.removeprefix("/")].decode(msg_bytes := _encode(topic, value))
            assert msg.utime * 1000 == t
            raw[topic.removeprefix("/"), msg_bytes] += 1
    assert raw == Counter(events)


def _encode(topic: str, fields: dict) -> bytes:
    """The LCM bytes of a JSON message: each field set back on the channel's type, the rows of a
    2-D array unwrapped."""
    msg = rules.TYPES[topic.removeprefix("/")]()
    for name, value in fields.items():
        if isinstance(value, list) and value and isinstance(value[0], dict):
            value = [row[plain.ROW] for row in value]
        setattr(msg, name, value)
    return msg.encode()


@pytest.mark.system
def test_the_transforms_are_the_logged_states(exported):
    out, decoded, events = exported
    cfg = json.loads((out / "scenario.json").read_text())
    uav = {m.utime * 1000: m for c, d in events if c == "UAV_STATE" for m in [multirotor_state_t.decode(d)]}
    usv = {m.utime * 1000: m for c, d in events if c == "USV_STATE" for m in [usv_state_t.decode(d)]}
    transforms = Counter()
    flip = np.diag([1.0, -1.0, -1.0])  # NED and Fossen's body axes against the world's and the usv frame's
    for t, tf in on(decoded, scene.TF):
        assert tf.parent_frame_id == scene.WORLD
        p = np.array([tf.translation.x, tf.translation.y, tf.translation.z])
        q = np.array([tf.rotation.w, tf.rotation.x, tf.rotation.y, tf.rotation.z])
        transforms[tf.child_frame_id] += 1
        assert (tf.timestamp.seconds * 10**9 + tf.timestamp.nanos) == t
        if tf.child_frame_id == scene.UAV:
            state = uav[t]
            np.testing.assert_allclose(p, state.position, atol=TOL, rtol=0)
            np.testing.assert_allclose(q, state.quaternion, atol=TOL, rtol=0)
            continue
        state = usv[t]
        rotation = flip @ np.array(otter.rotation(*state.eta[3:6])) @ flip
        np.testing.assert_allclose(_matrix(q), rotation, atol=TOL, rtol=0)
        hull = flip @ np.array(state.eta[0:3])
        if tf.child_frame_id == scene.USV:
            np.testing.assert_allclose(p, hull, atol=TOL, rtol=0)
        else:
            assert tf.child_frame_id == scene.DECK
            np.testing.assert_allclose(p[0:2], (hull + rotation @ [0, 0, cfg["usv"]["deck_height"]])[0:2], atol=TOL)
            assert abs(p[2] - state.deck_height) <= TOL
    assert transforms == {scene.UAV: len(uav), scene.USV: len(usv), scene.DECK: len(usv)}


def _matrix(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


@pytest.mark.system
def test_each_scene_entity_has_a_frame_and_a_size(exported):
    out, decoded, events = exported
    for topic in SCENE_TOPICS:
        updates = on(decoded, topic)
        assert updates, f"nothing on {topic}"
        for _, update in updates:
            for entity in update.entities:
                assert entity.frame_id in FRAMES and entity.id
                sized = [*entity.cubes, *entity.spheres, *entity.cylinders]
                for p in sized:
                    assert min(p.size.x, p.size.y, p.size.z) > 0, (topic, entity.id)
                for line in entity.lines:
                    assert line.thickness > 0 and len(line.points) >= 2, (topic, entity.id)
                for mesh in entity.triangles:
                    assert len(mesh.indices) % 3 == 0 and max(mesh.indices) < len(mesh.points), (topic, entity.id)
                assert sized or entity.lines or entity.triangles, (topic, entity.id)
    _, vehicles = on(decoded, scene.VEHICLES)[0]
    by_id = {e.id: e for e in vehicles.entities}
    assert {(c.size.x, c.size.y) for c in by_id["deck"].cubes} == {(otter.PARAMS.L, otter.PARAMS.B)}
    assert {c.size.x for c in by_id["usv"].cubes} == {otter.PARAMS.L}
    goals = {e.id for _, u in on(decoded, scene.GOALS) for e in u.entities}
    assert goals == {"uav_goal", "usv_goal"}


@pytest.mark.system
def test_the_plan_is_the_multirotors_predicted_trajectory(exported):
    _, decoded, _ = exported
    planned = [(t, s) for t, s in on(decoded, "/UAV_STATUS") if s["n_predicted"] > 0]
    plans = [(t, e) for t, u in on(decoded, scene.PLANS) for e in u.entities if e.id == "uav_plan"]
    assert len(plans) == len(planned) > 0
    for (t, plan), (t_status, status) in zip(plans, planned):
        assert t == t_status
        points = [[p.x, p.y, p.z] for p in plan.lines[0].points]
        np.testing.assert_allclose(points, [row["values"][0:3] for row in status["predicted_states"]], atol=TOL, rtol=0)


@pytest.mark.system
def test_the_sea_is_the_scenarios_water_about_the_usv(exported):
    out, decoded, _ = exported
    cfg = json.loads((out / "scenario.json").read_text())
    water = waters.water(cfg)
    usv = {t: s for t, s in on(decoded, "/USV_STATE")}
    meshes = on(decoded, scene.SEA)
    assert len(meshes) >= 3 * scene.SEA_RATE * 0.9
    for t, update in meshes:
        mesh = update.entities[0].triangles[0]
        x, y = usv[t]["eta"][0], -usv[t]["eta"][1]
        assert min(p.x for p in mesh.points) <= x <= max(p.x for p in mesh.points)
        assert min(p.y for p in mesh.points) <= y <= max(p.y for p in mesh.points)
        for p in mesh.points[::97]:
            assert abs(p.z - float(water.elevation(p.x, p.y, t * 1e-9, wave.params(cfg)))) <= TOL


@pytest.mark.system
def test_the_events_are_log_lines_with_their_text(exported):
    _, decoded, _ = exported
    events = [value["description"] for _, value in on(decoded, "/SIM_EVENT")]
    logs = [log.message for _, log in on(decoded, scene.EVENTS) if log.name == "simulator"]
    assert logs == events and events, events


def test_a_truncated_or_malformed_log_is_named_with_its_offset(tmp_path):
    log = tmp_path / "log.lcm"
    writer = lcm.EventLog(str(log), "w", overwrite=True)
    for k in range(3):
        state = multirotor_state_t()
        state.utime, state.quaternion = 20_000 * k, [1.0, 0.0, 0.0, 0.0]
        writer.write_event(k, "UAV_STATE", state.encode())
    writer.close()
    whole = log.read_bytes()
    event = len(whole) // 3
    cases = {"truncated": (whole[:-5], 2 * event, "truncated event"),
             "header": (whole[:event + 10], event, "truncated event header"),
             "garbage": (whole[:event] + b"\x00" * 40, event, "no LCM sync word")}
    for name, (blob, offset, problem) in cases.items():
        bad = tmp_path / f"{name}.lcm"
        bad.write_bytes(blob)
        done = subprocess.run([*EXPORT, str(bad), "--scenario", "calm", "--mcap", str(tmp_path / "out.mcap")],
                              capture_output=True, text=True, cwd=REPO_ROOT)
        assert done.returncode == 2, (name, done.stderr)
        assert f"{bad}: byte {offset}: {problem}" in done.stderr, (name, done.stderr)
        assert not (tmp_path / "out.mcap").exists()
    ok = subprocess.run([*EXPORT, str(log), "--scenario", "calm"], capture_output=True, text=True, cwd=REPO_ROOT)
    assert ok.returncode == 0, ok.stderr


def test_a_scene_on_a_sea_is_drawn_from_the_sea():
    cfg = config.load("sea", ["sim.duration=1"])
    built = scene.Scene(cfg)
    state = usv_state_t()
    state.utime, state.eta, state.deck_height = 1_500_000, [12.0, -3.0, 0.0, 0.01, -0.02, 0.3], 0.4
    assert [o.topic for o in built.message("USV_STATE", state)].count(scene.SEA) == 1
    water = waters.water(cfg)
    points = built.grid.points(12.0, 3.0, 1.5)
    expected = water.sea.elevation(points[:, 0], points[:, 1], 1.5)
    np.testing.assert_allclose(points[:, 2], expected, atol=1e-9)


def test_a_message_that_breaks_its_rule_is_kept_apart_once():
    cfg = config.load("calm", [])
    s = stream.Stream(cfg)
    state = multirotor_state_t()
    state.utime, state.quaternion = 0, [2.0, 0.0, 0.0, 0.0]
    (out,) = s.message("UAV_STATE", state.encode(), 0)
    assert out.topic == "/rejected/UAV_STATE" and out.message["reason"] == "quaternion"
    (out,) = s.message("NOT_A_CHANNEL", b"\x01\x02", 0)
    assert out.topic == "/rejected/NOT_A_CHANNEL" and out.message["reason"] == stream.UNKNOWN_CHANNEL


def test_the_layout_shows_what_the_export_writes():
    layout = json.loads((REPO_ROOT / "docs" / "foxglove" / "landing_layout.json").read_text())
    panels = layout["configById"]

    def leaves(node):
        return [node] if isinstance(node, str) else [*leaves(node["first"]), *leaves(node["second"])]

    assert sorted(leaves(layout["layout"])) == sorted(panels)
    assert {p.split("!")[0] for p in panels} == {"3D", "Plot", "RosOut"}
    schemas = {stream.topic(c): plain.schema(t) for c, t in rules.TYPES.items()}
    schemas[scene.WATER_AT_VEHICLES] = scene.WATER_SCHEMA
    for name, panel in panels.items():
        if name.startswith("3D!"):
            assert set(panel["topics"]) == set(SCENE_TOPICS) and panel["followTf"] in FRAMES
        elif name.startswith("RosOut!"):
            assert panel["topicToRender"] == scene.EVENTS
        else:
            for series in panel["paths"]:
                topic, *path = series["value"].split(".")
                node = schemas[topic]
                for field in path:
                    node = node["properties"][field.split("[")[0]]
                    node = node["items"] if "[" in field else node
                assert node["type"] in ("integer", "number"), series["value"]


def test_the_learned_map_is_evaluated_at_the_vehicles():
    cfg = config.load("calm", [])
    built = scene.Scene(cfg)
    state = usv_state_t()
    state.utime, state.eta = 1_000_000, [10.0, -2.0, 0.0, 0.0, 0.0, 0.0]
    (before,) = [o.message for o in built.message("USV_STATE", state) if o.topic == scene.WATER_AT_VEHICLES]
    assert "f_w_learned" not in before[scene.USV]
    estimate = dataclasses.replace(WaveMapEstimate.empty(), prior_mean=0.25)  # 0.25 m^2/s^2 everywhere
    built.message("WAVE_MAP", wave_map.to_message(estimate, 1_000_000))
    state.utime += 100_000
    (after,) = [o.message for o in built.message("USV_STATE", state) if o.topic == scene.WATER_AT_VEHICLES]
    assert after[scene.USV]["f_w_learned"] == pytest.approx(0.25)
    assert after[scene.USV]["f_w"] == pytest.approx(float(waters.water(cfg).f_w(10.0, 2.0, 1.1)))


def test_the_hulls_quaternion_is_its_rotation_in_the_world():
    flip = np.diag([1.0, -1.0, -1.0])
    rng = np.random.default_rng(7)
    for phi, theta, psi in rng.uniform(-np.pi, np.pi, (20, 3)) * [0.5, 0.4, 1.0]:
        expected = flip @ np.array(otter.rotation(phi, theta, psi)) @ flip
        np.testing.assert_allclose(_matrix(scene.hull_quaternion(phi, theta, psi)), expected, atol=1e-12)
