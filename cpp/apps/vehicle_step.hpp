// What one control step of a vehicle produces: the command to apply, the goal
// to send to the peer, and the status to publish.
#pragma once

#include <optional>

#include "plain_types.hpp"

namespace landing {

struct VehicleStep {
  Command command;
  Goal goal;
  Status status;
  std::optional<Problem> problem;  // when the controller records its problems
};

}  // namespace landing
