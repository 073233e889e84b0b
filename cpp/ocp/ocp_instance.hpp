// The run-time data of one OCP: horizon, parameters, samples, bounds, x_init.
#pragma once

#include <string>
#include <vector>

#include "ocp_problem.hpp"

namespace landing {

enum class Block { state, input, goal };

struct Bounds {
  std::vector<double> lower, upper;  // +-infinity allowed
};

class OcpInstance {
 public:
  // Bounds start at +-infinity and there are no samples; every parameter block
  // and stage parameter must be set before the instance is complete.
  OcpInstance(const OcpProblem& problem, int horizon);

  // All setters throw std::invalid_argument on an unknown name or a wrong size.
  void set_param(const std::string& block, const std::vector<double>& values);
  // One stage parameter for every stage k = 0..N-1 (N values).
  void set_stage_param(const std::string& name, const std::vector<double>& per_stage);
  // Sampled cost sum_j weight_j * sample.l(goal, p, t_j), with one of the
  // sample groups of ocp_descriptor.h (default: the first, f_W of the known wave).
  void set_samples(const std::vector<double>& times, const std::vector<double>& weights,
                   int group = LANDING_OCP_FIRST_SAMPLE);
  void set_bounds(Block block, const std::vector<double>& lower, const std::vector<double>& upper);
  void set_initial_state(const std::vector<double>& x_init);
  // Throws std::invalid_argument naming what was never set.
  void check_complete() const;

  const OcpProblem& problem() const { return problem_; }
  int horizon() const { return horizon_; }
  const std::vector<double>& p() const { return p_; }
  const double* stage_params(int k) const { return stage_params_.data() + k * problem_.ns(); }
  int n_samples() const { return static_cast<int>(sample_times_.size()); }
  const std::vector<double>& sample_times() const { return sample_times_; }
  const std::vector<double>& sample_weights() const { return sample_weights_; }
  int sample_group() const { return sample_group_; }
  const Bounds& bounds(Block block) const { return bounds_[static_cast<int>(block)]; }
  const std::vector<double>& x_init() const { return x_init_; }

 private:
  const OcpProblem& problem_;
  int horizon_;
  std::vector<double> p_;
  std::vector<bool> param_set_;
  std::vector<double> stage_params_;  // row k: s_k
  std::vector<bool> stage_param_set_;
  std::vector<double> sample_times_, sample_weights_;
  int sample_group_ = LANDING_OCP_FIRST_SAMPLE;
  Bounds bounds_[3];
  std::vector<double> x_init_;
};

}  // namespace landing
