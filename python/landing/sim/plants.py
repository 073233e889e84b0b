"""Both simulated plants, integrated together one simulator tick at a time.

The multirotor follows eq. (3); the Otter is simulated in 6 DOF (Fossen's
model) and its deck rides the wave: deck height = deck offset - z_NED (the
hull's own heave) + A_W at the hull. Commands are held over the tick (zero-order
hold); the integrator is RK4 at `sim.step` and every substep's state is kept so
contact with the deck is detected at that resolution.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing import wave
from landing.models import multirotor, otter
from landing.models.integrators import rk4


def wave_params(cfg: dict) -> np.ndarray:
    w = cfg["wave"]
    return np.array([w["calm_x"], w["amplitude_slope"], w["omega"], w["wavenumber"]])


def _substep_function(f: ca.Function, name: str, step: float, substeps: int) -> ca.Function:
    """x_{k+1} = RK4 step, accumulated: returns the state after each of `substeps` steps."""
    x, u = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", f.size1_in(1))
    one = ca.Function(name + "_step", [x, u], [rk4(f, x, u, step)])
    return one.mapaccum(name + "_tick", substeps)


@dataclass
class Contact:
    """What the multirotor touched during a tick, and where."""

    kind: str  # "deck" or "water"
    t: float  # s
    position: np.ndarray  # m, world
    v_rel: np.ndarray  # m/s, multirotor minus deck (world)
    f_w: float  # wave map at the USV at that time, m^2/s^2


class Plants:
    def __init__(self, cfg: dict):
        self.step = cfg["sim"]["step"]
        self.tick = 1.0 / cfg["uav"]["control_rate"]
        self.substeps = round(self.tick / self.step)
        self.wave = wave_params(cfg)
        self.deck_offset = cfg["usv"]["deck_height"]
        self.touchdown_height = cfg["sim"]["touchdown_height"]
        self._uav_tick = _substep_function(multirotor.dynamics(), "uav", self.step, self.substeps)
        self._usv_tick = _substep_function(otter.full_dynamics(), "usv", self.step, self.substeps)
        u = cfg["uav"]
        self.uav = np.array([*u["initial_position"], *u["initial_velocity"], *u["initial_attitude"]])
        self.usv = np.zeros(otter.NX)
        self.usv[0:6] = cfg["usv"]["initial_eta"]
        self.t = 0.0

    def deck_height(self, usv: np.ndarray, t: float) -> float:
        """World z of the deck (m): offset above the hull, hull heave, wave elevation."""
        x, y = usv[0], -usv[1]
        return self.deck_offset - usv[2] + float(wave.ELEVATION(x, y, t, self.wave))

    def usv_world_xy(self, usv: np.ndarray) -> np.ndarray:
        return np.array([usv[0], -usv[1]])

    def f_w(self, usv: np.ndarray, t: float) -> float:
        x, y = self.usv_world_xy(usv)
        return float(wave.WAVE_MAP(x, y, t, self.wave))

    def _on_deck(self, uav: np.ndarray, usv: np.ndarray) -> bool:
        """Is the multirotor above the deck's footprint (body-frame box L x B)?"""
        dn, de = uav[0] - usv[0], -uav[1] - usv[1]  # NED offsets
        psi = usv[5]
        forward = np.cos(psi) * dn + np.sin(psi) * de
        starboard = -np.sin(psi) * dn + np.cos(psi) * de
        return abs(forward) <= otter.PARAMS.L / 2 and abs(starboard) <= otter.PARAMS.B / 2

    def advance(self, uav_input: np.ndarray, usv_input: np.ndarray, stop_at_water: bool = True) -> Contact | None:
        """Integrate one tick; stop at (and report) the first deck contact, and
        at the first water contact if `stop_at_water`."""
        uav_traj = np.array(self._uav_tick(self.uav, uav_input))
        usv_traj = np.array(self._usv_tick(self.usv, usv_input))
        prev_deck = self.deck_height(self.usv, self.t)
        for k in range(self.substeps):
            t = self.t + (k + 1) * self.step
            uav, usv = uav_traj[:, k], usv_traj[:, k]
            deck = self.deck_height(usv, t)
            contact = None
            if self._on_deck(uav, usv):  # the deck shields the water beneath it
                if uav[2] - deck <= self.touchdown_height:
                    contact = "deck"
            elif stop_at_water and uav[2] <= float(wave.ELEVATION(uav[0], uav[1], t, self.wave)):
                contact = "water"
            if contact:
                self._set(uav, usv, t)
                v_deck = np.array([*self._usv_world_velocity(usv), (deck - prev_deck) / self.step])
                return Contact(contact, t, uav[0:3].copy(), uav[3:6] - v_deck, self.f_w(usv, t))
            prev_deck = deck
        self._set(uav_traj[:, -1], usv_traj[:, -1], self.t + self.tick)
        return None

    def _set(self, uav: np.ndarray, usv: np.ndarray, t: float) -> None:
        uav = uav.copy()
        uav[6:10] /= np.linalg.norm(uav[6:10])  # keep the quaternion on the unit sphere
        self.uav, self.usv, self.t = uav, usv.copy(), t

    @staticmethod
    def _usv_world_velocity(usv: np.ndarray) -> np.ndarray:
        psi, u, v = usv[5], usv[6], usv[7]
        north, east = np.cos(psi) * u - np.sin(psi) * v, np.sin(psi) * u + np.cos(psi) * v
        return np.array([north, -east])
