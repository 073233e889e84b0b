"""Wave loads on the Otter: hydrostatic and Froude-Krylov forcing over its two pontoons.

Each pontoon's waterplane is a row of points along its length. At each point
the relative immersion zeta_i is how far the surface stands above the hull's
local waterline: the surface elevation there plus the hull's downward
displacement at that point, z + y_i phi - x_i theta (NED, small angles). The
water pushes the point up by rho g w_i zeta_i (w_i the waterplane area the point
stands for), so the heave force and the roll and pitch moments about CO are

    tau = -rho g sum_i w_i zeta_i a_i,    a_i = [1, y_i, -x_i] (heave, roll, pitch).

The weights and the points' lateral position make the still-water part of this
sum exactly Fossen's restoring matrix G (`waterplane`), which the 6-DOF model
already applies as -G eta. What the surface adds, -rho g sum_i w_i eta_i a_i
(the incident wave's hydrostatic, Froude-Krylov, pressure on the waterplane),
is G q_s: q_s is the surface's pose over the waterplane (heave, roll, pitch),
the hull pose that would be in still-water equilibrium on that surface. The
damping too acts on the motion relative to the water (the relative-motion
hypothesis of strip theory), so

    tau_wave = G q_s + D q_s',

q_s' from the surface's vertical velocity at the points. Without D q_s' the
hull would lag a long wave's heave by D33 / G33 of a period, and G35 (the centre
of flotation lies aft of CO) would turn that lag into a pitch larger than the
wave's slope. In waves much longer than the hull the points see a plane and
the hull rides it: heave follows the surface, pitch and roll its slope. Waves
much shorter than the hull cancel along it and the load falls towards zero.

On a sea of M components the plant sums the same load by component
(`component_transfer`, `spectral_load`): the points' share of each component,
C_i = a_i (G - i omega_i D) sum_j fit_j s(x_j) e^{i k_i . d_j} (d_j a point's
offset from CO, s the shelter field), depends on the hull's heading alone and
is made once per simulator tick; each substep then needs one cosine and sine per
component at the hull's centre, tau = Re sum_i C_i e^{i theta_i(CO, t)}, instead
of one per component and point (20 times as many).

Assumptions: linear hydrostatics, as G is; the pressure is taken at the
waterline (no decay exp(-k T) over the 0.2 m draft, no diffraction); the added
mass acts on the hull's own acceleration; surge, sway and yaw feel no wave
force. The points move with the hull's position and yaw; roll and pitch are too
small to move them. STATIONS points per pontoon sample a wave at least four
times per wavelength down to 0.8 m; the sea's shortest component
(landing.models.sea.CUTOFF) is about as long as the hull.
"""
from __future__ import annotations

import functools
from typing import NamedTuple

import casadi as ca
import numpy as np

from landing.models import otter
from landing.models.sea import Sea, shelter

STATIONS = 10  # points along each pontoon, at the midpoints of equal lengths
HEAVE_ROLL_PITCH = slice(2, 5)  # within eta and nu


class Waterplane(NamedTuple):
    """The points of both pontoons in body axes (x forward, y starboard, from CO)."""

    x: np.ndarray  # m
    y: np.ndarray  # m
    area: np.ndarray  # m^2, waterplane area each point stands for


def waterplane(p: otter.OtterParams = otter.PARAMS, restoring: np.ndarray = otter.MATRICES.G,
               stations: int = STATIONS) -> Waterplane:
    """Points whose hydrostatic stiffness rho g sum w a a^T is the restoring matrix G.

    The area varies along the pontoon as a quadratic in x, fitted so that its sum,
    first and second moments give G's heave, heave-pitch and pitch terms (its
    centroid is the centre of flotation); the points stand at y = +-sqrt(G44 / G33),
    the waterplane's radius of roll stiffness (within the pontoon's beam)."""
    rho_g = p.rho * p.g
    x = -p.L / 2 + (np.arange(stations) + 0.5) * p.L / stations
    powers = np.vander(x, 3, increasing=True)  # columns 1, x, x^2
    # one pontoon's share of sum w, sum w x, sum w x^2 (K33, -K35, K55 over rho g)
    moments = np.array([restoring[2, 2], -restoring[2, 4], restoring[4, 4]]) / (2 * rho_g)
    area = powers @ np.linalg.solve(powers.T @ powers, moments)
    y_roll = np.sqrt(restoring[3, 3] / restoring[2, 2])
    return Waterplane(np.tile(x, 2), np.repeat([-y_roll, y_roll], stations), np.tile(area, 2))


