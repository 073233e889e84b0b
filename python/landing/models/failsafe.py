"""What a vehicle does without its optimiser: one definition of each failsafe law.

The same CasADi functions serve the controllers (generated to C: the input
after too many failed solves) and the simulator (the vehicle's own autopilot
when its controller is lost), so both fall back to the very same behaviour.

- Multirotor `hold`: go to and hold the horizontal position where the failsafe
  began, at `clearance` above the deck's crest there and never lower than it
  began (never descending onto the deck blind). The reference holds the facts
  (start, crest, clearance, climb speed) and the law derives the point, so the
  rule lives here only. A PD law on position gives the wanted acceleration; the
  thrust is its component along the body z axis, and the body rates turn that
  axis towards it. The result still has to be clamped to the input bounds.
- USV `stop`: both propellers at rest.

Each law is (x, reference) -> u.
"""
from __future__ import annotations

import math

import casadi as ca

from landing.models import multirotor, otter

# PD gains of the multirotor hold: critically damped, ~2 s to settle
POSITION_GAIN = 1.0  # 1/s^2
VELOCITY_GAIN = 2.0  # 1/s
ATTITUDE_GAIN = 4.0  # 1/s, body rate per radian of tilt error
MAX_TILT = math.radians(30.0)  # rad, of the wanted thrust axis from the vertical
MIN_LIFT = 0.5 * multirotor.GRAVITY  # m/s^2: the wanted thrust axis always points up

# reference of the hold, by name: where the failsafe began (m, world), the deck's
# crest below it (m, world z), the clearance above the crest (m, failsafe.height)
# and the vertical speed bound (m/s, the MPC's own |vz| bound, uav.speed_bounds[2]:
# the climb is as gentle as its descent). The C++ controller has the same names
# (LANDING_UAV_FAILSAFE_*, generated from the OCP definition).
HOLD_REFERENCE_NAMES = ("start_x", "start_y", "start_z", "crest", "clearance", "climb_speed")
HOLD_REFERENCE = len(HOLD_REFERENCE_NAMES)


def hold_reference(start, crest: float, clearance: float, climb_speed: float) -> list[float]:
    """The hold's reference in HOLD_REFERENCE_NAMES order."""
    values = {"start_x": start[0], "start_y": start[1], "start_z": start[2], "crest": crest, "clearance": clearance,
              "climb_speed": climb_speed}
    return [float(values[name]) for name in HOLD_REFERENCE_NAMES]


def multirotor_hold() -> ca.Function:
    """(x, [start (3), crest, clearance, vz bound]) -> [thrust, wx, wy, wz] taking the
    multirotor state x = [p, v, q] to the hold point above the start."""
    x, ref = ca.SX.sym("x", multirotor.NX), ca.SX.sym("hold", HOLD_REFERENCE)
    p, v, q = x[0:3], x[3:6], x[6:10] / ca.norm_2(x[6:10])
    named = dict(zip(HOLD_REFERENCE_NAMES, ca.vertsplit(ref)))
    start = ca.vertcat(named["start_x"], named["start_y"], named["start_z"])
    crest, clearance, speed = named["crest"], named["clearance"], named["climb_speed"]
    point = ca.vertcat(start[0], start[1], ca.fmax(start[2], crest + clearance))
    error = point - p
    climb = ca.fmin(speed, ca.fmax(-speed, POSITION_GAIN / VELOCITY_GAIN * error[2]))  # m/s
    ax, ay = POSITION_GAIN * error[0] - VELOCITY_GAIN * v[0], POSITION_GAIN * error[1] - VELOCITY_GAIN * v[1]
    az = ca.fmax(MIN_LIFT, multirotor.GRAVITY + VELOCITY_GAIN * (climb - v[2]))
    horizontal = ca.sqrt(ax**2 + ay**2 + 1e-12)
    scale = ca.fmin(1.0, az * math.tan(MAX_TILT) / horizontal)
    wanted = ca.vertcat(scale * ax, scale * ay, az)
    rotation = multirotor.rotation(q)
    b3 = rotation[:, 2]
    rates = ATTITUDE_GAIN * ca.mtimes(rotation.T, ca.cross(b3, wanted / ca.norm_2(wanted)))
    u = ca.vertcat(ca.dot(wanted, b3), rates[0], rates[1], 0.0)
    return ca.Function("multirotor_hold", [x, ref], [u], ["x", "hold"], ["u"])


USV_STOP = (0.0, 0.0)  # rad/s, both propellers


def usv_stop() -> ca.Function:
    """(x, no reference) -> USV_STOP, whatever the state."""
    x, ref = ca.SX.sym("x", otter.NX_REDUCED), ca.SX.sym("ref", 0)
    return ca.Function("usv_stop", [x, ref], [ca.DM(USV_STOP)], ["x", "ref"], ["u"])
