#include "deck_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace landing {

DeckTracker::DeckTracker(const DeckTrackerSettings& settings) : settings_(settings) {}

// x <- F x, P <- F P F' + Q for F = [[1, dt], [0, 1]] and white acceleration of variance q:
// Q = q [[dt^4 / 4, dt^3 / 2], [dt^3 / 2, dt^2]].
DeckTracker::Axis DeckTracker::predicted(const Axis& a, double dt, double q) {
  Axis b = a;
  b.p = a.p + dt * a.v;
  b.pp = a.pp + 2 * dt * a.pv + dt * dt * a.vv + q * std::pow(dt, 4) / 4;
  b.pv = a.pv + dt * a.vv + q * std::pow(dt, 3) / 2;
  b.vv = a.vv + q * dt * dt;
  return b;
}

bool DeckTracker::update(double image_time, const Vec3& pad, double std, double yaw) {
  const double r = std * std;
  if (time_ && image_time < *time_) return false;
  yaw_ = yaw;
  if (!time_) {
    const double vv = settings_.initial_speed_std * settings_.initial_speed_std;
    for (int i = 0; i < 3; ++i) axes_[i] = Axis{pad[i], 0.0, r, 0.0, vv};
    time_ = image_time;
    return true;
  }
  const double q = settings_.acceleration_std * settings_.acceleration_std;
  for (int i = 0; i < 3; ++i) {
    const Axis a = predicted(axes_[i], image_time - *time_, q);
    // the position is measured: gain K = P H' / (H P H' + r), H = [1, 0]
    const double s = a.pp + r, kp = a.pp / s, kv = a.pv / s, innovation = pad[i] - a.p;
    axes_[i] = Axis{a.p + kp * innovation, a.v + kv * innovation, (1 - kp) * a.pp, (1 - kp) * a.pv,
                    a.vv - kv * a.pv};
  }
  time_ = image_time;
  return true;
}

std::optional<DeckTrack> DeckTracker::at(double t) const {
  if (!time_) return std::nullopt;
  const double q = settings_.acceleration_std * settings_.acceleration_std;
  DeckTrack track;
  track.age = t - *time_;
  track.yaw = yaw_;
  for (int i = 0; i < 3; ++i) {
    const Axis a = predicted(axes_[i], std::max(0.0, t - *time_), q);
    track.position[i] = a.p;
    track.velocity[i] = a.v;
    track.position_std = std::max(track.position_std, std::sqrt(a.pp));
  }
  return track;
}

}  // namespace landing
