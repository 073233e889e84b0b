// LCM messages <-> plain structs. Decoding validates: a message with a NaN or
// infinite field, or a multirotor quaternion that is not of unit length, is
// rejected (std::nullopt) so that nothing downstream ever sees it.
#pragma once

#include <optional>

#include "landing_msgs/artificial_goal_t.hpp"
#include "landing_msgs/controller_status_t.hpp"
#include "landing_msgs/multirotor_command_t.hpp"
#include "landing_msgs/multirotor_state_t.hpp"
#include "landing_msgs/usv_command_t.hpp"
#include "landing_msgs/usv_state_t.hpp"
#include "plain_types.hpp"

namespace landing {

constexpr double kQuaternionNormTolerance = 1e-3;

std::optional<MultirotorState> from_lcm(const landing_msgs::multirotor_state_t& msg);
std::optional<UsvState> from_lcm(const landing_msgs::usv_state_t& msg);
std::optional<Goal> from_lcm(const landing_msgs::artificial_goal_t& msg);

landing_msgs::multirotor_state_t to_lcm(const MultirotorState& s);
landing_msgs::usv_state_t to_lcm(const UsvState& s);
landing_msgs::artificial_goal_t to_lcm(const Goal& g);
landing_msgs::controller_status_t to_lcm(const Status& s);
landing_msgs::multirotor_command_t to_multirotor_command(const Command& c);
landing_msgs::usv_command_t to_usv_command(const Command& c);

}  // namespace landing
