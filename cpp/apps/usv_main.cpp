// usv_mpc: the surface vessel's MPC process.
#include "controller_node.hpp"
#include "landing/channels.hpp"
#include "usv_controller.hpp"
#include "usv_ocp.h"

namespace {

struct Usv {
  using Controller = landing::UsvController;
  using State = landing::UsvState;
  using StateMsg = landing_msgs::usv_state_t;
  static constexpr const char* kName = "usv_mpc";
  static constexpr bool kSeesTheDeck = false;
  static const char* state_channel() { return landing::channels::USV_STATE; }
  static const char* peer_goal_channel() { return landing::channels::UAV_GOAL_RELAYED; }
  static const char* goal_channel() { return landing::channels::USV_GOAL; }
  static const char* status_channel() { return landing::channels::USV_STATUS; }
  static const char* problem_channel() { return landing::channels::USV_PROBLEM; }
  static const char* report_channel() { return landing::channels::USV_DECK_FORECAST; }
  static const char* command_channel() { return landing::channels::USV_COMMAND; }
  static const landing_ocp_descriptor& ocp() { return *usv_ocp_descriptor(); }
  static landing::UsvSettings read_settings(landing::ParamsFile& file, const landing_ocp_descriptor& ocp) {
    return landing::read_usv_settings(file, ocp);
  }
  static landing_msgs::usv_command_t command_message(const landing::Command& c) { return landing::to_usv_command(c); }
};

}  // namespace

int main(int argc, char** argv) { return landing::run_controller<Usv>(argc, argv); }
