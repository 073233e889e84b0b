"""Maritime Robotics Otter USV, eq. (4), for both the simulated plant and the MPC.

The facts (parameters, equations) are those of Fossen's Handbook of Marine Craft
Hydrodynamics and Motion Control (2021) and of his Python Vehicle Simulator (MIT
licence); the code is a CasADi SX re-implementation, so both models below can be
differentiated and code-generated.

Frames and units
    eta = [x, y, z, phi, theta, psi]: position of the body origin CO in NED (m)
        and zyx Euler angles (rad).
    nu = [u, v, w, p, q, r]: body-frame (x forward, y starboard, z down)
        linear (m/s) and angular (rad/s) velocities.
    n = [n1, n2]: actual speeds of the left and right propellers (rad/s);
    n_cmd: their commanded speeds (rad/s).

Full model (`full_dynamics`, 14 states), no waves (a current, if given, enters through the
velocity relative to the water: see full_dynamics):
    eta' = J(eta) nu
    M nu' = tau(n) - (C_RB(nu) + C_A(nu)) nu - D nu + tau_nl(nu) - G eta + g_0(eta)
    n' = (sat(n_cmd) - n) / T_n
with M = M_RB + M_A, C_A including the Munk moment, tau_nl the quadratic yaw
damping plus strip-theory cross-flow drag, G the linear hydrostatic restoring
about CO and g_0 the payload weight applied as an extra force at r_p. Fossen
already counts the payload in the displaced volume, so g_0 adds its weight a
second time: the hull sinks and trims to z = 0.038 m, theta = -0.025 rad (-0.032
at 1.9 m/s), and since G acts on z, phi, theta only, the weight component along
the pitched body x axis is an uncompensated ~6 N forward push (0.08 m/s creep
with the propellers off). Fossen saturates the propeller state n before the
thrust map; here the command is saturated instead. That is the same whenever n
starts inside [n_min, n_max] (the lag keeps it there), and keeps kinks out of
the thrust map.

Reduced model (`reduced_dynamics`, 8 states [x, y, psi, u, v, r, n1, n2]) for
the MPC: rows/columns (0, 1, 5) of the same M and D, the 3-DOF Coriolis matrix of
that M, the same thrust map and propeller lag, the planar (w = p = q = 0)
quadratic yaw damping and cross-flow drag, and g_0 at the static trim. It drops
heave, roll and pitch: they are stable and fast (coupled modes with periods
0.68-1.15 s and damping ratios 0.22-0.39), the thrust has no component in them
(they are excited only through the mass and Coriolis coupling), and the MPC steers the hull
horizontally. What it still misses is the speed dependence of the trim push
(~1.6 N more at 1.9 m/s, a 1 % surge-speed bias) and the heave/pitch transient:
against the full model (RK4, 0.01 s) on the reference profiles the horizontal
position differs by at most 0.03 m over any 2 s prediction (the USV MPC
horizon) and by 0.52 m after 30 s open loop.

Kept, against the first plan of a linear-damping-only reduction: the nonlinear
terms are not small at these speeds. The quadratic yaw damping is 10 |r| times
the linear one, equal to it already at r = 0.1 rad/s; on the 'turn' and 'zigzag'
profiles (peak r = 0.24 rad/s, peak |v| = 0.14 m/s) it peaks at 24-25 N m against
10 N m of linear yaw damping, and cross-flow drag peaks at 8 N in sway (0.36x
the linear sway damping) and 5.4 N m in yaw. Dropping them gives 0.56 m and
1.0 rad of error over a 2 s prediction and 11.5 m after 30 s on 'turn';
dropping the trim push gives 2.8 m after 30 s on 'straight'. The
kept terms are k |s| s like the thrust map: once continuously differentiable,
with a second derivative that only jumps at s = 0, so the model is twice
differentiable almost everywhere, as Ipopt needs.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "n1", "n2")
REDUCED_STATE_NAMES = ("x", "y", "psi", "u", "v", "r", "n1", "n2")
INPUT_NAMES = ("n1_cmd", "n2_cmd")
NX, NX_REDUCED, NU = 14, 8, 2
PLANAR_DOF = (0, 1, 5)  # surge, sway, yaw within nu (and x, y, psi within eta)
REDUCED_INDICES = tuple(STATE_NAMES.index(name) for name in REDUCED_STATE_NAMES)


def world_xy(north, east):
    """The world's horizontal position (x north, y west) of an NED one (x north, y east): y flips.
    Floats, numpy arrays and CasADi expressions alike."""
    return north, -east


def ned_xy(x, y):
    """The NED horizontal position of a world one: the same flip, which is its own inverse."""
    return world_xy(x, y)


# Hoerner's 2-D cross-flow drag coefficient against B / (2 T), Fossen's digitised curve.
_HOERNER_B_2T = (0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464, 0.8336,
                 0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508, 3.7379, 4.0031)
_HOERNER_CD = (1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986, 0.8796,
               0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859, 0.5599, 0.5593)


@dataclass(frozen=True)
class OtterParams:
    """Physical constants of the Otter; lengths in body axes from CO."""

    g: float = 9.81  # gravity, m/s^2
    rho: float = 1025.0  # sea water density for mass and hydrostatics, kg/m^3
    rho_cross_flow: float = 1026.0  # density Fossen uses in the cross-flow drag, kg/m^3
    L: float = 2.0  # length, m
    B: float = 1.08  # beam, m
    m_hull: float = 55.0  # hull mass, kg
    m_payload: float = 25.0  # payload mass, kg
    r_g_hull: tuple[float, float, float] = (0.2, 0.0, -0.2)  # hull CG, m
    r_p: tuple[float, float, float] = (0.05, 0.0, -0.35)  # payload position, m
    gyration_ratios: tuple[float, float, float] = (0.4, 0.25, 0.25)  # hull R44/B, R55/L, R66/L, -
    # Added mass over hull mass (surge, sway, heave) and over the dyadic's diagonal (K, M, N), -
    added_mass_ratios: tuple[float, ...] = (0.1, 1.5, 1.0, 0.2, 0.8, 1.7)
    B_pont: float = 0.25  # beam of one pontoon, m
    y_pont: float = 0.395  # pontoon waterline centroid from the centreline, m
    Cw_pont: float = 0.75  # pontoon waterline area coefficient, -
    Cb_pont: float = 0.4  # pontoon block coefficient, -
    x_cf: float = -0.2  # longitudinal centre of flotation, m
    U_max: float = 6 * 0.5144  # top speed (6 knots), sets the surge damping, m/s
    T_sway: float = 1.0  # sway time constant, sets the sway damping, s
    T_yaw: float = 1.0  # yaw time constant, sets the linear yaw damping, s
    zeta_heave: float = 0.3  # heave relative damping, -
    zeta_roll: float = 0.2  # roll relative damping, -
    zeta_pitch: float = 0.4  # pitch relative damping, -
    yaw_quadratic: float = 10.0  # quadratic / linear yaw damping ratio per |r|, s/rad
    cross_flow_strips: int = 20  # strip-theory intervals along L, -
    bollard_fwd: float = 24.4  # forward bollard pull of both propellers, kgf
    bollard_rev: float = 13.6  # reverse bollard pull of both propellers, kgf
    k_pos: float = 0.02216 / 2  # thrust coefficient for n > 0, N s^2/rad^2
    k_neg: float = 0.01289 / 2  # thrust coefficient for n < 0, N s^2/rad^2
    T_n: float = 0.1  # propeller speed time constant, s

    @property
    def m(self) -> float:
        """Total mass, hull plus payload, kg."""
        return self.m_hull + self.m_payload

    @property
    def y_prop(self) -> tuple[float, float]:
        """Lateral positions of the left and right propellers, under the pontoons, m."""
        return (-self.y_pont, self.y_pont)

    @property
    def n_max(self) -> float:
        """Top propeller speed, where one propeller gives half the bollard pull, rad/s."""
        return float(np.sqrt(0.5 * self.bollard_fwd * self.g / self.k_pos))

    @property
    def n_min(self) -> float:
        """Top reverse propeller speed, rad/s (negative)."""
        return float(-np.sqrt(0.5 * self.bollard_rev * self.g / self.k_neg))


PARAMS = OtterParams()


class OtterMatrices(NamedTuple):
    """Constant model matrices about CO in body axes (SI units, N, m, rad)."""

    r_g: np.ndarray  # CG of hull plus payload, m
    I_g: np.ndarray  # inertia dyadic, Fossen's construction, kg m^2
    M_RB: np.ndarray  # rigid-body mass matrix
    M_A: np.ndarray  # added mass matrix
    M: np.ndarray  # M_RB + M_A
    D: np.ndarray  # linear damping
    G: np.ndarray  # hydrostatic restoring
    trim: np.ndarray  # static [z, phi, theta] under the payload weight g_0, m, rad
    draft: float  # m
    cd_2d: float  # Hoerner cross-flow drag coefficient of one pontoon, -


def _skew(a):
    """S(a), S(a) b = a x b, for SX or DM 3-vectors."""
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]),
        ca.horzcat(a[2], 0, -a[0]),
        ca.horzcat(-a[1], a[0], 0),
    )


def _transport(r) -> ca.DM:
    """H(r): H^T A H moves a 6-DOF matrix A from the point r to CO."""
    h = ca.DM.eye(6)
    h[0:3, 3:6] = _skew(ca.DM(r)).T
    return h


def rotation(phi, theta, psi):
    """R(phi, theta, psi), zyx convention: body vectors to NED."""
    cf, sf, ct, st = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta)
    cp, sp = ca.cos(psi), ca.sin(psi)
    return ca.vertcat(
        ca.horzcat(cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st),
        ca.horzcat(sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf),
        ca.horzcat(-st, ct * sf, ct * cf),
    )


def _payload_load(rot, p: OtterParams):
    """g_0: the payload weight at r_p as a body-frame force and moment about CO (N, N m)."""
    weight = ca.mtimes(rot.T, ca.DM([0, 0, p.m_payload * p.g]))
    return ca.vertcat(weight, ca.mtimes(_skew(ca.DM(p.r_p)), weight))


def _matrices(p: OtterParams) -> OtterMatrices:
    r_g = (p.m_hull * np.array(p.r_g_hull) + p.m_payload * np.array(p.r_p)) / p.m
    s_g, s_p = _skew(ca.DM(r_g)), _skew(ca.DM(p.r_p))
    # Fossen's dyadic: hull radii of gyration, then parallel-axis terms using the combined CG.
    radii = ca.DM(p.gyration_ratios) * ca.DM([p.B, p.L, p.L])
    i_g = p.m_hull * ca.diag(radii**2) - p.m_hull * s_g @ s_g - p.m_payload * s_p @ s_p
    h_g = _transport(r_g)
    m_rb = h_g.T @ ca.diagcat(p.m * ca.DM.eye(3), i_g) @ h_g
    ratios = ca.DM(p.added_mass_ratios)
    m_a = ca.diag(ratios * ca.vertcat(p.m_hull, p.m_hull, p.m_hull, ca.diag(i_g)))
    mass = m_rb + m_a

    nabla = p.m / p.rho  # displaced volume, m^3
    draft = nabla / (2 * p.Cb_pont * p.B_pont * p.L)
    a_w = p.Cw_pont * p.L * p.B_pont  # waterline area of one pontoon, m^2
    cw = p.Cw_pont
    i_t = (2 / 12 * p.L * p.B_pont**3 * (6 * cw**3 / ((1 + cw) * (1 + 2 * cw)))
           + 2 * a_w * p.y_pont**2)
    i_l = 0.8 * 2 / 12 * p.B_pont * p.L**3
    kb = (5 * draft / 2 - 0.5 * nabla / (p.L * p.B_pont)) / 3
    kg = draft - r_g[2]
    gm_t = kb + i_t / nabla - kg
    gm_l = kb + i_l / nabla - kg
    g33 = p.rho * p.g * 2 * a_w
    g44 = p.rho * p.g * nabla * gm_t
    g55 = p.rho * p.g * nabla * gm_l
    h_f = _transport([p.x_cf, 0.0, 0.0])
    restoring = h_f.T @ ca.diag(ca.DM([0, 0, g33, g44, g55, 0])) @ h_f

    def relative_damping(stiffness, inertia, zeta):
        return 2 * zeta * np.sqrt(stiffness / inertia) * inertia

    damping = ca.diag(ca.DM([
        p.bollard_fwd * p.g / p.U_max,  # full bollard pull balances the drag at U_max
        float(mass[1, 1]) / p.T_sway,
        relative_damping(g33, float(mass[2, 2]), p.zeta_heave),
        relative_damping(g44, float(mass[3, 3]), p.zeta_roll),
        relative_damping(g55, float(mass[4, 4]), p.zeta_pitch),
        float(mass[5, 5]) / p.T_yaw,
    ]))
    # Small-angle equilibrium of heave, roll, pitch: G eta = g_0 at level attitude.
    heave_roll_pitch = slice(2, 5)
    level_load = np.array(_payload_load(ca.DM.eye(3), p)).ravel()
    trim = np.linalg.solve(np.array(restoring)[heave_roll_pitch, heave_roll_pitch],
                           level_load[heave_roll_pitch])
    cd_2d = float(np.interp(p.B_pont / (2 * draft), _HOERNER_B_2T, _HOERNER_CD))
    arrays = (np.array(a) for a in (i_g, m_rb, m_a, mass, damping, restoring))
    return OtterMatrices(r_g, *arrays, trim, draft, cd_2d)


MATRICES = _matrices(PARAMS)


# rad/s: the MPC's thrust map k n sqrt(n^2 + s^2) instead of k n |n|. The exact map
# has zero slope at n = 0, so a USV at rest (or any plan with n = 0) is a stationary
# point the optimiser cannot leave when its goal moves behind it; the smoothed map
# differs from k n|n| by under 0.5 % above 10 rad/s.
THRUST_SMOOTHING = 10.0
COEFFICIENT_BLEND = 1.0  # rad/s


def propeller_thrust(n, p: OtterParams = PARAMS, smoothing: float = 0.0):
    """Thrust (N) of each propeller at speed n (rad/s): Fossen's k n|n|, or the MPC's smoothed map."""
    if smoothing:
        # the coefficient too goes from k_neg to k_pos smoothly, within +-COEFFICIENT_BLEND:
        # switched at n = 0, the slope of the map would jump there (k_neg s to k_pos s), a
        # kink Ipopt stalls on when braking
        size = ca.sqrt(n**2 + smoothing**2)
        k = 0.5 * (p.k_pos + p.k_neg) + 0.5 * (p.k_pos - p.k_neg) * n / ca.sqrt(n**2 + COEFFICIENT_BLEND**2)
        return k * n * size
    return ca.if_else(n > 0, p.k_pos, p.k_neg) * n * ca.fabs(n)


def _thrust_forces(n, p: OtterParams, smoothing: float = 0.0):
    """Generalised propeller force in surge, sway, yaw (N, N, N m)."""
    thrust = propeller_thrust(n, p, smoothing)
    return ca.vertcat(thrust[0] + thrust[1], 0, -p.y_prop[0] * thrust[0] - p.y_prop[1] * thrust[1])


def _propeller_lag(n, n_cmd, p: OtterParams):
    """n' (rad/s^2): first-order lag towards the saturated command."""
    return (ca.fmin(ca.fmax(n_cmd, p.n_min), p.n_max) - n) / p.T_n


