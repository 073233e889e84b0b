"""The generated LCM types: wire round trips, fingerprints and the lcm-spy jar."""
import math
import shutil
import zipfile

import pytest

from landing.bus import channels, messages
from landing.bus.messages import (
    artificial_goal_t,
    controller_status_t,
    deck_detection_t,
    deck_forecast_t,
    landing_decision_t,
    multirotor_command_t,
    multirotor_state_t,
    ocp_problem_t,
    sim_event_t,
    usv_command_t,
    usv_state_t,
    wave_map_t,
)
from landing import config
from landing.paths import REPO_ROOT, lcm_types_jar

HORIZON = 20  # steps of the multirotor OCP (2 s at 0.1 s)


def make(message_type, **fields):
    message = message_type()
    for name, value in fields.items():
        setattr(message, name, value)
    return message


def uav_status():
    costs = {"tracking": 812.5, "input": 3.2, "coop": 40.1, "tilt": 0.0}
    return make(
        controller_status_t,
        utime=15_020_000, state_utime=15_000_000, vehicle=artificial_goal_t.SENDER_UAV,
        mode=controller_status_t.MODE_RUNNING, solve_time_us=8_412, iterations=11, return_status=0,
        failures=2, rejected_messages=1, tilt_active=True, peer_goal_age=0.08,
        n_costs=len(costs), cost_names=list(costs), cost_values=list(costs.values()),
        n_predicted=HORIZON + 1, state_dim=10,
        predicted_states=[[30.0 - 0.1 * k, 0.0, 5.0 - 0.05 * k, -1.0, 0.0, -0.5, 1.0, 0.0, 0.0, 0.0] for k in range(HORIZON + 1)],
        input_dim=4, n_inputs=HORIZON,
        predicted_inputs=[[9.81 + 0.01 * k, 0.0, 0.05, 0.0] for k in range(HORIZON)],
        prediction_dt=0.1, eval_time_us=412, peak_rss_kb=137_000,
    )


def usv_problem():
    n_w, n_g = 2 + 10 * 2 + 8, 8 + 10 * 8 + 1
    return make(
        ocp_problem_t,
        utime=1_500_000, vehicle=artificial_goal_t.SENDER_USV, horizon=10, nx=8, x_init=[12.3, 0.05, 0.0, 1.5, 0.0, 0.0, 60.0, 60.0],
        np=3, p=[20.0, 0.0, 0.1], n_stage_values=10, stage_params=[0.0] + [1.0] * 9,
        n_samples=2, sample_times=[0.0, 5.0], sample_weights=[500.0, 500.0], sample_group="tilt_learned_period_mean",
        n_w=n_w, w_lower=[-1e19] * n_w, w_upper=[1e19] * n_w, warm=True,
        w_start=[0.5] * n_w, z_lower_start=[0.0] * n_w, z_upper_start=[0.0] * n_w, n_g=n_g, lambda_start=[-1.0] * n_g,
        w_end=[0.25] * n_w,
    )


def usv_status_waiting():
    """Before the first state: every variable-length array is empty."""
    return make(
        controller_status_t,
        utime=0, vehicle=artificial_goal_t.SENDER_USV, mode=controller_status_t.MODE_READY,
        peer_goal_age=-1.0, prediction_dt=0.1,
    )


