"""The live view of `landing run --foxglove`: the run's bus as Foxglove's WebSocket server serves it.

A process of its own, started by the launcher before the run and niced, so that it yields the CPU
to the run's processes: it only listens on the run's LCM URL, and builds the same messages as
`landing export` (landing.viz.stream) as they come. When the server is bound it prints READY on
its standard output; a server it cannot start (an address in use) is an error on its standard
error and exit status 2, before the run starts.

    python -m landing.viz.live --lcm-url URL --scenario runs/<run>/scenario.json [--host H] [--port P]
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Callable

from landing import paths

READY = "READY"
DEFAULT_HOST = "127.0.0.1"  # this machine only; another address serves the run to its network, unencrypted
DEFAULT_PORT = 8765  # Foxglove's own default
STOP_SIGNALS = {signal.SIGTERM, signal.SIGINT}
START_TIMEOUT = 30.0  # s for the view to import its libraries, build its scene and bind
NICENESS = 19
STOP_GRACE = 5.0  # s


class LiveViewError(RuntimeError):
    """The live view could not start; the message says why."""


def start(scenario: Path, url: str, host: str, port: int, log: Path,
          preexec_fn: Callable[[], None] | None = None) -> subprocess.Popen:
    """The live view of the run on `url`, started and serving: its process (stop it with `stop`).
    Its errors go to the file `log`. LiveViewError if it cannot serve."""
    if importlib.util.find_spec("foxglove") is None:
        raise LiveViewError("--foxglove needs the foxglove-sdk package: pip install -r requirements.txt")
    argv = ["nice", "-n", str(NICENESS), sys.executable, "-m", "landing.viz.live", "--lcm-url", url,
            "--scenario", str(scenario), "--host", host, "--port", str(port)]
    env = {**os.environ, "PYTHONPATH": str(paths.REPO_ROOT / "python")}
    with open(log, "wb") as errors:
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=errors, text=True, env=env, preexec_fn=preexec_fn)
    ready, _, _ = select.select([proc.stdout], [], [], START_TIMEOUT)
    line = proc.stdout.readline() if ready else ""
    if not line.startswith(READY):
        stop(proc)
        reason = log.read_text(errors="replace").strip().splitlines()
        raise LiveViewError(f"--foxglove: no live view on {host}:{port}: "
                            f"{reason[-1] if reason else f'not ready within {START_TIMEOUT:.0f} s'}")
    return proc


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(STOP_GRACE)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    proc.stdout.close()


def serve(url: str, cfg: dict, host: str, port: int) -> None:
    """Serve the run on `url` (resolved scenario `cfg`) on ws://host:port until SIGTERM or SIGINT."""
    # imported here, not above: the launcher imports this module for `start`, with or without the SDK
    import foxglove
    import lcm

    from landing.viz.sink import Topics
    from landing.viz.stream import Stream

    context = foxglove.Context()
    try:
        server = foxglove.start_server(name="landing", host=host, port=port, context=context)
    except RuntimeError as exc:  # the SDK's error when it cannot bind
        raise LiveViewError(f"cannot serve on {host}:{port}: {exc}") from None
    topics, stream = Topics(context), Stream(cfg)
    bus = lcm.LCM(url)

    def handle(channel: str, data: bytes) -> None:
        for out in stream.message(channel, data, time.monotonic_ns() // 1000):
            topics.log(out)

    def listen() -> None:
        while True:
            bus.handle()

    bus.subscribe(".*", handle)
    # The signals that stop the view wait for the main thread alone, so that none interrupts the bus's wait.
    signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    threading.Thread(target=listen, name="lcm", daemon=True).start()
    print(f"{READY} ws://{host}:{server.port}", flush=True)
    signal.sigwait(STOP_SIGNALS)
    server.stop()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lcm-url", required=True, help="the run's LCM URL (its run folder's lcm_url)")
    parser.add_argument("--scenario", type=Path, required=True, help="the run's resolved scenario (scenario.json)")
    parser.add_argument("--host", default=DEFAULT_HOST, help=f"address to bind (default {DEFAULT_HOST})")
    parser.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port to bind (default {DEFAULT_PORT})")
    args = parser.parse_args(argv)
    try:
        serve(args.lcm_url, json.loads(args.scenario.read_text()), args.host, args.port)
    except LiveViewError as exc:
        print(exc, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
