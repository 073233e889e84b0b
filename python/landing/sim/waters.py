"""The water the plants float on, as the scenario's `wave_model` names it.

Each water gives the plants what differs between the paper's wave and a real sea:
the USV's trajectory over a tick, the deck's height, the surface under the
multirotor, and the hull's attitude as its IMU reads it. The deck's height is
made in two parts: `at_hull` (CasADi, evaluated in the plants' tick function at
every substep) and `deck` (NumPy, from the USV's state and that value), so that
the paper's deck keeps its arithmetic to the bit. The CasADi functions all take
the paper's wave vector `w` (landing.models.wave.params), which only the
paper's water reads, so that one tick function serves both.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from landing.models import otter, otter_waves, wave
from landing.models.integrators import rk4, substep_function
from landing.models.sea import Sea, expected_tilt
from landing.sim.tilt_sensor import TRUE_ATTITUDE


def _tick_symbols():
    """The arguments of `usv_tick`: the USV's state, its propeller command and the tick's start time."""
    return ca.MX.sym("usv", otter.NX), ca.MX.sym("n_cmd", otter.NU), ca.MX.sym("t0")


def _deck_symbols():
    """The arguments of `at_hull`: the USV's state, the time (s) and the paper's wave vector."""
    return ca.SX.sym("usv", otter.NX), ca.SX.sym("t"), ca.SX.sym("wave", len(wave.WAVE_PARAM_NAMES))


def current(cfg: dict) -> tuple[float, float] | None:
    """The scenario's current (north, east; m/s) for otter.full_dynamics; None if there is none."""
    c = cfg["current"]
    if c["speed"] == 0:
        return None
    direction = np.radians(c["direction"])  # from world +x (north) towards +y (west)
    return c["speed"] * float(np.cos(direction)), -c["speed"] * float(np.sin(direction))


class PaperWater:
    """The paper's A_W: the hull never feels it. The deck rides it kinematically (deck height =
    offset - the hull's heave + A_W at the hull) and the IMU reads the hull's attitude tilted by
    wave.hull_tilt (landing.sim.tilt_sensor.TRUE_ATTITUDE)."""

    F_W_UNIT = "m^2/s^2"  # f_W: the heave rate squared

    def __init__(self, cfg: dict):
        self.current = current(cfg)
        self.params = np.array(wave.params(cfg))
        self.offset = cfg["usv"]["deck_height"]
        usv, t, w = _deck_symbols()
        self.at_hull = ca.Function("wave_at_hull", [usv, t, w], [wave.elevation(*otter.world_xy(usv[0], usv[1]), t, w)])
        self.elevation = wave.ELEVATION

    def deck(self, usv: np.ndarray, at_hull):
        """World z of the deck (m, per column of usv): offset - the hull's heave + A_W at the hull."""
        return self.offset - usv[2] + at_hull

    def usv_tick(self, step: float, substeps: int) -> ca.Function:
        """(usv, n_cmd, t0) -> the USV's state after each substep."""
        tick = substep_function(otter.full_dynamics(current=self.current), "usv", step, substeps)
        usv, usv_u, t0 = _tick_symbols()
        return ca.Function("usv_tick", [usv, usv_u, t0], [tick(usv, usv_u)])

    def attitude(self, eta: np.ndarray, t: float) -> np.ndarray:
        """[roll, pitch] (rad) the IMU reads, noise-free."""
        return np.ravel(TRUE_ATTITUDE(eta, t, self.params))

    def f_w(self, x: float, y: float, t: float) -> float:
        """The paper's f_W (m^2/s^2) at (x, y) and t."""
        return float(wave.WAVE_MAP(x, y, t, self.params))

    def mean_f_w(self, x: float, y: float) -> float:
        """f_W at (x, y) over one of its periods."""
        return wave.mean_wave_map(x, y, self.params)

    def expected_tilt(self, x: float, y: float, heading: float = 0.0) -> float:
        """E[phi^2] (rad^2) the IMU measures at (x, y) in the long run, noise aside: the wave's tilt
        (f_W over a period, by the paper's tilt proxy) on the hull's trim under its payload,
        whatever the hull's heading (rad)."""
        del heading
        trim = otter.MATRICES.trim
        return self.mean_f_w(x, y) + trim[1] ** 2 + trim[2] ** 2

    def crest(self, x: float, y: float) -> float:
        """How high (m) the water rises above still water at (x, y): A_W's amplitude there."""
        return float(wave.heave_amplitude(x, y, self.params))


