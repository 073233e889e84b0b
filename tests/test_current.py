"""A current on the Otter: Fossen's model takes it as the velocity relative to the water."""
import numpy as np

from landing import config
from landing.models import otter
from landing.models.integrators import substep_function
from landing.sim import waters


def _drift(current, seconds: float = 120.0, step: float = 0.01) -> np.ndarray:
    """The hull's state after `seconds` with its propellers stopped, from rest heading north."""
    tick = substep_function(otter.full_dynamics(current=current), "drift", step, round(seconds / step))
    return np.asarray(tick(np.zeros(otter.NX), np.zeros(otter.NU)))[:, -1]


def test_a_hull_with_its_propellers_stopped_drifts_with_the_current():
    # In still water the payload's push drifts it slowly ahead; in a current it makes the same way
    # through the water, carried by the current besides.
    still = _drift(None)[6:8]
    assert still[0] > 0.05  # m/s: the push is there to be kept
    for north, east in ((0.5, 0.0), (0.0, 0.3), (-0.4, 0.4)):
        x = _drift((north, east))
        psi, u, v = x[5], x[6], x[7]
        c, s = np.cos(psi), np.sin(psi)
        through_water = [u - (c * north + s * east), v - (-s * north + c * east)]  # body axes
        assert np.allclose(through_water, still, atol=0.005), (through_water, still, north, east)


def test_the_scenario_s_current_is_in_the_world_frame():
    cfg = config.load("sea", ["current.speed=0.5", "current.direction=90"])  # towards world +y: west
    north, east = waters.current(cfg)
    assert abs(north) < 1e-12 and abs(east + 0.5) < 1e-12
    assert waters.current(config.load("calm")) is None  # none on the paper's scenarios
