"""Run one scenario: logger, both controllers and the simulator, supervised.

`landing run --scenario cooperative` starts landing_logger, uav_mpc, usv_mpc and
the simulator on an LCM port of their own, waits for the simulator to finish,
then writes summary.json and (unless --no-figures) the figures into --out
(default: a new folder under runs/). A process that dies ends the run with a message naming it and
its exit status, unless it is a controller and `--restarts` allows another
start; the log is kept either way, and Ctrl-C (or SIGTERM) stops every child
and leaves an incomplete summary.
"""
from __future__ import annotations

import argparse
import copy
import ctypes
import json
import os
import random
import signal
import socket
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Callable, TypeVar

from landing import config, paths
from landing.ocp import VEHICLES
from landing.run import controller_params, summary
from landing.bus import logs
from landing.viz import live

T = TypeVar("T")

LCM_GROUP = "239.255.76.67"
# Each process's UDP receive buffer, B (the kernel caps it at net.core.rmem_max): a
# lockstep run goes faster than real time, and its bursts overflow the default 208 kB,
# which drops messages (setup-system.sh raises rmem_max when it may). Every process hears
# every channel (udpm filters by channel in user space), so a niced controller starved of
# CPU on a loaded machine must buffer the whole bus meanwhile: problems of ~10 kB at 60 Hz,
# and in the fuzz test their fuzz as well.
LCM_RECEIVE_BUFFER = 2**22
# The logger (cpp/apps/landing_logger.cpp) queues without limit what it has not yet
# written, so a lockstep bus's bursts (some 4000 messages a second) cost it memory, not
# messages. Where permitted (root, CAP_SYS_NICE) it still runs above everything else, and
# in lockstep the simulator and controllers run niced, so that its queue stays short.
LOCKSTEP_NICENESS = 19
LOGGER_RT_PRIORITY = 10
LOGGER = "landing_logger"
STOP_GRACE = 5.0  # s a child gets to exit after a signal before it is killed
POLL = 0.05  # s between looks at the children


class LaunchError(RuntimeError):
    """The run could not start or did not finish; the message says why."""


def free_port() -> int:
    """A UDP port no socket on this host is bound to (LCM sockets set SO_REUSEADDR,
    so a plain bind fails wherever another run's bus lives)."""
    rng = random.Random(os.getpid() ^ time.monotonic_ns())  # port choice only, never the results
    for _ in range(200):
        port = rng.randrange(20000, 60000)
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            try:
                s.bind(("", port))
            except OSError:
                continue
            return port
    raise LaunchError("no free UDP port for the run's LCM bus")


def lcm_url(port: int) -> str:
    return f"udpm://{LCM_GROUP}:{port}?ttl=0&recv_buf_size={LCM_RECEIVE_BUFFER}"


def _logger_priority() -> list[str]:
    """The prefix that runs the logger at a real-time priority, if this process may grant one."""
    prefix = ["chrt", "-f", str(LOGGER_RT_PRIORITY)]
    try:
        permitted = subprocess.run([*prefix, "true"], capture_output=True).returncode == 0
    except OSError:  # no chrt
        permitted = False
    return prefix if permitted else []


_PR_SET_PDEATHSIG = 1  # prctl(2)


def _die_with_parent() -> None:
    """In a child before it execs: SIGTERM when this launcher dies, however it dies (a SIGKILL too,
    which no handler here sees), so that no logger or controller outlives its run's launcher."""
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


