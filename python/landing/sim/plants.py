"""Both simulated plants, integrated together one simulator tick at a time.

The multirotor follows eq. (3); the Otter is simulated in 6 DOF (Fossen's
model) on the scenario's water (landing.sim.waters): on the paper's wave its
deck rides A_W (deck height = deck offset - z_NED, the hull's own heave, + A_W
at the hull); on a sea the hull feels the waves and the deck is the pad on the
hull. Commands are held over the tick (zero-order hold); the integrator is RK4
at `sim.step` and every substep's state is kept so contact with the deck is
detected at that resolution. A contact is measured, not judged
(landing.touchdown judges it against the scenario's limits).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing.models import wave
from landing.models import multirotor, otter, wind
from landing.models.integrators import substep_function
from landing.sim import waters


def _multirotor_dynamics(cfg: dict) -> ca.Function:
    """Eq. (3) in still air (drag 0: the paper's plant), else with the wind's drag, (x, [u; w])."""
    drag = cfg["wind"]["drag"]
    return wind.dynamics_in_wind(drag) if drag > 0 else multirotor.dynamics()


def _tick_function(multirotor_dynamics: ca.Function, water, step: float, substeps: int) -> ca.Function:
    """One tick of both plants in one call and one output matrix (a call from
    Python, and each output's conversion to NumPy, cost more than the
    arithmetic): per substep (column), the multirotor's state, the USV's state,
    what the deck's height is made of (the water's at_hull) and the water's height
    under the multirotor at that substep's time."""
    uav_tick = substep_function(multirotor_dynamics, "uav", step, substeps)
    usv_tick = water.usv_tick(step, substeps)
    uav, uav_u = ca.MX.sym("uav", uav_tick.size1_in(0)), ca.MX.sym("uav_u", uav_tick.size1_in(1))
    usv, usv_u = ca.MX.sym("usv", otter.NX), ca.MX.sym("usv_u", otter.NU)
    t0, w = ca.MX.sym("t0"), ca.MX.sym("wave", len(wave.WAVE_PARAM_NAMES))
    times = t0 + step * ca.DM(range(1, substeps + 1)).T
    uav_traj, usv_traj = uav_tick(uav, uav_u), usv_tick(usv, usv_u, t0)
    at_hull = water.at_hull.map(substeps)(usv_traj, times, w)
    under_uav = water.elevation.map(substeps)(uav_traj[0, :], uav_traj[1, :], times, w)
    out = ca.vertcat(uav_traj, usv_traj, at_hull, under_uav)
    tick = ca.Function("plants_tick", [uav, uav_u, usv, usv_u, t0, w], [out])
    return tick.expand()  # SX evaluates faster than MX, with the same result


@dataclass
class Contact:
    """What the multirotor touched during a tick, and where."""

    kind: str  # "deck" or "water"
    t: float  # s
    position: np.ndarray  # m, world
    v_rel: np.ndarray  # m/s, multirotor minus deck (world)
    f_w: float  # wave map at the USV at that time, m^2/s^2
    deck_v_z: float  # m/s, the deck's vertical velocity (world, up)
    deck_tilt: float  # deg, the hull's tilt: arccos(cos roll cos pitch) of the attitude its IMU reads
    edge_margin: float  # m, how far inside the deck's edge the multirotor is (< 0: beside the deck)


