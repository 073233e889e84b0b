// landing_logger: every message on the bus into an LCM log file, losing none.
//
//   landing_logger --lcm-url URL --out FILE
//
// lcm-logger cannot raise LCM's queue of 30 messages per subscription, which a
// lockstep run's bursts (thousands of messages a second, recorded problems of
// 10 kB each) overflow even at a real-time priority. This logger subscribes to every
// channel with no queue limit and writes LCM's own log format (lcm-logplayer,
// lcm-spy and lcm.EventLog read it). It flushes the file every tick and
// closes it on SIGINT or SIGTERM, after writing what is still queued.
#include <lcm/lcm-cpp.hpp>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

volatile std::sig_atomic_t stop_requested = 0;

void request_stop(int) { stop_requested = 1; }

constexpr int kTickMs = 100;       // between flushes and looks at the stop flag
constexpr int kUnlimitedQueue = 0;  // LCM: no limit on a subscription's queue

class Recorder {
 public:
  explicit Recorder(lcm::LogFile& log) : log_(log) {}

  void on_message(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    lcm::LogEvent event;
    event.eventnum = 0;  // the log numbers its events itself
    event.timestamp = buffer->recv_utime;
    event.channel = channel;
    event.datalen = static_cast<int32_t>(buffer->data_size);
    event.data = buffer->data;
    if (log_.writeEvent(&event) != 0) failed_ = true;
  }

  bool failed() const { return failed_; }

 private:
  lcm::LogFile& log_;
  bool failed_ = false;
};

int usage(const char* why) {
  std::fprintf(stderr, "landing_logger: %s\nusage: landing_logger --lcm-url URL --out FILE\n", why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string url, out;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--lcm-url") == 0) {
      url = argv[i + 1];
    } else if (std::strcmp(argv[i], "--out") == 0) {
      out = argv[i + 1];
    } else {
      return usage((std::string("unknown argument ") + argv[i]).c_str());
    }
  }
  if (argc % 2 != 1 || url.empty() || out.empty()) return usage("--lcm-url and --out are required");

  lcm::LCM bus(url);
  if (!bus.good()) return usage(("cannot open the LCM bus " + url).c_str());
  lcm::LogFile log(out, "w");
  if (!log.good()) return usage(("cannot write " + out).c_str());
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);

  Recorder recorder(log);
  lcm::Subscription* everything = bus.subscribe(".*", &Recorder::on_message, &recorder);
  everything->setQueueCapacity(kUnlimitedQueue);
  while (!stop_requested && !recorder.failed()) {
    bus.handleTimeout(kTickMs);
    std::fflush(log.getFilePtr());
  }
  while (!recorder.failed() && bus.handleTimeout(0) > 0) {
  }  // what is still queued
  std::fflush(log.getFilePtr());
  if (recorder.failed()) {
    std::fprintf(stderr, "landing_logger: writing %s failed\n", out.c_str());
    return 1;
  }
  return 0;
}
