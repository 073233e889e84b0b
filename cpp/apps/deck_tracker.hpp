// The USV's pad as the multirotor tracks it from its camera's detections: a
// Kalman filter of the pad's world position and velocity, each axis a constant
// velocity driven by white acceleration. It predicts through dropouts, and its
// uncertainty grows while it does; a detection older than the last one taken in
// changes nothing (the camera's latency may reorder nothing, a replay may).
#pragma once

#include <array>
#include <optional>

#include "plain_types.hpp"

namespace landing {

struct DeckTrackerSettings {
  double acceleration_std;   // m/s^2, of the pad's white acceleration, each axis
  double initial_speed_std;  // m/s, of each velocity component at the first detection
};

struct DeckTrack {
  Vec3 position{};      // m, world
  Vec3 velocity{};      // m/s, world
  double position_std = 0.0;  // m, the largest std of the position's components
  double age = 0.0;     // s since the last detection taken in
  double yaw = 0.0;     // rad, world: the pad's heading (its bow axis from x towards y), as last detected
};

class DeckTracker {
 public:
  explicit DeckTracker(const DeckTrackerSettings& settings);

  // A detection of the pad at world position `pad` (m) with std `std` (m) per
  // coordinate and heading `yaw` (rad, world), in the image of time `image_time`
  // (s). False (and nothing changes) if it is older than the last one taken in.
  bool update(double image_time, const Vec3& pad, double std, double yaw);
  // The estimate carried on to time t (s, not before the last detection); none before the first.
  std::optional<DeckTrack> at(double t) const;

 private:
  struct Axis {
    double p = 0.0, v = 0.0;
    double pp = 0.0, pv = 0.0, vv = 0.0;  // covariance [[pp, pv], [pv, vv]]
  };
  static Axis predicted(const Axis& a, double dt, double q);

  DeckTrackerSettings settings_;
  std::optional<double> time_;  // s, of the last detection taken in
  double yaw_ = 0.0;            // rad, of the last detection taken in
  std::array<Axis, 3> axes_{};
};

}  // namespace landing
