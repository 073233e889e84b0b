"""C++ <-> Python over a real LCM bus.

`lcm_echo` (cpp/apps/tools) decodes what Python publishes on ECHO_IN_<type>
with the C++ types, passes it through the controllers' translators (from_lcm,
to_lcm) and publishes it again on ECHO_OUT_<type>; what the translators reject
is answered on ECHO_REJECTED with the input channel as payload. The ECHO
channels belong to this test and the tool only.
"""
from __future__ import annotations

import math
import select
import subprocess

import lcm
import pytest

from landing import paths
from landing.run.launch import free_port, lcm_url
from landing.bus.messages import artificial_goal_t, multirotor_state_t, usv_state_t

ECHO = paths.build_dir() / "cpp" / "lcm_echo"
REJECTED = "ECHO_REJECTED"
TIMEOUT = 5.0  # s: for the echo to start, or to answer one message
UTIME = 2**53 + 1  # lost if a time ever passes through a double


def make(message_type, **fields):
    message = message_type()
    for name, value in fields.items():
        setattr(message, name, value)
    return message


def quaternion(angle, axis):
    """Unit quaternion (qw, qx, qy, qz) of a rotation by `angle` about the unit `axis`."""
    s = math.sin(angle / 2)
    return [math.cos(angle / 2), *(s * a for a in axis)]


# Realistic values, with doubles that no decimal text survives exactly
# (1/3, pi, -0.0, a subnormal).
SAMPLES = {
    "multirotor_state_t": make(
        multirotor_state_t,
        utime=UTIME, position=[30.123456789012345, -0.0, 4.9999999999999991],
        velocity=[-0.8, 5e-324, -1 / 3], quaternion=quaternion(0.1, (1 / 3, 2 / 3, 2 / 3)),
    ),
    "usv_state_t": make(
        usv_state_t,
        utime=UTIME, eta=[12.3, -0.05, 0.02, 0.01, -0.03, math.pi - 1e-15],
        nu=[1.5, 0.01, -0.0, 0.0, 0.001, 1e-310], propeller_speed=[103.93, -101.74], deck_height=math.pi / 10,
    ),
    "artificial_goal_t": make(
        artificial_goal_t,
        utime=UTIME, sender=artificial_goal_t.SENDER_USV, sequence=2**40 + 7,
        position=[20.4, -1e-9, 1.3000000000000003], landing_possible=True,
    ),
}


def corrupted(name, **fields):
    """A copy of SAMPLES[name] with `fields` replaced."""
    sample = SAMPLES[name]
    return make(type(sample), **{**{k: getattr(sample, k) for k in sample.__slots__}, **fields})


def exact(value):
    """Floats as their exact hex text, so that == compares bits (and -0.0 != 0.0)."""
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, (list, tuple)):
        return [exact(v) for v in value]
    return value


def fields(message):
    return {name: exact(getattr(message, name)) for name in message.__slots__}


class Echo:
    """The Python end of the bus: publishes to lcm_echo and waits for its answer."""

    def __init__(self, url):
        self.lcm = lcm.LCM(url)
        self.answers = []
        for name in SAMPLES:
            self.lcm.subscribe(f"ECHO_OUT_{name}", self._answer)
        self.lcm.subscribe(REJECTED, self._answer)

    def _answer(self, channel, data):
        self.answers.append((channel, data))

    def ask(self, channel, data):
        """Publishes `data` on `channel`; the one answer (channel, bytes)."""
        self.answers.clear()
        self.lcm.publish(channel, data)
        remaining_ms = int(TIMEOUT * 1000)
        while not self.answers and remaining_ms > 0:
            self.lcm.handle_timeout(100)
            remaining_ms -= 100
        assert self.answers, f"lcm_echo did not answer a message on {channel} within {TIMEOUT} s"
        return self.answers.pop(0)


def start_echo(*args):
    """lcm_echo on a bus of its own, once it reports it is subscribed."""
    if not ECHO.is_file():
        pytest.fail(f"{ECHO} missing: run `make build`")
    url = lcm_url(free_port())
    process = subprocess.Popen(
        [str(ECHO), "--lcm-url", url, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    readable, _, _ = select.select([process.stdout], [], [], TIMEOUT)
    line = process.stdout.readline() if readable else ""
    if line != "ready\n":
        stop(process)
        pytest.fail(f"lcm_echo did not start (exit {process.returncode}): {process.stderr.read()}")
    return process, url


def stop(process):
    if process.poll() is None:
        process.terminate()
        try:
            process.wait(timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@pytest.fixture(scope="module")
def echo(request):
    process, url = start_echo()
    request.addfinalizer(lambda: stop(process))
    return Echo(url)


@pytest.mark.parametrize("name", SAMPLES)
def test_message_comes_back_bit_identical(echo, name):
    sent = SAMPLES[name]
    channel, data = echo.ask(f"ECHO_IN_{name}", sent.encode())
    assert channel == f"ECHO_OUT_{name}"
    assert fields(type(sent).decode(data)) == fields(sent)
    assert data == sent.encode()


def _tilted(factor):
    return [factor * q for q in SAMPLES["multirotor_state_t"].quaternion]


REJECTED_CASES = {
    "multirotor_nan_velocity": ("multirotor_state_t", {"velocity": [-0.8, math.nan, 0.0]}),
    "multirotor_inf_position": ("multirotor_state_t", {"position": [30.0, 0.0, math.inf]}),
    "quaternion_too_long": ("multirotor_state_t", {"quaternion": _tilted(1.002)}),
    "quaternion_too_short": ("multirotor_state_t", {"quaternion": _tilted(0.998)}),
    "usv_nan_yaw": ("usv_state_t", {"eta": [12.3, -0.05, 0.02, 0.01, -0.03, math.nan]}),
    "usv_inf_deck_height": ("usv_state_t", {"deck_height": -math.inf}),
    "goal_sender_0": ("artificial_goal_t", {"sender": 0}),
    "goal_sender_3": ("artificial_goal_t", {"sender": 3}),
    "goal_nan_position": ("artificial_goal_t", {"position": [math.nan, 0.0, 1.0]}),
}


@pytest.mark.parametrize("case", REJECTED_CASES)
def test_invalid_message_is_rejected(echo, case):
    name, bad = REJECTED_CASES[case]
    channel, data = echo.ask(f"ECHO_IN_{name}", corrupted(name, **bad).encode())
    assert (channel, data) == (REJECTED, f"ECHO_IN_{name}".encode())


def test_message_of_another_type_is_rejected(echo):
    """The C++ decoder checks the type's fingerprint."""
    channel, data = echo.ask("ECHO_IN_usv_state_t", SAMPLES["multirotor_state_t"].encode())
    assert (channel, data) == (REJECTED, b"ECHO_IN_usv_state_t")


def test_echo_exits_after_count():
    process, url = start_echo("--count", "1")
    try:
        Echo(url).ask("ECHO_IN_artificial_goal_t", SAMPLES["artificial_goal_t"].encode())
        assert process.wait(timeout=TIMEOUT) == 0
    finally:
        stop(process)
