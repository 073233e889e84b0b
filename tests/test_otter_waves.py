"""The Otter in the waves (landing.models.otter_waves, the sea's plant in landing.sim.waters):
the load against the restoring matrix it must agree with, and the hull's response against the
physics of a floating body in regular waves and in free decay."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from landing import config
from landing.models import otter, otter_waves
from landing.models.sea import GRAVITY, Sea
from landing.sim.plants import Plants
from landing.sim.waters import SeaWater

P, MATS = otter.PARAMS, otter.MATRICES
HRP = otter_waves.HEAVE_ROLL_PITCH
STEP, SUBSTEPS = 0.002, 10  # the simulator's: sim.step, and substeps per 20 ms tick
TICK = STEP * SUBSTEPS
PAYLOAD_WEIGHT = P.m_payload * P.g  # N; otter.py applies it on top of G (g_0), at r_p
# Both propellers in reverse against the payload's forward push at the trim (otter.py: g_0 along
# the pitched body x): the hull then floats at rest, as a seakeeping response is defined.
HOLD = -math.sqrt(PAYLOAD_WEIGHT * math.sin(-MATS.trim[2]) / 2 / P.k_neg)


def regular_wave(amplitude: float, period: float, direction_deg: float) -> Sea:
    """A regular deep-water wave as a one-component Sea without shelter."""
    omega = 2 * math.pi / period
    return Sea(hs=4 * amplitude / math.sqrt(2), tp=period, amplitude=[amplitude], omega=[omega],
               k=[omega**2 / GRAVITY], direction=[math.radians(direction_deg)], phase=[0.0],
               calm_x=0.0, calm_ratio=1.0, calm_width=1.0)


def at_rest(offset=None) -> np.ndarray:
    """The hull at its static trim (plus `offset` on [eta, nu]), propellers holding it."""
    x = np.zeros(otter.NX)
    x[2:5] = MATS.trim
    if offset is not None:
        x[:12] += offset
    x[12:14] = HOLD
    return x


def simulate(sea: Sea, x0: np.ndarray, duration: float):
    """The sea's plant (SeaWater's tick), ticks of 20 ms: times (s) and states (14, ticks)."""
    tick = SeaWater(sea, 0.0).usv_tick(STEP, SUBSTEPS)
    state = ca.MX.sym("state", otter.NX + 1)
    one = ca.Function("tick", [state], [ca.vertcat(tick(state[:otter.NX], [HOLD, HOLD], state[-1])[:, -1],
                                                   state[-1] + TICK)])
    ticks = round(duration / TICK)
    out = np.array(one.expand().mapaccum(ticks)(np.append(x0, 0.0)))
    return out[-1], out[:otter.NX]


def amplitude(t: np.ndarray, signal: np.ndarray, omega: float) -> float:
    """Amplitude at frequency omega of a least-squares sinusoid plus constant."""
    basis = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    c = np.linalg.lstsq(basis, signal, rcond=None)[0]
    return float(np.hypot(c[1], c[2]))


def response(sea: Sea, periods_settled: int = 4, periods_measured: int = 2) -> dict[str, float]:
    """Steady amplitudes in a regular wave over the wave's at the hull (heading 0: body x is world x):
    heave over the elevation, and pitch over the slope along the hull and roll over the slope across
    it where the wave has one."""
    period = 2 * math.pi / sea.omega[0]
    t, x = simulate(sea, at_rest(), (periods_settled + periods_measured) * period)
    kept = t > periods_settled * period
    t, x = t[kept], x[:, kept]
    elevation, slope_x, slope_y, _ = sea.surface(x[0], -x[1], t)
    wave_slope = sea.k[0] * sea.amplitude[0]

    def ratio(motion, wave):
        return amplitude(t, motion, sea.omega[0]) / amplitude(t, wave, sea.omega[0])

    ratios = {"heave": ratio(-x[2], elevation)}
    if amplitude(t, slope_x, sea.omega[0]) > 1e-6 * wave_slope:
        ratios["pitch"] = ratio(x[4], slope_x)
    if amplitude(t, slope_y, sea.omega[0]) > 1e-6 * wave_slope:
        ratios["roll"] = ratio(x[3], slope_y)  # starboard (body y) is the world's -y: roll follows +slope_y
    return ratios


def period_for_wavelength(wavelength: float) -> float:
    return math.sqrt(2 * math.pi * wavelength / GRAVITY)  # deep water


def test_the_waterplane_stiffness_is_G():
    plane = otter_waves.WATERPLANE
    np.testing.assert_allclose(otter_waves.stiffness(plane), MATS.G[HRP, HRP], rtol=1e-12, atol=1e-9)
    assert np.all(plane.area > 0)
    inner, outer = P.y_pont - P.B_pont / 2, P.y_pont + P.B_pont / 2
    assert np.all((inner < np.abs(plane.y)) & (np.abs(plane.y) < outer))  # the points lie on the pontoons


def test_a_plane_surface_loads_the_hull_with_G_times_its_pose():
    """Still water gives no load; a tilted, rising plane gives G q_s + D q_s', q_s its heave, roll and
    pitch under the hull, whatever the hull's position and heading."""
    x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
    height, rise, slope = 0.3, 0.2, np.array([0.05, -0.08])  # m, m/s, world d/dx and d/dy
    plane = ca.Function("plane", [x, y, t], [ca.vertcat(height + rise * t + slope[0] * x + slope[1] * y,
                                                        slope[0], slope[1], rise)])
    still = ca.Function("still", [x, y, t], [ca.vertcat(0 * x, 0, 0, 0)])
    eta = np.array([3.0, -2.0, 0.1, 0.02, -0.03, 0.7])  # NED pose
    north, west = eta[0], -eta[1]
    psi = eta[5]
    forward = np.array([math.cos(psi), -math.sin(psi)])  # world (x, y) of the body x and y axes
    starboard = np.array([-math.sin(psi), -math.cos(psi)])
    at_co = height + rise * 1.5 + slope @ [north, west]
    pose = [-at_co, -slope @ starboard, slope @ forward]  # heave NED, roll starboard down, pitch bow up
    expected = MATS.G[HRP, HRP] @ pose + MATS.D[HRP, HRP] @ [-rise, 0, 0]
    load = np.ravel(otter_waves.load_function(plane)(eta, 1.5))
    np.testing.assert_allclose(load[HRP], expected, rtol=1e-10)
    np.testing.assert_array_equal(load[[0, 1, 5]], 0)
    np.testing.assert_array_equal(np.ravel(otter_waves.load_function(still)(eta, 1.5)), 0)


