"""An irregular directional sea: JONSWAP spectrum, cos-2s spreading, sheltered water.

    eta(x, y, t) = s(x) * sum_i a_i cos(k_i (x cos th_i + y sin th_i) - omega_i t + phi_i)

Deep water (omega^2 = g k). The M components split the spectrum's energy into M
equal bins, each frequency drawn at random within its bin (so the record never
repeats), each direction drawn from D(theta), each phase uniform; all from one
seeded generator. The shelter field s(x) = local Hs / Hs dips to calm_hs / hs on
the line x = calm_x and rises to 1 in open water, like the paper's A_W whose
amplitude grows away from its calm line (landing.models.wave).

Frame: the simulator's world, x north, y west, z up (m). A direction th is where
the waves travel towards, counter-clockwise from +x: 0 deg towards +x (north),
90 deg towards +y (west). The USV's NED y is the world's -y.

The numpy methods and the CasADi function share one formula (`_surface`), written
over a small backend of elementary functions.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import casadi as ca
import numpy as np

GRAVITY = 9.81  # m/s^2, as the vehicle models
STREAM = 2  # this sea's random stream under the run's seed (tilt sensor: 1; the relay: the bare seed)
SIGMA_BELOW, SIGMA_ABOVE = 0.07, 0.09  # JONSWAP peak widths below and above the peak frequency
CUTOFF = 3.0  # highest component frequency / peak frequency: the shorter waves hold 0.6-1.5 % of the
#               energy (gamma 10-1) and are shorter than the Otter's 2 m hull at Tp = 3.5 s; the
#               components carry their energy, so the sea's Hs is the one asked
_GRID = 20001  # points of the quadratures and inverse CDFs


def _peak_shape(nu: np.ndarray, gamma: float) -> np.ndarray:
    """JONSWAP over nu = omega / omega_p, before normalisation: 5 nu^-5 exp(-5/4 nu^-4) gamma^r.
    Its gamma = 1 case (Pierson-Moskowitz) integrates to 1 over (0, inf)."""
    nu = np.asarray(nu, dtype=float)
    sigma = np.where(nu <= 1.0, SIGMA_BELOW, SIGMA_ABOVE)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        pm = np.where(nu > 0, 5.0 * nu**-5.0 * np.exp(-1.25 * nu**-4.0), 0.0)
    return pm * gamma ** np.exp(-((nu - 1.0) ** 2) / (2.0 * sigma**2))


def _peak_normaliser(gamma: float) -> float:
    """Integral of _peak_shape over (0, inf): 1 plus the peak's excess, which gamma^r - 1
    confines to 0.5 < nu < 2 (it is below 1e-17 beyond)."""
    nu = np.linspace(0.5, 2.0, _GRID)
    excess = _peak_shape(nu, gamma) - _peak_shape(nu, 1.0)
    return 1.0 + float(np.trapezoid(excess, nu))


def jonswap(omega, hs: float, tp: float, gamma: float):
    """JONSWAP S(omega) (m^2 s/rad) at omega (rad/s), normalised so that 4 sqrt(m0) = hs;
    gamma = 1 is Pierson-Moskowitz."""
    omega_p = 2.0 * math.pi / tp
    m0 = hs**2 / 16.0
    return m0 / omega_p * _peak_shape(np.asarray(omega, dtype=float) / omega_p, gamma) / _peak_normaliser(gamma)


def spreading(theta, mean: float, s: float):
    """cos-2s directional spreading D(theta) (1/rad), theta and mean in rad; it integrates to 1."""
    scale = math.exp(math.lgamma(s + 1.0) - math.lgamma(s + 0.5)) / (2.0 * math.sqrt(math.pi))
    return scale * np.abs(np.cos((np.asarray(theta, dtype=float) - mean) / 2.0)) ** (2.0 * s)


def _inverse_cdf(density: np.ndarray, grid: np.ndarray, quantiles: np.ndarray) -> np.ndarray:
    """Points of `grid` at the given quantiles of `density` (trapezoid CDF, linear interpolation)."""
    cdf = np.concatenate(([0.0], np.cumsum((density[1:] + density[:-1]) / 2.0 * np.diff(grid))))
    return np.interp(quantiles * cdf[-1], cdf, grid)


def shelter(x, calm_x, calm_ratio, calm_width, exp=np.exp):
    """s = local Hs / hs and ds/dx at x: a Gaussian dip to calm_ratio on the calm line.
    Written once for the plant's sea and for what the OCPs know of it (`exp`: numpy's or CasADi's)."""
    d = (x - calm_x) / calm_width
    dip = (1.0 - calm_ratio) * exp(-d * d)
    return 1.0 - dip, dip * 2.0 * d / calm_width


def expected_tilt(x, block, exp=np.exp):
    """E[tilt^2] (rad^2) of the hull at world x from a tilt block (Sea.tilt_block): the open
    water's times the shelter field squared. What the OCPs know of the sea (`exp`: CasADi's),
    and what the plant reports as f_W (numpy's)."""
    ratio, _ = shelter(x, block[1], block[2], block[3], exp)
    return block[0] * ratio**2


_NUMPY = SimpleNamespace(cos=np.cos, sin=np.sin, exp=np.exp, const=np.asarray,
                         along=lambda v: np.asarray(v, dtype=float)[..., None],  # a trailing component axis
                         total=lambda v: np.sum(v, axis=-1))
_CASADI = SimpleNamespace(cos=ca.cos, sin=ca.sin, exp=ca.exp, const=ca.DM,
                          along=lambda v: v,  # a scalar times a column of components
                          total=ca.sum1)


