"""The irregular sea (landing.models.sea) against wavespectra, a well-kept implementation of the
JONSWAP and of cos-2s spreading (a test-only dependency, see requirements.txt), and against itself:
the surface's Hs and Tp, its shelter field, its derivatives, its CasADi twin, its seeding."""
from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
import xarray as xr
from scipy.signal import welch  # scipy comes with wavespectra
from wavespectra.construct.direction import cartwright
from wavespectra.construct.frequency import jonswap as reference_jonswap
from wavespectra.construct.frequency import pierson_moskowitz as reference_pierson_moskowitz

from landing import config
from landing.models.sea import Sea, jonswap, spreading

RECORD = 1200.0  # s, 20 minutes: the usual length of a sea-state record
SAMPLE = 0.1  # s; the highest component is below 1 Hz
WELCH_SEGMENT = 512  # samples: 46 segments give a steady peak, which wavespectra's tp refines by a parabola
SEEDS = (1, 2, 3)


@pytest.fixture(scope="module")
def sea_cfg():
    return config.load("sea")


def _seeded(cfg: dict, seed: int) -> dict:
    return {**cfg, "sim": {**cfg["sim"], "seed": seed}}


def _energy_band(density: np.ndarray, grid: np.ndarray, share: float = 0.99) -> np.ndarray:
    """Mask of the grid points between the quantiles (1 -/+ share)/2 of the density: where the energy is."""
    cdf = np.cumsum(density) / np.sum(density)
    return (cdf >= (1 - share) / 2) & (cdf <= (1 + share) / 2)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 7.0])
def test_the_spectrum_is_wavespectras_jonswap(gamma):
    hs, tp = 1.3, 3.5
    freq = np.arange(0.02, 3.0, 1e-4)  # Hz: wavespectra scales its sampled spectrum to hs
    build = reference_pierson_moskowitz if gamma == 1.0 else reference_jonswap
    extra = {} if gamma == 1.0 else {"gamma": gamma}
    reference = build(freq=freq, fp=1 / tp, hs=hs, **extra).values  # m^2/Hz
    ours = 2 * math.pi * jonswap(2 * math.pi * freq, hs, tp, gamma)  # m^2 s/rad -> m^2/Hz
    band = _energy_band(reference, freq)
    error = np.max(np.abs(ours[band] / reference[band] - 1))
    print(f"gamma {gamma}: largest relative difference over 99 % of the energy {error:.1e}")
    assert error < 0.01


@pytest.mark.parametrize("s", [1.0, 10.0, 75.0])
def test_the_spreading_is_wavespectras_cos_2s(s):
    directions = np.arange(0.0, 360.0, 0.25)  # deg
    mean = 180.0  # the energy away from the ends, where both are 0
    dspr = math.degrees(math.sqrt(2 / (s + 1)))  # wavespectra's spread for this s (its s = 2/dspr^2 - 1)
    reference = cartwright(dir=directions, dm=mean, dspr=dspr).values  # 1/deg
    ours = spreading(np.radians(directions), math.radians(mean), s) * math.pi / 180
    band = _energy_band(reference, directions)
    assert np.max(np.abs(ours[band] / reference[band] - 1)) < 0.01


def test_the_headings_follow_the_spreading():
    """For cos-2s, E[cos(theta - mean)] = s / (s + 1), and the headings' circular mean is the mean."""
    s, mean, m = 10.0, math.radians(30.0), 20000
    sea = Sea.generate(hs=1.0, tp=3.5, gamma=3.3, direction=mean, spreading_s=s, components=m, seed=1,
                       calm_x=0.0, calm_hs=1.0, calm_width=1.0)
    deviation = sea.direction - mean
    sampling = 4 * np.std(np.cos(deviation)) / math.sqrt(m)  # four standard errors
    assert abs(np.mean(np.cos(deviation)) - s / (s + 1)) < sampling
    assert abs(math.atan2(np.mean(np.sin(deviation)), np.mean(np.cos(deviation)))) < sampling


def _measured(sea: Sea, x: float) -> tuple[float, float]:
    """Hs (4 sigma) and Tp (the peak of a Welch periodogram) of 20 minutes of elevation at (x, 0)."""
    elevation = sea.elevation(x, 0.0, np.arange(0.0, RECORD, SAMPLE))
    freq, psd = welch(elevation, fs=1 / SAMPLE, nperseg=WELCH_SEGMENT)
    tp = float(xr.DataArray(psd, coords={"freq": freq}, dims=["freq"]).spec.tp(smooth=True))
    return 4 * float(np.std(elevation)), tp


@pytest.mark.parametrize("seed", SEEDS)
def test_twenty_minutes_of_open_water_have_the_hs_and_tp_asked(sea_cfg, seed):
    sea = Sea.from_config(_seeded(sea_cfg, seed))
    open_water = sea_cfg["sea"]["calm_x"] - 10 * sea_cfg["sea"]["calm_width"]
    hs, tp = _measured(sea, open_water)
    print(f"seed {seed}: Hs {hs / sea_cfg['sea']['hs'] - 1:+.2%}, Tp {tp / sea_cfg['sea']['tp'] - 1:+.2%}")
    assert hs == pytest.approx(sea_cfg["sea"]["hs"], rel=0.05)
    assert tp == pytest.approx(sea_cfg["sea"]["tp"], rel=0.05)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_shelter_field_gives_the_local_hs(sea_cfg, seed):
    sea = Sea.from_config(_seeded(sea_cfg, seed))
    calm_x, width = sea_cfg["sea"]["calm_x"], sea_cfg["sea"]["calm_width"]
    assert float(sea.local_hs(calm_x)) == pytest.approx(sea_cfg["sea"]["calm_hs"], rel=1e-12)
    for x in (calm_x, calm_x - width / 2, calm_x - 2 * width):  # the lee, its edge, near open water
        hs, _ = _measured(sea, x)
        print(f"seed {seed}, x {x:g} m: Hs {hs:.3f} m, the field's {float(sea.local_hs(x)):.3f} m")
        assert hs == pytest.approx(float(sea.local_hs(x)), rel=0.05)