WATERPLANE = waterplane()


def lever_arms(plane: Waterplane) -> np.ndarray:
    """a_i (3, points): how a point's immersion acts on heave, roll and pitch."""
    return np.vstack([np.ones_like(plane.x), plane.y, -plane.x])


def stiffness(plane: Waterplane, p: otter.OtterParams = otter.PARAMS) -> np.ndarray:
    """rho g sum w a a^T (3 x 3, heave, roll, pitch): the still-water restoring of the points."""
    arms = lever_arms(plane)
    return p.rho * p.g * (arms * plane.area) @ arms.T


def points_world(eta, plane: Waterplane = WATERPLANE):
    """World (x north, y west) of each point (rows of 1 x points) at the NED pose eta."""
    c, s = ca.cos(eta[5]), ca.sin(eta[5])
    bx, by = ca.DM(plane.x).T, ca.DM(plane.y).T
    return otter.world_xy(eta[0] + c * bx - s * by, eta[1] + s * bx + c * by)


def surface_pose(surface: ca.Function, eta, t, plane: Waterplane = WATERPLANE,
                 p: otter.OtterParams = otter.PARAMS, restoring: np.ndarray = otter.MATRICES.G):
    """q_s and q_s' (3 each: heave m NED, roll, pitch rad; and their rates) of the surface under the
    hull at the NED pose eta and time t (s). `surface`: (x, y, t) -> [eta, eta_x, eta_y, eta_t] (world)."""
    x, y = points_world(eta, plane)
    at_points = surface.map(plane.x.size)(x, y, t)
    fit = ca.DM(_fit(plane, p, restoring))
    return ca.mtimes(fit, at_points[0, :].T), ca.mtimes(fit, at_points[3, :].T)


def wave_load(surface: ca.Function, eta, t, mats: otter.OtterMatrices = otter.MATRICES):
    """tau_wave (6, body axes, N and N m) = G q_s + D q_s' at the NED pose eta and time t (s)."""
    pose, rate = surface_pose(surface, eta, t)
    hrp = HEAVE_ROLL_PITCH
    load = ca.mtimes(ca.DM(mats.G[hrp, hrp]), pose) + ca.mtimes(ca.DM(mats.D[hrp, hrp]), rate)
    return ca.vertcat(ca.DM.zeros(2), load, ca.DM.zeros(1))


def _fit(plane: Waterplane = WATERPLANE, p: otter.OtterParams = otter.PARAMS,
         restoring: np.ndarray = otter.MATRICES.G) -> np.ndarray:
    """(3, points): q_s from the surface's elevation at the points, G q_s = -rho g sum w eta a."""
    return np.linalg.solve(restoring[HEAVE_ROLL_PITCH, HEAVE_ROLL_PITCH],
                           -p.rho * p.g * lever_arms(plane) * plane.area)


def load_function(surface: ca.Function) -> ca.Function:
    """'otter_wave_load': tau_wave(eta, t) of the sea `surface` (landing.models.sea.Sea.casadi_surface)."""
    eta, t = ca.SX.sym("eta", 6), ca.SX.sym("t")
    return ca.Function("otter_wave_load", [eta, t], [wave_load(surface, eta, t)], ["eta", "t"], ["tau_wave"])


def loaded_dynamics(current: tuple[float, float] | None = None) -> ca.Function:
    """'otter6dof_loaded': xdot(x, u) for u = [n_cmd, tau_wave] (2 + 6): the 6-DOF Otter
    (otter.full_dynamics, in `current` if given) with tau_wave added to its generalised forces."""
    still = otter.full_dynamics(current=current)
    x, n_cmd, load = ca.SX.sym("x", otter.NX), ca.SX.sym("n_cmd", otter.NU), ca.SX.sym("tau_wave", 6)
    nu_dot = ca.mtimes(ca.DM(np.linalg.inv(otter.MATRICES.M)), load)
    xdot = still(x, n_cmd) + ca.vertcat(ca.SX.zeros(6), nu_dot, ca.SX.zeros(otter.NU))
    return ca.Function("otter6dof_loaded", [x, ca.vertcat(n_cmd, load)], [xdot], ["x", "u"], ["xdot"])


def _components(sea: Sea):
    """The sea's wavenumbers along world x and y, as CasADi columns (M)."""
    return ca.DM(sea.k * np.cos(sea.direction)), ca.DM(sea.k * np.sin(sea.direction))


