// The USV's controller: eq. (11) on the Otter's surge-sway-yaw model. It
// reports "landing possible" (21) with its goal, whose z is the deck's
// still-water height (the USV cannot choose its height).
//
// The strategy decides the tilt term J_S^tilt, a sampled cost of f_W at the goal:
//   cooperative    none;
//   calm           eq. (20): the mean over one period of f_W, samples
//                  t_j = j period / N_W, j = 0..N_W, weight lambda_s / (N_W + 1),
//                  counted as often as the co-operation cost (goal_cost_stages)
//                  (the learned map: its envelope, the slow spatial part);
//   ride_the_wave  (20) with its mean over a period replaced by the sum over
//                  the prediction, t_k = t_c + k dt, k = 1..N: each weight
//                  lambda_s / (N_W + 1), (20)'s own factor. On a sea, none: the
//                  vehicles meet as in Cooperative, and the multirotor times the
//                  touchdown by the USV's forecast of its deck's tilt.
//
// On a sea the USV forecasts its deck's motion (deck_motion_forecast.hpp) each step, publishes
// the forecast, and sends roll and pitch with its goal as far ahead as their verified skill allows.
//
// With the learned tilt field, Calm and Ride the Wave search, then commit (docs/learned-wave-map.md).
// Searching, the tilt term takes the optimistic bound exp(mu - kappa_e sigma) (learning.exploration):
// water not measured may be calmer, so it goes to look. It commits while the cautious bound
// exp(mu + kappa sigma) (learning.confidence) where the USV is is at most landing.commit_tilt, and
// reports landing possible where (21) holds; a map that finds that water rougher sends it searching
// again. Committed, or past learning.search_time, the tilt term takes the cautious bound, which
// holds it on water it measured; past the search time it commits on the median (kappa 0), so that
// a run that found no water calm for sure still lands.
#pragma once

#include <deque>
#include <optional>
#include <string>
#include <utility>

#include "deck_motion_forecast.hpp"
#include "heave_fit.hpp"
#include "landing_conditions.hpp"
#include "mpc_controller.hpp"
#include "vehicle_step.hpp"

namespace landing {

// The deck-motion forecast's settings from the USV's ([forecast], its control period).
DeckMotionForecastSettings forecast_settings(const UsvSettings& settings);

class UsvController {
 public:
  UsvController(const landing_ocp_descriptor& ocp, const UsvSettings& settings);

  bool accept_state(int64_t utime, int64_t wall_us) { return mpc_.accept_state(utime, wall_us); }
  bool on_peer_goal(const Goal& goal) { return mpc_.on_peer_goal(goal); }
  bool on_wave_map(const WaveMap& map) { return mpc_.on_wave_map(map); }
  void count_rejected(Rejection why) { mpc_.count_rejected(why); }
  VehicleStep step(const UsvState& state);
  Status ready_status(int64_t utime) const { return mpc_.ready_status(utime); }
  double step_delay() const { return mpc_.settings().step_delay; }

  // The reduced OCP state [x, y, psi, u, v, r, n1, n2] of a 6-DOF state.
  static std::vector<double> reduced_state(const UsvState& state);

 private:
  static VehicleHooks hooks();
  void set_tilt_samples(double t);
  // The planar case: the state bounds hold the yaw rate at 0.
  bool heading_held() const;
  // The deck's heave as a harmonic from the state's time on, where the USV is (its
  // goal may lie half a metre ahead of it, half a radian of the paper's wave): from
  // the analytic wave with the known map on the paper's wave; else fitted to the deck heights
  // measured over the last heave_window s, at periods from 1 s to twice the window;
  // where they make no harmonic (an irregular sea), the harmonic nearest their
  // autoregressive forecast over the next deck_forecast.span s; with too little
  // history for either, the deck standing still at its highest rise.
  Harmonic deck_heave(const UsvState& state);
  // Ride the Wave with its tilt term; with forecast timing (on a sea) the multirotor times it instead.
  bool rides_the_wave() const {
    return settings_.strategy == UsvStrategy::ride_the_wave && !settings_.forecast_timing;
  }
  // The goal's share of the forecast: every send_stride-th point, as far as it is usable.
  Goal::TiltForecast tilt_forecast(const DeckMotionForecast& forecast) const;

  MpcController mpc_;
  UsvSettings settings_;
  std::deque<std::pair<int64_t, double>> deck_heights_;  // (utime, deck height above still water) in the window
  std::optional<DeckMotionForecaster> forecaster_;        // on a sea
};

}  // namespace landing
