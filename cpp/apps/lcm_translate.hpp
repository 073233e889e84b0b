// LCM messages <-> plain structs. Decoding validates, and says why it rejects
// (python/landing/bus/rules.py describes each reason): bytes of another type
// (fingerprint) or that do not decode (malformed), a NaN or infinite field, a
// multirotor quaternion off unit length by more than kQuaternionNormTolerance,
// a goal from an unknown sender or with a negative heave amplitude, a wave map
// with a hyperparameter that is not positive, a deck detection off unit length,
// with a std that is not positive, a negative range or an image not in
// [0, its time]. Nothing
// downstream ever sees a rejected message. The receiver's own rules (clock,
// operating area, the peer's identity) are MpcController's.
#pragma once

#include <optional>
#include <utility>

#include <lcm/lcm_coretypes.h>

#include "landing_msgs/artificial_goal_t.hpp"
#include "landing_msgs/controller_status_t.hpp"
#include "landing_msgs/deck_detection_t.hpp"
#include "landing_msgs/deck_forecast_t.hpp"
#include "landing_msgs/landing_decision_t.hpp"
#include "landing_msgs/multirotor_command_t.hpp"
#include "landing_msgs/multirotor_state_t.hpp"
#include "landing_msgs/ocp_problem_t.hpp"
#include "landing_msgs/usv_command_t.hpp"
#include "landing_msgs/usv_state_t.hpp"
#include "landing_msgs/wave_map_t.hpp"
#include "deck_motion_forecast.hpp"
#include "plain_types.hpp"

namespace landing {

// A value, or the reason it was rejected.
template <class T>
class Checked {
 public:
  // Implicit both ways, as std::optional is: `return value;` or `return Rejection::...;`.
  Checked(T value) : value_(std::move(value)) {}
  Checked(Rejection reason) : reason_(reason) {}
  explicit operator bool() const { return value_.has_value(); }
  bool has_value() const { return value_.has_value(); }
  const T& operator*() const { return *value_; }
  const T* operator->() const { return &*value_; }
  Rejection reason() const { return reason_; }  // meaningful without a value

 private:
  std::optional<T> value_;
  Rejection reason_ = Rejection::malformed;
};

// The message of type Msg in `size` bytes: fingerprint if they are not of that
// type, malformed if the rest does not decode.
template <class Msg>
Checked<Msg> decode(const void* data, int size) {
  int64_t fingerprint = 0;
  if (__int64_t_decode_array(data, 0, size, &fingerprint, 1) < 0 || fingerprint != Msg::getHash()) {
    return Rejection::fingerprint;
  }
  Msg msg;
  if (msg.decode(data, 0, size) < 0) return Rejection::malformed;
  return msg;
}

Checked<MultirotorState> from_lcm(const landing_msgs::multirotor_state_t& msg);
Checked<UsvState> from_lcm(const landing_msgs::usv_state_t& msg);
Checked<Goal> from_lcm(const landing_msgs::artificial_goal_t& msg);
// non_finite, or field: a hyperparameter that is not positive, a negative observation count.
// Its size is the receiver's rule (MpcController::on_wave_map).
Checked<WaveMap> from_lcm(const landing_msgs::wave_map_t& msg);
Checked<DeckDetection> from_lcm(const landing_msgs::deck_detection_t& msg);

landing_msgs::multirotor_state_t to_lcm(const MultirotorState& s);
landing_msgs::usv_state_t to_lcm(const UsvState& s);
landing_msgs::wave_map_t to_lcm(const WaveMap& m);
landing_msgs::deck_detection_t to_lcm(const DeckDetection& d);
landing_msgs::artificial_goal_t to_lcm(const Goal& g);
landing_msgs::controller_status_t to_lcm(const Status& s);
landing_msgs::ocp_problem_t to_lcm(const Problem& p);
landing_msgs::deck_forecast_t to_lcm(const DeckMotionForecast& f);
landing_msgs::landing_decision_t to_lcm(const LandingDecision& d);
landing_msgs::multirotor_command_t to_multirotor_command(const Command& c);
landing_msgs::usv_command_t to_usv_command(const Command& c);

}  // namespace landing
