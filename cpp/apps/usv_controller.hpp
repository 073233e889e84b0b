// The USV's controller: eq. (11) on the Otter's surge-sway-yaw model. It
// reports "landing possible" (21) with its goal, whose z is the deck's
// still-water height (the USV cannot choose its height).
#pragma once

#include <string>

#include "landing_conditions.hpp"
#include "mpc_controller.hpp"
#include "params_file.hpp"
#include "vehicle_step.hpp"

namespace landing {

class UsvController {
 public:
  UsvController(const landing_ocp_descriptor& ocp, ParamsFile& file);

  bool on_peer_goal(const Goal& goal) { return mpc_.on_peer_goal(goal); }
  void count_rejected() { mpc_.count_rejected(); }
  VehicleStep step(const UsvState& state);
  Status ready_status(int64_t utime) const { return mpc_.ready_status(utime); }

  // The reduced OCP state [x, y, psi, u, v, r, n1, n2] of a 6-DOF state.
  static std::vector<double> reduced_state(const UsvState& state);

 private:
  MpcController mpc_;
  double deck_height_;  // m, world z of the deck in still water
  double eps1_;
  std::string strategy_;
};

}  // namespace landing
