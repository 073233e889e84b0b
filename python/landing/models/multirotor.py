"""Multirotor rigid-body model of eq. (3) (Nan et al. 2022).

State x = [p (3), v (3), q (4)]: position (m) and velocity (m/s) in the world
frame (x north, y west, z up), unit quaternion q = [qw, qx, qy, qz] rotating the
body frame (x forward, y left, z up) into the world frame.
Input u = [c, wx, wy, wz]: mass-normalised collective thrust (m/s^2) along the
body z axis and body rates (rad/s).
"""
from __future__ import annotations

import casadi as ca

GRAVITY = 9.81  # m/s^2
# The model is mass-normalised and has no size. Views draw it as a quadrotor of this arm (m, centre
# to rotor) and rotor diameter (m): 0.5 m rotor to rotor, about the footprint the touchdown allows.
DRAWN_ARM, DRAWN_ROTOR_DIAMETER = 0.25, 0.2
NX, NU = 10, 4
STATE_NAMES = ("px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy", "qz")
INPUT_NAMES = ("thrust", "wx", "wy", "wz")


def rotation(q):
    """R(q): body to world, for the unit quaternion q = [qw, qx, qy, qz] (CasADi or numbers)."""
    qw, qx, qy, qz = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (qy**2 + qz**2), 2 * (qx * qy - qw * qz), 2 * (qx * qz + qw * qy)),
        ca.horzcat(2 * (qx * qy + qw * qz), 1 - 2 * (qx**2 + qz**2), 2 * (qy * qz - qw * qx)),
        ca.horzcat(2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx**2 + qy**2)),
    )


def _derivative(x, u):
    v, q = x[3:6], x[6:10]
    c, w = u[0], u[1:4]
    qw, qx, qy, qz = q[0], q[1], q[2], q[3]
    # q (.) [0, 0, c]: the body z axis in the world frame, scaled by c.
    acc = ca.vertcat(
        2 * (qw * qy + qx * qz) * c,
        2 * (qy * qz - qw * qx) * c,
        (1 - 2 * qx**2 - 2 * qy**2) * c - GRAVITY,
    )
    wx, wy, wz = w[0], w[1], w[2]
    lam = ca.vertcat(
        ca.horzcat(0, -wx, -wy, -wz),
        ca.horzcat(wx, 0, wz, -wy),
        ca.horzcat(wy, -wz, 0, wx),
        ca.horzcat(wz, wy, -wx, 0),
    )
    return ca.vertcat(v, acc, 0.5 * ca.mtimes(lam, q))


def dynamics() -> ca.Function:
    """x' = f_M(x, u) as a CasADi function."""
    x, u = ca.SX.sym("x", NX), ca.SX.sym("u", NU)
    return ca.Function("multirotor", [x, u], [_derivative(x, u)], ["x", "u"], ["xdot"])
