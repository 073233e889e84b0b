"""The Otter USV models against Fossen's own simulator (tests/data, see its README)."""
from __future__ import annotations

import csv
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from landing.models import otter
from landing.models.integrators import rk4

REFERENCE_CSV = Path(__file__).resolve().parent / "data" / "otter_open_loop.csv"
SAMPLE = 0.1  # s, row spacing of the CSV; commands are held over each sample

POSITION = [0, 1, 2]
ANGLES = [3, 4, 5]
VELOCITIES = list(range(6, 12))
PROPELLERS = [12, 13]


@pytest.fixture(scope="module")
def profiles() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """profile -> (states (rows, 14) in STATE_NAMES order, commands (rows, 2))."""
    if not REFERENCE_CSV.is_file():
        pytest.fail(f"reference data missing: {REFERENCE_CSV}")
    rows: dict[str, list[dict[str, str]]] = {}
    with REFERENCE_CSV.open() as fh:
        for row in csv.DictReader(fh):
            rows.setdefault(row["profile"], []).append(row)
    return {
        name: (np.array([[float(r[c]) for c in otter.STATE_NAMES] for r in rs]),
               np.array([[float(r[c]) for c in otter.INPUT_NAMES] for r in rs]))
        for name, rs in rows.items()
    }


@pytest.fixture(scope="module")
def full():
    return otter.full_dynamics()


def fossen_euler_sample(f: ca.Function, h: float) -> ca.Function:
    """One sample of Fossen's simulator loop: Euler on nu and n, then eta with the new nu."""
    x0, u = ca.SX.sym("x", otter.NX), ca.SX.sym("u", otter.NU)
    x = x0
    for _ in range(round(SAMPLE / h)):
        rates = x[6:14] + h * f(x, u)[6:14]
        eta = x[0:6] + h * f(ca.vertcat(x[0:6], rates), u)[0:6]
        x = ca.vertcat(eta, rates)
    return ca.Function("euler_sample", [x0, u], [x])


def rk4_sample(f: ca.Function, h: float) -> ca.Function:
    x, u = ca.SX.sym("x", f.size1_in(0)), ca.SX.sym("u", otter.NU)
    return ca.Function("rk4_sample", [x, u], [rk4(f, x, u, SAMPLE, round(SAMPLE / h))])


def simulate(sample: ca.Function, x0, cmds: np.ndarray) -> np.ndarray:
    """States at every CSV row: cmds[k] held from row k to row k + 1."""
    steps = sample.mapaccum(len(cmds) - 1)(x0, cmds[:-1].T)
    return np.vstack([x0, np.array(steps).T])


def max_error(a: np.ndarray, b: np.ndarray, cols: list[int]) -> float:
    return float(np.abs(a[:, cols] - b[:, cols]).max())


def test_api():
    assert otter.NX == len(otter.STATE_NAMES) == 14
    assert otter.NX_REDUCED == len(otter.REDUCED_STATE_NAMES) == 8
    assert otter.NU == len(otter.INPUT_NAMES) == 2
    f, fr = otter.full_dynamics(), otter.reduced_dynamics()
    assert (f.name(), f.size1_in(0), f.size1_in(1), f.size1_out(0)) == ("otter6dof", 14, 2, 14)
    assert (fr.name(), fr.size1_in(0), fr.size1_in(1), fr.size1_out(0)) == ("otter3dof", 8, 2, 8)
    x14 = np.arange(14.0)
    x8 = otter.reduce_state(x14)
    assert [otter.STATE_NAMES[i] for i in otter.REDUCED_INDICES] == list(otter.REDUCED_STATE_NAMES)
    np.testing.assert_array_equal(x8, [0, 1, 5, 6, 7, 11, 12, 13])
    np.testing.assert_array_equal(otter.reduce_state(otter.expand_state(x8)), x8)
    assert otter.reduce_state(np.zeros((3, 14))).shape == (3, 8)


def test_parameters_match_reference():
    p = otter.PARAMS
    assert (p.L, p.B, p.m, p.T_n, p.y_prop) == (2.0, 1.08, 80.0, 0.1, (-0.395, 0.395))
    assert p.k_pos == pytest.approx(0.01108) and p.k_neg == pytest.approx(0.006445)
    assert p.n_max == pytest.approx(103.93, abs=5e-3) and p.n_min == pytest.approx(-101.74, abs=5e-3)
    assert p.k_pos * p.n_max**2 == pytest.approx(119.7, abs=0.05)
    assert p.k_neg * p.n_min**2 == pytest.approx(66.7, abs=0.05)
    with pytest.raises(AttributeError):
        p.m_payload = 0.0


def test_matrices_match_reference():
    mats = otter.MATRICES
    np.testing.assert_allclose(np.diag(mats.M), [85.5, 162.5, 135, 24.89, 45.48, 42.65], atol=5e-3)
    for (i, j), value in {(0, 4): -19.75, (1, 3): 19.75, (1, 5): 12.25, (2, 4): -12.25, (3, 5): 5.54}.items():
        assert mats.M[i, j] == pytest.approx(value, abs=5e-3)
    np.testing.assert_allclose(mats.M, mats.M.T, atol=1e-12)
    np.testing.assert_allclose(np.diag(mats.D), [77.55, 162.5, 605.4, 62.07, 266.6, 42.65], atol=5e-3)
    np.testing.assert_allclose(mats.D, np.diag(np.diag(mats.D)))
    for (i, j), value in {(2, 2): 7541, (3, 3): 967, (4, 4): 2743, (2, 4): 1508, (4, 2): 1508}.items():
        assert mats.G[i, j] == pytest.approx(value, abs=0.5)
    planar = np.ix_(otter.PLANAR_DOF, otter.PLANAR_DOF)
    np.testing.assert_allclose(mats.M[planar], [[85.5, 0, 0], [0, 162.5, 12.25], [0, 12.25, 42.65]], atol=5e-3)


