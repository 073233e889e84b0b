"""The simulator process: plants, wave, radio relay, and the clock of the run.

Each tick (the multirotor's control period) the simulator
  1. for each vehicle due this tick, USV first (the sequential scheme: the
     multirotor then solves with the USV goal of this very tick): delivers the
     relayed peer goals that are due, publishes the vehicle's state, and
  2. in lockstep mode waits for the command that answers that state; in
     real-time mode it waits for nothing: commands are applied from the first
     tick after they arrive, and each state's period is counted on time, late
     or missed (landing.sim.deadlines; the last command stays applied);
  3. integrates both plants over the tick with the commands held.
With wave_map = learned, the USV's side also learns the wave map from its
measured tilt and publishes it (landing.sim.wave_mapper) just before the USV's
states. Touchdown (or water contact) is published as a SIM_EVENT and ends the run if
`sim.stop_at_touchdown`; the run ends with a RUN_END event carrying its metrics.

A controller that does not answer (lockstep: within `sim.command_timeout` of
wall time; real time: on time in none of `sim.lost_periods` control periods in a row) is lost: its
vehicle flies the failsafe of `landing.models.failsafe`, the simulator stops
waiting for it but keeps publishing its state, and the first valid command
that answers the newest of those states gives the vehicle back (CONTROLLER_LOST
and CONTROLLER_REJOINED events). The run itself goes on. RUN_END also counts
every message the simulator sent, by channel (sent.<CHANNEL>).
"""
from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

import lcm
import numpy as np

from landing import touchdown
from landing.bus import channels, rules
from landing.models import failsafe
from landing.bus.messages import (
    multirotor_command_t,
    multirotor_state_t,
    sim_event_t,
    usv_command_t,
    usv_state_t,
)
from landing.bus.run_end import RunEnd, VehicleEnd
from landing.sim import camera
from landing.sim.deadlines import Deadlines
from landing.sim.plants import Contact, Plants
from landing.sim.relay import GoalRelay
from landing.sim.tilt_sensor import TiltSensor
from landing.sim.wave_mapper import WaveMapper

US_PER_SECOND = 1_000_000  # utime is in microseconds
HOLD = failsafe.multirotor_hold()
READY_TIMEOUT = 30.0  # s (wall) for both controllers to report ready


class ControllerLost(RuntimeError):
    """A controller stopped answering; the message names it."""


@dataclass
class Vehicle:
    """What the simulator tracks about one controlled vehicle."""

    name: str
    period_ticks: int
    state_channel: str
    command_channel: str
    goal_channel: str
    relayed_goal_channel: str  # where this vehicle's controller hears its peer
    command: np.ndarray
    command_type: type
    ready: bool = False
    pending: np.ndarray | None = None  # real-time mode: arrived, applied next tick
    deadlines: Deadlines = field(default_factory=Deadlines)  # each state's period and how it was answered
    commands: int = 0
    lost: bool = False
    losses: int = 0
    hold: np.ndarray | None = None  # multirotor failsafe reference (landing.models.failsafe.HOLD_REFERENCE)
    published_utime: int = -1  # the newest state sent to the controller


