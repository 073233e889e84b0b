"""`landing run --foxglove`: a WebSocket client of Foxglove's protocol sees the run as it goes on."""
from __future__ import annotations

import asyncio
import json
import socket
import struct
import subprocess
import time

import pytest
import websockets

from conftest import LANDING_RUN, finished, landing_run
from landing.paths import REPO_ROOT

# The SDK's server speaks Foxglove's WebSocket protocol (foxglove.websocket.v1: JSON ops, binary message
# frames) under the subprotocol name foxglove.sdk.v1, and refuses a client that offers only the old name.
SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 1  # the server's binary opcode of a message: then u32 subscription, u64 time (ns), payload
WATCHED = ("/tf", "/UAV_STATE")
CONNECT_TIMEOUT = 60.0  # s: the launcher resolves the scenario and starts the view first


def free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def watch(port: int) -> dict[str, list[tuple[int, bytes]]]:
    """(time ns, payload) of each message on WATCHED, subscribed as soon as advertised, until the run ends."""
    deadline = time.monotonic() + CONNECT_TIMEOUT
    while True:
        try:
            ws = await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=SUBPROTOCOLS, max_size=None)
            break
        except OSError:
            assert time.monotonic() < deadline, "no live view to connect to"
            await asyncio.sleep(0.05)
    received: dict[str, list[tuple[int, bytes]]] = {topic: [] for topic in WATCHED}
    subscribed: dict[int, str] = {}
    async with ws:
        try:
            async for frame in ws:
                if isinstance(frame, str):
                    op = json.loads(frame)
                    subscriptions = []
                    for c in op["channels"] if op["op"] == "advertise" else []:
                        if c["topic"] in WATCHED:
                            subscribed[len(subscribed) + 1] = c["topic"]
                            subscriptions.append({"id": len(subscribed), "channelId": c["id"]})
                    if subscriptions:
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
                    continue
                opcode, sid, stamp = struct.unpack_from("<BIQ", frame)
                assert opcode == MESSAGE_DATA
                received[subscribed[sid]].append((stamp, frame[13:]))
        except websockets.ConnectionClosed:
            pass  # the run ended, and its view with it
    return received


@pytest.mark.system
def test_a_client_follows_the_run_live(tmp_path):
    port = free_tcp_port()
    run = landing_run(tmp_path / "run", "--scenario", "calm", "--set", "sim.duration=4", "--foxglove", str(port))
    received = asyncio.run(watch(port))
    code, out, err = finished(run)
    assert code == 0, err
    assert (tmp_path / "run" / "foxglove.log").read_text() == ""
    states = [(stamp, json.loads(payload)) for stamp, payload in received["/UAV_STATE"]]
    assert len(states) > 50, f"{len(states)} states"
    stamps = [stamp for stamp, _ in states]
    assert stamps == sorted(set(stamps)), "the states' times do not advance"
    assert all(stamp == state["utime"] * 1000 for stamp, state in states)
    assert stamps[-1] - stamps[0] > 1e9, "less than a second of the run seen"
    transforms = [stamp for stamp, _ in received["/tf"]]
    assert len(transforms) > len(states) and transforms == sorted(transforms)


@pytest.mark.system
def test_a_busy_port_stops_the_run_before_it_starts(tmp_path):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        run = landing_run(tmp_path / "run", "--scenario", "calm", "--foxglove", str(port))
        code, _, err = finished(run, timeout=120)
    assert code == 1
    assert f"--foxglove: no live view on 127.0.0.1:{port}" in err and "in use" in err, err
    assert not (tmp_path / "run" / "log.lcm").exists(), "the run started"


def test_the_help_states_the_bind_address():
    text = subprocess.run([*LANDING_RUN, "--help"], capture_output=True, text=True, cwd=REPO_ROOT, check=True).stdout
    flat = " ".join(text.split())
    assert "--foxglove [PORT]" in flat and "--foxglove-host HOST" in flat
    assert "default 127.0.0.1: this machine only" in flat