class Children:
    """The run's processes, each in its own session, with its output in the run folder."""

    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.procs: dict[str, subprocess.Popen] = {}
        self.argv: dict[str, tuple[list[str], dict | None]] = {}
        self._files = []

    def start(self, name: str, argv: list[str], env: dict | None = None) -> None:
        log = open(self.out_dir / f"{name}.log", "ab" if name in self.procs else "wb")  # noqa: SIM115 - closed in stop_all
        self._files.append(log)
        self.argv[name] = (argv, env)
        self.procs[name] = subprocess.Popen(
            argv, stdout=log, stderr=subprocess.STDOUT, start_new_session=True, env={**os.environ, **(env or {})},
            preexec_fn=_die_with_parent
        )

    def restart(self, name: str) -> None:
        self.start(name, *self.argv[name])

    def first_exit(self) -> tuple[str, int] | None:
        for name, proc in self.procs.items():
            code = proc.poll()
            if code is not None:
                return name, code
        return None

    def stop(self, name: str, sig: int) -> int | None:
        proc = self.procs[name]
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, sig)
            except ProcessLookupError:
                pass
            try:
                proc.wait(STOP_GRACE)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        return proc.returncode

    def stop_all(self, order: list[str]) -> None:
        for name in order:
            if name in self.procs:
                # the logger writes what it still holds and closes its file on SIGINT; the others exit on SIGTERM
                self.stop(name, signal.SIGINT if name == LOGGER else signal.SIGTERM)
        for f in self._files:
            f.close()

    def tail(self, name: str, lines: int = 5) -> str:
        text = (self.out_dir / f"{name}.log").read_text(errors="replace").strip().splitlines()
        return "\n".join("    " + line for line in text[-lines:])


def _out_dir(arg: Path | None, scenario: str) -> Path:
    if arg is None:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S-%f")
        arg = paths.REPO_ROOT / "runs" / f"{Path(scenario).stem}-{stamp}"
    arg.mkdir(parents=True, exist_ok=True)
    stale = arg / "log.lcm"
    if stale.exists():
        stale.unlink()
    return arg


def _check_built() -> dict[str, Path]:
    binaries = {"uav_mpc": paths.controller_binary("uav"), "usv_mpc": paths.controller_binary("usv"),
                LOGGER: paths.build_dir() / "cpp" / LOGGER}
    missing = [f"{name} ({path})" for name, path in binaries.items() if not path.is_file()]
    if missing:
        raise LaunchError(f"not built: {', '.join(missing)}; run `make build`")
    return binaries


def _wait_for_file(path: Path, children: Children, timeout: float = 10.0) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        if (ended := children.first_exit()) is not None:
            raise LaunchError(f"{ended[0]} exited with status {ended[1]} at start:\n{children.tail(ended[0])}")
        if time.monotonic() > deadline:
            raise LaunchError(f"{LOGGER} did not create {path} within {timeout} s")
        time.sleep(POLL)


class _Interrupted(Exception):
    pass


def _raise_interrupt(signum, frame):  # noqa: ARG001 - signal handler signature
    raise _Interrupted(signal.Signals(signum).name)


CONTROLLERS = ("uav_mpc", "usv_mpc")


def cap_solves_in_real_time(cfg: dict) -> None:
    """In real time a solve may not outlast its control period: cap Ipopt's wall time below it."""
    for vehicle in VEHICLES:
        budget = cfg["sim"]["realtime_solve_fraction"] / cfg[vehicle]["control_rate"]  # s
        options = cfg[vehicle]["ipopt"]
        options["max_wall_time"] = min(options["max_wall_time"], budget)


def without_wall_time_caps(cfg: dict) -> dict:
    """`cfg` as the controllers get it in lockstep: no solve is cut by the wall clock (Ipopt's
    max_wall_time stays at its default, none), so that the run is a function of its scenario alone."""
    uncapped = copy.deepcopy(cfg)
    for vehicle in VEHICLES:
        del uncapped[vehicle]["ipopt"]["max_wall_time"]
    return uncapped


def cpu_list(text: str) -> set[int]:
    """The CPUs of a taskset-style list ("0", "0,2", "0-3"), which must all be this process's to use."""
    cpus = set()
    try:
        for part in text.split(","):
            first, _, last = part.partition("-")
            cpus |= set(range(int(first), int(last or first) + 1))
    except ValueError:
        raise LaunchError(f"--controller-cpus {text!r}: not a CPU list such as 0 or 0,2 or 0-3") from None
    if not cpus or not cpus <= os.sched_getaffinity(0):
        raise LaunchError(f"--controller-cpus {text!r}: this process may use CPUs {sorted(os.sched_getaffinity(0))}")
    return cpus