SAMPLES = {
    "multirotor_state_t": make(
        multirotor_state_t,
        utime=1_520_000, position=[30.0, 0.0, 5.0], velocity=[-0.8, 0.0, -0.25],
        quaternion=[math.cos(0.05), 0.0, math.sin(0.05), 0.0],
    ),
    "usv_state_t": make(
        usv_state_t,
        utime=1_500_000, eta=[12.3, -0.05, 0.02, 0.01, -0.03, 0.002], nu=[1.5, 0.01, 0.0, 0.0, 0.001, 0.0005],
        propeller_speed=[62.4, 61.9], deck_height=0.31, measured_attitude=[0.012, -0.21],
    ),
    "multirotor_command_t": make(
        multirotor_command_t, utime=1_540_000, state_utime=1_520_000, thrust=9.7, body_rate=[0.0, 0.12, 0.0],
    ),
    "usv_command_t": make(usv_command_t, utime=1_600_000, state_utime=1_500_000, propeller_speed=[80.0, 79.5]),
    "artificial_goal_t": make(
        artificial_goal_t,
        utime=1_600_000, sender=artificial_goal_t.SENDER_USV, sequence=16, position=[20.4, 0.0, 0.3],
        landing_possible=True, tilt_forecast_count=2, tilt_forecast_step=0.25, roll_forecast=[0.0625, -0.03125],
        pitch_forecast=[-0.125, 0.0], roll_forecast_std=[0.015625, 0.03125], pitch_forecast_std=[0.03125, 0.0625],
    ),
    "deck_forecast_t": make(
        deck_forecast_t,
        utime=1_600_000, step=0.125, count=2, heave=[0.25, 0.5], roll=[0.0625, -0.03125], pitch=[-0.125, 0.0],
        heave_std=[0.03125, 0.0625], roll_std=[0.015625, 0.03125], pitch_std=[0.03125, 0.0625], usable=1,
    ),
    "landing_decision_t": make(
        landing_decision_t,
        utime=21_000_000, decision=landing_decision_t.COMMIT, forecast_utime=20_900_000, forecast_sequence=209,
        window_start=0.0, window_end=1.0, tilt_limit=7.0, confidence=1.0, count=2, tilt_bound=[5.5, 6.25],
        max_tilt_bound=6.25,
    ),
    "controller_status_t": uav_status(),
    "ocp_problem_t": usv_problem(),
    "wave_map_t": make(
        wave_map_t,
        utime=12_500_000, n_support=3, support=[[10.0, 0.1, 11.7], [10.4, 0.1, 12.1], [10.8, 0.0, 12.5]],
        weight=[0.4, -0.2, 0.1], prior_mean=0.31, n_hyper=6, hyper=[0.5, 20.0, 0.5, 2.0, 5.0, 1.0],
        n_observations=3, fitted_utime=10_000_000,
    ),
    "deck_detection_t": make(
        deck_detection_t,
        utime=21_300_000, image_utime=21_260_000, position=[0.12, -0.05, -2.9],
        quaternion=[math.cos(0.04), math.sin(0.04), 0.0, 0.0], position_std=0.039, range=2.9,
    ),
    "sim_event_t": make(
        sim_event_t,
        utime=21_340_000, kind=sim_event_t.TOUCHDOWN, description="touchdown at x = 36.1 m",
        position=[36.1, 0.0, 0.35], f_w=0.0123, v_rel=[0.02, 0.0, -0.31],
        n_values=2, value_names=["uav_deadline_misses", "usv_deadline_misses"], values=[0.0, 3.0],
    ),
}
TYPES = {name: type(sample) for name, sample in SAMPLES.items()}


def fields(message):
    """The message's fields, with the tuples that decode() returns as lists."""
    def plain(value):
        return [plain(v) for v in value] if isinstance(value, (list, tuple)) else value
    return {name: plain(getattr(message, name)) for name in message.__slots__}


def test_every_lcm_file_has_a_sample_and_is_exported():
    defined = {path.stem for path in (REPO_ROOT / "lcmtypes").glob("*.lcm")}
    assert defined == set(SAMPLES) == set(messages.__all__)


@pytest.mark.parametrize("message", [*SAMPLES.values(), usv_status_waiting()], ids=[*SAMPLES, "status_empty"])
def test_round_trip(message):
    decoded = type(message).decode(message.encode())
    assert fields(decoded) == fields(message)


def test_fingerprints_are_distinct():
    fingerprints = {t._get_packed_fingerprint() for t in TYPES.values()}
    assert len(fingerprints) == len(TYPES)


@pytest.mark.parametrize("name", TYPES)
def test_decode_rejects_other_types(name):
    for other, sample in SAMPLES.items():
        if other != name:
            with pytest.raises(ValueError):
                TYPES[name].decode(sample.encode())


def test_jar_has_a_class_per_type():
    jar = lcm_types_jar()
    if not jar.exists() and shutil.which("javac") is None:
        pytest.skip("no JDK: the build skips the jar")
    assert jar.exists(), f"{jar} missing: run `make build`"
    with zipfile.ZipFile(jar) as archive:
        classes = set(archive.namelist())
    assert {f"landing_msgs/{name}.class" for name in TYPES} <= classes


def test_the_readme_states_the_goal_s_size_without_and_with_the_longest_forecast():
    """The radio budget in the README is the encoding's: the goal with no forecast and with the most points."""
    empty = artificial_goal_t()
    longest = artificial_goal_t()
    longest.tilt_forecast_count = channels.MAX_TILT_FORECAST
    for name in ("roll_forecast", "pitch_forecast", "roll_forecast_std", "pitch_forecast_std"):
        setattr(longest, name, [0.0] * channels.MAX_TILT_FORECAST)
    text = " ".join((REPO_ROOT / "README.md").read_text().split())
    assert (f"an `artificial_goal_t` of {len(empty.encode())} bytes in LCM's encoding without a tilt forecast, "
            f"and at most {len(longest.encode())} bytes with one") in text
    rates = config.load("sea")
    usv, uav = rates["usv"]["control_rate"], rates["uav"]["control_rate"]
    assert (f"at the USV's {usv:g} Hz, {len(longest.encode()) * usv / 1000:.1f} kB/s from the USV, and at "
            f"{uav:g} Hz, {len(empty.encode()) * uav / 1000:.1f} kB/s, from the multirotor") in text
