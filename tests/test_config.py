"""Scenario files are read strictly: every kind of mistake is an error naming the key."""
from __future__ import annotations

import subprocess
import sys
import tomllib

import pytest

from landing import config
from landing.run import controller_params
from landing.paths import REPO_ROOT, SCENARIO_DIR


def scenario_text(**edits: str) -> str:
    """cooperative.toml with whole lines replaced: edits map an existing line's start to its new text."""
    lines = (SCENARIO_DIR / "cooperative.toml").read_text().splitlines()
    for start, new in edits.items():
        idx = next(i for i, line in enumerate(lines) if line.startswith(start))
        lines[idx] = new
    return "\n".join(lines) + "\n"


def write(tmp_path, text: str):
    path = tmp_path / "broken.toml"
    path.write_text(text)
    return path


def test_builtin_scenario_loads_with_paper_values():
    cfg = config.load("cooperative")
    assert cfg["uav"]["initial_position"] == [30.0, 0.0, 5.0]
    assert cfg["usv"]["initial_goal"] == [20.0, 0.0]
    assert cfg["landing"]["h_d"] == 1.0


@pytest.mark.parametrize(
    "edits, message",
    [
        ({"duration": "durration = 60.0"}, "sim.durration: unknown key"),
        ({"duration": "# removed"}, "sim.duration: missing key"),
        ({"duration": 'duration = "long"'}, "sim.duration: expected a number"),
        ({"duration": "duration = -1.0"}, "sim.duration: -1.0 is outside"),
        ({"horizon_steps": "horizon_steps = 2.5"}, "uav.horizon_steps: expected an integer"),
        ({"initial_goal = [35.0": "initial_goal = [35.0, 0.0]"}, "uav.initial_goal: expected 3 numbers, got 2"),
        ({"stop_at_touchdown": "stop_at_touchdown = 1"}, "sim.stop_at_touchdown: expected true or false"),
        ({"strategy": 'strategy = "sideways"'}, "usv.strategy: 'sideways' is not one of"),
        ({"initial_attitude": "initial_attitude = [1.0, 0.5, 0.0, 0.0]"}, "uav.initial_attitude"),
        ({"x = ": "x = [5.0, -5.0]"}, "area.x: min 5.0 must be below max -5.0"),
        ({"search_height": "search_height = 0.2"}, "landing.search_height: 0.2 m must be at least landing.guard_height"),
    ],
)
def test_each_kind_of_mistake_names_file_and_key(tmp_path, edits, message):
    path = write(tmp_path, scenario_text(**edits))
    with pytest.raises(config.ConfigError) as info:
        config.load(str(path))
    assert str(path) in str(info.value)
    assert message in str(info.value)


def test_a_file_that_does_not_parse(tmp_path):
    path = write(tmp_path, "[sim\nduration = 1\n")
    with pytest.raises(config.ConfigError, match="does not parse"):
        config.load(str(path))


def test_all_errors_are_reported_at_once(tmp_path):
    path = write(tmp_path, scenario_text(duration="durration = 60.0", seed="seed = -3"))
    with pytest.raises(config.ConfigError) as info:
        config.load(str(path))
    text = str(info.value)
    assert "sim.durration: unknown key" in text and "sim.duration: missing key" in text and "sim.seed" in text


def test_overrides_are_validated_like_the_file():
    cfg = config.load("cooperative", ["uav.W=[1000,0,100]", "usv.strategy=cooperative", "sim.seed=7"])
    assert cfg["uav"]["W"] == [1000.0, 0.0, 100.0] and cfg["sim"]["seed"] == 7
    with pytest.raises(config.ConfigError, match="uav.W: expected 3 numbers"):
        config.load("cooperative", ["uav.W=[1000,0]"])
    with pytest.raises(config.ConfigError, match="unknown key"):
        config.load("cooperative", ["uav.V=[1,2,3]"])
    with pytest.raises(config.ConfigError, match="cannot read"):
        config.load("cooperative", ["sim.duration=abc"])


def test_every_key_has_a_unit_and_help():
    for line in config.describe():
        name, rest = line.split(" (", 1)
        assert rest.split(")")[0].split(", ", 1)[1], f"{name} has no unit"


def test_controller_parameter_files_carry_the_ocp_static_blocks():
    cfg = config.load("cooperative")
    for vehicle in ("uav", "usv"):
        text = controller_params.render(cfg, vehicle, "test")
        keys = [line.split(" = ")[0] for line in text.splitlines() if " = " in line]
        assert len(keys) == len(set(keys))
        assert f"vehicle = {vehicle}" in text
    assert "param.Q = 1000.0 1000.0 100.0" in controller_params.render(cfg, "uav", "test")


@pytest.mark.parametrize(
    "edits, key",
    [
        ({"duration": "duration = -5.0"}, "sim.duration"),
        ({"propeller_bounds": "propeller_bounds = [-150.0, 103.93]"}, "usv.propeller_bounds"),
    ],
)
def test_landing_run_rejects_a_malformed_scenario_before_starting_anything(tmp_path, edits, key):
    path = write(tmp_path, scenario_text(**edits))
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "landing.cli", "run", "--scenario", str(path), "--out", str(out)],
        capture_output=True, text=True, cwd=REPO_ROOT, timeout=120,
    )
    assert proc.returncode == 2
    assert key in proc.stderr and str(path) in proc.stderr
    assert not out.exists(), "no run folder (and no process) for an invalid scenario"


def test_scenario_files_parse_as_toml():
    for path in SCENARIO_DIR.glob("*.toml"):
        with path.open("rb") as f:
            tomllib.load(f)
        config.load(str(path))


def test_propeller_bounds_beyond_the_otter_s_limits_are_an_error():
    cfg = config.load("cooperative", ["usv.propeller_bounds=[-150.0, 103.93]"])
    with pytest.raises(config.ConfigError, match="usv.propeller_bounds: .* exceeds the Otter's propeller limits"):
        controller_params.resolve(cfg, "usv")


def test_the_scenario_keys_page_is_the_schema_and_the_shipped_scenarios():
    page = REPO_ROOT / "docs" / "scenarios.md"
    assert page.read_text() == config.scenarios_page(), "regenerate: python -m landing.config --docs docs/scenarios.md"