def test_command_saturation_and_thrust():
    f = otter.full_dynamics()
    p = otter.PARAMS
    xdot = np.array(f(np.zeros(14), [500.0, -500.0])).ravel()
    np.testing.assert_allclose(xdot[12:14], [p.n_max / p.T_n, p.n_min / p.T_n])
    # At rest, M nu' changes by exactly tau. Opposite speeds: k_pos != k_neg leaves a net
    # surge force, and the left (forward) propeller turns the bow to starboard (+r).
    x = np.zeros(14)
    x[12:14] = [50.0, -50.0]
    tau = otter.MATRICES.M @ (np.array(f(x, [0, 0]) - f(np.zeros(14), [0, 0])).ravel()[6:12])
    thrust = 2500 * np.array([p.k_pos, -p.k_neg])
    np.testing.assert_allclose(tau, [thrust.sum(), 0, 0, 0, 0, 0.395 * (thrust[0] - thrust[1])], atol=1e-9)


def test_reduced_model_is_twice_differentiable():
    fr = otter.reduced_dynamics()
    x, u = ca.SX.sym("x", 8), ca.SX.sym("u", 2)
    xdot = fr(x, u)
    hess = ca.Function("h", [x, u], [ca.hessian(ca.sum1(xdot), ca.vertcat(x, u))[0]])
    value = np.array(hess([1.0, -2.0, 0.3, 1.2, 0.1, -0.2, 70.0, 40.0], [80.0, 30.0]))
    assert np.all(np.isfinite(value)) and np.abs(value).max() > 0


@pytest.mark.parametrize("name", ["straight", "turn", "reverse", "zigzag"])
def test_fossen_euler_replicates_reference(profiles, full, name):
    states, cmds = profiles[name]
    sim = simulate(fossen_euler_sample(full, 0.02), states[0], cmds)
    # Measured 5.0e-8 in every profile: the CSV's 9 significant digits (n ~ 80 rad/s).
    assert max_error(sim, states, list(range(otter.NX))) < 1e-6


@pytest.mark.parametrize("name", ["straight", "turn", "reverse", "zigzag"])
def test_rk4_close_to_reference(profiles, full, name):
    states, cmds = profiles[name]
    sim = simulate(rk4_sample(full, 0.01), states[0], cmds)
    # RK4 at 0.01 s is converged (measured <= 2.8e-5 from RK4 at 0.005 s), so what is left is
    # the reference's own Euler error. Measured maxima over the four profiles: positions
    # 4.9 cm, angles 5.5 mrad, velocities 0.014 m/s or rad/s, propellers 3.6 rad/s (Euler's
    # 0.8 per step against exp(-0.2) on the lag); tolerances are those plus ~40 %.
    assert max_error(sim, simulate(rk4_sample(full, 0.005), states[0], cmds), list(range(otter.NX))) < 1e-4
    assert max_error(sim, states, POSITION) < 0.07
    assert max_error(sim, states, ANGLES) < 8e-3
    assert max_error(sim, states, VELOCITIES) < 0.02
    assert max_error(sim, states, PROPELLERS) < 5.0


@pytest.mark.parametrize("name", ["straight", "turn", "zigzag"])
def test_reference_gap_shrinks_with_step(profiles, full, name):
    states, cmds = profiles[name]
    exact = simulate(rk4_sample(full, 0.01), states[0], cmds)
    coarse = simulate(fossen_euler_sample(full, 0.02), states[0], cmds)
    fine = simulate(fossen_euler_sample(full, 0.005), states[0], cmds)
    cols = POSITION + ANGLES + VELOCITIES
    # First order: a 4x smaller step gives a ~4x smaller gap (measured ratio 0.24-0.25).
    assert max_error(fine, exact, cols) < 0.3 * max_error(coarse, exact, cols)


@pytest.mark.parametrize("name", ["straight", "turn"])
def test_reduced_tracks_full(profiles, full, name):
    _, cmds = profiles[name]
    reduced = otter.reduced_dynamics()
    x0 = np.zeros(otter.NX)
    sim_full = simulate(rk4_sample(full, 0.01), x0, cmds)
    sim_reduced = simulate(rk4_sample(reduced, 0.01), otter.reduce_state(x0), cmds)
    # Open loop over 30 s: measured 0.52 m (straight) and 0.43 m (turn), mostly a 1 % surge
    # speed bias from the speed-dependent part of the payload's pitch push.
    drift = np.hypot(*(sim_reduced[:, 0:2] - sim_full[:, 0:2]).T)
    assert drift.max() < 0.75

    # What the MPC sees: 2 s predictions (its horizon) started from the full model's states.
    # Measured at most 0.029 m (straight) and 0.023 m (turn), well under the 0.1 m landing
    # thresholds; asserted with ~70 % margin.
    horizon = round(2.0 / SAMPLE)
    x, u = ca.SX.sym("x", otter.NX_REDUCED), ca.SX.sym("u", otter.NU, horizon)
    predict = ca.Function("predict", [x, u], [rk4_sample(reduced, 0.01).mapaccum(horizon)(x, u)[:, -1]])
    starts = range(len(cmds) - horizon)
    predicted = predict.map(len(starts))(
        otter.reduce_state(sim_full[list(starts)]).T,
        np.hstack([cmds[k:k + horizon].T for k in starts]),
    )
    actual = sim_full[[k + horizon for k in starts]]
    assert np.hypot(*(np.array(predicted)[0:2] - actual[:, 0:2].T)).max() < 0.05
