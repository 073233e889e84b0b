"""Learning the tilt field (landing.wavemap.field) from the USV's measured tilt, online.

Windows. The USV's tilt observations phi^2 (one per USV state) are averaged over windows of
`window` s: each window is one observation of log E[phi^2] at the window's mean position and
middle time. In log space its error is the relative error of a mean of squared tilts, which hardly
depends on how rough the water is: one noise std for every window, fitted with the rest. (The
error is not what the scatter within a window says: on a sea the hull's tilt comes in wave groups
longer than a few periods, so a window's parts rise and fall together.) The field is positive
whatever the fit.

The Gaussian process. On the logs y_i:

    k(a, b) = s^2 exp(-|a - b|^2 / (2 l^2)) exp(-(t_a - t_b)^2 / (2 memory^2))   (+ noise^2 if a = b)

the prior mean at its generalised-least-squares estimate (the mean level of the water measured:
water never measured looks like it, give or take the prior's s), s, l and the noise at the largest
marginal likelihood on a grid within HYPER_GRID (a grid: no local search to get stuck, and the
same answer on any machine). s is at least S_MIN: a field that a few windows show flat may still
differ where the USV has not been, and the search needs that doubt to go and look. `memory` (s) is
how long the field stays what it was measured to be.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from landing.wavemap.field import SUPPORT_POINTS, FieldEstimate

M = SUPPORT_POINTS
MIN_VALUE = 1e-8  # rad^2: a window's mean phi^2 is at least this (its log is finite)
S_MIN = 1.0  # the least prior std of the log field (-): water elsewhere may differ by a factor e
# s (-), l (m) and the windows' noise std (-) until enough windows for a fit: a window of a few
# wave periods errs by some 50 % on a sea
DEFAULT_HYPER = (1.0, 20.0)
DEFAULT_NOISE = 0.5
MIN_FIT_WINDOWS = 5
# the noise at least 0.35: a handful of windows can agree by chance
# l at most 40 m: a sea's calm water is a lee tens of metres wide, and a longer l slows a search to
# a crawl (sigma grows as slowly away from the data)
HYPER_GRID = (np.geomspace(S_MIN, 3.0, 8), np.geomspace(5.0, 40.0, 8), np.geomspace(0.35, 1.2, 6))
EMPTY_PRIOR = 0.0  # log rad^2: 1 rad^2, rougher than any sea, so that no landing is committed before data


@dataclass(frozen=True)
class Window:
    """One window's observation of log E[phi^2]: where, when and its value."""

    x: float
    y: float
    t: float
    log_mean: float


def window_observation(samples: np.ndarray) -> Window:
    """The window of `samples` (rows x m, y m, t s, phi^2 rad^2)."""
    x, y, t, phi2 = samples.T
    return Window(float(x.mean()), float(y.mean()), 0.5 * float(t[0] + t[-1]), math.log(max(float(phi2.mean()),
                                                                                              MIN_VALUE)))


def _covariance(a: np.ndarray, b: np.ndarray, s: float, length: float, memory: float) -> np.ndarray:
    """k between the rows (x, y, t) of a and of b, without the noise."""
    r2 = (a[:, None, 0] - b[None, :, 0]) ** 2 + (a[:, None, 1] - b[None, :, 1]) ** 2
    dt2 = (a[:, None, 2] - b[None, :, 2]) ** 2
    return s**2 * np.exp(-r2 / (2 * length**2) - dt2 / (2 * memory**2))


@dataclass(frozen=True)
class _Posterior:
    prior: float
    alpha: np.ndarray  # (K + noise^2 I)^-1 (y - prior)
    lower: np.ndarray  # chol(K + noise^2 I)
    nlml: float