def test_in_long_waves_heave_follows_the_surface_and_pitch_its_slope():
    """A 20 s wave, 312 hull lengths long. Heave within 1 %: what is left of the quasi-static limit
    is (T_n / T)^2, below 0.3 %. Pitch overshoots the slope, by less than 7 %, for the Otter model's
    own reasons, not the load's (which is exactly G times the slope, test above): the payload's
    weight, which otter.py applies on top of G at r_p, 0.35 m above CO, lowers the pitch stiffness
    (+3.8 % in the plant's linearisation), and the heave's acceleration couples into pitch through
    the mass matrix (M35 = -m x_g: the CG lies 0.15 m ahead of CO; +2.2 %), a share that does not
    vanish in longer waves since the slope, like the acceleration, goes as omega^2. Beam on, the
    roll overshoots the slope by the payload's term, G44 / (G44 - W |z_p|) (9.7 %), to 1 %."""
    head = response(regular_wave(0.5, 20.0, 0.0))
    assert head["heave"] == pytest.approx(1.0, abs=0.01)
    assert 1.0 < head["pitch"] < 1.07
    beam = response(regular_wave(0.5, 20.0, 90.0))
    assert beam["heave"] == pytest.approx(1.0, abs=0.01)
    g44 = MATS.G[3, 3]
    assert beam["roll"] == pytest.approx(g44 / (g44 + PAYLOAD_WEIGHT * P.r_p[2]), rel=0.01)


