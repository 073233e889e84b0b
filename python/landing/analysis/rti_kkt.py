"""How near a KKT point each control period of the real-time iteration ends, against Ipopt's from the same start.

In a run with `solver = "sqp_rti"` and `ocp.record_problems`, every period the controller records
the problem it stepped on, the plan it started from and the plan it ended with (`w_end`). For
an evenly spaced sample of those periods, this takes landing.ocp.kkt's residual of the NLP at the
start, at the iteration's end, and at the end of Ipopt's real-time configuration from the same
start: `realtime.max_iterations` warm iterations (2 by default) with the scenario's options and
MUMPS, its multipliers starting at zero (the record holds none: acados's are in its own form).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from landing.bus.messages import controller_status_t
from landing.ocp import get_definition
from landing.ocp.kkt import KktResidual
from landing.ocp.nlp import build_nlp
from landing.ocp.replay import problem_parameters

PERIODS_SAMPLED = 40  # per controller: three residuals and a budgeted Ipopt solve each
IPOPT_ITERATIONS = 2  # the bench's per-period budget of Ipopt


class _Shape:
    """The NLP, its residual and Ipopt's budgeted solver for one (samples, group) of a vehicle."""

    def __init__(self, vehicle: str, horizon: int, n_samples: int, group: str, ipopt: dict):
        self.nlp = build_nlp(get_definition(vehicle), horizon, n_samples, group)
        self.residual = KktResidual(self.nlp)
        options = ipopt | {"warm_start_init_point": "yes", "max_iter": IPOPT_ITERATIONS}
        self.ipopt = ca.nlpsol("budgeted", "ipopt", self.nlp.nlp(), {"ipopt": options, "print_time": False})


def _rti_problems(log, vehicle: str) -> list:
    """The recorded problems of `vehicle` that a real-time iteration stepped on."""
    status = log[f"{vehicle.upper()}_STATUS"]
    rti = {m.state_utime for m in status.messages if m.solver == controller_status_t.SOLVER_SQP_RTI}
    return [m for m in log.messages(f"{vehicle.upper()}_PROBLEM") if m.utime in rti and len(m.w_end)]


def _summary(values: list[float]) -> dict:
    a = np.asarray(values)
    return {"median": float(np.median(a)), "p90": float(np.percentile(a, 90)), "max": float(np.max(a))}


def kkt_metrics(log, vehicle: str, cfg: dict, sampled: int = PERIODS_SAMPLED) -> dict:
    """The residuals at start, after the iteration and after Ipopt's budget, over `sampled` periods."""
    problems = _rti_problems(log, vehicle)
    if not problems:
        return {"periods": 0}
    chosen = [problems[i] for i in np.unique(np.linspace(0, len(problems) - 1, sampled).astype(int))]
    ipopt = {k: v for k, v in cfg[vehicle]["ipopt"].items() if k != "max_wall_time"} | {
        "linear_solver": "mumps", "sb": "yes", "print_level": 0}
    shapes: dict[tuple[int, str], _Shape] = {}
    start, end, budgeted = [], [], []
    for m in chosen:
        key = (m.n_samples, m.sample_group)
        if key not in shapes:
            shapes[key] = _Shape(vehicle, m.horizon, *key, ipopt)
        s = shapes[key]
        P, lbx, ubx = problem_parameters(m), np.array(m.w_lower), np.array(m.w_upper)
        w_ipopt = s.ipopt(x0=m.w_start, p=P, lbx=lbx, ubx=ubx, lbg=s.nlp.lbg, ubg=s.nlp.ubg)["x"]
        start.append(s.residual(m.w_start, P, lbx, ubx).value)
        end.append(s.residual(m.w_end, P, lbx, ubx).value)
        budgeted.append(s.residual(np.array(w_ipopt).ravel(), P, lbx, ubx).value)
    end_a, budgeted_a, start_a = np.array(end), np.array(budgeted), np.array(start)
    return {"periods": len(problems), "sampled": len(chosen), "ipopt_iterations": IPOPT_ITERATIONS,
            "start": _summary(start), "rti": _summary(end), "ipopt": _summary(budgeted),
            "rti_over_start": _summary(end_a / np.maximum(start_a, 1e-300)),
            "rti_at_most_ipopt": float(np.mean(end_a <= budgeted_a))}


def kkt_row(label: str, vehicle: str, k: dict) -> str:
    """One row of the bench's table of these residuals."""
    def three(s):
        return f"{s['median']:.1e} / {s['p90']:.1e} / {s['max']:.1e}"
    return (f"| {label} | {vehicle}_mpc | {k['sampled']} of {k['periods']} | {three(k['start'])} | {three(k['rti'])} | "
            f"{three(k['ipopt'])} | {three(k['rti_over_start'])} | {100 * k['rti_at_most_ipopt']:.0f} % |")
