// uav_mpc: the multirotor's MPC process.
#include "controller_node.hpp"
#include "landing/channels.hpp"
#include "uav_controller.hpp"
#include "uav_ocp.h"

namespace {

struct Uav {
  using Controller = landing::UavController;
  using State = landing::MultirotorState;
  using StateMsg = landing_msgs::multirotor_state_t;
  static constexpr const char* kName = "uav_mpc";
  static constexpr bool kSeesTheDeck = true;  // its camera: DECK_DETECTION
  static const char* state_channel() { return landing::channels::UAV_STATE; }
  static const char* peer_goal_channel() { return landing::channels::USV_GOAL_RELAYED; }
  static const char* goal_channel() { return landing::channels::UAV_GOAL; }
  static const char* status_channel() { return landing::channels::UAV_STATUS; }
  static const char* problem_channel() { return landing::channels::UAV_PROBLEM; }
  static const char* report_channel() { return landing::channels::UAV_LANDING_DECISION; }
  static const char* command_channel() { return landing::channels::UAV_COMMAND; }
  static const landing_ocp_descriptor& ocp() { return *uav_ocp_descriptor(); }
  static landing::UavSettings read_settings(landing::ParamsFile& file, const landing_ocp_descriptor& ocp) {
    return landing::read_uav_settings(file, ocp);
  }
  static landing_msgs::multirotor_command_t command_message(const landing::Command& c) {
    return landing::to_multirotor_command(c);
  }
};

}  // namespace

int main(int argc, char** argv) { return landing::run_controller<Uav>(argc, argv); }