def test_in_waves_shorter_than_the_hull_the_response_falls_towards_zero():
    """Head waves of 1, 1/2 and 1/4 hull length: crests and troughs share the waterplane and their
    loads cancel along it, so heave (over the wave's amplitude) and pitch (over its slope) fall;
    at a quarter of the hull's length both are a small fraction of the long-wave response of 1.
    (There the stations sample the wave 2.5 times per wavelength and the load they sum is about
    4/3 of the continuous waterplane's: small either way.)"""
    ratios = [response(regular_wave(0.01, period_for_wavelength(P.L * f), 0.0), periods_settled=20,
                       periods_measured=10) for f in (1.0, 0.5, 0.25)]
    heave, pitch = [r["heave"] for r in ratios], [r["pitch"] for r in ratios]
    assert heave == sorted(heave, reverse=True) and pitch == sorted(pitch, reverse=True)
    assert heave[-1] < 0.15 and pitch[-1] < 0.05


def _payload_stiffness() -> np.ndarray:
    """How the payload's weight W at r_p (g_0, on top of G) changes the generalised force about
    CO per unit of roll and pitch, linearised at level attitude: the weight's body components
    W (-theta, phi, 1) and their moments r_p x F."""
    x_p, _, z_p = P.r_p
    stiffness = np.zeros((6, 6))
    stiffness[0, 4], stiffness[1, 3] = PAYLOAD_WEIGHT, -PAYLOAD_WEIGHT  # surge from pitch, sway from roll
    stiffness[3, 3] = stiffness[4, 4] = PAYLOAD_WEIGHT * z_p  # destabilising: the payload sits above CO
    stiffness[5, 3] = -PAYLOAD_WEIGHT * x_p  # yaw from roll
    return stiffness


def _linear_modes():
    """Eigenvalues and eigenvectors of M q'' + D q' + (G + payload) q = 0 (q = eta, small motions)
    with an oscillating part: the heave, roll and pitch modes, coupled by M and G."""
    stiffness = MATS.G + _payload_stiffness()
    system = np.block([[np.zeros((6, 6)), np.eye(6)],
                       [-np.linalg.solve(MATS.M, stiffness), -np.linalg.solve(MATS.M, MATS.D)]])
    values, vectors = np.linalg.eig(system)
    keep = values.imag > 1e-6
    return values[keep], vectors[:, keep]


def _prony(signal: np.ndarray, dt: float) -> complex:
    """The pole lambda of a damped sinusoid y_n = A e^{sigma n dt} cos(omega n dt + phi):
    y_n = 2 e^{sigma dt} cos(omega dt) y_{n-1} - e^{2 sigma dt} y_{n-2}, by least squares."""
    (a1, a2), *_ = np.linalg.lstsq(np.column_stack([signal[1:-1], signal[:-2]]), signal[2:], rcond=None)
    root = max(np.roots([1.0, -a1, -a2]), key=lambda z: z.imag)
    return complex(np.log(root) / dt)


def test_free_decay_gives_the_natural_periods_of_G_and_the_mass_matrix():
    """The hull released in still water from each coupled mode oscillates at that mode's damped
    period and decays at its rate, to 1 %. The modes are those of M (with added mass), D and G (with
    the payload's weight, above): heave and pitch are coupled through G35 and M35, roll through M24
    (sway), so their periods are not the uncoupled 2 pi sqrt(M_ii / G_ii)."""
    still = regular_wave(0.0, 10.0, 0.0)
    _, settled = simulate(still, at_rest(), 20.0)
    rest = settled[:, -1]
    values, vectors = _linear_modes()
    for value, vector in zip(values, vectors.T):
        shape = np.real(vector / vector[np.argmax(np.abs(vector[:6]))])  # largest displacement 1
        x0 = rest.copy()
        x0[:12] += 0.02 * shape[:12]  # the hull's rates are nu; at rest they are eta's rates
        _, x = simulate(still, x0, 3.0)
        dof = int(np.argmax(np.abs(shape[2:5]))) + 2
        measured = _prony(x[dof] - rest[dof], TICK)
        assert 2 * math.pi / measured.imag == pytest.approx(2 * math.pi / value.imag, rel=0.01)
        assert measured.real == pytest.approx(value.real, rel=0.01)


