"""The analytic wave of Section V and its spatio-temporal map f_W.

    A_W(x, t) = -a (x - x_c) sin(omega t + k x)
    f_W(x, y, t) = (dA_W/dt)^2

With the paper's values a = 1/20, x_c = 40 m, omega = pi/5 rad/s and
k = 2 pi/5 rad/m (A_W = -(1/20)(x - 40) sin(pi/5 (t + 2x))). The parameters are
one vector `wave = [x_c, a, omega, k]` so that the OCPs take them at run time.
This module is the only definition of the wave: the OCP generators and the
simulator both build on it.
"""
from __future__ import annotations

import math

import casadi as ca

WAVE_PARAM_NAMES = ("calm_x", "amplitude_slope", "omega", "wavenumber")  # also the keys of the scenario's [wave]


def params(cfg: dict) -> list[float]:
    """The parameter vector `wave` of a resolved scenario."""
    return [cfg["wave"][name] for name in WAVE_PARAM_NAMES]


def elevation(x, y, t, wave):
    """Surface elevation A_W (m, up) at (x, y) (m, world) and time t (s)."""
    del y  # the paper's wave is long-crested along y
    calm_x, slope, omega, k = wave[0], wave[1], wave[2], wave[3]
    return -slope * (x - calm_x) * ca.sin(omega * t + k * x)


def heave_amplitude(x, y, wave):
    """How far (m) A_W rises above still water at (x, y): its amplitude in time."""
    del y
    return wave[1] * ca.fabs(x - wave[0])


def heave_phase(x, y, t, wave):
    """Phase (rad) of A_W at (x, y) at time t: A_W(x, y, t + s) = heave_amplitude sin(omega s + phase).

    A_W at a point is a sinusoid of frequency omega (wave[2]); its phase follows from the
    elevation and its rate there, so the deck's heave at a point travels as three numbers
    (amplitude, frequency, phase) over the radio."""
    return ca.atan2(wave[2] * elevation(x, y, t, wave), elevation_rate(x, y, t, wave))


def harmonic_heave(amplitude, frequency, phase, s):
    """Height (m) and vertical speed (m/s) of a heave amplitude sin(frequency s + phase), s seconds on:
    the deck's motion as the USV sends it with its goal (artificial_goal_t)."""
    angle = frequency * s + phase
    return amplitude * ca.sin(angle), amplitude * frequency * ca.cos(angle)


def elevation_rate(x, y, t, wave):
    """dA_W/dt (m/s) by symbolic differentiation of `elevation`."""
    tt = ca.SX.sym("t")
    xs, ys = ca.SX.sym("x"), ca.SX.sym("y")
    ws = ca.SX.sym("wave", len(WAVE_PARAM_NAMES))
    rate = ca.Function("rate", [xs, ys, tt, ws], [ca.jacobian(elevation(xs, ys, tt, ws), tt)])
    return rate(x, y, t, wave)


def wave_map(x, y, t, wave):
    """f_W = (dA_W/dt)^2: the squared tilt proxy of eq. (6)."""
    return elevation_rate(x, y, t, wave) ** 2


# rad of hull tilt per m/s of dA_W/dt: the tilt proxy of eq. (6) read as an
# angle, so that a hull riding A_W measures phi^2 = f_W (eq. (5)).
TILT_PER_RATE = 1.0


def hull_tilt(x, y, t, wave):
    """Angle (rad) by which the wave tilts a hull at (x, y) and t, about the
    world y axis (the crests run along y)."""
    return TILT_PER_RATE * elevation_rate(x, y, t, wave)


def _numeric_functions():
    x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
    w = ca.SX.sym("wave", len(WAVE_PARAM_NAMES))
    args = [x, y, t, w]
    return (
        ca.Function("wave_elevation", args, [elevation(x, y, t, w)]),
        ca.Function("wave_elevation_rate", args, [elevation_rate(x, y, t, w)]),
        ca.Function("wave_map", args, [wave_map(x, y, t, w)]),
    )


ELEVATION, ELEVATION_RATE, WAVE_MAP = _numeric_functions()


def wave_map_period(wave) -> float:
    """Period of f_W in time (s): half that of A_W, since f_W is a squared sinusoid."""
    return float(math.pi / wave[2])


def mean_wave_map(x: float, y: float, wave, samples: int = 200) -> float:
    """f_W at (x, y) averaged over one of its periods."""
    period = wave_map_period(wave)
    return float(sum(float(WAVE_MAP(x, y, period * j / samples, wave)) for j in range(samples)) / samples)
