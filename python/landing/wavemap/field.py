"""The tilt field: what a USV can learn of any sea, the one definition for the OCPs and the learner.

On an irregular sea the phase of each wave cannot be learned from a hull's motion, but the hull's
tilt statistics can: its expected squared tilt E[phi^2] (rad^2) as a field in space that changes
slowly in time. The learner (`field_learner`) turns the USV's measured tilt into windowed means of
phi^2 and fits a Gaussian process to their logarithm; this module is that posterior as the OCPs and
the controllers take it:

    g(x, y)   = log E[phi^2],  mean  mu(x, y) = prior + sum_i weights[i] k_s((x, y), support[i])
    sigma^2   = s^2 - |factor k_s(x, y)|^2,   k_s(a, b) = s^2 exp(-|a - b|^2 / (2 l^2))
    bound     = exp(mu + kappa sigma)

`bound` is the map the tilt terms use: positive by construction, and for kappa > 0 (scenario key
learning.confidence) as far above the mean as the posterior is unsure, so that water never measured
does not look calm; the controllers make the landing decision's upper bound from mu and sigma. The learner folds the time decay of its kernel into
`weights` and `factor` for the time it publishes at (the map is the field now), so the OCPs need
no time. Unused support slots carry weight 0 and a zero column of `factor`.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing.wavemap import layout

# The windows the field rests on: 32 windows of 5 s cover more than a run's minute.
SUPPORT_POINTS = 32
HYPER_NAMES = ("s", "l")  # the log field's prior std (-) and its length scale (m), each > 0
# The field as the OCPs take it: one parameter block each, in this order.
FIELD_BLOCKS = (("field_support", 2 * SUPPORT_POINTS), ("field_weights", SUPPORT_POINTS), ("field_prior", 1),
                ("field_hyper", len(HYPER_NAMES)), ("field_factor", SUPPORT_POINTS * SUPPORT_POINTS))
FIELD_PARAM_SIZE = sum(size for _, size in FIELD_BLOCKS)
# sigma = sqrt(sigma^2 + VARIANCE_FLOOR): smooth where the data pin the field (sigma^2 -> 0)
VARIANCE_FLOOR = 1e-6


def _spatial(x, y, support, hyper):
    """k_s at (x, y) with every support point (a column of SUPPORT_POINTS)."""
    s, length = hyper[0], hyper[1]
    terms = [s**2 * ca.exp(-((x - support[2 * i]) ** 2 + (y - support[2 * i + 1]) ** 2) / (2 * length**2))
             for i in range(SUPPORT_POINTS)]
    return ca.vertcat(*terms)


def log_mean_and_std(x, y, support, weights, prior, hyper, factor):
    """mu and sigma of log E[phi^2] at (x, y) from the field's blocks (FIELD_BLOCKS)."""
    k = _spatial(x, y, support, hyper)
    mu = prior + ca.dot(weights, k)
    explained = ca.mtimes(ca.reshape(factor, SUPPORT_POINTS, SUPPORT_POINTS).T, k)  # factor is row-major
    variance = hyper[0] ** 2 - ca.sumsqr(explained)
    return mu, ca.sqrt(ca.fmax(variance, 0) + VARIANCE_FLOOR)


def bound(x, y, kappa, *blocks):
    """exp(mu + kappa sigma) (rad^2) at (x, y) from the field's blocks: the bound of E[phi^2] the
    tilt terms take, an upper confidence bound for kappa > 0, a lower one for kappa < 0."""
    mu, sigma = log_mean_and_std(x, y, *blocks)
    return ca.exp(mu + kappa * sigma)


def split_field_params(p):
    """The slices (support, weights, prior, hyper, factor) of a flat field vector p (FIELD_BLOCKS)."""
    return layout.split(p, FIELD_BLOCKS)


@dataclass
class FieldEstimate:
    """The posterior of log E[phi^2] as the OCPs take it (see the module docstring).

    support: (M, 2) window positions (x m, y m, world); weights: (M,); prior: the log field's mean
    far from the data; hyper: HYPER_NAMES values; factor: (M, M); n_windows: the windows behind it;
    fitted_at: simulation time (s) of the last hyperparameter fit, 0 while they are the defaults.
    """

    support: np.ndarray
    weights: np.ndarray
    prior: float
    hyper: np.ndarray
    factor: np.ndarray
    n_windows: int
    fitted_at: float

    @classmethod
    def empty(cls, prior: float, hyper) -> FieldEstimate:
        """The field before any window: the prior everywhere, with its full uncertainty."""
        m = SUPPORT_POINTS
        return cls(np.zeros((m, 2)), np.zeros(m), float(prior), np.asarray(hyper, dtype=float), np.zeros((m, m)), 0,
                   0.0)

    def blocks(self) -> dict[str, np.ndarray]:
        """The OCPs' parameter blocks, by name (FIELD_BLOCKS)."""
        values = (self.support.reshape(-1), self.weights, np.array([self.prior]), self.hyper, self.factor.reshape(-1))
        return {name: np.asarray(v, dtype=float) for (name, _), v in zip(FIELD_BLOCKS, values)}

    def pack(self) -> np.ndarray:
        return np.concatenate(list(self.blocks().values()))

    def log_mean_and_std(self, xy) -> tuple[np.ndarray, np.ndarray]:
        """mu and sigma of log E[phi^2] at each row (x, y) of xy (K, 2)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        mu, sigma = LOG_MEAN_AND_STD(xy[:, 0][None], xy[:, 1][None], self.pack())
        return np.asarray(mu).reshape(-1), np.asarray(sigma).reshape(-1)

    def bound(self, xy, kappa: float) -> np.ndarray:
        """exp(mu + kappa sigma) (rad^2) at each row (x, y) of xy (`bound`)."""
        mu, sigma = self.log_mean_and_std(xy)
        return np.exp(mu + kappa * sigma)


def _log_mean_and_std_function() -> ca.Function:
    x, y, p = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("field", FIELD_PARAM_SIZE)
    return ca.Function("tilt_field", [x, y, p], list(log_mean_and_std(x, y, *split_field_params(p))))


LOG_MEAN_AND_STD = _log_mean_and_std_function()
