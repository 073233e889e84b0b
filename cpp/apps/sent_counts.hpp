// What a controller process has published on each of its channels since it
// started. Each status carries the counts, its own step's messages included,
// so that the log can be checked against what was sent (summary.json `log`).
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "landing_msgs/controller_status_t.hpp"

namespace landing {

class SentCounts {
 public:
  explicit SentCounts(std::vector<std::string> channels)
      : channels_(std::move(channels)), counts_(channels_.size(), 0) {}

  // One message about to be published on `channel`, one of the constructor's.
  void count(const std::string& channel) {
    const auto it = std::find(channels_.begin(), channels_.end(), channel);
    if (it == channels_.end()) throw std::logic_error("SentCounts: not one of this process's channels: " + channel);
    ++counts_[static_cast<std::size_t>(it - channels_.begin())];
  }

  void stamp(landing_msgs::controller_status_t& status) const {
    status.n_sent_channels = static_cast<int32_t>(channels_.size());
    status.sent_channels = channels_;
    status.sent = counts_;
  }

 private:
  std::vector<std::string> channels_;
  std::vector<int32_t> counts_;
};

}  // namespace landing
