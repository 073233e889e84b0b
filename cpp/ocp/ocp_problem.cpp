#include "ocp_problem.hpp"

#include <algorithm>
#include <stdexcept>

namespace landing {

namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void expect_column(const GeneratedFunction& f, bool input, int i, int n) {
  const Sparsity& s = input ? f.sparsity_in(i) : f.sparsity_out(i);
  if (!s.is_dense_column(n)) {
    fail(std::string(f.name()) + (input ? " input " : " output ") + std::to_string(i) + " is not a dense " +
         std::to_string(n) + "-vector");
  }
}

void expect_counts(const GeneratedFunction& f, int n_in, int n_out) {
  if (f.n_in() != n_in || f.n_out() != n_out) fail(std::string(f.name()) + " has the wrong number of inputs or outputs");
}

// Sizes each group's z must have by the contract of definition.py.
int expected_nz(const landing_ocp_descriptor& d, int which) {
  switch (which) {
    case LANDING_OCP_STAGE: return d.nx + d.nu + d.ngoal;
    case LANDING_OCP_TERMINAL: return d.nx + d.ngoal;
    default: return d.ngoal;
  }
}

int expected_nq(const landing_ocp_descriptor& d, int which) {
  switch (which) {
    case LANDING_OCP_STAGE: return d.ns;
    default: return which >= LANDING_OCP_FIRST_SAMPLE ? 1 : 0;
  }
}

}  // namespace

OcpGroup::OcpGroup(const landing_ocp_group& group)
    : info(group), value(group.value), derivatives(group.derivatives), hessian(group.hessian) {}

OcpProblem::OcpProblem(const landing_ocp_descriptor& descriptor) : d_(descriptor), failsafe_(descriptor.failsafe) {
  if (d_.n_groups < LANDING_OCP_FIRST_SAMPLE) fail(std::string(d_.vehicle) + " OCP lacks its stage, terminal or goal group");
  groups_.reserve(d_.n_groups);
  for (int which = 0; which < d_.n_groups; ++which) {
    groups_.emplace_back(d_.groups[which]);
    const std::string cost = d_.groups[which].cost_name;
    auto it = std::find(cost_names_.begin(), cost_names_.end(), cost);
    if (it == cost_names_.end()) it = cost_names_.insert(cost_names_.end(), cost);
    cost_index_.push_back(static_cast<int>(it - cost_names_.begin()));
  }
  aux_.reserve(d_.n_aux);
  for (int i = 0; i < d_.n_aux; ++i) aux_.emplace_back(d_.aux[i]);
  check();
}

GeneratedFunction& OcpProblem::aux(const std::string& name) {
  for (int i = 0; i < d_.n_aux; ++i) {
    if (name == d_.aux_names[i]) return aux_[i];
  }
  fail(std::string(d_.vehicle) + " OCP has no auxiliary function '" + name + "'");
}

std::vector<double> OcpProblem::failsafe(const std::vector<double>& x, const std::vector<double>& reference) {
  if (static_cast<int>(x.size()) != d_.nx || static_cast<int>(reference.size()) != d_.n_failsafe_ref) {
    throw std::invalid_argument(std::string(d_.vehicle) + " failsafe: x or reference has the wrong size");
  }
  std::vector<double> u(d_.nu);
  if (!failsafe_({x.data(), reference.data()}, {u.data()})) throw std::runtime_error("the failsafe law failed");
  return u;
}

void OcpProblem::check() const {
  int offset = 0;
  for (int i = 0; i < d_.n_params; ++i) {
    if (d_.params[i].offset != offset) fail(std::string("parameter block ") + d_.params[i].name + " is not contiguous");
    offset += d_.params[i].size;
  }
  if (offset != d_.np) fail("parameter blocks do not add up to np");
  expect_counts(failsafe_, 2, 1);
  expect_column(failsafe_, true, 0, d_.nx);
  expect_column(failsafe_, true, 1, d_.n_failsafe_ref);
  expect_column(failsafe_, false, 0, d_.nu);
  for (const GeneratedFunction& f : aux_) {
    expect_counts(f, 3, 1);
    expect_column(f, true, 0, d_.ngoal);
    expect_column(f, true, 1, d_.np);
    expect_column(f, true, 2, 1);
    expect_column(f, false, 0, 1);
  }
  for (int which = 0; which < d_.n_groups; ++which) {
    const OcpGroup& g = groups_[which];
    const landing_ocp_group& info = g.info;
    const std::string name = std::string(d_.vehicle) + " group " + info.name;
    if (info.nz != expected_nz(d_, which) || info.nq != expected_nq(d_, which)) fail(name + " has the wrong nz or nq");
    if (info.n_dynamics != (which == LANDING_OCP_STAGE ? d_.nx : 0)) fail(name + " has the wrong n_dynamics");
    if (is_sample_group(which) && info.nc != 0) fail(name + " must not have constraints");
    expect_counts(g.value, 3, 2);
    expect_counts(g.derivatives, 3, 2);
    expect_counts(g.hessian, 5, 1);
    for (const GeneratedFunction* f : {&g.value, &g.derivatives, &g.hessian}) {
      expect_column(*f, true, 0, info.nz);
      expect_column(*f, true, 1, d_.np);
      expect_column(*f, true, 2, info.nq);
    }
    expect_column(g.hessian, true, 3, 1);
    expect_column(g.hessian, true, 4, info.nc);
    expect_column(g.value, false, 0, 1);
    expect_column(g.value, false, 1, info.nc);
    expect_column(g.derivatives, false, 0, info.nz);
    const Sparsity& jac = g.jacobian_sparsity();
    if (jac.nrow != info.nc || jac.ncol != info.nz) fail(name + " Jacobian has the wrong shape");
    const Sparsity& hess = g.hessian_sparsity();
    if (hess.nrow != info.nz || !hess.is_lower_triangular()) fail(name + " Hessian is not a lower triangle in z");
  }
}

const landing_ocp_param_block& OcpProblem::param_block(const std::string& name) const {
  std::string known;
  for (int i = 0; i < d_.n_params; ++i) {
    if (name == d_.params[i].name) return d_.params[i];
    known += std::string(i ? ", " : "") + d_.params[i].name;
  }
  fail(std::string(d_.vehicle) + " OCP has no parameter block '" + name + "' (known: " + known + ")");
}

int OcpProblem::find_group(const std::string& name) const {
  for (int which = 0; which < d_.n_groups; ++which) {
    if (name == d_.groups[which].name) return which;
  }
  return -1;
}

int OcpProblem::group_index(const std::string& name) const {
  const int which = find_group(name);
  if (which < 0) fail(std::string(d_.vehicle) + " OCP has no function group '" + name + "'");
  return which;
}

int OcpProblem::stage_param_index(const std::string& name) const {
  for (int i = 0; i < d_.ns; ++i) {
    if (name == d_.stage_param_names[i]) return i;
  }
  fail(std::string(d_.vehicle) + " OCP has no stage parameter '" + name + "'");
}

}  // namespace landing
