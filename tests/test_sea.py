"""The irregular sea (landing.models.sea): its surface, CasADi twin and seeding."""
from __future__ import annotations

import numpy as np
import pytest

from landing import config
from landing.models.sea import Sea


@pytest.fixture(scope="module")
def sea_cfg():
    return config.load("sea")


def test_numpy_and_casadi_surfaces_agree(sea_cfg):
    sea = Sea.from_config(sea_cfg)
    points = np.random.default_rng(0).uniform([-50, -50, 0], [100, 50, 1200], (200, 3))
    numeric = np.array(sea.surface(points[:, 0], points[:, 1], points[:, 2])).T
    casadi = np.array(sea.casadi_surface().map(len(points))(*points.T)).T
    np.testing.assert_allclose(casadi, numeric, rtol=0, atol=1e-12)


def test_the_seed_decides_the_sea(sea_cfg):
    same, other = Sea.from_config(sea_cfg), Sea.from_config(sea_cfg)
    reseeded = Sea.from_config({**sea_cfg, "sim": {**sea_cfg["sim"], "seed": sea_cfg["sim"]["seed"] + 1}})
    for name in ("omega", "direction", "phase"):
        np.testing.assert_array_equal(getattr(same, name), getattr(other, name))
        assert not np.allclose(getattr(same, name), getattr(reseeded, name))
