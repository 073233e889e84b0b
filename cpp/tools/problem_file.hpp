// The text format in which tests describe an OCP instance to the tools.
//
// One entry per line, `key values...`, blank lines and `#` comments ignored;
// numbers as strtod reads them (inf, -inf allowed):
//   vehicle NAME                      horizon N
//   param BLOCK v...                  stage_param NAME v_0 ... v_{N-1}
//   sample T WEIGHT                   (once per sample, in order)
//   sample_group NAME                 (the samples' group: tilt_known, tilt_learned, tilt_learned_period_mean)
//   x_init v...                       lower|upper state|input|goal v...
//   option NAME VALUE                 warm_option NAME VALUE   (Ipopt)
//   cold_input v...                   cold_goal v...
//   point w...   obj_factor s   lambda v...                     (eval)
//   shift STAGES   repeats N                                    (bench, replay)
//   start_w w...   start_z_lower v...   start_z_upper v...   start_lambda v...
//   start_warm 0|1                    (replay: Ipopt's start point, with its multipliers if warm)
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ipopt_options.hpp"
#include "landing_ocp_names.h"
#include "ocp_instance.hpp"
#include "primal_dual.hpp"

namespace landing {

struct ProblemFile {
  std::string vehicle;
  int horizon = 0;
  std::vector<std::pair<std::string, std::vector<double>>> params, stage_params;
  std::vector<double> sample_times, sample_weights;
  std::string sample_group = LANDING_OCP_SAMPLE_GROUP_TILT_KNOWN;
  std::vector<double> x_init;
  std::vector<std::pair<Block, Bounds>> bounds;
  IpoptOptions options, warm_options;
  std::vector<double> cold_input, cold_goal;
  std::vector<double> point, lambda;
  double obj_factor = 1.0;
  double shift = 1.0;
  int repeats = 0;
  PrimalDual start;
  bool start_warm = false;
};

// Throws std::runtime_error naming the line on a malformed entry.
ProblemFile read_problem_file(const std::string& path);

// Everything of `file` that belongs to the instance (parameters, samples, bounds).
void configure_instance(const ProblemFile& file, OcpInstance& instance);

}  // namespace landing
