"""Explicit integrators shared by the OCP discretisation and the plants."""
from __future__ import annotations

import casadi as ca


def rk4(f: ca.Function, x, u, dt, substeps: int = 1):
    """`substeps` classical Runge-Kutta steps of x' = f(x, u) over dt, u held."""
    h = dt / substeps
    for _ in range(substeps):
        k1 = f(x, u)
        k2 = f(x + h / 2 * k1, u)
        k3 = f(x + h / 2 * k2, u)
        k4 = f(x + h * k3, u)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def substep_function(f: ca.Function, name: str, step: float, substeps: int) -> ca.Function:
    """x_{k+1} = RK4 step of x' = f(x, u), accumulated: the state after each of `substeps` steps."""
    x, u = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", f.size1_in(1))
    one = ca.Function(name + "_step", [x, u], [rk4(f, x, u, step)])
    return one.mapaccum(name + "_tick", substeps)
