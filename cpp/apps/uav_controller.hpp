// The multirotor's controller: eq. (12) with the landing logic (21)-(23).
// While the conditions have not latched, the goal holds h_d above the USV
// goal; once they have, the holding height drops to the touchdown height and
// J_M^tilt (24) enters with weight lambda_m at t_k = t_c + k dt, and the
// goal's height moves at a bounded rate. The OCP's flare keeps every contact
// with the deck soft (python/landing/ocp/uav.py); a landing whose plan meets
// the deck while it heaves fast is aborted, and tried again once (21)-(23)
// have held anew. With a camera, the flare closes on the pad as the deck
// tracker has it, and the descent guard (descent_guard.hpp) holds it up while
// the track does not place the contact on the pad. With forecast timing (Ride the Wave on a sea)
// the latched landing first waits low over the crest and commits in a lull the USV forecasts.
#pragma once

#include <deque>
#include <optional>

#include "landing_conditions.hpp"
#include "deck_tracker.hpp"
#include "descent_guard.hpp"
#include "mpc_controller.hpp"
#include "vehicle_step.hpp"

namespace landing {

class UavController {
 public:
  UavController(const landing_ocp_descriptor& ocp, const UavSettings& settings);

  bool accept_state(int64_t utime, int64_t wall_us) { return mpc_.accept_state(utime, wall_us); }
  bool on_peer_goal(const Goal& goal) { return mpc_.on_peer_goal(goal); }
  bool on_wave_map(const WaveMap& map) { return mpc_.on_wave_map(map); }
  // What the camera saw of the pad: newer than the last, at most the lead after the clock (else
  // rejected, stale or future), put into the world by the multirotor's state at the image's time
  // (none of the last second's states: dropped) and taken into the deck's track.
  bool on_deck_detection(const DeckDetection& detection);
  void count_rejected(Rejection why) { mpc_.count_rejected(why); }
  VehicleStep step(const MultirotorState& state);
  Status ready_status(int64_t utime) const { return mpc_.ready_status(utime); }
  double step_delay() const { return mpc_.settings().step_delay; }

 private:
  VehicleHooks hooks();
  // floor: m, world, the lowest the goal may go (the descent guard's), if any
  void bound_goal_height(OcpInstance& ocp, std::optional<double> floor) const;
  // m: how far the goal's height may move in a control period once landing (landing.goal_z_rate)
  double goal_z_step() const { return landing_.config().goal_z_rate * mpc_.settings().control_period; }
  // The deck's heave as the USV last sent it, its phase carried on to this state's time.
  static Harmonic deck_heave(const Goal& usv, int64_t utime);
  // m, world: the deck's highest rise as the USV last sent it
  static double crest(const Goal& usv, const Harmonic& heave) { return usv.position[2] + heave.amplitude; }
  void set_tilt_samples(double t);
  // Whether the multirotor at height z can climb away from the deck: it is above the crest, or
  // the deck heaves slower than it may climb. Below that the landing is committed.
  bool can_climb_away(const Goal& usv, const Harmonic& heave, double z) const;
  void check_abort(const StepOutcome& out, const Goal& usv, const Harmonic& heave, double z);
  // s from t until the last plan first meets the predicted deck; none if it meets none.
  std::optional<double> planned_contact_time(double t, const Goal& usv, const Harmonic& heave) const;
  // ... or until its end, if it meets none.
  double time_to_contact(double t, const Goal& usv, const Harmonic& heave) const;
  // The guard's verdict at time t on the multirotor in `state`, with the pad's track then.
  GuardVerdict guard_verdict(double t, const MultirotorState& state, const std::optional<DeckTrack>& track,
                             const Goal& usv, const Harmonic& heave) const;
  // The descent guard's floor (m, world) for this step under `verdict` (none: the guard does not
  // act), and the stop it counts.
  std::optional<double> guard_floor(std::optional<GuardVerdict> verdict, const Goal& usv, const Harmonic& heave);
  // s until a multirotor at height z, descending at the flare's bound, meets the deck.
  double flare_contact(double z, const Goal& usv, const Harmonic& heave) const;
  // The USV's tilt forecast judged over [start, end] s after t against `limit` (rad).
  LandingDecision judge(double t, const Goal& usv, double start, double end, double limit) const;
  // Ride the Wave on a sea (landing.forecast_timing): the commit and the abort, when it takes one.
  std::optional<LandingDecision> time_the_touchdown(double t, const MultirotorState& state, const Goal& usv,
                                                    const Harmonic& heave);

  MpcController mpc_;
  UavLanding landing_;
  UavSettings::Failsafe failsafe_;
  bool sees_deck_;  // it has a camera (camera.enabled): the deck tracker and the guard act
  DeckTracker deck_tracker_;
  DescentGuard guard_;
  std::optional<GuardVerdict> holding_for_;  // the guard holds it up, for this verdict
  // This landing closes on the tracked pad: the guard found the plan's contact off it.
  bool closes_on_track_ = false;
  std::vector<std::vector<double>> plan_;  // the last solve's predicted states ...
  int64_t plan_utime_ = 0;                 // ... from this time (us)
  std::optional<int64_t> detection_utime_;  // us, of the last detection accepted
  std::deque<MultirotorState> recent_states_;  // the last second's, oldest first
};

}  // namespace landing
