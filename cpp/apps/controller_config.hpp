// What every controller reads from its parameter file (see
// python/landing/run/controller_params.py): horizon, timing, start values, the
// OCP's static parameter blocks, the variable bounds and the Ipopt options.
#pragma once

#include <string>
#include <vector>

#include "ipopt_options.hpp"
#include "ocp_descriptor.h"
#include "ocp_instance.hpp"
#include "params_file.hpp"
#include "plain_types.hpp"

namespace landing {

struct BlockBounds {
  std::vector<double> lower, upper;
};

struct ControllerConfig {
  std::string vehicle;
  int horizon_steps = 0;
  double control_period = 0.0;  // s
  double step_delay = 0.0;      // s of wall time after each solve, before publishing (a slower computer)
  double dt = 0.0;              // s, prediction step (the OCP's "dt" block)
  std::vector<double> initial_goal;       // OCP goal (ngoal)
  std::vector<double> peer_initial_goal;  // m, world (3): the peer goal until one is received
  std::vector<double> input_guess;        // nu: cold-start input
  std::vector<std::pair<std::string, std::vector<double>>> static_params;  // param.<block>
  BlockBounds state_bounds, input_bounds, goal_bounds;
  IpoptOptions ipopt;
  bool record_problems = false;  // publish each problem solved (ocp_problem_t), for landing bench
  bool check_inertia = false;    // block_ldl: compare each factorisation's inertia with MUMPS's
  WaveMapKind wave_map = WaveMapKind::known;  // f_W of the tilt terms
};

// Reads the common keys; `vehicle` must match the file's and the descriptor's.
ControllerConfig read_controller_config(ParamsFile& file, const landing_ocp_descriptor& ocp);

// Writes the static parameters and bounds into an instance.
void apply_config(const ControllerConfig& config, OcpInstance& instance);

}  // namespace landing
