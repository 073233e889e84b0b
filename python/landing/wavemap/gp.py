"""Online Gaussian-process regression of f_W from the USV's tilt observations.

The USV observes phi^2 = arccos(cos(alpha) cos(beta))^2 (eq. (5), rad^2; numerically
f_W in m^2/s^2) at its position and time. The posterior mean of eq. (7) with the
kernel of `kernel` is kept on at most M = kernel.SUPPORT_POINTS observations, so
that it fits the OCPs' fixed-size map parameters:

    mu(z) = prior_mean + k(z, Z) w,   w = (K(Z, Z) + noise^2 I)^-1 (y - prior_mean).

The hyperparameters and the noise std maximise the log marginal likelihood (eq. (8)),
in log space within bounds: a CasADi expression of it (Cholesky of the M x M Gram
matrix, unused slots masked) gives exact gradients to a small projected BFGS, started
from the last fit and from the best periods of a grid (the period likelihood is
multimodal). Ipopt on the same expression is too slow per start for the simulator loop.

Prior mean: zero, not the mean of the observations. Near the data the two predict
alike; away from it a data-mean map stays at the level measured where the USV has
been, so a USV holding station in rough water sees no calmer water to go to. The zero
prior makes unexplored water look calm, optimistically: an error that corrects itself,
since the USV measures wherever the map leads it, where a flat map never leads it.
"""
from __future__ import annotations

import functools
import math
from collections import deque
from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing.wavemap import kernel

M = kernel.SUPPORT_POINTS
MIN_FIT_POINTS = 8  # fewer observations than this keep the default hyperparameters
JITTER = 1e-8  # relative to K's largest diagonal entry, raised tenfold while the Cholesky fails
JITTER_TRIES = 8
PRIOR_MEAN = 0.0  # m^2/s^2; why zero: see the module docstring
DEFAULT_NOISE_STD = 0.05  # m^2/s^2, before the first fit
PREFIT_WAVE_SIGMA = 1e-3  # m^2/s^2, s_wave before the first fit
DEFAULT_PERIOD_BOUNDS = (2.0, 20.0)  # s
PERIOD_INDEX = kernel.HYPER_NAMES.index("P")
# Bounds of the fitted hyperparameters (kernel.HYPER_NAMES order; the period's come from
# the learner) and of the noise std.
HYPER_BOUNDS = ((1e-3, 10.0), (5.0, 200.0), (1e-3, 10.0), (0.5, 50.0), (None, None), (0.5, 5.0))
NOISE_BOUNDS = (1e-3, 1.0)
PERIOD_GRID = 24  # periods on a log grid within the bounds at which the likelihood is screened
PERIOD_STARTS = 2  # of whose best local minima start a local search
MAX_STEP = 1.0  # longest step of the local search per variable, in log space


def default_hyper(period_bounds=DEFAULT_PERIOD_BOUNDS, spread: float = 0.5) -> np.ndarray:
    """Hyperparameters before a fit: both sigmas at spread (m^2/s^2), l_env 20 m, l_wave 2 m,
    l_per 1 and P at the geometric mean of period_bounds (s)."""
    hyper = np.array([spread, 20.0, spread, 2.0, 0.0, 1.0])
    hyper[PERIOD_INDEX] = math.sqrt(period_bounds[0] * period_bounds[1])
    return hyper


def tilt_squared(pitch, roll):
    """phi^2 (rad^2) of eq. (5) from the pitch alpha and roll beta (rad)."""
    return np.arccos(np.clip(np.cos(pitch) * np.cos(roll), -1.0, 1.0)) ** 2


@dataclass
class WaveMapEstimate:
    """The posterior mean of f_W as the OCPs take it (see kernel.mean).

    support: (M, 3) points (x m, y m, t s); the first n_observations are the data,
    the rest copies of the first point (or zeros) with weight 0.
    weights: (M,) in m^2/s^2 per unit of kernel; prior_mean: m^2/s^2;
    hyper: kernel.HYPER_NAMES values; noise_std: m^2/s^2;
    fitted_at: simulation time (s) of the last hyperparameter fit, 0 while they are the defaults.
    """

    support: np.ndarray
    weights: np.ndarray
    prior_mean: float
    hyper: np.ndarray
    noise_std: float
    n_observations: int
    fitted_at: float

    @classmethod
    def empty(cls, period_bounds=DEFAULT_PERIOD_BOUNDS) -> WaveMapEstimate:
        """The map before any observation (mu = 0 everywhere), with the default hyperparameters."""
        return cls(np.zeros((M, 3)), np.zeros(M), 0.0, default_hyper(period_bounds), DEFAULT_NOISE_STD, 0, 0.0)

    def mean(self, points) -> np.ndarray:
        """mu (m^2/s^2) at each row (x, y, t) of points (K, 3)."""
        return self.prior_mean + kernel.cross_covariance(np.atleast_2d(points), self.support, self.hyper) @ self.weights

    def envelope(self, xy) -> np.ndarray:
        """The envelope term's posterior mean (m^2/s^2, kernel.envelope) at each row (x, y) of xy (K, 2)."""
        xy = np.atleast_2d(xy)
        return np.asarray(kernel.ENVELOPE(xy[:, 0][None], xy[:, 1][None], kernel.pack_map_params(self))).reshape(-1)


