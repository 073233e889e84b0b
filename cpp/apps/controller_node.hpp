// The LCM edge of a controller process, shared by both vehicles: it decodes
// and validates what arrives (lcm_translate, then the controller's own rules:
// MpcController::accept_state and on_peer_goal), steps the controller on each
// new state, and publishes goal, status and command (in that order: the
// simulator's lockstep waits for the command, by which time the goal is
// already on the bus).
// Before the first state it publishes a READY status every kHeartbeat; asked
// to stop, a STOPPED one. Every status counts what the process has sent.
//
// `Vehicle` supplies: Controller, StateMsg, kName, the channel names (report_channel: what
// its step may also report, the USV's deck forecast or the multirotor's landing decisions),
// ocp() (the generated descriptor), read_settings(file, ocp) (its generated
// settings reader) and command_message(Command).
#pragma once

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "lcm_translate.hpp"
#include "params_file.hpp"
#include "sent_counts.hpp"
#include "vehicle_step.hpp"

namespace landing {

inline std::atomic<bool> g_stop{false};

inline void request_stop(int) { g_stop = true; }

template <class Vehicle>
class ControllerNode {
 public:
  ControllerNode(lcm::LCM& lcm, typename Vehicle::Controller& controller)
      : lcm_(lcm),
        controller_(controller),
        sent_({Vehicle::goal_channel(), Vehicle::status_channel(), Vehicle::command_channel(),
               Vehicle::problem_channel(), Vehicle::report_channel()}) {
    lcm_.subscribe(Vehicle::state_channel(), &ControllerNode::on_state, this);
    lcm_.subscribe(Vehicle::peer_goal_channel(), &ControllerNode::on_peer_goal, this);
    lcm_.subscribe(channels::WAVE_MAP, &ControllerNode::on_wave_map, this);
    if constexpr (Vehicle::kSeesTheDeck) lcm_.subscribe(channels::DECK_DETECTION, &ControllerNode::on_deck_detection, this);
  }

  void run() {
    using Clock = std::chrono::steady_clock;
    auto last_heartbeat = Clock::now() - kHeartbeat;
    while (!g_stop) {
      lcm_.handleTimeout(kPollMs);
      while (!g_stop && lcm_.handleTimeout(0) > 0) {
      }  // drain the queue: in real time only the newest state is worth solving
      if (pending_) {
        step(*pending_);
        pending_.reset();
      } else if (!started_ && Clock::now() - last_heartbeat >= kHeartbeat) {
        publish_status(to_lcm(controller_.ready_status(0)));
        last_heartbeat = Clock::now();
      }
    }
    // the last word: the final counts, so that the log can show it lost none of this process's messages
    Status stopped = controller_.ready_status(last_utime_);
    stopped.mode = Mode::Stopped;
    publish_status(to_lcm(stopped));
  }

 private:
  static constexpr int kPollMs = 50;
  static constexpr std::chrono::milliseconds kHeartbeat{200};

  static int64_t wall_us() {
    using namespace std::chrono;
    return duration_cast<microseconds>(steady_clock::now().time_since_epoch()).count();
  }

  template <class Msg>
  void publish(const char* channel, const Msg& msg) {
    lcm_.publish(channel, &msg);
  }

  void publish_status(landing_msgs::controller_status_t status) {
    sent_.count(Vehicle::status_channel());
    sent_.stamp(status);
    publish(Vehicle::status_channel(), status);
  }

  // The message in `rbuf`, decoded and validated by from_lcm; a rejection is counted.
  template <class Msg>
  auto translate(const lcm::ReceiveBuffer* rbuf) -> decltype(from_lcm(std::declval<Msg>())) {
    const Checked<Msg> msg = decode<Msg>(rbuf->data, static_cast<int>(rbuf->data_size));
    if (!msg) {
      controller_.count_rejected(msg.reason());
      return msg.reason();
    }
    auto value = from_lcm(*msg);
    if (!value) controller_.count_rejected(value.reason());
    return value;
  }