def run(scenario: str, overrides: list[str], out: Path | None, realtime: bool,
        restarts: int = 0, controller_cpus: str | None = None,
        controller_env: dict[str, str] | None = None, figures: bool = True,
        foxglove: tuple[str, int] | None = None) -> tuple[dict, Path, logs.RunLog]:
    """Run a scenario end to end; returns (summary, run folder, its log as read). Raises LaunchError.

    A controller that exits is restarted up to `restarts` times (its vehicle flies
    the simulator's failsafe meanwhile); any other exit ends the run. `controller_cpus`
    (a CPU list) pins both controllers to those CPUs, as on an onboard computer's cores;
    `controller_env` adds to their environment (the bench preloads a library with it).
    Without `figures` the run folder holds no PNGs (`landing plot` draws them from the log).
    `foxglove` (host, port) serves the run live to Foxglove meanwhile (landing.viz.live)."""
    pinned = ["taskset", "-c", ",".join(map(str, sorted(cpu_list(controller_cpus))))] if controller_cpus else []
    cfg = config.load(scenario, overrides)
    if realtime:
        cap_solves_in_real_time(cfg)
    controllers_cfg = cfg if realtime else without_wall_time_caps(cfg)
    source = f"{scenario} {' '.join(overrides)}"
    try:
        params = {v: controller_params.render(controllers_cfg, v, source) for v in VEHICLES}
    except config.ConfigError as exc:  # a check that needs the models: name the file like the reader does
        raise config.ConfigError(f"{config.scenario_path(scenario)}:\n  {exc}") from None
    binaries = _check_built()
    out_dir = _out_dir(out, scenario)
    (out_dir / "scenario.json").write_text(json.dumps(cfg, indent=2) + "\n")
    for vehicle, text in params.items():
        (out_dir / f"{vehicle}.params").write_text(text)
    url = lcm_url(free_port())
    (out_dir / "lcm_url").write_text(url + "\n")
    try:
        viewer = live.start(out_dir / "scenario.json", url, *foxglove, out_dir / "foxglove.log",
                            _die_with_parent) if foxglove else None
    except live.LiveViewError as exc:
        raise LaunchError(str(exc)) from None
    children = Children(out_dir)
    failure = None
    restarted: dict[str, int] = {}
    previous = {s: signal.signal(s, _raise_interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    single_thread = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}  # deterministic and no oversubscription
    try:
        children.start(LOGGER, [*_logger_priority(), str(binaries[LOGGER]), "--lcm-url", url,
                                "--out", str(out_dir / "log.lcm")])
        _wait_for_file(out_dir / "log.lcm", children)
        niced = [] if realtime else ["nice", "-n", str(LOCKSTEP_NICENESS)]
        for vehicle in VEHICLES:
            children.start(f"{vehicle}_mpc", [*pinned, *niced, str(binaries[f"{vehicle}_mpc"]), "--params",
                                              str(out_dir / f"{vehicle}.params"), "--lcm-url", url],
                           {**single_thread, **(controller_env or {})})
        sim = [*niced, sys.executable, "-m", "landing.sim", "--scenario", str(out_dir / "scenario.json"), "--lcm-url", url]
        children.start("simulator", sim + (["--realtime"] if realtime else []), {"PYTHONPATH": str(paths.REPO_ROOT / "python")})
        parent = os.getppid()
        while True:
            while (ended := children.first_exit()) is None:
                time.sleep(POLL)
                if os.getppid() != parent:  # e.g. a campaign's Dask worker that died: nobody waits for this run
                    raise _Interrupted("the death of its parent process")
            name, code = ended
            if name in CONTROLLERS and restarted.get(name, 0) < restarts:
                restarted[name] = restarted.get(name, 0) + 1
                print(f"landing run: {name} exited with status {code}; restart {restarted[name]} of {restarts}",
                      file=sys.stderr)
                children.restart(name)
                continue
            break
        if name != "simulator" or code != 0:
            failure = f"{name} exited with status {code}:\n{children.tail(name)}"
    except _Interrupted as exc:
        failure = f"interrupted by {exc}"
    finally:
        time.sleep(0.2)  # let the logger receive the last messages
        children.stop_all(["simulator", "uav_mpc", "usv_mpc", LOGGER])
        if viewer:
            live.stop(viewer)
        for s, handler in previous.items():
            signal.signal(s, handler)
    run_log = logs.read(out_dir / "log.lcm")
    result = {**summary.summarize(run_log), "scenario": scenario, "strategy": cfg["usv"]["strategy"],
              "overrides": overrides, "lcm_url": url, "failure": failure, "restarts": restarted}
    if failure:
        result["complete"] = False
    summary.write(result, out_dir)
    if figures:
        from landing.run import plots  # matplotlib: a second of start-up that a run without figures saves

        plots.plot_run(run_log, out_dir)
    if failure:
        raise LaunchError(f"run failed: {failure}\n(log and summary kept in {out_dir})")
    return result, out_dir, run_log


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.epilog = "scenario keys (unit; range):\n  " + "\n  ".join(config.describe())
    parser.add_argument("--scenario", default="calm", help="scenario name (in landing/scenarios) or file (default: calm)")
    parser.add_argument("--out", type=Path, help="run folder (default: runs/<scenario>-<time>)")
    parser.add_argument("--realtime", action="store_true", help="pace the simulator by the wall clock")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scenario key, e.g. --set uav.W=[1000,0,100] (repeatable)")
    parser.add_argument("--seed", type=int, help="seed of the run's random generators (sets sim.seed)")
    parser.add_argument("--restarts", type=int, default=0, metavar="N",
                        help="restart a controller that exits up to N times (default 0: its exit ends the run)")
    parser.add_argument("--no-figures", action="store_true",
                        help="draw no figures into the run folder (landing plot draws them later from its log)")
    parser.add_argument("--controller-cpus", metavar="CPUS",
                        help="pin both controllers to these CPUs (taskset's list: 0, 0,2, 0-3), e.g. one core as "
                             "on an onboard computer; the simulator and logger stay free")
    parser.add_argument("--foxglove", nargs="?", type=int, const=live.DEFAULT_PORT, metavar="PORT",
                        help=f"serve the run live to Foxglove's WebSocket client while it goes on, on "
                             f"ws://HOST:PORT (port {live.DEFAULT_PORT} if none given; docs/visualising.md)")
    parser.add_argument("--foxglove-host", default=live.DEFAULT_HOST, metavar="HOST",
                        help=f"the address --foxglove binds (default {live.DEFAULT_HOST}: this machine only; "
                             "any other serves the run, unencrypted and to anyone, on that network)")


def guarded(command: str, work: Callable[[], T]) -> tuple[T | None, int]:
    """work()'s result and 0, or None and the exit status of `landing <command>` when it fails:
    2 for an invalid scenario, 1 for a run that could not be made, with the reason printed."""
    try:
        return work(), 0
    except config.ConfigError as exc:
        print(f"landing {command}: invalid scenario: {exc}", file=sys.stderr)
        return None, 2
    except LaunchError as exc:
        print(f"landing {command}: {exc}", file=sys.stderr)
        return None, 1


def main(args: argparse.Namespace) -> int:
    overrides = list(args.set) + ([f"sim.seed={args.seed}"] if args.seed is not None else [])

    def start():
        if args.restarts < 0:
            raise LaunchError("--restarts must be 0 or more")
        return run(args.scenario, overrides, args.out, args.realtime, args.restarts, args.controller_cpus,
                   figures=not args.no_figures,
                   foxglove=(args.foxglove_host, args.foxglove) if args.foxglove is not None else None)

    done, status = guarded("run", start)
    if done is None:
        return status
    result, out_dir, _ = done
    print(summary.format_text(result))
    print(f"run folder: {out_dir}")
    return 0