def posterior_weights(points, values, prior_mean: float, hyper, noise_std: float) -> np.ndarray:
    """w = (K + noise^2 I)^-1 (values - prior_mean) by Cholesky, with jitter if K is ill-conditioned."""
    gram = kernel.cross_covariance(points, points, hyper) + noise_std**2 * np.eye(len(points))
    jitter = JITTER * float(np.max(np.diag(gram)))
    for _ in range(JITTER_TRIES):
        try:
            lower = np.linalg.cholesky(gram + jitter * np.eye(len(points)))
            return np.linalg.solve(lower.T, np.linalg.solve(lower, np.asarray(values, dtype=float) - prior_mean))
        except np.linalg.LinAlgError:
            jitter *= 10.0
    raise np.linalg.LinAlgError(f"K + noise^2 I is not positive definite even with jitter {jitter:g}")


def _forward_substitution(lower, rhs):
    """z with lower z = rhs for a lower-triangular SX matrix."""
    z = []
    for i in range(rhs.shape[0]):
        z.append((rhs[i] - sum((lower[i, j] * z[j] for j in range(i)), ca.SX(0))) / lower[i, i])
    return ca.vertcat(*z)


@functools.cache
def _likelihood() -> tuple[ca.Function, ca.Function]:
    """The negative log marginal likelihood (up to a constant) of log([hyper, noise_std]),
    and it with its gradient.

    Parameters: the points (3M, row-major), the centred values (M) and a mask (M, 1 for
    a used slot). Unused slots get K = I there and a value 0, so they add nothing."""
    log_theta = ca.SX.sym("log_theta", len(kernel.HYPER_NAMES) + 1)
    theta = ca.exp(log_theta)
    hyper, noise = theta[: len(kernel.HYPER_NAMES)], theta[-1]
    points, values, used = ca.SX.sym("points", 3 * M), ca.SX.sym("values", M), ca.SX.sym("used", M)
    gram = ca.SX(M, M)
    for i in range(M):
        point = points[3 * i : 3 * i + 3]
        for j in range(i):
            gram[i, j] = gram[j, i] = used[i] * used[j] * kernel.kernel(point, points[3 * j : 3 * j + 3], hyper)
        gram[i, i] = used[i] * ((1 + JITTER) * kernel.kernel(point, point, hyper) + noise**2) + 1 - used[i]
    lower = ca.chol(gram).T
    z = _forward_substitution(lower, used * values)
    nlml = 0.5 * ca.sumsqr(z) + ca.sum1(ca.log(ca.diag(lower)))
    data = ca.vertcat(points, values, used)
    return (
        ca.Function("wave_map_nlml", [log_theta, data], [nlml], {"cse": True}),
        ca.Function("wave_map_nlml_grad", [log_theta, data], [nlml, ca.gradient(nlml, log_theta)], {"cse": True}),
    )


def _minimise_in_box(cost, cost_grad, x, low, high, max_iter: int = 40, tol: float = 1e-3, f_tol: float = 1e-3):
    """A generator (cost and cost_grad are generators, see `fit_steps`) that returns
    (x, f). Projected BFGS with Armijo backtracking: a local minimum of cost within [low, high],
    once the free gradient's norm is below tol or a step gains (or would gain, to first
    order) less than f_tol.

    Variables at a bound with the gradient pointing out are held there; steps are at
    most MAX_STEP long per variable; the inverse Hessian estimate starts as a scaled
    identity and is reset whenever its step is not a descent direction."""
    x = np.clip(x, low, high)
    f, g = yield from cost_grad(x)
    inverse_hessian = None
    for _ in range(max_iter):
        free = ~(((x <= low) & (g > 0)) | ((x >= high) & (g < 0)))
        if np.linalg.norm(g[free]) < tol:
            break
        step = np.zeros_like(x)
        if inverse_hessian is not None:
            step[free] = -inverse_hessian[np.ix_(free, free)] @ g[free]
        if inverse_hessian is None or step @ g >= 0:
            inverse_hessian = None
            step = np.where(free, -g, 0.0)
        step *= min(1.0, MAX_STEP / np.max(np.abs(step)))
        if -g @ step < f_tol:
            break
        alpha = 1.0
        while True:
            trial = np.clip(x + alpha * step, low, high)
            f_trial = yield from cost(trial)
            if f_trial <= f + 1e-4 * g @ (trial - x):
                break
            alpha *= 0.5
            if alpha < 1e-4:
                return x, f
        f_new, g_new = yield from cost_grad(trial)
        s, y = trial - x, g_new - g
        if s @ y > 1e-12:
            if inverse_hessian is None:
                inverse_hessian = (s @ y) / (y @ y) * np.eye(len(x))
            rho = 1.0 / (s @ y)
            update = np.eye(len(x)) - rho * np.outer(s, y)
            inverse_hessian = update @ inverse_hessian @ update.T + rho * np.outer(s, s)
        x, f, g, gain = trial, f_new, g_new, f - f_new
        if gain < f_tol:
            break
    return x, f