def component_transfer(sea: Sea, mats: otter.OtterMatrices = otter.MATRICES) -> ca.Function:
    """'otter_wave_transfer': eta (NED pose) -> C (6 M: Re C_i by rows of 3, then Im C_i), the
    load tau = Re sum_i C_i e^{i theta_i} of the sea's components on the waterplane's points
    about the hull at eta, theta_i the components' phases at its CO (`spectral_load`)."""
    eta = ca.SX.sym("eta", 6)
    x, y = points_world(eta)
    centre_x, centre_y = otter.world_xy(eta[0], eta[1])
    kx, ky = _components(sea)
    phase = ca.mtimes(kx, x - centre_x) + ca.mtimes(ky, y - centre_y)  # (M, points): k_i . d_j
    ratio, _ = shelter(x, sea.calm_x, sea.calm_ratio, sea.calm_width, ca.exp)
    weights = ca.DM(_fit()) * ca.repmat(ratio, 3, 1)  # (3, points)
    f_re, f_im = ca.mtimes(ca.cos(phase), weights.T), ca.mtimes(ca.sin(phase), weights.T)  # (M, 3)
    hrp = HEAVE_ROLL_PITCH
    stiffness, damping = ca.DM(mats.G[hrp, hrp].T), ca.DM(mats.D[hrp, hrp].T)
    a, omega = ca.repmat(ca.DM(sea.amplitude), 1, 3), ca.repmat(ca.DM(sea.omega), 1, 3)
    c_re = a * (ca.mtimes(f_re, stiffness) + omega * ca.mtimes(f_im, damping))  # G F - i omega D F
    c_im = a * (ca.mtimes(f_im, stiffness) - omega * ca.mtimes(f_re, damping))
    return ca.Function("otter_wave_transfer", [eta], [ca.vertcat(ca.vec(c_re.T), ca.vec(c_im.T))],
                       ["eta"], ["transfer"])


def spectral_load(sea: Sea) -> ca.Function:
    """'otter_wave_load': tau_wave (6, body axes) at the NED pose eta and time t (s) from the
    components' transfer (component_transfer) at a nearby pose: exactly load_function's at that
    pose, and the hull's motion since then moves each component's phase at CO."""
    eta, t = ca.SX.sym("eta", 6), ca.SX.sym("t")
    m = sea.amplitude.size
    transfer = ca.SX.sym("transfer", 6 * m)
    kx, ky = _components(sea)
    centre_x, centre_y = otter.world_xy(eta[0], eta[1])
    theta = kx * centre_x + ky * centre_y - ca.DM(sea.omega) * t + ca.DM(sea.phase)
    c_re, c_im = ca.reshape(transfer[:3 * m], 3, m), ca.reshape(transfer[3 * m:], 3, m)
    load = ca.mtimes(c_re, ca.cos(theta)) - ca.mtimes(c_im, ca.sin(theta))
    return ca.Function("otter_wave_load", [eta, t, transfer], [ca.vertcat(ca.SX.zeros(2), load, 0)],
                       ["eta", "t", "transfer"], ["tau_wave"])


@functools.cache
def _transfer(sea: Sea) -> ca.Function:
    """component_transfer of `sea` with the Otter's own matrices, made once per sea."""
    return component_transfer(sea)


def expected_tilt(sea: Sea, eta) -> float:
    """E[roll^2 + pitch^2] (rad^2) of the hull at the NED pose eta on `sea`: its linear response
    to each component's load over its waterplane (component_transfer), summed over the components
    (random phases), plus its trim under the payload. What the USV's IMU measures in the long run
    there, noise aside: the true expected squared tilt that a learned map is judged against."""
    m, mats = sea.amplitude.size, otter.MATRICES
    rest = np.array([eta[0], eta[1], mats.trim[0], mats.trim[1], mats.trim[2], eta[5]], dtype=float)
    c = np.asarray(_transfer(sea)(rest), dtype=float).reshape(-1)
    load = np.zeros((m, 6), dtype=complex)
    load[:, HEAVE_ROLL_PITCH] = c[: 3 * m].reshape(m, 3) + 1j * c[3 * m :].reshape(m, 3)
    # the components' phases go as -omega t: each responds as X e^{-i omega t}
    response = [np.linalg.solve(-w**2 * mats.M - 1j * w * mats.D + mats.G, f) for w, f in zip(sea.omega, load)]
    variance = sum(0.5 * (abs(x[3]) ** 2 + abs(x[4]) ** 2) for x in response)
    return float(variance + mats.trim[1] ** 2 + mats.trim[2] ** 2)
