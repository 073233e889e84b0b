#include "landing_conditions.hpp"

#include <cmath>
#include <numeric>

namespace landing {

double distance(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

bool usv_landing_possible(double x, double y, double goal_x, double goal_y, double eps1) {
  return std::hypot(x - goal_x, y - goal_y) <= eps1;
}

double UavLanding::hold_height(const Goal& usv_goal) const {
  const double heave = config_.clear_heave ? usv_goal.heave_amplitude : 0.0;
  if (waiting()) return config_.wait_height + usv_goal.heave_amplitude;  // above the crest, whatever clear_heave
  return active_ ? config_.touchdown_hold_height - heave : config_.h_d + heave;
}

double UavLanding::goal_floor(const Goal& usv_goal) const {
  return config_.clear_heave ? usv_goal.heave_amplitude : 0.0;
}

std::optional<std::size_t> planned_contact(const std::vector<std::vector<double>>& states, int z, double dt,
                                           double deck_z, const Harmonic& heave, double start) {
  for (std::size_t k = 1; k < states.size(); ++k) {
    if (states[k].at(z) <= deck_z + heave.height(start + k * dt)) return k;
  }
  return std::nullopt;
}

std::optional<double> planned_contact_deck_speed(const std::vector<std::vector<double>>& states, int z,
                                                 double dt, double deck_z, const Harmonic& heave) {
  const std::optional<std::size_t> k = planned_contact(states, z, dt, deck_z, heave);
  if (!k) return std::nullopt;
  return heave.rate(*k * dt);
}

void UavLanding::abort(bus::AbortReason why) {
  if (config_.forecast_timing && why != bus::AbortReason::failsafe) {
    if (!descending()) return;
    waiting_ = true;
  } else {
    if (!active_) return;
    active_ = holding_ = false;
  }
  count_stop(why);
}

int UavLanding::aborts() const { return std::accumulate(stops_.begin(), stops_.end(), 0); }

void UavLanding::update(double t, const Goal& usv_goal, const Vec3& own_goal, const Vec3& position) {
  if (active_) return;
  const Vec3& g = usv_goal.position;
  const Vec3 holding_point{g[0], g[1], g[2] + hold_height(usv_goal)};
  const bool now = usv_goal.landing_possible && distance(own_goal, holding_point) <= config_.eps2 &&
                   distance(position, own_goal) <= config_.eps3;
  if (now && !holding_) holding_since_ = t;
  holding_ = now;
  if (holding_ && t - holding_since_ >= config_.hold_time - 1e-9) {
    active_ = true;
    waiting_ = config_.forecast_timing;
    active_since_ = t;
    ++attempts_;
  }
}

}  // namespace landing