def _log_bounds(period_bounds) -> tuple[np.ndarray, np.ndarray]:
    bounds = [*HYPER_BOUNDS, NOISE_BOUNDS]
    bounds[PERIOD_INDEX] = period_bounds
    low, high = np.array(bounds, dtype=float).T
    return np.log(low), np.log(high)


def fit_steps(points, values, prior_mean: float, period_bounds, warm=None):
    """(hyper, noise_std) maximising the log marginal likelihood of values (n <= M) at
    points (n, 3), as a generator that yields before each evaluation of the likelihood
    (0.1-0.3 ms each, 100-200 per fit) and returns them: a caller can spread a fit over its
    own loop (WaveMapLearner's evaluation budget).

    With the other hyperparameters at warm = (hyper, noise_std) if given, else set from
    the spread of the values, the likelihood is screened over PERIOD_GRID periods on a
    log grid within period_bounds (s). A local search starts from each of its PERIOD_STARTS
    best local minima and from warm itself; the best optimum is kept."""
    n = len(points)
    padded = np.zeros((M, 3))
    padded[:n] = points
    centred = np.zeros(M)
    centred[:n] = np.asarray(values, dtype=float) - prior_mean
    data = np.concatenate([padded.reshape(-1), centred, np.arange(M) < n])
    nlml, nlml_grad = _likelihood()

    def cost(x):
        yield
        return float(nlml(x, data))

    def cost_grad(x):
        yield
        f, g = nlml_grad(x, data)
        return float(f), np.asarray(g).reshape(-1)

    low, high = _log_bounds(period_bounds)
    if warm is None:
        spread = max(float(np.std(values)), 1e-2)
        warm = (default_hyper(period_bounds, spread), 0.1 * spread)
    base = np.clip(np.log(np.append(warm[0], warm[1])), low, high)
    grid = np.tile(base, (PERIOD_GRID, 1))
    grid[:, PERIOD_INDEX] = np.linspace(low[PERIOD_INDEX], high[PERIOD_INDEX], PERIOD_GRID)
    profile = np.zeros(PERIOD_GRID)
    for i, start in enumerate(grid):
        profile[i] = yield from cost(start)
    padded_profile = np.concatenate([[np.inf], profile, [np.inf]])
    minima = np.flatnonzero((profile <= padded_profile[:-2]) & (profile <= padded_profile[2:]))
    starts = [base, *grid[minima[np.argsort(profile[minima])][:PERIOD_STARTS]]]
    optima = []
    for start in starts:
        optima.append((yield from _minimise_in_box(cost, cost_grad, start, low, high)))
    theta = np.exp(min(optima, key=lambda r: r[1])[0])
    return theta[:-1], float(theta[-1])