def _planar_nonlinear_damping(v, r, p: OtterParams, mats: OtterMatrices):
    """Quadratic yaw damping plus cross-flow drag on surge, sway, yaw (N, N, N m)."""
    x_strip = ca.DM(np.linspace(-p.L / 2, p.L / 2, p.cross_flow_strips + 1))
    v_strip = v + x_strip * r  # local sway velocity of each strip
    # Fossen sums all strip ends with weight L / strips (not a trapezoid rule).
    gain = 0.5 * p.rho_cross_flow * mats.draft * mats.cd_2d * p.L / p.cross_flow_strips
    drag = -gain * ca.fabs(v_strip) * v_strip
    yaw_quad = -p.yaw_quadratic * mats.D[5, 5] * ca.fabs(r) * r
    return ca.vertcat(0, ca.sum1(drag), yaw_quad + ca.dot(x_strip, drag))


def _coriolis_rb(nu, p: OtterParams, mats: OtterMatrices):
    """C_RB(nu), formed at the CG and moved to CO as Fossen does."""
    w = nu[3:6]
    c_cg = ca.diagcat(p.m * _skew(w), -_skew(ca.mtimes(ca.DM(mats.I_g), w)))
    h_g = _transport(mats.r_g)
    return h_g.T @ c_cg @ h_g


