// The landing conditions (21)-(23) of the paper, the latch that switches the
// multirotor from holding above the USV goal to landing on it, and the abort
// that switches it back.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "heave_fit.hpp"
#include "landing/channels.hpp"
#include "landing/controller_settings.hpp"
#include "plain_types.hpp"

namespace landing {

double distance(const Vec3& a, const Vec3& b);

// (21): the USV is within eps1 of its own goal (horizontal distance).
bool usv_landing_possible(double x, double y, double goal_x, double goal_y, double eps1);


// Where the plan first meets the deck: the first predicted state k >= 1 (rows
// of `states`, height at index `z`, dt s apart, the first `start` s from the
// heave's time) on or below deck_z + heave(start + k dt); none if the plan stays above it.
std::optional<std::size_t> planned_contact(const std::vector<std::vector<double>>& states, int z, double dt,
                                           double deck_z, const Harmonic& heave, double start = 0.0);
// The deck's vertical speed (m/s) at the plan's contact; none if the plan stays above the deck.
std::optional<double> planned_contact_deck_speed(const std::vector<std::vector<double>>& states, int z,
                                                 double dt, double deck_z, const Harmonic& heave);

// Landings stopped since the start, per reason (indexed by bus::AbortReason).
using AbortCounts = std::array<int32_t, bus::kAbortReasonCount>;

// Latches on when (21)-(23) have held continuously for hold_time, and stays on
// until the landing is aborted; then (21)-(23) must hold for hold_time again.
// (22) compares the multirotor goal with the holding point above the USV
// goal, since the co-operation cost (15) puts the goal there, never on the
// USV goal itself.
class UavLanding {
 public:
  explicit UavLanding(const UavSettings::Landing& config) : config_(config) {}

  // t: s; usv_goal: the USV's last goal (it reports (21)); own_goal: the
  // multirotor goal of the last solve; position: the multirotor's (world).
  void update(double t, const Goal& usv_goal, const Vec3& own_goal, const Vec3& position);
  // Gives the landing up (if one is under way) for `why`: back to holding above the deck. With
  // landing.forecast_timing a descent stopped for any reason but the failsafe goes back to the
  // wait over the crest instead, still latched, for the next lull (waiting: nothing to stop).
  void abort(bus::AbortReason why);
  // A landing under way that the descent guard stops for `why`: counted, and it stays under way.
  void count_stop(bus::AbortReason why) { ++stops_[static_cast<int>(why)]; }
  // With landing.forecast_timing a latched landing first waits wait_height above the deck's crest
  // (waiting()); commit() sends it down.
  void commit() { waiting_ = false; }

  bool active() const { return active_; }
  bool waiting() const { return active_ && waiting_; }
  bool descending() const { return active_ && !waiting_; }
  int attempts() const { return attempts_; }  // latches so far
  int aborts() const;  // stops of every reason
  const AbortCounts& abort_counts() const { return stops_; }
  double active_since() const { return active_since_; }  // s, valid once active
  // The holding height of (15) above the USV goal: h_d (plus the heave at the
  // goal if clear_heave) while waiting, the touchdown height once landing
  // (less the heave if clear_heave: the multirotor descends until it meets the deck);
  // with forecast timing, latched but not committed, wait_height above the crest.
  double hold_height(const Goal& usv_goal) const;
  // How far below the USV goal (17) lets the multirotor goal go: with clear_heave
  // the deck's trough, where the landing goal lies, and where a multirotor that
  // aborts below still water must hold a goal as it climbs back ((18) keeps it
  // above its goal); else 0, the paper's (17). Waiting h_d above the crest, the
  // goal never comes near it.
  double goal_floor(const Goal& usv_goal) const;
  double tilt_weight() const { return descending() ? config_.lambda_m : 0.0; }
  const UavSettings::Landing& config() const { return config_; }

 private:
  UavSettings::Landing config_;
  bool active_ = false;
  bool waiting_ = false;  // forecast timing: latched, not committed
  bool holding_ = false;  // conditions hold now
  double holding_since_ = 0.0;
  double active_since_ = 0.0;
  int attempts_ = 0;
  AbortCounts stops_{};
};

}  // namespace landing
