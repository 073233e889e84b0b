// The multirotor's controller: eq. (12) with the landing logic (21)-(23).
// While the conditions have not latched, the goal holds h_d above the USV
// goal; once they have, the holding height drops to the touchdown height and
// J_M^tilt (24) enters with weight lambda_m at t_k = t_c + k dt, and the
// goal's height moves at a bounded rate. The OCP's flare keeps every contact
// with the deck soft (python/landing/ocp/uav.py); a landing whose plan meets
// the deck while it heaves fast is aborted, and tried again once (21)-(23)
// have held anew.
#pragma once

#include <deque>
#include <optional>

#include "landing_conditions.hpp"
#include "deck_tracker.hpp"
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
  void bound_goal_height(OcpInstance& ocp) const;
  // The deck's heave as the USV last sent it, its phase carried on to this state's time.
  static Harmonic deck_heave(const Goal& usv, int64_t utime);
  void set_tilt_samples(double t);
  void check_abort(const StepOutcome& out, const Goal& usv, const Harmonic& heave, double z);

  MpcController mpc_;
  UavLanding landing_;
  UavSettings::Failsafe failsafe_;
  DeckTracker deck_tracker_;
  std::optional<int64_t> detection_utime_;  // us, of the last detection accepted
  std::deque<MultirotorState> recent_states_;  // the last second's, oldest first
};

}  // namespace landing
