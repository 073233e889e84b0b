"""The WAVE_MAP message (wave_map_t.lcm) <-> the learned map it carries: a periodic map
(landing.wavemap.gp.WaveMapEstimate) or a tilt field (landing.wavemap.field.FieldEstimate)."""
from __future__ import annotations

import numpy as np

from landing.bus.messages import wave_map_t
from landing.wavemap import field_learner
from landing.wavemap.field import FieldEstimate
from landing.wavemap.gp import WaveMapEstimate

US_PER_SECOND = 1_000_000
MODELS = {"periodic": wave_map_t.MODEL_PERIODIC, "field": wave_map_t.MODEL_FIELD}  # learning.model -> model


def to_message(estimate: WaveMapEstimate | FieldEstimate, utime: int) -> wave_map_t:
    """The message of either map, the other model's fields carrying its empty map."""
    is_field = isinstance(estimate, FieldEstimate)
    periodic = WaveMapEstimate.empty() if is_field else estimate
    tilt_field = estimate if is_field else FieldEstimate.empty(field_learner.EMPTY_PRIOR, field_learner.DEFAULT_HYPER)
    msg = wave_map_t()
    msg.utime = utime
    msg.model = MODELS["field" if is_field else "periodic"]
    msg.n_support = len(periodic.weights)
    msg.support = [[float(v) for v in row] for row in periodic.support]
    msg.weight = [float(w) for w in periodic.weights]
    msg.prior_mean = float(periodic.prior_mean)
    msg.n_hyper = len(periodic.hyper)
    msg.hyper = [float(h) for h in periodic.hyper]
    msg.n_field = len(tilt_field.weights)
    msg.field_support = [[float(v) for v in row] for row in tilt_field.support]
    msg.field_weight = [float(w) for w in tilt_field.weights]
    msg.field_prior = float(tilt_field.prior)
    msg.n_field_hyper = len(tilt_field.hyper)
    msg.field_hyper = [float(h) for h in tilt_field.hyper]
    msg.field_factor = [[float(v) for v in row] for row in tilt_field.factor]
    msg.n_observations = int(estimate.n_observations if not is_field else estimate.n_windows)
    msg.fitted_utime = round(estimate.fitted_at * US_PER_SECOND)
    return msg


def from_message(msg: wave_map_t) -> WaveMapEstimate | FieldEstimate:
    """The map of the message's model (a periodic map's noise std is not sent: NaN)."""
    fitted_at = msg.fitted_utime / US_PER_SECOND
    if msg.model == wave_map_t.MODEL_FIELD:
        return FieldEstimate(np.array(msg.field_support, dtype=float).reshape(-1, 2),
                             np.array(msg.field_weight, dtype=float), msg.field_prior,
                             np.array(msg.field_hyper, dtype=float),
                             np.array(msg.field_factor, dtype=float).reshape(msg.n_field, msg.n_field),
                             msg.n_observations, fitted_at)
    return WaveMapEstimate(np.array(msg.support, dtype=float).reshape(-1, 3), np.array(msg.weight, dtype=float),
                           msg.prior_mean, np.array(msg.hyper, dtype=float), float("nan"), msg.n_observations,
                           fitted_at)