def test_on_a_sea_the_deck_is_the_pad_on_the_hull_and_the_imu_reads_the_hull():
    """The sea's plants: the deck's height is the pad's, deck_height above CO on the heaving,
    rolling, pitching hull, its vertical speed at contact the pad's, and the tilt (touchdown and
    IMU) the hull's own roll and pitch, with no proxy."""
    cfg = config.load("sea", ["usv.deck_height=0.3", "sim.stop_at_touchdown=false"])
    plants = Plants(cfg)
    idle_uav, idle_usv = np.array(cfg["uav"]["input_reference"]), np.zeros(otter.NU)
    for _ in range(100):  # 2 s in open water: the hull heaves, rolls and pitches
        plants.advance(idle_uav, idle_usv, stop_at_water=False, stop_at_deck=False)
    usv = plants.usv
    z, roll, pitch = usv[2], usv[3], usv[4]
    assert min(abs(roll), abs(pitch)) > 1e-3
    assert plants.deck == pytest.approx(-z + 0.3 * math.cos(roll) * math.cos(pitch), abs=1e-12)
    np.testing.assert_array_equal(plants.attitude(usv[0:6], plants.t), [roll, pitch])
    assert plants.deck_tilt(usv, plants.t) == pytest.approx(math.degrees(math.acos(math.cos(roll) * math.cos(pitch))))

    plants.uav[0:3] = [usv[0], -usv[1], plants.deck + 0.06]  # just above the pad, falling onto it
    plants.uav[3:6] = [0.0, 0.0, -1.0]
    contact = plants.advance(idle_uav, idle_usv, stop_at_water=False)
    assert contact is not None and contact.kind == "deck"
    pad = np.array([0.0, 0.0, -0.3])
    velocity_ned = otter.rotation(*plants.usv[3:6]).full() @ (plants.usv[6:9] + np.cross(plants.usv[9:12], pad))
    assert contact.deck_v_z == pytest.approx(-velocity_ned[2], abs=0.01)  # one substep's difference
    assert contact.deck_tilt == pytest.approx(plants.deck_tilt(plants.usv, contact.t))


def test_the_plants_load_by_component_is_the_load_over_the_points():
    """The plant sums the sea's load by component (otter_waves.spectral_load), from the components'
    transfer over the waterplane made once a tick. At the pose the transfer was made at it is the
    load over the points (load_function) of the same sea, shelter and all; 20 ms later, with the
    hull moving at 2 m/s and turning at the USV's bound (0.5 rad/s), it is within 1 % of the load's
    own size."""
    cfg = config.load("sea")
    sea = Sea.from_config(cfg)
    over_points = otter_waves.load_function(sea.casadi_surface())
    transfer, by_component = otter_waves.component_transfer(sea), otter_waves.spectral_load(sea)
    rng = np.random.default_rng(7)
    for x in (0.0, 20.0, 40.0, 60.0):  # open water, the shelter's flank, the calm line, beyond
        eta = np.array([x, rng.uniform(-5, 5), 0.05, 0.02, -0.03, rng.uniform(-math.pi, math.pi)])
        t = rng.uniform(0, 100)
        exact = np.ravel(over_points(eta, t))
        np.testing.assert_allclose(np.ravel(by_component(eta, t, transfer(eta))), exact,
                                   rtol=1e-9, atol=1e-9 * np.abs(exact).max())
        later = eta + [2 * 0.02 * math.cos(eta[5]), 2 * 0.02 * math.sin(eta[5]), 0, 0, 0, 0.5 * 0.02]
        moved = np.ravel(by_component(later, t + 0.02, transfer(eta)))
        reference = np.ravel(over_points(later, t + 0.02))
        assert np.abs(moved - reference).max() < 0.01 * np.abs(reference).max()
