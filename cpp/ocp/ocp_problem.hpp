// A vehicle's generated OCP functions, checked against the descriptor once.
#pragma once

#include <string>
#include <vector>

#include "generated_function.hpp"
#include "ocp_descriptor.h"

namespace landing {

// The functions of one group (see ocp_descriptor.h for their signatures).
struct OcpGroup {
  explicit OcpGroup(const landing_ocp_group& group);

  const landing_ocp_group& info;
  GeneratedFunction value;
  GeneratedFunction derivatives;
  GeneratedFunction hessian;

  const Sparsity& jacobian_sparsity() const { return derivatives.sparsity_out(1); }
  const Sparsity& hessian_sparsity() const { return hessian.sparsity_out(0); }
};

class OcpProblem {
 public:
  // Throws std::invalid_argument if the generated functions do not have the
  // shapes the descriptor and the contract of definition.py promise.
  explicit OcpProblem(const landing_ocp_descriptor& descriptor);

  const landing_ocp_descriptor& descriptor() const { return d_; }
  int nx() const { return d_.nx; }
  int nu() const { return d_.nu; }
  int ngoal() const { return d_.ngoal; }
  int np() const { return d_.np; }
  int ns() const { return d_.ns; }
  int n_groups() const { return d_.n_groups; }
  // The groups of (goal, p, t_j) -> l that samples may use.
  bool is_sample_group(int which) const { return which >= LANDING_OCP_FIRST_SAMPLE && which < d_.n_groups; }
  OcpGroup& group(int which) { return groups_.at(which); }
  const OcpGroup& group(int which) const { return groups_.at(which); }
  // Rows of c that are path constraints h >= 0, per group.
  int nh(int which) const { return group(which).info.nc - group(which).info.n_dynamics; }
  // The index of the group named `name` (ocp_descriptor.h); throws std::invalid_argument if none is.
  int group_index(const std::string& name) const;
  // The same, or -1 if there is none.
  int find_group(const std::string& name) const;

  // Throws std::invalid_argument naming the known blocks if `name` is unknown.
  const landing_ocp_param_block& param_block(const std::string& name) const;
  int stage_param_index(const std::string& name) const;
  // Distinct cost names in group order ("track", "coop", "tilt") and each group's index into it.
  // An auxiliary (goal, p, t) -> scalar function by name; throws std::invalid_argument if unknown.
  GeneratedFunction& aux(const std::string& name);
  // The failsafe law (x, reference) -> u; throws std::invalid_argument on wrong
  // sizes, std::runtime_error if the generated code fails.
  std::vector<double> failsafe(const std::vector<double>& x, const std::vector<double>& reference);
  int n_failsafe_ref() const { return d_.n_failsafe_ref; }
  const std::vector<std::string>& cost_names() const { return cost_names_; }
  int cost_index(int which) const { return cost_index_.at(which); }

 private:
  void check() const;

  const landing_ocp_descriptor& d_;
  std::vector<OcpGroup> groups_;
  std::vector<GeneratedFunction> aux_;
  GeneratedFunction failsafe_;
  std::vector<std::string> cost_names_;
  std::vector<int> cost_index_;
};

}  // namespace landing
