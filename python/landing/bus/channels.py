"""LCM channel names, and what a subscriber rejects: the one place they are defined.

The build turns this table into `landing/channels.hpp` for the C++ controllers
(`python -m landing.bus.channels --cpp-header FILE`), so both sides always agree.
`landing.bus.rules` describes each rejection and applies the rules on the Python side.
"""
import argparse
from pathlib import Path

# name -> (channel, message type, who publishes, who subscribes)
CHANNELS = {
    "UAV_STATE": ("UAV_STATE", "multirotor_state_t", "simulator", "uav_mpc"),
    "USV_STATE": ("USV_STATE", "usv_state_t", "simulator", "usv_mpc"),
    "UAV_COMMAND": ("UAV_COMMAND", "multirotor_command_t", "uav_mpc", "simulator"),
    "USV_COMMAND": ("USV_COMMAND", "usv_command_t", "usv_mpc", "simulator"),
    "UAV_GOAL": ("UAV_GOAL", "artificial_goal_t", "uav_mpc", "simulator (radio relay)"),
    "USV_GOAL": ("USV_GOAL", "artificial_goal_t", "usv_mpc", "simulator (radio relay)"),
    "UAV_GOAL_RELAYED": ("UAV_GOAL_RELAYED", "artificial_goal_t", "simulator (radio relay)", "usv_mpc"),
    "USV_GOAL_RELAYED": ("USV_GOAL_RELAYED", "artificial_goal_t", "simulator (radio relay)", "uav_mpc"),
    "UAV_STATUS": ("UAV_STATUS", "controller_status_t", "uav_mpc", "simulator, logger"),
    "USV_STATUS": ("USV_STATUS", "controller_status_t", "usv_mpc", "simulator, logger"),
    "SIM_EVENT": ("SIM_EVENT", "sim_event_t", "simulator", "logger"),
    "DECK_DETECTION": ("DECK_DETECTION", "deck_detection_t", "simulator (the multirotor's camera, [camera])",
                       "uav_mpc, logger"),
    "WAVE_MAP": ("WAVE_MAP", "wave_map_t", "simulator (USV side, wave_map = learned)", "uav_mpc, usv_mpc, logger"),
    "UAV_PROBLEM": ("UAV_PROBLEM", "ocp_problem_t", "uav_mpc (with ocp.record_problems)", "logger (landing bench)"),
    "USV_PROBLEM": ("USV_PROBLEM", "ocp_problem_t", "usv_mpc (with ocp.record_problems)", "logger (landing bench)"),
    "USV_DECK_FORECAST": ("USV_DECK_FORECAST", "deck_forecast_t", "usv_mpc (on a sea)", "logger"),
    "UAV_LANDING_DECISION": ("UAV_LANDING_DECISION", "landing_decision_t",
                             "uav_mpc (Ride the Wave on a sea, when it decides)", "logger"),
}


# Why a subscriber rejects a message (landing.bus.rules describes each, and the order of the checks).
REJECTIONS = ("fingerprint", "malformed", "non_finite", "quaternion", "sender", "field", "area", "stale", "future",
              "unsent")
# Why the multirotor stopped a landing (controller_status_t.abort_reasons): its plan met a deck heaving
# faster than landing.abort_deck_speed; it fell back on its failsafe law; the descent guard held it
# above landing.guard_height because its camera's track no longer placed the deck (deck_lost, and
# it climbs to landing.search_height to look) or placed the contact too near the pad's edge (off_pad);
# Ride the Wave on a sea: the USV's newest forecast no longer kept the tilt at the planned contact under
# landing.abort_tilt (tilt_forecast), and it climbed back to wait.
ABORT_REASONS = ("deck_speed", "failsafe", "deck_lost", "off_pad", "tilt_forecast")
# us: how far a state may come after the last state accepted, and a peer goal after the receiver's clock
MAX_LEAD_US = 1_000_000
# the most points of the deck's tilt forecast a USV goal carries (artificial_goal_t.tilt_forecast_count)
MAX_TILT_FORECAST = 25
# a multirotor quaternion's norm may differ from 1 by this much
QUATERNION_TOLERANCE = 1e-3


def channel(name: str) -> str:
    return CHANNELS[name][0]


def cpp_header() -> str:
    lines = [
        "// Generated from python/landing/bus/channels.py at build time; do not edit.",
        "#pragma once",
        "#include <cstdint>",
        "namespace landing::channels {",
    ]
    for key, (chan, msg, pub, sub) in CHANNELS.items():
        lines.append(f'inline constexpr const char* {key} = "{chan}";  // {msg}: {pub} -> {sub}')
    lines += [
        "}  // namespace landing::channels",
        "namespace landing::bus {",
        "// Why a subscriber rejects a message (python/landing/bus/rules.py describes each).",
        f"enum class Rejection : int {{ {', '.join(REJECTIONS)} }};",
        f"inline constexpr int kRejectionCount = {len(REJECTIONS)};",
        "inline constexpr const char* kRejectionNames[kRejectionCount] = {"
        + ", ".join(f'"{r}"' for r in REJECTIONS) + "};",
        "// Why the multirotor stopped a landing (python/landing/bus/channels.py describes each).",
        f"enum class AbortReason : int {{ {', '.join(ABORT_REASONS)} }};",
        f"inline constexpr int kAbortReasonCount = {len(ABORT_REASONS)};",
        "inline constexpr const char* kAbortReasonNames[kAbortReasonCount] = {"
        + ", ".join(f'"{r}"' for r in ABORT_REASONS) + "};",
        "// us: how far a state may come after the last state accepted, and a peer goal after the receiver's clock",
        f"inline constexpr int64_t kMaxLeadUs = {MAX_LEAD_US};",
        "// the most points of the deck's tilt forecast a USV goal carries",
        f"inline constexpr int kMaxTiltForecast = {MAX_TILT_FORECAST};",
        f"inline constexpr double kQuaternionNormTolerance = {QUATERNION_TOLERANCE!r};",
        "}  // namespace landing::bus",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cpp-header", type=Path, required=True, help="header file to write")
    args = parser.parse_args()
    args.cpp_header.parent.mkdir(parents=True, exist_ok=True)
    text = cpp_header()
    if not args.cpp_header.exists() or args.cpp_header.read_text() != text:
        args.cpp_header.write_text(text)


if __name__ == "__main__":
    main()
