"""`landing plot --animate`: the GIF of a short run, its frames by the rule of landing.run.animate."""
from __future__ import annotations

import math
import subprocess
import sys

import lcm
import numpy as np
import pytest
from PIL import Image, ImageSequence

from conftest import Run, execute
from landing.bus import logs
from landing.bus.messages import sim_event_t
from landing.paths import REPO_ROOT

FPS, SPEED = 5, 1.0  # few frames: each costs a matplotlib draw
PLOT = [sys.executable, "-m", "landing.cli", "plot"]


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("animate") / "calm_3s"
    out.mkdir()
    execute(Run("calm for 3 s", "calm", ("sim.duration=3",)), out)
    return out


def plot(*args) -> subprocess.CompletedProcess:
    return subprocess.run([*PLOT, *map(str, args)], cwd=REPO_ROOT, capture_output=True, text=True, check=False)


@pytest.mark.system
def test_animation_has_a_frame_per_step_and_moves(short_run, tmp_path):
    done = plot(short_run, "--animate", "--fps", FPS, "--speed", SPEED, "--out", tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    run = logs.read(short_run)
    # the span the frames cover: the log's first multirotor state to its last (no touchdown in 3 s)
    assert run.event(sim_event_t.TOUCHDOWN) is None
    span = run["UAV_STATE"].t[-1] - run["UAV_STATE"].t[0]
    with Image.open(tmp_path / "animation.gif") as gif:
        assert gif.n_frames == math.floor(span * FPS / SPEED + 1e-9) + 1
        assert gif.info["duration"] == 1000 / FPS
        frames = [np.asarray(f.convert("RGB"), dtype=int) for f in ImageSequence.Iterator(gif)]
    assert len(frames) == gif.n_frames
    # the scene moves: beyond the clock's few digits, a good part of the picture changes
    changed = np.any(frames[0] != frames[-1], axis=-1).mean()
    assert changed > 0.02, changed


@pytest.mark.system
def test_window_keeps_the_last_seconds(short_run, tmp_path):
    done = plot(short_run, "--animate", "--fps", FPS, "--window", 1, "--out", tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    with Image.open(tmp_path / "animation.gif") as gif:
        assert gif.n_frames == 1 * FPS + 1


def test_a_log_without_states_fails_clearly(tmp_path):
    lcm.EventLog(str(tmp_path / "log.lcm"), "w").close()  # a log with no messages at all
    done = plot(tmp_path, "--animate", "--out", tmp_path)
    assert done.returncode == 2
    assert "holds no states of the multirotor" in done.stdout
    assert not (tmp_path / "animation.gif").exists()


def test_fps_must_be_positive(tmp_path):
    done = plot(tmp_path, "--animate", "--fps", 0)
    assert done.returncode == 2 and "must be > 0" in done.stderr
