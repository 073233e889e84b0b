#include "ocp_instance.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace landing {

namespace {

void expect_size(const std::string& what, const std::vector<double>& v, int n) {
  if (static_cast<int>(v.size()) != n) {
    throw std::invalid_argument(what + " needs " + std::to_string(n) + " values, got " + std::to_string(v.size()));
  }
}

}  // namespace

OcpInstance::OcpInstance(const OcpProblem& problem, int horizon)
    : problem_(problem),
      horizon_(horizon),
      p_(problem.np(), 0.0),
      param_set_(problem.descriptor().n_params, false),
      stage_params_(horizon * problem.ns(), 0.0),
      stage_param_set_(problem.ns(), false) {
  if (horizon < 1) throw std::invalid_argument("the horizon must have at least one stage");
  const double inf = std::numeric_limits<double>::infinity();
  const int sizes[3] = {problem.nx(), problem.nu(), problem.ngoal()};
  for (int b = 0; b < 3; ++b) bounds_[b] = {std::vector<double>(sizes[b], -inf), std::vector<double>(sizes[b], inf)};
}

void OcpInstance::set_param(const std::string& block, const std::vector<double>& values) {
  const landing_ocp_param_block& b = problem_.param_block(block);
  expect_size("parameter block '" + block + "'", values, b.size);
  std::copy(values.begin(), values.end(), p_.begin() + b.offset);
  param_set_[&b - problem_.descriptor().params] = true;
}

void OcpInstance::set_stage_param(const std::string& name, const std::vector<double>& per_stage) {
  const int i = problem_.stage_param_index(name);
  expect_size("stage parameter '" + name + "'", per_stage, horizon_);
  for (int k = 0; k < horizon_; ++k) stage_params_[k * problem_.ns() + i] = per_stage[k];
  stage_param_set_[i] = true;
}

void OcpInstance::set_samples(const std::vector<double>& times, const std::vector<double>& weights, int group) {
  expect_size("sample weights", weights, static_cast<int>(times.size()));
  if (!problem_.is_sample_group(group)) throw std::invalid_argument("group " + std::to_string(group) + " is not a sample group");
  sample_times_ = times;
  sample_weights_ = weights;
  sample_group_ = group;
}

void OcpInstance::set_bounds(Block block, const std::vector<double>& lower, const std::vector<double>& upper) {
  Bounds& b = bounds_[static_cast<int>(block)];
  expect_size("lower bounds", lower, static_cast<int>(b.lower.size()));
  expect_size("upper bounds", upper, static_cast<int>(b.upper.size()));
  b.lower = lower;
  b.upper = upper;
}

void OcpInstance::set_initial_state(const std::vector<double>& x_init) {
  expect_size("initial state", x_init, problem_.nx());
  x_init_ = x_init;
}

void OcpInstance::check_complete() const {
  std::string missing;
  const landing_ocp_descriptor& d = problem_.descriptor();
  for (int i = 0; i < d.n_params; ++i) {
    if (!param_set_[i]) missing += std::string(" ") + d.params[i].name;
  }
  for (int i = 0; i < d.ns; ++i) {
    if (!stage_param_set_[i]) missing += std::string(" ") + d.stage_param_names[i];
  }
  if (x_init_.empty()) missing += " x_init";
  if (!missing.empty()) throw std::invalid_argument(std::string(d.vehicle) + " OCP: not set:" + missing);
}

}  // namespace landing
