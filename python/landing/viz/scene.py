"""The 3-D scene of a run, built from its decoded messages: Foxglove's well-known messages
(transforms, scene updates, logs) and the values derived for plots. It does not know where they
go: landing.viz.mcap_export writes them to a file, landing.viz.live serves them.

Frames: `world` (the simulator's: x north, y west, z up; m); `uav` (the multirotor's body: x
forward, y left, z up); `usv` (the Otter's hull at its reference point CO: x bow, y port, z up,
which are Fossen's body axes with y and z flipped); `deck` (the landing pad: the hull's attitude,
at the deck's height as the simulator logged it).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    LinePrimitive,
    LinePrimitiveLineType,
    Log,
    LogLevel,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    TriangleListPrimitive,
    Vector3,
)

from landing.bus import channels, wave_map
from landing.bus.messages import landing_decision_t, sim_event_t
from landing.models import multirotor, otter, wave
from landing.sim import waters
from landing.wavemap.field import FieldEstimate

NS_PER_US = 1000
WORLD, UAV, USV, DECK = "world", "uav", "usv", "deck"
# the derived topics; each LCM channel has its own, "/" + its name (landing.viz.stream)
TF = "/tf"
VEHICLES = "/scene/vehicles"
GOALS = "/scene/goals"
PLANS = "/scene/plans"
SEA = "/scene/sea"
CALM_LINE = "/scene/calm_line"
EVENTS = "/events"
WATER_AT_VEHICLES = "/water/at_vehicles"

# The multirotor as landing.models.multirotor draws it, its body a box of this size.
ARM, ROTOR_DIAMETER = multirotor.DRAWN_ARM, multirotor.DRAWN_ROTOR_DIAMETER
UAV_BODY = (0.16, 0.16, 0.08)  # m
# The Otter: its L x B (2 x 1.08 m) footprint, the deck the touchdown checks, and its two
# pontoons at their beam and spacing; their height is a drawing's.
PONTOON_HEIGHT, PONTOON_BOTTOM = 0.3, -0.2  # m, the bottom below CO
GOAL_DIAMETER = 0.3  # m
PLAN_THICKNESS = 0.05  # m
# The sea's surface around the USV: a square patch on a fixed world grid (so that the mesh does
# not swim as the USV moves), redrawn at SEA_RATE of simulated time to keep files small. The
# paper's waves are 5 m long: 0.5 m is ten points a wave.
SEA_HALF_WIDTH = 8.0  # m
SEA_SPACING = 0.5  # m
SEA_RATE = 5.0  # Hz
STATIC_PERIOD = 1.0  # s of simulated time between redraws of what does not move (a viewer may join late)

_GREY = Color(r=0.6, g=0.6, b=0.65, a=1.0)
_ORANGE = Color(r=1.0, g=0.55, b=0.1, a=1.0)  # the multirotor's goal and plan
_BLUE = Color(r=0.2, g=0.5, b=1.0, a=1.0)  # the USV's
_DECK = Color(r=0.2, g=0.8, b=0.3, a=0.8)
_WATER = Color(r=0.1, g=0.35, b=0.7, a=0.6)
_CALM = Color(r=1.0, g=0.9, b=0.2, a=1.0)
_EVENT_LEVELS = {sim_event_t.TOUCHDOWN: LogLevel.Info, sim_event_t.WATER_CONTACT: LogLevel.Error,
                 sim_event_t.RUN_END: LogLevel.Info, sim_event_t.CONTROLLER_LOST: LogLevel.Warning,
                 sim_event_t.CONTROLLER_REJOINED: LogLevel.Info}
_DECISIONS = {landing_decision_t.COMMIT: "commit", landing_decision_t.ABORT: "abort"}


class Out(NamedTuple):
    """One message for a topic at a time of the simulation."""

    topic: str
    message: object  # a Foxglove message, or a dict sent as JSON
    time_ns: int  # simulation time
    schema: dict | None = None  # the JSON Schema of a dict


WATER_SCHEMA = {
    "title": "water_at_vehicles", "type": "object",
    "properties": {
        "utime": {"type": "integer"},
        "f_w_unit": {"type": "string"},
        **{vehicle: {"type": "object", "properties": {
            "f_w": {"type": "number"}, "f_w_learned": {"type": "number"}, "elevation": {"type": "number"},
            "height_above_water": {"type": "number"}}}
           for vehicle in (UAV, USV)},
    },
}


def _stamp(time_ns: int) -> Timestamp:
    return Timestamp(sec=time_ns // 1_000_000_000, nsec=time_ns % 1_000_000_000)


def _pose(x=0.0, y=0.0, z=0.0, yaw=0.0) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2),
                                                                         w=math.cos(yaw / 2)))


def hull_quaternion(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of the `usv` frame in the world from Fossen's zyx Euler angles (rad, NED):
    R = S R_nb S with S = diag(1, -1, -1), i.e. the NED quaternion with y and z negated."""
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    w = cr * cp * cy + sr * sp * sy
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    return w, x, -y, -z


