"""The wave map's kernel and posterior mean: the one definition used by the OCPs and the learner.

    k(a, b) = s_env^2 exp(-r^2 / (2 l_env^2))
            + s_wave^2 exp(-r^2 / (2 l_wave^2)) exp(-2 sin^2(pi (t_a - t_b) / P) / l_per^2)
    r^2 = (x_a - x_b)^2 + (y_a - y_b)^2

A slow spatial envelope (f_W's period mean, which grows away from the calm
line) plus a local wave term periodic in time. Points are (x m, y m, t s) in
the world frame and simulation time. The map sent to the OCPs is one flat
parameter vector [support (M x 3, row-major), weights (M), prior_mean, hyper],
and its mean is

    mu(x, y, t) = prior_mean + sum_i weights[i] k((x, y, t), support[i]; hyper).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from landing.wavemap import layout

# M. J_M^tilt and Ride the Wave evaluate the map at 20 sample times per solver
# iteration, i.e. 20 M kernel terms (each two exps and a sin) in the generated
# OCP; 32 keeps that cheap while holding more than a wave period of the newest
# observations and a memory of the water crossed (gp.WaveMapLearner).
SUPPORT_POINTS = 32

# Units: s_env, s_wave in m^2/s^2 (rad^2 as a squared tilt); l_env, l_wave in m;
# P (the period in time) in s; l_per (the periodic kernel's length) dimensionless.
HYPER_NAMES = ("s_env", "l_env", "s_wave", "l_wave", "P", "l_per")

# The map as the OCPs take it: one parameter block each, contiguous in this order
# (landing.ocp.definition.WAVE_MAP_BLOCKS, and the controllers' names for them).
MAP_BLOCKS = (("map_support", 3 * SUPPORT_POINTS), ("map_weights", SUPPORT_POINTS), ("map_prior", 1),
              ("map_hyper", len(HYPER_NAMES)))
MAP_PARAM_SIZE = sum(size for _, size in MAP_BLOCKS)


def _coefficients(hyper):
    """The hyperparameters as the factors _covariance multiplies by (computed once per map)."""
    s_env, l_env, s_wave, l_wave, period, l_per = (hyper[i] for i in range(len(HYPER_NAMES)))
    return s_env**2, -0.5 / l_env**2, s_wave**2, -0.5 / l_wave**2, ca.pi / period, -2 / l_per**2


def _covariance(r2, dt, coefficients):
    """k from the squared horizontal distance r2 (m^2) and the time difference dt (s)."""
    env_var, env_rate, wave_var, wave_rate, phase_rate, period_rate = coefficients
    envelope = env_var * ca.exp(env_rate * r2)
    return envelope + wave_var * ca.exp(wave_rate * r2 + period_rate * ca.sin(phase_rate * dt) ** 2)


def kernel(a, b, hyper):
    """k(a, b) for the points a, b = (x, y, t) (3-vectors, SX or MX)."""
    return _covariance((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2, a[2] - b[2], _coefficients(hyper))


def _distance2(x, y, support, i):
    """The squared horizontal distance (m^2) from (x, y) to support point i."""
    return (x - support[3 * i]) ** 2 + (y - support[3 * i + 1]) ** 2


def mean(x, y, t, support, weights, prior_mean, hyper):
    """mu(x, y, t) (m^2/s^2) of the map given by its blocks (MAP_BLOCKS)."""
    coefficients = _coefficients(hyper)
    terms = [weights[i] * _covariance(_distance2(x, y, support, i), t - support[3 * i + 2], coefficients)
             for i in range(SUPPORT_POINTS)]
    return prior_mean + ca.sum1(ca.vertcat(*terms))


def envelope(x, y, support, weights, prior_mean, hyper):
    """The posterior mean of the envelope term alone at (x, y) (m^2/s^2): the slow spatial
    part of mu, without the wave term's swing in time. The Calm strategy ranks water by it:
    with l_wave down to 0.5 m, the wave term's own mean over a period ripples in space with
    the fit's errors, ripples a goal would chase (docs/learned-wave-map.md)."""
    env_var, env_rate = _coefficients(hyper)[:2]
    terms = [weights[i] * env_var * ca.exp(env_rate * _distance2(x, y, support, i)) for i in range(SUPPORT_POINTS)]
    return prior_mean + ca.sum1(ca.vertcat(*terms))


def split_map_params(p):
    """The slices (support, weights, prior_mean, hyper) of a flat map parameter vector p (MAP_BLOCKS)."""
    return layout.split(p, MAP_BLOCKS)


def map_param_blocks(estimate) -> dict[str, np.ndarray]:
    """A `gp.WaveMapEstimate` as the OCPs' parameter blocks, by name (MAP_BLOCKS)."""
    values = (np.asarray(estimate.support, dtype=float).reshape(-1), np.asarray(estimate.weights, dtype=float),
              np.array([float(estimate.prior_mean)]), np.asarray(estimate.hyper, dtype=float))
    return {name: v for (name, _), v in zip(MAP_BLOCKS, values)}


def pack_map_params(estimate) -> np.ndarray:
    """The flat map parameter vector (MAP_PARAM_SIZE) of a `gp.WaveMapEstimate`."""
    return np.concatenate(list(map_param_blocks(estimate).values()))


def _kernel_function() -> ca.Function:
    a, b = ca.SX.sym("a", 3), ca.SX.sym("b", 3)
    hyper = ca.SX.sym("hyper", len(HYPER_NAMES))
    return ca.Function("wave_map_kernel", [a, b, hyper], [kernel(a, b, hyper)])


KERNEL = _kernel_function()


def cross_covariance(points_a: np.ndarray, points_b: np.ndarray, hyper) -> np.ndarray:
    """k between every row of points_a (n, 3) and of points_b (m, 3): an (n, m) array,
    `KERNEL` evaluated over all pairs (CasADi maps a call whose inputs repeat horizontally)."""
    a, b = np.atleast_2d(points_a), np.atleast_2d(points_b)
    n, m = len(a), len(b)
    if n == 0 or m == 0:
        return np.zeros((n, m))
    pairs_a, pairs_b = np.repeat(a, m, axis=0).T, np.tile(b, (n, 1)).T
    values = KERNEL(pairs_a, pairs_b, np.asarray(hyper, dtype=float))
    return np.asarray(values).reshape(n, m)


def _envelope_function() -> ca.Function:
    x, y, p = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("map", MAP_PARAM_SIZE)
    return ca.Function("wave_map_envelope", [x, y, p], [envelope(x, y, *split_map_params(p))])


ENVELOPE = _envelope_function()