class WaveMapLearner:
    """Keeps a bounded set of observations and the map fitted to them.

    observation_interval: s of t between kept observations; refit_interval: s between
    hyperparameter fits; period_bounds: (s, s) of the fitted period; capacity: how many
    observations are kept (at most kernel.SUPPORT_POINTS), as (x m, y m, t s, phi^2 rad^2)
    in `observations`, oldest first.

    The newest `recent` (all of them by default) are kept as they come: the wave where the
    USV is now, in time. The rest of the capacity is a memory of the water it has crossed:
    an observation that leaves the recent ones joins it if it lies at least `spacing` (m)
    from every observation already there (the oldest makes room). Without it, a USV that
    waits in one spot would soon keep only that spot, and the map would forget which way
    the calm water lies.

    fit_budget: likelihood evaluations a call of
    `estimate` may spend on a fit (None: the whole fit at once); a fit that needs more
    goes on in the next calls, on the data it started with, and its hyperparameters apply
    from the call that completes it. The budget counts evaluations, not wall time, so
    runs stay reproducible."""

    def __init__(self, observation_interval: float, refit_interval: float, period_bounds: tuple[float, float],
                 capacity: int = M, recent: int | None = None, spacing: float = 0.0, fit_budget: int | None = None):
        if not 0 < capacity <= M:
            raise ValueError(f"capacity must be in 1..{M}, got {capacity}")
        recent = capacity if recent is None else recent
        if not 0 < recent <= capacity or spacing < 0:
            raise ValueError(f"recent must be in 1..capacity and spacing >= 0, got {recent}, {spacing}")
        if observation_interval < 0 or refit_interval < 0:
            raise ValueError(f"intervals must be >= 0, got {observation_interval}, {refit_interval}")
        if not 0 < period_bounds[0] < period_bounds[1]:
            raise ValueError(f"period_bounds must be 0 < low < high, got {period_bounds}")
        if fit_budget is not None and fit_budget < 1:
            raise ValueError(f"fit_budget must be at least 1 evaluation, got {fit_budget}")
        self.fit_budget = fit_budget
        self._fit = None  # the fit under way: (its generator, the time it started at)
        self.observation_interval = observation_interval
        self.refit_interval = refit_interval
        self.period_bounds = (float(period_bounds[0]), float(period_bounds[1]))
        self.recent: deque[tuple[float, float, float, float]] = deque(maxlen=recent)
        self.memory: deque[tuple[float, float, float, float]] = deque(maxlen=capacity - recent)
        self.spacing = spacing
        self._estimate = WaveMapEstimate.empty(self.period_bounds)
        # Until the first fit the period is a guess: the map is the envelope alone, since a wave
        # term of the wrong period draws dips and crests in time that the tilt terms would chase.
        self._estimate.hyper[kernel.HYPER_NAMES.index("s_wave")] = PREFIT_WAVE_SIGMA
        self._fitted = False
        self._stale = False
        _likelihood()  # built here (~0.5 s, once per process), not in the first fit

    def observe(self, x: float, y: float, t: float, phi2: float) -> bool:
        """Record phi^2 (rad^2) at (x m, y m, t s) unless less than observation_interval after
        the last kept one (or before it); True if kept. ValueError on a non-finite input."""
        if not all(math.isfinite(v) for v in (x, y, t, phi2)):
            raise ValueError(f"non-finite observation {(x, y, t, phi2)}")
        if self.recent and t - self.recent[-1][2] < self.observation_interval:
            return False
        if len(self.recent) == self.recent.maxlen and self.memory.maxlen:
            self._remember(self.recent[0])
        self.recent.append((float(x), float(y), float(t), float(phi2)))
        self._stale = True
        return True

    def _remember(self, observation) -> None:
        x, y = observation[0], observation[1]
        if all(math.hypot(x - o[0], y - o[1]) >= self.spacing for o in self.memory):
            self.memory.append(observation)

    @property
    def observations(self) -> list[tuple[float, float, float, float]]:
        return [*self.memory, *self.recent]

    def _advance_fit(self, t: float, points, values):
        """Starts a fit if one is due (refit_interval after the last one started, or the first
        with MIN_FIT_POINTS observations) and spends the budget on it: (hyper, noise_std,
        started at) once it is complete, else None."""
        due = not self._fitted or t - self._estimate.fitted_at >= self.refit_interval
        if self._fit is None and len(points) >= MIN_FIT_POINTS and due:
            warm = (self._estimate.hyper, self._estimate.noise_std) if self._fitted else None
            self._fit = (fit_steps(points, values, PRIOR_MEAN, self.period_bounds, warm), float(t))
        if self._fit is None:
            return None
        steps, started = self._fit
        spent = 0
        while self.fit_budget is None or spent < self.fit_budget:
            try:
                next(steps)
            except StopIteration as done:
                self._fit, self._fitted = None, True
                return (*done.value, started)
            spent += 1
        return None

    def estimate(self, t: float) -> WaveMapEstimate:
        """The map at simulation time t (s): the weights for the observations now, with the
        hyperparameters of the last completed fit (see fit_budget)."""
        n = len(self.observations)
        if n == 0:
            return self._estimate
        data = np.array(self.observations)
        points, values = data[:, :3], data[:, 3]
        fitted = self._advance_fit(t, points, values)
        if not (self._stale or fitted):
            return self._estimate
        hyper, noise_std, fitted_at = fitted or (self._estimate.hyper, self._estimate.noise_std,
                                                  self._estimate.fitted_at)
        if not self._fitted:  # the envelope alone: the wave's swing in time is noise to it
            noise_std = max(DEFAULT_NOISE_STD, float(np.std(values)))
        support = np.tile(points[0], (M, 1))
        support[:n] = points
        weights = np.zeros(M)
        weights[:n] = posterior_weights(points, values, PRIOR_MEAN, hyper, noise_std)
        self._estimate = WaveMapEstimate(support, weights, PRIOR_MEAN, hyper, noise_std, n, fitted_at)
        self._stale = False
        return self._estimate