def _coriolis_kirchhoff(mass: np.ndarray, nu):
    """6-DOF Coriolis-centripetal matrix of a mass matrix (Fossen's m2c)."""
    m = ca.DM(0.5 * (mass + mass.T))
    d1 = ca.mtimes(m[0:3, :], nu)
    d2 = ca.mtimes(m[3:6, :], nu)
    zero = ca.SX.zeros(3, 3)
    return ca.blockcat([[zero, -_skew(d1)], [-_skew(d1), -_skew(d2)]])


def _euler_kinematics(eta, nu, rot):
    """J(eta) nu: NED position rate (m/s) and zyx Euler angle rates (rad/s)."""
    phi, theta = eta[3], eta[4]
    cf, sf, ct, st = ca.cos(phi), ca.sin(phi), ca.cos(theta), ca.sin(theta)
    t_euler = ca.vertcat(
        ca.horzcat(1, sf * st / ct, cf * st / ct),
        ca.horzcat(0, cf, -sf),
        ca.horzcat(0, sf / ct, cf / ct),
    )
    return ca.vertcat(ca.mtimes(rot, nu[0:3]), ca.mtimes(t_euler, nu[3:6]))


def full_dynamics(p: OtterParams = PARAMS, current: tuple[float, float] | None = None) -> ca.Function:
    """'otter6dof': xdot(x, n_cmd) for x = [eta, nu, n] (14), n_cmd (2, rad/s).

    `current`: a uniform, constant current (north, east; m/s). Fossen's model then takes the
    hydrodynamic terms (added-mass Coriolis, damping, cross-flow) on the velocity relative to the
    water, nu_r = nu - nu_c with nu_c the current in body axes; the rigid body's on nu. The
    added mass acts on the hull's own acceleration (nu_c' = -S(w) nu_c is left out: the hull
    yaws slowly)."""
    mats = _matrices(p)
    x, n_cmd = ca.SX.sym("x", NX), ca.SX.sym("n_cmd", NU)
    eta, nu, n = x[0:6], x[6:12], x[12:14]
    rot = rotation(eta[3], eta[4], eta[5])
    nu_r = nu if current is None else nu - ca.vertcat(rot.T @ ca.DM([current[0], current[1], 0.0]), ca.DM.zeros(3))

    tau = ca.SX.zeros(6)
    tau[list(PLANAR_DOF)] = _thrust_forces(n, p) + _planar_nonlinear_damping(nu_r[1], nu_r[5], p, mats)
    if current is None:  # one Coriolis matrix on nu, as ever: the paper's runs keep their bits
        coriolis = _coriolis_rb(nu, p, mats) + _coriolis_kirchhoff(mats.M_A, nu)
        forces = (tau - ca.mtimes(coriolis, nu) - ca.mtimes(ca.DM(mats.D), nu)
                  - ca.mtimes(ca.DM(mats.G), eta) + _payload_load(rot, p))
    else:
        forces = (tau - ca.mtimes(_coriolis_rb(nu, p, mats), nu) - ca.mtimes(_coriolis_kirchhoff(mats.M_A, nu_r), nu_r)
                  - ca.mtimes(ca.DM(mats.D), nu_r) - ca.mtimes(ca.DM(mats.G), eta) + _payload_load(rot, p))
    nu_dot = ca.mtimes(ca.DM(np.linalg.inv(mats.M)), forces)

    xdot = ca.vertcat(_euler_kinematics(eta, nu, rot), nu_dot, _propeller_lag(n, n_cmd, p))
    return ca.Function("otter6dof", [x, n_cmd], [xdot], ["x", "n_cmd"], ["xdot"])


