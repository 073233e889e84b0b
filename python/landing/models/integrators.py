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
