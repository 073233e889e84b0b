// The landing conditions (21)-(23) of the paper and the latch that switches
// the multirotor from holding above the USV goal to landing on it.
#pragma once

#include "plain_types.hpp"

namespace landing {

double distance(const Vec3& a, const Vec3& b);

// (21): the USV is within eps1 of its own goal (horizontal distance).
bool usv_landing_possible(double x, double y, double goal_x, double goal_y, double eps1);

struct UavLandingConfig {
  double h_d;                    // m, holding height above the USV goal
  double touchdown_hold_height;  // m, holding height once landing
  double eps2;                   // m, (22)
  double eps3;                   // m, (23)
  double hold_time;              // s, (21)-(23) must hold this long before latching
  double lambda_m;               // weight of J_M^tilt once latched
};

// Latches on when (21)-(23) have held continuously for hold_time; stays on.
// (22) compares the multirotor goal with the point h_d above the USV goal,
// since the co-operation cost (15) puts the goal there, never on the USV goal.
class UavLanding {
 public:
  explicit UavLanding(const UavLandingConfig& config) : config_(config) {}

  // t: s; own_goal: the multirotor goal of the last solve; all positions world.
  void update(double t, bool usv_reports_possible, const Vec3& own_goal, const Vec3& usv_goal, const Vec3& position);

  bool active() const { return active_; }
  double active_since() const { return active_since_; }  // s, valid once active
  double hold_height() const { return active_ ? config_.touchdown_hold_height : config_.h_d; }
  double tilt_weight() const { return active_ ? config_.lambda_m : 0.0; }

 private:
  UavLandingConfig config_;
  bool active_ = false;
  bool holding_ = false;  // conditions hold now
  double holding_since_ = 0.0;
  double active_since_ = 0.0;
};

}  // namespace landing