def reduced_dynamics(p: OtterParams = PARAMS) -> ca.Function:
    """'otter3dof': xdot(x, n_cmd) for x = [x, y, psi, u, v, r, n1, n2] (8), n_cmd (2, rad/s)."""
    mats = _matrices(p)
    planar = np.ix_(PLANAR_DOF, PLANAR_DOF)
    mass, damping = mats.M[planar], mats.D[planar]
    x, n_cmd = ca.SX.sym("x", NX_REDUCED), ca.SX.sym("n_cmd", NU)
    psi, nu, n = x[2], x[3:6], x[6:8]
    u, v, r = nu[0], nu[1], nu[2]

    # 3-DOF Coriolis of the symmetric planar mass matrix (Fossen's m2c, 3-DOF case).
    c13 = -mass[1, 1] * v - 0.5 * (mass[1, 2] + mass[2, 1]) * r
    c23 = mass[0, 0] * u
    coriolis = ca.vertcat(ca.horzcat(0, 0, c13), ca.horzcat(0, 0, c23), ca.horzcat(-c13, -c23, 0))
    # g_0 at the static trim: the weight component along the pitched body x axis.
    _, trim_phi, trim_theta = mats.trim
    trim_load = _payload_load(rotation(trim_phi, trim_theta, 0.0), p)[list(PLANAR_DOF)]
    forces = (_thrust_forces(n, p, THRUST_SMOOTHING) + _planar_nonlinear_damping(v, r, p, mats) + trim_load
              - ca.mtimes(coriolis, nu) - ca.mtimes(ca.DM(damping), nu))
    nu_dot = ca.mtimes(ca.DM(np.linalg.inv(mass)), forces)
    pos_dot = ca.vertcat(ca.cos(psi) * u - ca.sin(psi) * v, ca.sin(psi) * u + ca.cos(psi) * v, r)

    # No saturation of n_cmd here: the OCP bounds it, and min/max would put a kink
    # exactly where full thrust is optimal (Ipopt then fails to converge).
    xdot = ca.vertcat(pos_dot, nu_dot, (n_cmd - n) / p.T_n)
    return ca.Function("otter3dof", [x, n_cmd], [xdot], ["x", "n_cmd"], ["xdot"])


def reduce_state(x14) -> np.ndarray:
    """Full state(s) (..., 14) -> reduced state(s) (..., 8)."""
    return np.asarray(x14)[..., list(REDUCED_INDICES)]


def expand_state(x8) -> np.ndarray:
    """Reduced state(s) (..., 8) -> full state(s) (..., 14), level and at rest vertically."""
    x8 = np.asarray(x8, dtype=float)
    x14 = np.zeros(x8.shape[:-1] + (NX,))
    x14[..., list(REDUCED_INDICES)] = x8
    return x14