@dataclass(frozen=True, eq=False)
class Sea:
    """One realisation of the sea: its M components and its shelter field."""

    hs: float  # m, significant height in open water (4 sqrt(m0))
    tp: float  # s, peak period
    amplitude: np.ndarray  # m, a_i (open water)
    omega: np.ndarray  # rad/s
    k: np.ndarray  # rad/m, omega^2 / g
    direction: np.ndarray  # rad, towards which each component travels, from +x towards +y
    phase: np.ndarray  # rad
    calm_x: float  # m, x of the calm line
    calm_ratio: float  # -, local Hs / hs on the calm line
    calm_width: float  # m, e-folding distance of the shelter from the calm line

    def __post_init__(self):
        for name in ("amplitude", "omega", "k", "direction", "phase"):
            values = np.array(getattr(self, name), dtype=float)
            values.flags.writeable = False  # frozen means frozen
            object.__setattr__(self, name, values)

    @classmethod
    def generate(cls, *, hs: float, tp: float, gamma: float, direction: float, spreading_s: float,
                 components: int, seed: int, calm_x: float, calm_hs: float, calm_width: float) -> Sea:
        """A sea of the given spectrum (direction in rad) drawn from generator [seed, STREAM]."""
        rng = np.random.default_rng([seed, STREAM])
        nu = np.linspace(0.0, CUTOFF, _GRID)
        bins = (np.arange(components) + rng.random(components)) / components
        omega = 2.0 * math.pi / tp * _inverse_cdf(_peak_shape(nu, gamma), nu, bins)
        theta = np.linspace(direction - math.pi, direction + math.pi, _GRID)
        headings = _inverse_cdf(spreading(theta, direction, spreading_s), theta, rng.random(components))
        return cls(hs=hs, tp=tp, amplitude=np.full(components, math.sqrt(2.0 * hs**2 / 16.0 / components)),
                   omega=omega, k=omega**2 / GRAVITY, direction=headings,
                   phase=rng.uniform(0.0, 2.0 * math.pi, components),
                   calm_x=calm_x, calm_ratio=calm_hs / hs, calm_width=calm_width)

    @classmethod
    def from_config(cls, cfg: dict) -> Sea:
        """The sea of a resolved scenario: its [sea] table, seeded by sim.seed."""
        sea = cfg["sea"]
        return cls.generate(hs=sea["hs"], tp=sea["tp"],
                            gamma=1.0 if sea["spectrum"] == "pierson_moskowitz" else sea["gamma"],
                            direction=math.radians(sea["direction"]), spreading_s=sea["spreading"],
                            components=sea["components"], seed=cfg["sim"]["seed"],
                            calm_x=sea["calm_x"], calm_hs=sea["calm_hs"], calm_width=sea["calm_width"])

    def _shelter(self, x, lib):
        return shelter(x, self.calm_x, self.calm_ratio, self.calm_width, lib.exp)

    def tilt_block(self, length: float, beam: float) -> list[float]:
        """[open water's E[tilt^2] (rad^2), calm_x (m), calm_ratio (-), calm_width (m)]: the OCPs'
        block `sea` (landing.ocp.definition.SEA_BLOCK) and the argument of expected_tilt."""
        return [self.hull_tilt_variance(length, beam), self.calm_x, self.calm_ratio, self.calm_width]

    def hull_tilt_variance(self, length: float, beam: float) -> float:
        """E[tilt^2] (rad^2) of a hull heading +x in open water that lies on the mean slope under its
        length x beam footprint: each component's slope a k, averaged over the footprint (sinc in
        each axis), small angles (tilt^2 = roll^2 + pitch^2). What the OCPs know of the sea."""
        along, across = self.k * np.cos(self.direction), self.k * np.sin(self.direction)
        footprint = np.sinc(along * length / (2 * math.pi)) * np.sinc(across * beam / (2 * math.pi))
        return float(np.sum(self.amplitude**2 / 2 * self.k**2 * footprint**2))

    def _surface(self, x, y, t, lib):
        """[eta, eta_x, eta_y, eta_t] in either backend (the shelter varies along x only)."""
        a = lib.const(self.amplitude)
        kx, ky = lib.const(self.k * np.cos(self.direction)), lib.const(self.k * np.sin(self.direction))
        angle = kx * lib.along(x) + ky * lib.along(y) - lib.const(self.omega) * lib.along(t) + lib.const(self.phase)
        crest, sine = lib.total(a * lib.cos(angle)), a * lib.sin(angle)
        s, s_x = self._shelter(x, lib)
        return (s * crest, s_x * crest - s * lib.total(kx * sine), -s * lib.total(ky * sine),
                s * lib.total(lib.const(self.omega) * sine))

    def surface(self, x, y, t):
        """(eta, eta_x, eta_y, eta_t) at once, as casadi_surface gives them; broadcasts."""
        return self._surface(x, y, t, _NUMPY)

    def elevation(self, x, y, t):
        """eta (m, up) at (x, y) (m, world) and t (s); broadcasts."""
        return self.surface(x, y, t)[0]

    def slope(self, x, y, t):
        """(d eta/dx, d eta/dy) (-); broadcasts."""
        return self.surface(x, y, t)[1:3]

    def vertical_velocity(self, x, y, t):
        """d eta/dt (m/s); broadcasts."""
        return self.surface(x, y, t)[3]

    def local_hs(self, x, y=0.0):
        """Significant height (m) at (x, y): hs times the shelter field."""
        x, _ = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        return self.hs * self._shelter(x, _NUMPY)[0]

    def casadi_surface(self) -> ca.Function:
        """(x, y, t) -> [eta, eta_x, eta_y, eta_t] (SX, the components as constants)."""
        x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
        return ca.Function("sea_surface", [x, y, t], [ca.vertcat(*self._surface(x, y, t, _CASADI))],
                           ["x", "y", "t"], ["surface"])
