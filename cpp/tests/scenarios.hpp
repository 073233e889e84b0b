// The paper's initial situation for each vehicle (Section V), as test instances.
#pragma once

#include <cmath>
#include <vector>

#include "ocp_instance.hpp"

namespace landing::test {

struct Start {
  std::vector<double> x_init, cold_input, cold_goal;
};

inline std::vector<double> after_start_flags(int horizon) {
  std::vector<double> flags(horizon, 1.0);
  flags[0] = 0.0;
  return flags;
}

inline const std::vector<double> kWave = {40.0, 0.05, M_PI / 5, 2 * M_PI / 5};

// No learned map yet: weights 0 (f_W = 0), hyperparameters 1 (the controllers' start); the tilt
// field at its prior, its bound's kappa 1.
inline void set_empty_wave_map(OcpInstance& instance) {
  const OcpProblem& p = instance.problem();
  instance.set_param("map_support", std::vector<double>(p.param_block("map_support").size, 0.0));
  instance.set_param("map_weights", std::vector<double>(p.param_block("map_weights").size, 0.0));
  instance.set_param("map_prior", {0.0});
  instance.set_param("map_hyper", std::vector<double>(p.param_block("map_hyper").size, 1.0));
  for (const char* zero : {"field_support", "field_weights", "field_factor"}) {
    instance.set_param(zero, std::vector<double>(p.param_block(zero).size, 0.0));
  }
  instance.set_param("field_prior", {0.0});
  instance.set_param("field_hyper", std::vector<double>(p.param_block("field_hyper").size, 1.0));
  instance.set_param("field_kappa", {1.0});
}

// Multirotor hovering at [30, 0, 5], goal guess [35, 0, 0], USV goal [20, 0, 0].
// The sea block (landing.ocp.definition.SEA_BLOCK) of the sea scenario: unused by the tilt_known group.
inline const std::vector<double> kSea = {0.0149, 40.0, 0.2, 20.0};

inline Start configure_uav(OcpInstance& instance) {
  instance.set_param("peer_goal", {20, 0, 0});
  instance.set_param("h_hold", {1});
  instance.set_param("floor", {0});
  instance.set_param("dt", {0.1});
  instance.set_param("Q", {1000, 1000, 100});
  instance.set_param("R", {0.1, 0.1, 0.1, 0.1});
  instance.set_param("u_ref", {9.81, 0, 0, 0});
  instance.set_param("W", {1000, 1000, 100});
  instance.set_param("goal_cost_stages", {1});
  instance.set_param("h_d", {1});
  instance.set_param("wave", kWave);
  instance.set_param("sea", kSea);
  instance.set_param("deck", {1.0, M_PI / 5, 0.3});  // the wave's heave at the USV goal
  instance.set_param("horizon_time", {instance.horizon() * 0.1});
  instance.set_param("flare", {0.25, 1.0});
  set_empty_wave_map(instance);
  instance.set_stage_param("after_start", after_start_flags(instance.horizon()));
  std::vector<double> elapsed(instance.horizon());
  for (int k = 0; k < instance.horizon(); ++k) elapsed[k] = 0.1 * k;
  instance.set_stage_param("elapsed", elapsed);
  instance.set_bounds(Block::input, {2, -6, -6, -6}, {20, 6, 6, 6});
  return {{30, 0, 5, 0, 0, 0, 1, 0, 0, 0}, {9.81, 0, 0, 0}, {35, 0, 0}};
}

// USV at rest at the origin, goal guess [20, 0], multirotor goal [35, 0, 0].
inline Start configure_usv(OcpInstance& instance) {
  instance.set_param("peer_goal", {35, 0, 0});
  instance.set_param("dt", {0.1});
  instance.set_param("Q", {1000, 1000});
  instance.set_param("R", {0.1, 0.1});
  instance.set_param("R_thrust", {0.1, 0.1});
  instance.set_param("W", {1000, 0});
  instance.set_param("goal_cost_stages", {1});
  instance.set_param("wave", kWave);
  instance.set_param("sea", kSea);
  set_empty_wave_map(instance);
  instance.set_stage_param("after_start", after_start_flags(instance.horizon()));
  instance.set_bounds(Block::input, {-101.74, -101.74}, {103.93, 103.93});
  return {std::vector<double>(8, 0.0), {0, 0}, {20, 0}};
}

}  // namespace landing::test
