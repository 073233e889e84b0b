// lcm_echo: the C++ half of tests/test_lcm_cpp_python.py.
//
//   lcm_echo --lcm-url URL [--count N]
//
// A message on ECHO_IN_<type> (multirotor_state_t, usv_state_t,
// artificial_goal_t) is decoded with the C++ type, translated to the plain
// struct and back as the controllers do (from_lcm, to_lcm) and republished on
// ECHO_OUT_<type>. One that does not decode or that the translator rejects is
// answered on ECHO_REJECTED, with the input channel's name as payload. Prints
// "ready" once subscribed; exits after N messages, or on SIGINT / SIGTERM.
// The ECHO channels exist for the test only (they are not in landing.bus.channels).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "lcm_translate.hpp"

namespace {

const std::string kInPrefix = "ECHO_IN_";
const std::string kOutPrefix = "ECHO_OUT_";
const char* const kRejected = "ECHO_REJECTED";

std::atomic<bool> g_stop{false};

void request_stop(int) { g_stop = true; }

class Echo {
 public:
  explicit Echo(lcm::LCM& lcm) : lcm_(lcm) {
    subscribe<landing_msgs::multirotor_state_t>("multirotor_state_t");
    subscribe<landing_msgs::usv_state_t>("usv_state_t");
    subscribe<landing_msgs::artificial_goal_t>("artificial_goal_t");
  }

  long handled() const { return handled_; }

 private:
  template <class Msg>
  void subscribe(const std::string& type) {
    lcm_.subscribe(kInPrefix + type, &Echo::on_message<Msg>, this);
  }

  template <class Msg>
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    ++handled_;
    Msg msg;
    if (msg.decode(rbuf->data, 0, rbuf->data_size) >= 0) {
      if (const auto plain = landing::from_lcm(msg)) {
        const Msg again = landing::to_lcm(*plain);
        lcm_.publish(kOutPrefix + channel.substr(kInPrefix.size()), &again);
        return;
      }
    }
    lcm_.publish(kRejected, channel.data(), static_cast<unsigned int>(channel.size()));
  }

  lcm::LCM& lcm_;
  long handled_ = 0;
};

int usage(const char* problem) {
  std::fprintf(stderr, "lcm_echo: %s\nusage: lcm_echo --lcm-url URL [--count N]\n", problem);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string url;
  long count = -1;  // no limit
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--lcm-url" && i + 1 < argc) {
      url = argv[++i];
    } else if (arg == "--count" && i + 1 < argc) {
      try {
        count = std::stol(argv[++i]);
      } catch (const std::exception&) {
        return usage("--count needs a number");
      }
    } else {
      return usage(("unknown or incomplete argument '" + arg + "'").c_str());
    }
  }
  // Never the default bus: the echo would answer whatever runs there.
  if (url.empty()) return usage("--lcm-url URL is required");

  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "lcm_echo: cannot open the LCM bus '%s'\n", url.c_str());
    return 3;
  }
  Echo echo(lcm);
  std::printf("ready\n");
  std::fflush(stdout);
  while (!g_stop && (count < 0 || echo.handled() < count)) {
    if (lcm.handleTimeout(100) < 0 && !g_stop) {
      std::fprintf(stderr, "lcm_echo: the LCM bus failed\n");
      return 1;
    }
  }
  return 0;
}
