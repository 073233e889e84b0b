"""The simulator's USV side of the learned wave map (wave_map = learned).

At each USV state it turns the measured roll and pitch into a tilt observation
phi^2 at the hull's (x, y, t) (eq. (5)) and feeds the learner of the scenario's
learning.model: the periodic map (landing.wavemap.gp, which also works on its
fit, `learning.fit_budget` likelihood evaluations a state) or the tilt field
(landing.wavemap.field_learner). Every `learning.publish_interval` it publishes
the learner's map as a WAVE_MAP message, before that state, so that both
controllers solve with it in the same tick.
"""
from __future__ import annotations

import time

import numpy as np

from landing.bus import channels
from landing.bus.wave_map import US_PER_SECOND, to_message
from landing.models import otter
from landing.wavemap import field_learner, gp


def learner(learning: dict) -> gp.WaveMapLearner | field_learner.FieldLearner:
    """The learner of `learning.model`, from the scenario's [learning]."""
    if learning["model"] == "field":
        return field_learner.FieldLearner(learning["window"], learning["field_memory"], learning["field_settle"])
    return gp.WaveMapLearner(learning["observation_interval"], learning["refit_interval"],
                             tuple(learning["period_bounds"]), recent=learning["recent_observations"],
                             spacing=learning["memory_spacing"], fit_budget=learning["fit_budget"])


class WaveMapper:
    def __init__(self, learning: dict, usv_period: float):
        self.learner = learner(learning)
        self.publish_every = round(learning["publish_interval"] / usv_period)  # USV states
        self._states = 0
        self.update_ms: list[float] = []  # wall time of each estimate (refits included)

    def on_usv_state(self, publish, usv_eta: np.ndarray, measured_attitude, t: float) -> None:
        """One USV state: its NED pose and measured [roll, pitch] (rad) at t (s);
        `publish(channel, bytes)` sends the map."""
        start = time.perf_counter()
        roll, pitch = measured_attitude
        x, y = otter.world_xy(float(usv_eta[0]), float(usv_eta[1]))
        self.learner.observe(x, y, t, float(gp.tilt_squared(pitch, roll)))
        estimate = self.learner.estimate(t)
        self.update_ms.append(1000.0 * (time.perf_counter() - start))
        self._states += 1
        if self._states % self.publish_every == 0:
            publish(channels.channel("WAVE_MAP"), to_message(estimate, round(t * US_PER_SECOND)).encode())

    def metrics(self) -> dict[str, float]:
        """The learner's cost in the simulator's loop (wall ms per USV state), for RUN_END."""
        ms = np.array(self.update_ms) if self.update_ms else np.zeros(1)
        return {"wave_map_update_ms_median": float(np.median(ms)), "wave_map_update_ms_max": float(ms.max())}
