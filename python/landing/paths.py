"""Where the repository, its build tree and its generated artefacts live."""
import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


def build_dir() -> Path:
    """The CMake build tree (LANDING_BUILD_DIR overrides the default `build/`)."""
    return Path(os.environ.get("LANDING_BUILD_DIR", REPO_ROOT / "build")).resolve()


def lcmgen_python_dir() -> Path:
    """Python modules that lcm-gen writes at build time."""
    return build_dir() / "lcmgen" / "python"


def lcm_types_jar() -> Path:
    """Java classes of the LCM types, for lcm-spy."""
    return build_dir() / "landing_msgs.jar"


def controller_binary(vehicle: str) -> Path:
    """The compiled controller executable of `vehicle` ('uav' or 'usv')."""
    return build_dir() / "cpp" / f"{vehicle}_mpc"