class Simulator:
    def __init__(self, cfg: dict, lcm_url: str, realtime: bool):
        self.cfg = cfg
        self.realtime = realtime
        self.lc = lcm.LCM(lcm_url)
        self.plants = Plants(cfg)
        link = cfg["link"]
        self.gate = rules.Gate(cfg["area"])  # what the simulator accepts from the bus
        self.sent: Counter = Counter()  # channel -> messages published
        self.relay = GoalRelay(link["delay"], link["jitter"], link["drop_probability"], link["loss_windows"],
                               cfg["sim"]["seed"])
        self.usv_goal_offset = link["usv_goal_offset"]  # m, world x, y: the USV's navigation error
        self.tick = self.plants.tick
        self.tilt_sensor = TiltSensor(cfg["learning"]["sensor_noise"], cfg["sim"]["seed"], self.plants.attitude)
        self.wave_mapper = (WaveMapper(cfg["learning"], 1.0 / cfg["usv"]["control_rate"])
                            if cfg["wave_map"] == "learned" else None)
        self.camera = camera.Camera(cfg["camera"], cfg["sim"]["seed"]) if cfg["camera"]["enabled"] else None
        self.wet = False  # the multirotor has touched the water
        self.touched = False  # ... or the deck (once, when the run goes on after it)
        usv_ticks = round(cfg["uav"]["control_rate"] / cfg["usv"]["control_rate"])
        c = channels.channel
        self.usv = Vehicle("usv", usv_ticks, c("USV_STATE"), c("USV_COMMAND"), c("USV_GOAL"),
                           c("UAV_GOAL_RELAYED"), np.zeros(2), usv_command_t)
        self.uav = Vehicle("uav", 1, c("UAV_STATE"), c("UAV_COMMAND"), c("UAV_GOAL"),
                           c("USV_GOAL_RELAYED"), np.array(cfg["uav"]["input_reference"]), multirotor_command_t)
        self.vehicles = (self.usv, self.uav)  # service order within a tick
        # a goal published by one vehicle is relayed to where the other listens
        self._peer_relay = {self.usv.goal_channel: self.uav.relayed_goal_channel,
                            self.uav.goal_channel: self.usv.relayed_goal_channel}
        for v in self.vehicles:
            self.lc.subscribe(v.command_channel, self._on_command)
            self.lc.subscribe(v.goal_channel, self._on_goal)

    # --- message handlers -------------------------------------------------------
    def _vehicle_by_command(self, channel: str) -> Vehicle:
        return self.uav if channel == self.uav.command_channel else self.usv

    def _on_command(self, channel: str, data: bytes) -> None:
        v = self._vehicle_by_command(channel)
        msg = self.gate.accept(channel, data)
        if msg is None:
            return
        if v.lost and msg.state_utime != v.published_utime:
            # a lost controller rejoins with an answer to the newest state, not a stale one
            self.gate.rejected[channel, "stale"] += 1
            return
        answer = v.deadlines.answer(msg.state_utime)
        if answer is None:
            return  # it answers no state sent: nothing to apply
        values = np.array([msg.thrust, *msg.body_rate]) if v is self.uav else np.array(msg.propeller_speed)
        v.commands += 1
        if v.lost:
            self._rejoin(v, values)
        elif self.realtime:
            v.pending = values  # late or not, the newest plan the vehicle has
        elif answer == "on_time":
            v.command = values

    def _on_goal(self, channel: str, data: bytes) -> None:
        """A goal the gate rejects is never relayed: the relay carries only goals a controller could have sent."""
        msg = self.gate.accept(channel, data)
        if msg is not None:
            self.relay.push(msg.utime / US_PER_SECOND, self._peer_relay[channel],
                            rules.relayed_goal(channel, msg, data, self.usv_goal_offset))

    def _on_status(self, channel: str, data: bytes) -> None:
        if self.gate.accept(channel, data) is not None:
            (self.uav if channel == channels.channel("UAV_STATUS") else self.usv).ready = True

    # --- messages out -----------------------------------------------------------
    def _publish_state(self, v: Vehicle, utime: int) -> None:
        p = self.plants
        if v is self.uav:
            msg = multirotor_state_t()
            msg.position, msg.velocity, msg.quaternion = list(p.uav[0:3]), list(p.uav[3:6]), list(p.uav[6:10])
        else:
            msg = usv_state_t()
            msg.eta, msg.nu, msg.propeller_speed = list(p.usv[0:6]), list(p.usv[6:12]), list(p.usv[12:14])
            msg.deck_height = p.deck
            msg.measured_attitude = list(self.tilt_sensor.measure(p.usv[0:6], p.t))
            if self.wave_mapper is not None:
                self.wave_mapper.on_usv_state(self._publish, p.usv[0:6], msg.measured_attitude, p.t)
        msg.utime = utime
        v.published_utime = utime
        self.gate.sent(v.state_channel, utime)
        self._publish(v.state_channel, msg.encode())

    def _publish_detections(self, utime: int) -> None:
        """What the multirotor's camera saw of the pad (the deck's centre, its hull's attitude), due now."""
        p = self.plants
        eta = p.usv[0:6]

        def pad():
            return np.array([*p.usv_world_xy(p.usv), p.deck]), camera.pad_rotation(eta, p.attitude(eta, p.t))

        for msg in self.camera.step(utime / US_PER_SECOND, p.uav, pad):
            self._publish(channels.channel("DECK_DETECTION"), msg.encode())

    def _publish(self, channel: str, data: bytes) -> None:
        self.sent[channel] += 1
        self.lc.publish(channel, data)

    def _publish_event(self, kind: int, description: str, contact: Contact | None = None, values=None) -> None:
        msg = sim_event_t()
        msg.utime = round(self.plants.t * US_PER_SECOND)
        msg.kind = kind
        msg.description = description
        if contact is not None:
            msg.position, msg.f_w, msg.v_rel = list(contact.position), contact.f_w, list(contact.v_rel)
        values = values or {}
        msg.n_values = len(values)
        msg.value_names = list(values)
        msg.values = [float(x) for x in values.values()]
        self._publish(channels.channel("SIM_EVENT"), msg.encode())

    # --- lost controllers ---------------------------------------------------------
    def _lose(self, v: Vehicle, why: str) -> None:
        v.lost = True
        v.deadlines.close()
        v.losses += 1
        if v is self.uav:
            p = self.plants.uav[0:3]
            crest = self.plants.deck_offset + self.plants.water.crest(p[0], p[1])
            v.hold = np.array(failsafe.hold_reference(p, crest, self.cfg["failsafe"]["height"],
                                                      self.cfg["uav"]["speed_bounds"][2]))
        self._publish_event(sim_event_t.CONTROLLER_LOST, f"{v.name}_mpc lost at t = {self.plants.t:.3f} s: {why}",
                            values={"vehicle": rules.SENDERS[v.name.upper()]})
        self._apply_failsafe(v)

    def _rejoin(self, v: Vehicle, command: np.ndarray) -> None:
        v.lost, v.hold = False, None
        v.command = command
        self._publish_event(sim_event_t.CONTROLLER_REJOINED, f"{v.name}_mpc rejoined at t = {self.plants.t:.3f} s",
                            values={"vehicle": rules.SENDERS[v.name.upper()]})

    def _apply_failsafe(self, v: Vehicle) -> None:
        if v is self.usv:
            v.command = np.array(failsafe.USV_STOP)
            return
        u = self.cfg["uav"]
        # the autopilot's own rate limit: it may roll and yaw although the planar MPC does not
        rate = max(u["body_rate_bounds"])
        command = np.ravel(HOLD(self.plants.uav, v.hold))
        v.command = np.clip(command, [u["thrust_bounds"][0], -rate, -rate, -rate], [u["thrust_bounds"][1], rate, rate, rate])

    # --- the run ----------------------------------------------------------------
    def _wait_ready(self) -> None:
        """Wait for both controllers' READY heartbeat; statuses are not read after that."""
        subs = [self.lc.subscribe(channels.channel(c), self._on_status) for c in ("UAV_STATUS", "USV_STATUS")]
        deadline = time.monotonic() + READY_TIMEOUT
        while not all(v.ready for v in self.vehicles):
            if time.monotonic() > deadline:
                missing = [v.name for v in self.vehicles if not v.ready]
                raise ControllerLost(f"controller(s) {', '.join(missing)} did not report ready in {READY_TIMEOUT} s")
            self.lc.handle_timeout(50)
        for sub in subs:
            self.lc.unsubscribe(sub)

    def _await_command(self, v: Vehicle) -> None:
        timeout = self.cfg["sim"]["command_timeout"]
        deadline = time.monotonic() + timeout
        while (awaited := v.deadlines.awaiting) is not None:
            if time.monotonic() > deadline:
                # what came while this process was not running counts: on a loaded machine it may be
                # the simulator that was starved, with the answer waiting in its socket
                while v.deadlines.awaiting is not None and self.lc.handle_timeout(0) > 0:
                    pass
                if v.deadlines.awaiting is not None:
                    self._lose(v, f"no command for the state of t = {awaited / US_PER_SECOND:.3f} s within "
                                  f"{timeout} s")
                return
            self.lc.handle_timeout(100)

    def _service(self, v: Vehicle, utime: int) -> None:
        for data in self.relay.due(utime / US_PER_SECOND, v.relayed_goal_channel):
            self._publish(v.relayed_goal_channel, data)
        v.deadlines.close()
        missed = v.deadlines.missed_in_a_row
        if self.realtime and not v.lost and missed >= self.cfg["sim"]["lost_periods"]:
            self._lose(v, f"no command on time for {missed} control periods")
        v.deadlines.open(utime)  # lost or not: the controller may answer it (and so rejoin)
        if v is self.uav and self.camera is not None:
            self._publish_detections(utime)
        self._publish_state(v, utime)
        if not self.realtime and not v.lost:
            self._await_command(v)

    def _drain_until(self, wall_deadline: float) -> None:
        while (left := wall_deadline - time.monotonic()) > 0:
            self.lc.handle_timeout(max(1, int(left * 1000)))

    def run(self) -> dict:
        """Simulate to the end; returns the record also sent in RUN_END."""
        self._wait_ready()
        ticks = round(self.cfg["sim"]["duration"] / self.tick)
        wall_start = time.monotonic()
        contact = None
        for i in range(ticks):
            utime = round(i * self.tick * US_PER_SECOND)
            for v in self.vehicles:
                if i % v.period_ticks == 0:
                    self._service(v, utime)
            if self.realtime:
                self._drain_until(wall_start + (i + 1) * self.tick)
                for v in self.vehicles:
                    if v.pending is not None:
                        v.command, v.pending = v.pending, None
            if not self.realtime and any(v.lost for v in self.vehicles):
                # lockstep cannot wait for a lost controller: go at the wall clock's pace, so that
                # the time it takes to come back (a restart, a resumed process) passes here too
                self._drain_until(time.monotonic() + self.tick)
            for v in self.vehicles:
                if v.lost:
                    self._apply_failsafe(v)
            contact = self.plants.advance(self.uav.command, self.usv.command, stop_at_water=not self.wet,
                                          stop_at_deck=not self.touched)
            if contact is not None and contact.kind == "water":
                # The paper's A_W is a tilt model steeper than any real sea: the
                # crests are reported (once), not simulated as a crash.
                self.wet = True
                self._publish_event(sim_event_t.WATER_CONTACT, f"water contact at t = {contact.t:.3f} s", contact)
            elif contact is not None:
                # reported once: a run that goes on after it does not hold the multirotor on the
                # deck (every later tick would otherwise stop at its first substep)
                self.touched = True
                x, y = self.plants.usv_world_xy(self.plants.usv)
                measured = dict(zip(touchdown.CONTACT_METRICS, (self.plants.water.mean_f_w(x, y),
                                                                contact.deck_v_z, contact.deck_tilt,
                                                                contact.edge_margin)))
                self._publish_event(sim_event_t.TOUCHDOWN, f"touchdown at t = {contact.t:.3f} s", contact, measured)
                if self.cfg["sim"]["stop_at_touchdown"]:
                    break
        vehicles = {v.name: VehicleEnd(**v.deadlines.metrics(), losses=v.losses, commands=v.commands)
                    for v in self.vehicles}
        sent = self.sent + Counter({channels.channel("SIM_EVENT"): 1})  # RUN_END counts itself
        end = RunEnd(sim_time=self.plants.t, wall_time=time.monotonic() - wall_start, realtime=self.realtime,
                     **vehicles, link=self.relay.metrics(), sent=dict(sorted(sent.items())),
                     rejected=rules.counts(self.gate.rejected),
                     **(self.wave_mapper.metrics() if self.wave_mapper is not None else {}))
        self._publish_event(sim_event_t.RUN_END, "run complete", values=end.values())
        return end
