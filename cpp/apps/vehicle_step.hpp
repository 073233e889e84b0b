// What one control step of a vehicle produces: the command to apply, the goal
// to send to the peer, and the status to publish.
#pragma once

#include <optional>

#include "deck_motion_forecast.hpp"
#include "plain_types.hpp"

namespace landing {

struct VehicleStep {
  Command command;
  Goal goal;
  Status status;
  std::optional<Problem> problem;  // when the controller records its problems
  std::optional<DeckMotionForecast> deck_forecast;  // the USV's, on a sea
  std::optional<LandingDecision> decision;          // the multirotor's forecast timing, when it decides
};

}  // namespace landing