def _rotate(q: tuple[float, float, float, float], v: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    u = np.array([x, y, z])
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def _transform(time_ns: int, child: str, position, q) -> Out:
    w, x, y, z = q
    return Out(TF, FrameTransform(timestamp=_stamp(time_ns), parent_frame_id=WORLD, child_frame_id=child,
                                  translation=Vector3(x=float(position[0]), y=float(position[1]),
                                                      z=float(position[2])),
                                  rotation=Quaternion(x=x, y=y, z=z, w=w)), time_ns)


def _entity(time_ns: int, frame: str, name: str, **primitives) -> SceneEntity:
    return SceneEntity(timestamp=_stamp(time_ns), frame_id=frame, id=name, frame_locked=True, **primitives)


def _update(topic: str, time_ns: int, *entities: SceneEntity) -> Out:
    return Out(topic, SceneUpdate(entities=list(entities)), time_ns)


def _point(p) -> Point3:
    return Point3(x=float(p[0]), y=float(p[1]), z=float(p[2]))


def multirotor(time_ns: int) -> SceneEntity:
    """A quadrotor in its body frame: a body, two crossed arms and four rotors."""
    diagonal = [math.pi / 4, -math.pi / 4]
    rotors = [(ARM * math.cos(a), ARM * math.sin(a)) for a in (math.pi / 4, 3 * math.pi / 4, -3 * math.pi / 4,
                                                               -math.pi / 4)]
    return _entity(
        time_ns, UAV, "uav",
        cubes=[CubePrimitive(pose=_pose(), size=Vector3(x=UAV_BODY[0], y=UAV_BODY[1], z=UAV_BODY[2]), color=_GREY),
               *(CubePrimitive(pose=_pose(yaw=a), size=Vector3(x=2 * ARM, y=0.03, z=0.02), color=_GREY)
                 for a in diagonal)],
        cylinders=[CylinderPrimitive(pose=_pose(x, y, 0.03), size=Vector3(x=ROTOR_DIAMETER, y=ROTOR_DIAMETER, z=0.01),
                                     bottom_scale=1.0, top_scale=1.0, color=_ORANGE) for x, y in rotors])


def hull(time_ns: int) -> SceneEntity:
    """The Otter's two pontoons in the `usv` frame."""
    p = otter.PARAMS
    return _entity(time_ns, USV, "usv", cubes=[
        CubePrimitive(pose=_pose(0.0, side * p.y_pont, PONTOON_BOTTOM + PONTOON_HEIGHT / 2),
                      size=Vector3(x=p.L, y=p.B_pont, z=PONTOON_HEIGHT), color=_GREY)
        for side in (1, -1)])


def deck(time_ns: int) -> SceneEntity:
    """The deck the touchdown checks: the hull's L x B footprint at the pad."""
    p = otter.PARAMS
    return _entity(time_ns, DECK, "deck", cubes=[
        CubePrimitive(pose=_pose(), size=Vector3(x=p.L, y=p.B, z=0.02), color=_DECK)])


class SeaGrid:
    """The triangles of a square patch of the surface: fixed indices, points from the water."""

    def __init__(self, water, wave_params: np.ndarray):
        side = int(round(2 * SEA_HALF_WIDTH / SEA_SPACING)) + 1
        offsets = (np.arange(side) - (side - 1) / 2) * SEA_SPACING
        self.dx, self.dy = (a.ravel() for a in np.meshgrid(offsets, offsets, indexing="ij"))
        corner = (np.arange(side - 1)[:, None] * side + np.arange(side - 1)[None, :]).ravel()
        self.indices = np.stack([corner, corner + side, corner + 1, corner + 1, corner + side, corner + side + 1],
                                axis=1).ravel().tolist()
        self.elevation = water.elevation.map(self.dx.size)  # one CasADi call for the whole patch
        self.wave_params = wave_params

    def points(self, x: float, y: float, t: float) -> np.ndarray:
        """(n, 3) points of the patch about the grid node nearest (x, y) at time t (s)."""
        cx, cy = (round(v / SEA_SPACING) * SEA_SPACING for v in (x, y))
        xs, ys = cx + self.dx, cy + self.dy
        z = np.asarray(self.elevation(xs[None, :], ys[None, :], t, self.wave_params)).ravel()
        return np.stack([xs, ys, z], axis=1)


class Scene:
    """The scene's messages for each accepted message of a run, in the order they come."""

    def __init__(self, cfg: dict):
        self.water = waters.water(cfg)
        self.wave_params = np.array(wave.params(cfg))
        self.deck_offset = cfg["usv"]["deck_height"]
        self.calm_x = cfg["sea"]["calm_x"] if cfg["wave_model"] == "sea" else cfg["wave"]["calm_x"]
        self.area_y = cfg["area"]["y"]
        self.grid = SeaGrid(self.water, self.wave_params)
        self._uav_position: np.ndarray | None = None
        self._learned = None  # the newest WAVE_MAP's map
        self._next_sea_ns = 0
        self._next_static_ns = 0
        self._aborts: dict[str, int] = {}
        c = channels.channel
        self._handlers = {c("UAV_STATE"): self._uav_state, c("USV_STATE"): self._usv_state,
                          c("UAV_GOAL"): self._goal, c("USV_GOAL"): self._goal,
                          c("UAV_STATUS"): self._status, c("USV_STATUS"): self._status,
                          c("SIM_EVENT"): self._event, c("UAV_LANDING_DECISION"): self._decision,
                          c("WAVE_MAP"): self._wave_map}

    def message(self, channel: str, msg) -> list[Out]:
        handler = self._handlers.get(channel)
        return handler(channel, msg) if handler else []

    def _static(self, time_ns: int) -> list[Out]:
        if time_ns < self._next_static_ns:
            return []
        self._next_static_ns = time_ns + round(STATIC_PERIOD * 1e9)
        lo, hi = self.area_y
        calm = LinePrimitive(type=LinePrimitiveLineType.LineStrip, pose=_pose(), thickness=0.1,
                             points=[Point3(x=self.calm_x, y=lo, z=0.0), Point3(x=self.calm_x, y=hi, z=0.0)],
                             color=_CALM)
        return [_update(VEHICLES, time_ns, multirotor(time_ns), hull(time_ns), deck(time_ns)),
                _update(CALM_LINE, time_ns, _entity(time_ns, WORLD, "calm_line", lines=[calm]))]

    def _uav_state(self, _channel: str, msg) -> list[Out]:
        t = msg.utime * NS_PER_US
        self._uav_position = np.array(msg.position, dtype=float)
        qw, qx, qy, qz = msg.quaternion
        return [*self._static(t), _transform(t, UAV, msg.position, (qw, qx, qy, qz))]

    def _usv_state(self, _channel: str, msg) -> list[Out]:
        t = msg.utime * NS_PER_US
        north, east, down, phi, theta, psi = msg.eta
        position = np.array([north, -east, -down])
        q = hull_quaternion(phi, theta, psi)
        pad = position + _rotate(q, np.array([0.0, 0.0, self.deck_offset]))
        pad[2] = msg.deck_height
        out = [*self._static(t), _transform(t, USV, position, q), _transform(t, DECK, pad, q),
               self._water_at_vehicles(msg.utime, position)]
        if t >= self._next_sea_ns:
            self._next_sea_ns = t + round(1e9 / SEA_RATE)
            points = self.grid.points(position[0], position[1], msg.utime * 1e-6)
            mesh = TriangleListPrimitive(pose=_pose(), points=[_point(p) for p in points], color=_WATER,
                                         indices=self.grid.indices)
            out.append(_update(SEA, t, _entity(t, WORLD, "sea", triangles=[mesh])))
        return out

    def _water_at_vehicles(self, utime: int, usv_position: np.ndarray) -> Out:
        t = utime * 1e-6
        values = {"utime": utime, "f_w_unit": self.water.F_W_UNIT}
        for name, p in ((USV, usv_position), (UAV, self._uav_position)):
            if p is None:
                continue
            surface = float(self.water.elevation(p[0], p[1], t, self.wave_params))
            values[name] = {"f_w": self.water.f_w(p[0], p[1], t), "elevation": surface,
                            "height_above_water": float(p[2]) - surface}
            if self._learned is not None:
                values[name]["f_w_learned"] = self._learned_f_w(p[0], p[1], t)
        return Out(WATER_AT_VEHICLES, values, utime * NS_PER_US, WATER_SCHEMA)

    def _learned_f_w(self, x: float, y: float, t: float) -> float:
        """The learned map at (x, y) and t: the periodic map's mean, or the tilt field's median."""
        if isinstance(self._learned, FieldEstimate):
            return float(np.exp(self._learned.log_mean_and_std([[x, y]])[0][0]))
        return float(self._learned.mean([[x, y, t]])[0])

    def _wave_map(self, _channel: str, msg) -> list[Out]:
        self._learned = wave_map.from_message(msg)
        return []

    def _goal(self, channel: str, msg) -> list[Out]:
        t = msg.utime * NS_PER_US
        vehicle = channel.partition("_")[0].lower()
        sphere = SpherePrimitive(pose=_pose(*msg.position), size=Vector3(x=GOAL_DIAMETER, y=GOAL_DIAMETER,
                                                                         z=GOAL_DIAMETER),
                                 color=_ORANGE if vehicle == UAV else _BLUE)
        return [_update(GOALS, t, _entity(t, WORLD, f"{vehicle}_goal", spheres=[sphere]))]

    def _status(self, channel: str, msg) -> list[Out]:
        t = msg.utime * NS_PER_US
        vehicle = channel.partition("_")[0].lower()
        out = []
        if msg.n_predicted > 0:
            if vehicle == UAV:
                points = [row[0:3] for row in msg.predicted_states]
            else:  # the USV's OCP state is planar, in NED: drawn at its deck's still-water height
                points = [otter.world_xy(row[0], row[1]) + (self.deck_offset,) for row in msg.predicted_states]
            line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, pose=_pose(), thickness=PLAN_THICKNESS,
                                 points=[_point(p) for p in points], color=_ORANGE if vehicle == UAV else _BLUE)
            out.append(_update(PLANS, t, _entity(t, WORLD, f"{vehicle}_plan", lines=[line])))
        out += self._aborted(t, vehicle, msg)
        return out

    def _aborted(self, t: int, vehicle: str, msg) -> list[Out]:
        """A log line for each landing the multirotor stopped since its last status, by reason."""
        out = []
        for reason, count in zip(msg.abort_reasons, msg.aborts_by_reason):
            key = f"{vehicle}.{reason}"
            if count > self._aborts.get(key, 0):
                out.append(Out(EVENTS, Log(timestamp=_stamp(t), level=LogLevel.Warning, name=f"{vehicle}_mpc",
                                           message=f"landing stopped: {reason} ({count} so far)"), t))
            self._aborts[key] = count
        return out

    def _event(self, _channel: str, msg) -> list[Out]:
        t = msg.utime * NS_PER_US
        return [Out(EVENTS, Log(timestamp=_stamp(t), level=_EVENT_LEVELS[msg.kind], name="simulator",
                                message=msg.description), t)]

    def _decision(self, _channel: str, msg) -> list[Out]:
        t = msg.utime * NS_PER_US
        text = (f"Ride the Wave: {_DECISIONS[msg.decision]}, tilt bound {msg.max_tilt_bound:.1f} deg against "
                f"{msg.tilt_limit:.1f} deg over {msg.window_start:.1f}-{msg.window_end:.1f} s")
        return [Out(EVENTS, Log(timestamp=_stamp(t), level=LogLevel.Info, name="uav_mpc", message=text), t)]
