"""How far a point of build_nlp's NLP is from a KKT point, whichever solver produced it.

Solvers report their own residuals at their own multipliers: Ipopt its barrier problem's, acados
those of its form (the goal as stage states). To compare their iterates, the residual here needs
the primal point alone. It takes the multipliers that fit that point best: those minimising

    || grad f + J^T lambda ||^2 + sum_i (lambda_i s_i)^2

with the sign of each inequality's multiplier as the KKT conditions require, s_i the distance of
row i from its bound (variable bounds count as rows; sides further than NEAR take none). The residual is the largest of that
stationarity, that complementarity and the point's constraint violation, in the max norm.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing.ocp.nlp import ShootingNlp
from landing.ocp.replay import unbounded

# Only sides nearer than this to their bound (in the row's units) take a multiplier: one further off
# would add at least its multiplier times NEAR to the complementarity. It keeps the least squares
# small; the residual is then an upper bound of the one over every side.
NEAR = 1e-2


@dataclass(frozen=True)
class Residual:
    stationarity: float
    complementarity: float
    violation: float

    @property
    def value(self) -> float:
        return max(self.stationarity, self.complementarity, self.violation)


class KktResidual:
    """The residual above for one NLP shape."""

    def __init__(self, nlp: ShootingNlp):
        self._derivatives = ca.Function("kkt_derivatives", [nlp.w, nlp.P],
                                        [ca.gradient(nlp.f, nlp.w), nlp.g, ca.jacobian(nlp.g, nlp.w)])
        self._lbg, self._ubg = nlp.lbg, nlp.ubg
        self._qp: dict[int, list[ca.Function]] = {}

    def _fits(self, m: int) -> list[ca.Function]:
        """Two active-set QP solvers of the sign-bounded least squares in m multipliers: on these
        semidefinite problems each may stop at a poor fit (qpOASES by failing, CasADi's qrqp at times
        claiming success), so both are tried."""
        if m not in self._qp:
            dense = {"h": ca.Sparsity.dense(m, m)}
            self._qp[m] = [ca.conic("kkt_multipliers", "qpoases", dense, {"printLevel": "none", "error_on_fail": False}),
                           ca.conic("kkt_multipliers", "qrqp", dense, {"print_iter": False, "print_header": False,
                                                                       "print_info": False, "error_on_fail": False})]
        return self._qp[m]

    def __call__(self, w, P, lbx, ubx) -> Residual:
        w = np.asarray(w, float)
        gradient, g, jacobian = (np.array(v) for v in self._derivatives(w, P))
        gradient, g = gradient.ravel(), g.ravel()
        n = len(w)
        values = np.concatenate([g, w])
        lower = np.concatenate([self._lbg, unbounded(lbx)])
        upper = np.concatenate([self._ubg, unbounded(ubx)])
        rows = np.vstack([jacobian, np.eye(n)])
        equal = lower == upper
        violation = np.concatenate([np.maximum(lower - values, 0.0), np.maximum(values - upper, 0.0)])
        # one multiplier per equality row (free), per finite upper side (>= 0) and per finite lower side (<= 0)
        upper_side = ~equal & np.isfinite(upper) & (upper - values <= NEAR)
        lower_side = ~equal & np.isfinite(lower) & (values - lower <= NEAR)
        a = np.vstack([rows[equal], rows[upper_side], rows[lower_side]])
        slack = np.concatenate([np.zeros(equal.sum()), np.abs(upper - values)[upper_side],
                                np.abs(values - lower)[lower_side]])
        low = np.concatenate([np.full(equal.sum(), -np.inf), np.zeros(upper_side.sum()), np.full(lower_side.sum(), -np.inf)])
        high = np.concatenate([np.full(equal.sum(), np.inf), np.full(upper_side.sum(), np.inf), np.zeros(lower_side.sum())])
        h, q = a @ a.T + np.diag(slack ** 2), a @ gradient
        found = []
        for fit in self._fits(len(slack)):
            # clipped into their signs, any multipliers bound the best fit's residual from above
            multipliers = np.clip(np.nan_to_num(np.array(fit(h=h, g=q, lbx=low, ubx=high)["x"]).ravel()), low, high)
            found.append(Residual(stationarity=float(np.max(np.abs(gradient + a.T @ multipliers))),
                                  complementarity=float(np.max(np.abs(multipliers * slack), initial=0.0)),
                                  violation=float(np.max(violation, initial=0.0))))
        return min(found, key=lambda r: r.value)