class SeaWater:
    """A sea (landing.models.sea) that the hull feels (landing.models.otter_waves), with the deck
    the landing pad on the hull. The pad is the deck's centre, `deck_height` (m) above CO (the
    touchdown's L x B footprint is centred on CO), so its height follows the hull's heave, roll
    and pitch, and the IMU reads the hull's own roll and pitch."""

    F_W_UNIT = "rad^2"  # f_W: the hull's expected squared tilt

    def __init__(self, sea: Sea, deck_height: float, water_current: tuple[float, float] | None = None):
        self.sea = sea
        self.current = water_current
        self.tilt_block = sea.tilt_block(otter.PARAMS.L, otter.PARAMS.B)
        self.surface = sea.casadi_surface()
        usv, t, w = _deck_symbols()
        pad = ca.DM([0, 0, -deck_height])  # body axes, from CO
        pad_down = otter.rotation(usv[3], usv[4], usv[5])[2, :] @ pad  # NED
        self.at_hull = ca.Function("pad_height", [usv, t, w], [-(usv[2] + pad_down)])
        x, y = ca.SX.sym("x"), ca.SX.sym("y")
        self.elevation = ca.Function("sea_elevation", [x, y, t, w], [self.surface(x, y, t)[0]])

    def usv_tick(self, step: float, substeps: int) -> ca.Function:
        """(usv, n_cmd, t0) -> the USV's state after each substep, under the sea's load.

        The load is sampled once per substep, at its middle time and the hull's pose at its
        start: the four samples RK4 would take cost four times as much, and within a substep
        (sim.step, 2 ms) the hull moves the points by millimetres against waves of metres. Its
        components' transfer over the waterplane (otter_waves.component_transfer) is made at
        the tick's start: over a tick (20 ms) the hull turns by a hundredth of a radian at most
        (usv.yaw_rate_bound), which moves the points by a centimetre."""
        transfer, load = otter_waves.component_transfer(self.sea), otter_waves.spectral_load(self.sea)
        f = otter_waves.loaded_dynamics(self.current)
        x, u, t = ca.SX.sym("x", otter.NX), ca.SX.sym("u", otter.NU), ca.SX.sym("t")
        c = ca.SX.sym("transfer", transfer.size1_out(0))
        held = ca.vertcat(u, load(x[0:6], t + step / 2, c))
        one = ca.Function("usv_sea_step", [ca.vertcat(x, t), ca.vertcat(u, c)],
                          [ca.vertcat(rk4(f, x, held, step), t + step)])
        tick = one.mapaccum("usv_sea_tick", substeps)
        usv, usv_u, t0 = _tick_symbols()
        held_over_tick = ca.vertcat(usv_u, transfer(usv[0:6]))
        return ca.Function("usv_tick", [usv, usv_u, t0], [tick(ca.vertcat(usv, t0), held_over_tick)[:otter.NX, :]])

    @staticmethod
    def deck(usv: np.ndarray, at_hull):
        """World z of the deck (m): the pad's height, which the tick has already made."""
        del usv
        return at_hull

    @staticmethod
    def attitude(eta: np.ndarray, t: float) -> np.ndarray:
        """[roll, pitch] (rad) the IMU reads, noise-free: the hull's own (zyx Euler)."""
        del t
        return np.array(eta[3:5], dtype=float)

    def f_w(self, x: float, y: float, t: float) -> float:
        """f_W as the OCPs know it on this sea (rad^2): the hull's expected squared tilt at (x, y)
        (landing.ocp.definition.expected_sea_tilt), the same at every t."""
        del t, y  # the shelter varies along x only
        return float(expected_tilt(x, self.tilt_block))

    def mean_f_w(self, x: float, y: float) -> float:
        return self.f_w(x, y, 0.0)

    def expected_tilt(self, x: float, y: float, heading: float = 0.0) -> float:
        """E[phi^2] (rad^2) the IMU measures at (x, y) in the long run, noise aside, the hull heading
        `heading` (rad, NED): the hull's true expected squared tilt (otter_waves.expected_tilt)."""
        north, east = otter.ned_xy(x, y)
        return otter_waves.expected_tilt(self.sea, [north, east, 0.0, 0.0, 0.0, heading])

    def crest(self, x: float, y: float) -> float:
        """How high (m) the water rises above still water at (x, y): the local Hs, which a
        Rayleigh sea's crests exceed once in some 3000 waves (exp(-8))."""
        return float(self.sea.local_hs(x, y))


def water(cfg: dict) -> PaperWater | SeaWater:
    """The water of a resolved scenario."""
    if cfg["wave_model"] == "sea":
        return SeaWater(Sea.from_config(cfg), cfg["usv"]["deck_height"], current(cfg))
    return PaperWater(cfg)