def test_slope_and_rate_are_the_derivatives_of_the_elevation(sea_cfg):
    """The analytic slope (with the shelter's gradient) and rate against CasADi's AD of the elevation."""
    surface = Sea.from_config(sea_cfg).casadi_surface()
    x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
    out = surface(x, y, t)
    check = ca.Function("check", [x, y, t], [ca.jacobian(out[0], ca.vertcat(x, y, t)).T - out[1:]])
    for point in np.random.default_rng(0).uniform([0, -30, 0], [80, 30, 600], (50, 3)):
        assert np.max(np.abs(np.ravel(check(*point)))) < 1e-12


def test_numpy_and_casadi_surfaces_agree(sea_cfg):
    sea = Sea.from_config(sea_cfg)
    points = np.random.default_rng(0).uniform([-50, -50, 0], [100, 50, 1200], (200, 3))
    numeric = np.array(sea.surface(points[:, 0], points[:, 1], points[:, 2])).T
    casadi = np.array(sea.casadi_surface().map(len(points))(*points.T)).T
    np.testing.assert_allclose(casadi, numeric, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(numeric[:, 0], sea.elevation(points[:, 0], points[:, 1], points[:, 2]))
    np.testing.assert_array_equal(numeric[:, 1:3].T, sea.slope(points[:, 0], points[:, 1], points[:, 2]))
    np.testing.assert_array_equal(numeric[:, 3], sea.vertical_velocity(points[:, 0], points[:, 1], points[:, 2]))


def test_the_numpy_methods_broadcast(sea_cfg):
    sea = Sea.from_config(sea_cfg)
    grid = sea.elevation(np.linspace(0, 40, 5)[:, None], 0.0, np.linspace(0, 10, 7))
    assert grid.shape == (5, 7)
    assert grid[1, 3] == pytest.approx(sea.elevation(10.0, 0.0, 5.0), abs=1e-14)


def test_the_seed_decides_the_sea(sea_cfg):
    same, other = Sea.from_config(sea_cfg), Sea.from_config(sea_cfg)
    reseeded = Sea.from_config(_seeded(sea_cfg, sea_cfg["sim"]["seed"] + 1))
    for name in ("omega", "direction", "phase"):
        np.testing.assert_array_equal(getattr(same, name), getattr(other, name))
        assert not np.allclose(getattr(same, name), getattr(reseeded, name))


def test_a_sea_is_frozen(sea_cfg):
    sea = Sea.from_config(sea_cfg)
    with pytest.raises(ValueError):
        sea.phase[0] = 0.0


def test_the_papers_scenarios_stay_on_the_papers_wave():
    for name in ("cooperative", "calm", "ride_the_wave"):
        assert config.load(name)["wave_model"] == "paper"


def test_calm_water_rougher_than_open_water_is_refused():
    with pytest.raises(config.ConfigError, match="sea.calm_hs"):
        config.load("sea", ["sea.calm_hs=1.5"])


def _footprint_tilt_variance(sea: Sea, x: float, length: float, beam: float, record: float, sample: float) -> float:
    """E[|mean grad eta|^2] under a length x beam footprint centred at (x, 0), heading +x, over the
    record: the slope a rigid hull lying on the surface under it would take, averaged numerically."""
    along, across = np.meshgrid(np.linspace(-length / 2, length / 2, 11), np.linspace(-beam / 2, beam / 2, 7))
    squares = []
    for t in np.array_split(np.arange(0.0, record, sample), 100):  # chunks: points x times x components
        eta_x, eta_y = sea.slope(x + along.ravel()[None, :], across.ravel()[None, :], t[:, None])
        squares.append(eta_x.mean(axis=1) ** 2 + eta_y.mean(axis=1) ** 2)
    return float(np.mean(np.concatenate(squares)))


@pytest.mark.parametrize("tp", [20.0, 3.5])
def test_the_hull_tilt_the_ocps_know_is_the_slope_under_its_footprint(sea_cfg, tp):
    # Over waves far longer than the 2 m x 1.08 m Otter as over waves about as long as it
    # (landing.models.sea.Sea.hull_tilt_variance, the sinc of each axis, against a grid 0.2 m apart:
    # at Tp = 3.5 s the shortest component is 2.1 m long)
    sea = Sea.from_config({**sea_cfg, "sea": {**sea_cfg["sea"], "tp": tp}})
    x = sea.calm_x - 8 * sea.calm_width  # open water
    scale = tp / 3.5  # the same number of waves and of samples a wave
    measured = _footprint_tilt_variance(sea, x, 2.0, 1.08, RECORD * scale, SAMPLE * scale)
    # a record of N waves gives a variance to ~ sqrt(2 / N) (components beat): 4-8 % here
    assert abs(sea.hull_tilt_variance(2.0, 1.08) / measured - 1) < 0.12


def test_waves_shorter_than_the_hull_tilt_it_less_than_the_slope_at_a_point(sea_cfg):
    sea = Sea.from_config({**sea_cfg, "sea": {**sea_cfg["sea"], "tp": 1.2}})  # 2.2 m at the peak
    eta_x, eta_y = sea.slope(sea.calm_x - 8 * sea.calm_width, 0.0, np.arange(0.0, RECORD, SAMPLE))
    assert sea.hull_tilt_variance(2.0, 1.08) < 0.5 * float(np.mean(eta_x**2 + eta_y**2))