class Plants:
    def __init__(self, cfg: dict):
        self.step = cfg["sim"]["step"]
        self.tick = 1.0 / cfg["uav"]["control_rate"]
        self.substeps = round(self.tick / self.step)
        self.water = waters.water(cfg)
        self.wave = np.array(wave.params(cfg))
        self.deck_offset = cfg["usv"]["deck_height"]
        self.touchdown_height = cfg["sim"]["touchdown_height"]
        self._tick = _tick_function(_multirotor_dynamics(cfg), self.water, self.step, self.substeps)
        # the wind on the multirotor, a gust sample a tick (none in still air)
        air = cfg["wind"]["drag"] > 0
        self.gusts = wind.Gusts(wind.Wind.from_config(cfg), self.tick, cfg["sim"]["seed"]) if air else None
        u = cfg["uav"]
        self.uav = np.array([*u["initial_position"], *u["initial_velocity"], *u["initial_attitude"]])
        self.usv = np.zeros(otter.NX)
        self.usv[0:6] = cfg["usv"]["initial_eta"]
        self.t = 0.0
        self.deck = self.deck_height(self.usv, self.t)  # m, world z of the deck now

    def deck_height(self, usv: np.ndarray, t: float) -> float:
        """World z of the deck (m), as the water has it (landing.sim.waters)."""
        return float(self.water.deck(usv, float(self.water.at_hull(usv, t, self.wave))))

    def usv_world_xy(self, usv: np.ndarray) -> np.ndarray:
        return np.array(otter.world_xy(usv[0], usv[1]))

    def f_w(self, usv: np.ndarray, t: float) -> float:
        """f_W (the water's: m^2/s^2 on the paper's wave, rad^2 on a sea) at the USV at t."""
        x, y = self.usv_world_xy(usv)
        return self.water.f_w(x, y, t)

    @staticmethod
    def edge_margin(uav: np.ndarray, usv: np.ndarray) -> np.ndarray:
        """How far (m) the multirotor is inside the deck's footprint (body-frame box L x B),
        from its nearest edge; negative beside it. Per column."""
        north, east = otter.ned_xy(uav[0], uav[1])
        dn, de = north - usv[0], east - usv[1]  # NED offsets
        psi = usv[5]
        forward = np.cos(psi) * dn + np.sin(psi) * de
        starboard = -np.sin(psi) * dn + np.cos(psi) * de
        return np.minimum(otter.PARAMS.L / 2 - np.abs(forward), otter.PARAMS.B / 2 - np.abs(starboard))

    def attitude(self, eta: np.ndarray, t: float) -> np.ndarray:
        """[roll, pitch] (rad) of the hull at t as its IMU reads it, noise-free."""
        return self.water.attitude(eta, t)

    def deck_tilt(self, usv: np.ndarray, t: float) -> float:
        """The hull's tilt (deg) at t: of the attitude its IMU reads, noise-free."""
        roll, pitch = self.attitude(usv[0:6], t)
        return float(np.degrees(np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1.0, 1.0))))

    def advance(self, uav_input: np.ndarray, usv_input: np.ndarray, stop_at_water: bool = True,
                stop_at_deck: bool = True) -> Contact | None:
        """Integrate one tick; stop at (and report) the first deck contact if `stop_at_deck`,
        and the first water contact if `stop_at_water`."""
        held = uav_input if self.gusts is None else np.concatenate([uav_input, self.gusts.next()])
        out = self._tick(self.uav, held, self.usv, usv_input, self.t, self.wave).full()
        nu, ns = self.uav.size, self.usv.size
        uav_traj, usv_traj, at_hull, under_uav = out[:nu], out[nu:nu + ns], out[nu + ns], out[nu + ns + 1]
        times = self.t + self.step * np.arange(1, self.substeps + 1)
        deck = self.water.deck(usv_traj, at_hull)
        margin = self.edge_margin(uav_traj, usv_traj)
        on_deck = margin >= 0  # the deck shields the water beneath it
        hits_deck = on_deck & (uav_traj[2] - deck <= self.touchdown_height) & stop_at_deck
        hits_water = ~on_deck & (uav_traj[2] <= under_uav) & stop_at_water
        contacts = np.flatnonzero(hits_deck | hits_water)
        if not contacts.size:
            self._set(uav_traj[:, -1], usv_traj[:, -1], self.t + self.tick, deck[-1])
            return None
        k = contacts[0]
        uav, usv, t = uav_traj[:, k], usv_traj[:, k], times[k]
        prev_deck = deck[k - 1] if k else self.deck
        self._set(uav, usv, t, deck[k])
        v_deck = np.array([*self._usv_world_velocity(usv), (deck[k] - prev_deck) / self.step])
        kind = "deck" if hits_deck[k] else "water"
        return Contact(kind, t, uav[0:3].copy(), uav[3:6] - v_deck, self.f_w(usv, t), float(v_deck[2]),
                       self.deck_tilt(usv, t), float(margin[k]))

    def _set(self, uav: np.ndarray, usv: np.ndarray, t: float, deck: float) -> None:
        uav = uav.copy()
        uav[6:10] /= np.linalg.norm(uav[6:10])  # keep the quaternion on the unit sphere
        self.uav, self.usv, self.t, self.deck = uav, usv.copy(), t, float(deck)

    @staticmethod
    def _usv_world_velocity(usv: np.ndarray) -> np.ndarray:
        psi, u, v = usv[5], usv[6], usv[7]
        north, east = np.cos(psi) * u - np.sin(psi) * v, np.sin(psi) * u + np.cos(psi) * v
        return np.array([north, -east])
