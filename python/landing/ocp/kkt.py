"""How far a point of build_nlp's NLP is from a KKT point, whichever solver produced it.

Solvers report their own residuals at their own multipliers: Ipopt its barrier problem's, acados
those of its form (the goal as stage states). To compare their iterates, the residual here needs
the primal point alone. It takes the multipliers that fit that point best: those minimising

    || grad f + J^T lambda ||^2 + sum_i (lambda_i s_i)^2

with the sign of each inequality's multiplier as the KKT conditions require, s_i the distance of
row i from its bound (variable bounds count as rows). The residual is the largest of that
stationarity, that complementarity and the point's constraint violation, in the max norm.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from landing.ocp.nlp import ShootingNlp

NO_BOUND = 1e19  # bounds beyond this are none (Ipopt's nlp_upper_bound_inf; problems record +-1e20)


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
        self._qp: dict[int, ca.Function] = {}

    def _fit(self, m: int) -> ca.Function:
        """The sign-bounded least squares in m multipliers (qrqp, CasADi's own active-set QP: exact
        where its active set is right; qpOASES stops on these semidefinite problems)."""
        if m not in self._qp:
            self._qp[m] = ca.conic("kkt_multipliers", "qrqp", {"h": ca.Sparsity.dense(m, m)},
                                   {"print_iter": False, "print_header": False, "print_info": False,
                                    "error_on_fail": False})
        return self._qp[m]

    def __call__(self, w, P, lbx, ubx) -> Residual:
        w = np.asarray(w, float)
        gradient, g, jacobian = (np.array(v) for v in self._derivatives(w, P))
        gradient, g = gradient.ravel(), g.ravel()
        n = len(w)
        values = np.concatenate([g, w])
        lower = np.concatenate([self._lbg, np.asarray(lbx, float)])
        upper = np.concatenate([self._ubg, np.asarray(ubx, float)])
        rows = np.vstack([jacobian, np.eye(n)])
        lower = np.where(lower < -NO_BOUND, -np.inf, lower)
        upper = np.where(upper > NO_BOUND, np.inf, upper)
        equal = lower == upper
        violation = np.concatenate([np.maximum(lower - values, 0.0), np.maximum(values - upper, 0.0)])
        # one multiplier per equality row (free), per finite upper side (>= 0) and per finite lower side (<= 0)
        upper_side, lower_side = ~equal & np.isfinite(upper), ~equal & np.isfinite(lower)
        a = np.vstack([rows[equal], rows[upper_side], rows[lower_side]])
        slack = np.concatenate([np.zeros(equal.sum()), np.abs(upper - values)[upper_side],
                                np.abs(values - lower)[lower_side]])
        low = np.concatenate([np.full(equal.sum(), -np.inf), np.zeros(upper_side.sum()), np.full(lower_side.sum(), -np.inf)])
        high = np.concatenate([np.full(equal.sum(), np.inf), np.full(upper_side.sum(), np.inf), np.zeros(lower_side.sum())])
        fit = self._fit(len(slack))(h=a @ a.T + np.diag(slack ** 2), g=a @ gradient, lbx=low, ubx=high)
        multipliers = np.array(fit["x"]).ravel()
        return Residual(stationarity=float(np.max(np.abs(gradient + a.T @ multipliers))),
                        complementarity=float(np.max(np.abs(multipliers * slack), initial=0.0)),
                        violation=float(np.max(violation, initial=0.0)))