def _posterior(points: np.ndarray, y: np.ndarray, s: float, length: float, noise: float,
               memory: float) -> _Posterior:
    """The GP's posterior with the prior mean at its GLS estimate, and its negative log marginal likelihood."""
    gram = _covariance(points, points, s, length, memory) + noise**2 * np.eye(len(y))
    lower = np.linalg.cholesky(gram)
    solve = lambda v: np.linalg.solve(lower.T, np.linalg.solve(lower, v))  # noqa: E731
    ones = np.ones(len(y))
    prior = float(ones @ solve(y) / (ones @ solve(ones)))
    alpha = solve(y - prior)
    nlml = 0.5 * float((y - prior) @ alpha) + float(np.sum(np.log(np.diag(lower))))
    return _Posterior(prior, alpha, lower, nlml)


class FieldLearner:
    """Windows of the USV's tilt and the field fitted to them (see the module docstring).

    window: s per window; memory: s, the kernel's time scale; settle: s from the start in which
    nothing is measured. The newest SUPPORT_POINTS windows are kept."""

    def __init__(self, window: float, memory: float, settle: float = 0.0):
        if window <= 0 or memory <= 0 or settle < 0:
            raise ValueError(f"window and memory must be > 0 and settle >= 0, got {window}, {memory}, {settle}")
        self.window = float(window)
        self.memory = float(memory)
        self.settle = float(settle)
        self.windows: deque[Window] = deque(maxlen=M)
        self._samples: list[tuple[float, float, float, float]] = []
        self.hyper = np.array(DEFAULT_HYPER)
        self.noise = DEFAULT_NOISE
        self.fitted_at = 0.0
        self._estimate = FieldEstimate.empty(EMPTY_PRIOR, self.hyper)
        self._stale = False

    def observe(self, x: float, y: float, t: float, phi2: float) -> bool:
        """Add phi^2 (rad^2) measured at (x m, y m) at t (s); True when it closes a window.
        ValueError on a non-finite input."""
        if not all(math.isfinite(v) for v in (x, y, t, phi2)):
            raise ValueError(f"non-finite observation {(x, y, t, phi2)}")
        if t < self.settle:
            return False
        self._samples.append((float(x), float(y), float(t), float(phi2)))
        if t - self._samples[0][2] < self.window:
            return False
        self.windows.append(window_observation(np.array(self._samples)))
        self._samples = []
        self._stale = True
        return True

    def _fit(self, points, y) -> None:
        best = None
        for s in HYPER_GRID[0]:
            for length in HYPER_GRID[1]:
                for noise in HYPER_GRID[2]:
                    nlml = _posterior(points, y, s, length, noise, self.memory).nlml
                    if best is None or nlml < best[0]:
                        best = (nlml, s, length, noise)
        self.hyper, self.noise = np.array(best[1:3]), float(best[3])

    def estimate(self, t: float) -> FieldEstimate:
        """The field at simulation time t (s), as the OCPs take it."""
        if not self.windows:
            return self._estimate
        if self._stale:
            points = np.array([(w.x, w.y, w.t) for w in self.windows])
            y = np.array([w.log_mean for w in self.windows])
            if len(self.windows) >= MIN_FIT_WINDOWS:
                self._fit(points, y)
                self.fitted_at = float(t)
            self._points = points
            self._posterior = _posterior(points, y, *self.hyper, self.noise, self.memory)
            self._stale = False
        return self._at(t)

    def _at(self, t: float) -> FieldEstimate:
        """The posterior with the kernel's time decay to t folded into the weights and the factor."""
        n, post = len(self._points), self._posterior
        decay = np.exp(-((t - self._points[:, 2]) ** 2) / (2 * self.memory**2))
        support = np.zeros((M, 2))
        support[:n] = self._points[:, :2]
        weights = np.zeros(M)
        weights[:n] = post.alpha * decay
        factor = np.zeros((M, M))
        factor[:n, :n] = np.linalg.solve(post.lower, np.diag(decay))
        self._estimate = FieldEstimate(support, weights, post.prior, self.hyper.copy(), factor, n, self.fitted_at)
        return self._estimate