  void on_state(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto state = translate<typename Vehicle::StateMsg>(rbuf);
    if (state && controller_.accept_state(state->utime, wall_us())) pending_ = *state;
  }

  void on_peer_goal(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto goal = translate<landing_msgs::artificial_goal_t>(rbuf);
    if (goal) controller_.on_peer_goal(*goal);
  }

  void on_wave_map(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto map = translate<landing_msgs::wave_map_t>(rbuf);
    if (map) controller_.on_wave_map(*map);
  }

  void on_deck_detection(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    const auto detection = translate<landing_msgs::deck_detection_t>(rbuf);
    if (detection) controller_.on_deck_detection(*detection);
  }

  void step(const typename Vehicle::State& state) {
    started_ = true;
    const VehicleStep out = controller_.step(state);
    if (controller_.step_delay() > 0) std::this_thread::sleep_for(std::chrono::duration<double>(controller_.step_delay()));
    last_utime_ = out.status.utime;
    // the status counts the whole step, so its command and problem are counted before they go out
    sent_.count(Vehicle::goal_channel());
    sent_.count(Vehicle::command_channel());
    if (out.problem) sent_.count(Vehicle::problem_channel());
    if (out.deck_forecast || out.decision) sent_.count(Vehicle::report_channel());
    publish(Vehicle::goal_channel(), to_lcm(out.goal));
    publish_status(to_lcm(out.status));
    publish(Vehicle::command_channel(), Vehicle::command_message(out.command));
    if (out.problem) publish(Vehicle::problem_channel(), to_lcm(*out.problem));
    if (out.deck_forecast) publish(Vehicle::report_channel(), to_lcm(*out.deck_forecast));
    if (out.decision) publish(Vehicle::report_channel(), to_lcm(*out.decision));
  }

  lcm::LCM& lcm_;
  typename Vehicle::Controller& controller_;
  SentCounts sent_;
  std::optional<typename Vehicle::State> pending_;
  bool started_ = false;
  int64_t last_utime_ = 0;  // of the last status, us: the STOPPED status keeps the statuses' order
};

inline void print_usage(const char* name) {
  std::printf(
      "usage: %s --params FILE [--lcm-url URL]\n"
      "  --params FILE   controller parameters (written by `landing run`, or\n"
      "                  `python -m landing.run.controller_params --scenario NAME --vehicle V --out FILE`)\n"
      "  --lcm-url URL   LCM bus (default: $LCM_DEFAULT_URL or LCM's default)\n",
      name);
}

// The whole process: flags, parameters, bus, loop. Exit codes: 0 after a
// stop signal, 2 bad flags or parameters, 3 no bus.
template <class Vehicle>
int run_controller(int argc, char** argv) {
  std::string params, url;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--params" || arg == "--lcm-url") && i + 1 < argc) {
      (arg == "--params" ? params : url) = argv[++i];
    } else if (arg == "--help" || arg == "-h") {
      print_usage(Vehicle::kName);
      return 0;
    } else {
      std::fprintf(stderr, "%s: unknown or incomplete argument '%s'\n", Vehicle::kName, arg.c_str());
      print_usage(Vehicle::kName);
      return 2;
    }
  }
  if (params.empty()) {
    std::fprintf(stderr, "%s: --params FILE is required\n", Vehicle::kName);
    return 2;
  }
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  try {
    ParamsFile file = ParamsFile::read(params);
    typename Vehicle::Controller controller(Vehicle::ocp(), Vehicle::read_settings(file, Vehicle::ocp()));
    lcm::LCM lcm(url);
    if (!lcm.good()) {
      std::fprintf(stderr, "%s: cannot open the LCM bus '%s' (is there a multicast route?)\n", Vehicle::kName,
                   url.c_str());
      return 3;
    }
    ControllerNode<Vehicle> node(lcm, controller);
    std::fprintf(stderr, "%s: ready on %s\n", Vehicle::kName, url.empty() ? "the default LCM URL" : url.c_str());
    node.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", Vehicle::kName, e.what());
    return 2;
  }
  return 0;
}

}  // namespace landing
