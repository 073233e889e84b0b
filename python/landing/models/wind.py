"""Wind on the multirotor: a mean wind and seeded gusts, felt as quadratic drag.

The plant's multirotor feels it; its MPC does not know it (the prediction is eq. (3)).

- Gusts are a first-order Gauss-Markov process on each world axis, dv = -v/tau dt + sigma
  sqrt(2/tau) dW: stationary standard deviation sigma, correlation time tau, sampled exactly
  (v_{k+1} = e^{-dt/tau} v_k + sigma sqrt(1 - e^{-2 dt/tau}) n_k) once per simulator tick and held
  over it. The vertical axis gets half the horizontal intensity (near the surface the vertical
  turbulence is the weaker: MIL-F-8785C's low-altitude Dryden model gives sigma_w / sigma_u
  between 0.4 and 1; 0.5 is a plain middle value).
- Drag is the mass-normalised quadratic drag of the airframe, a = d |w - v| (w - v) (1/m),
  with w the wind's and v the vehicle's world velocity.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing.models import multirotor

STREAM = 3  # this process's random stream under the run's seed (tilt sensor 1, sea 2)
VERTICAL_INTENSITY = 0.5  # sigma_w / sigma_u of the gusts


@dataclass(frozen=True)
class Wind:
    """A mean wind (speed, towards `direction` in the world frame) and its gusts."""

    speed: float  # m/s
    direction: float  # rad, the way it blows towards, from world +x towards +y
    gust_intensity: float  # m/s, sigma of the horizontal gusts
    gust_time: float  # s, tau
    drag: float  # 1/m, d of the drag law

    @classmethod
    def from_config(cls, cfg: dict) -> Wind:
        """The wind of a resolved scenario (its [wind] table)."""
        w = cfg["wind"]
        return cls(w["speed"], np.radians(w["direction"]), w["gust_intensity"], w["gust_time"], w["drag"])

    @property
    def mean(self) -> np.ndarray:
        """The mean wind's world velocity (m/s)."""
        return self.speed * np.array([np.cos(self.direction), np.sin(self.direction), 0.0])


class Gusts:
    """The wind's world velocity (m/s), a gust sample every `step` s from generator [seed, STREAM]."""

    def __init__(self, wind: Wind, step: float, seed: int):
        self.wind = wind
        self.decay = np.exp(-step / wind.gust_time)
        self.sigma = wind.gust_intensity * np.array([1.0, 1.0, VERTICAL_INTENSITY])
        self.rng = np.random.default_rng([seed, STREAM])
        self.gust = self.sigma * self.rng.standard_normal(3)  # a stationary start

    def next(self) -> np.ndarray:
        """The wind over the next step."""
        self.gust = self.decay * self.gust + self.sigma * np.sqrt(1.0 - self.decay**2) * self.rng.standard_normal(3)
        return self.wind.mean + self.gust


def dynamics_in_wind(drag: float) -> ca.Function:
    """x' = f_M(x, u) of eq. (3) plus the drag of the wind w (world, m/s): (x, [u; w]) -> x', the
    input and the wind held together over a step (as landing.models.integrators holds an input)."""
    x, uw = ca.SX.sym("x", multirotor.NX), ca.SX.sym("uw", multirotor.NU + 3)
    u, w = uw[:multirotor.NU], uw[multirotor.NU:]
    relative = w - x[3:6]
    speed = ca.sqrt(ca.sumsqr(relative) + 1e-12)  # smooth at zero relative wind
    xdot = multirotor.dynamics()(x, u) + ca.vertcat(ca.DM.zeros(3), drag * speed * relative, ca.DM.zeros(4))
    return ca.Function("multirotor_in_wind", [x, uw], [xdot], ["x", "uw"], ["xdot"])
