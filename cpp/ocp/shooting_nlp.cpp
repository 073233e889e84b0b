#include "shooting_nlp.hpp"

#include <IpIpoptData.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <utility>

namespace landing {

namespace {

std::vector<int> range(int begin, int count) {
  std::vector<int> v(count);
  std::iota(v.begin(), v.end(), begin);
  return v;
}

std::vector<int> concat(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

ShootingNlp::ShootingNlp(OcpProblem& problem, const OcpInstance& instance, double infinity)
    : problem_(problem), instance_(instance), infinity_(infinity), layout_(problem, instance.horizon()) {
  for (int which = 0; which < problem.n_groups(); ++which) {
    z_.emplace_back(problem.group(which).info.nz);
    grad_.emplace_back(problem.group(which).info.nz);
  }
  g_.resize(layout_.n_g());
  grad_f_.resize(layout_.n_w());
  costs_.resize(problem.cost_names().size());
  start_.resize(layout_);
  solution_.resize(layout_);
}

bool ShootingNlp::prepare() {
  const bool rebuild = instance_.n_samples() != built_samples_ || instance_.sample_group() != built_sample_group_;
  if (rebuild) build_terms();
  refresh_term_parameters();
  values_valid_ = derivatives_valid_ = false;
  eval_seconds_ = 0.0;
  return rebuild;
}

void ShootingNlp::build_terms() {
  const NlpLayout& l = layout_;
  terms_.clear();
  jac_rows_ = range(l.init_rows(), l.nx);  // x_0 - x_init: identity on x_0
  jac_cols_ = range(l.x(0), l.nx);
  hess_rows_.clear();
  hess_cols_.clear();
  const std::vector<int> goal = range(l.goal(), l.ngoal);
  for (int k = 0; k < l.horizon; ++k) {
    add_term(LANDING_OCP_STAGE, k, concat(range(l.x(k), l.nx + l.nu), goal), l.stage_rows(k), l.x(k + 1));
  }
  add_term(LANDING_OCP_TERMINAL, 0, concat(range(l.x(l.horizon), l.nx), goal), l.terminal_rows(), -1);
  add_term(LANDING_OCP_GOAL, 0, goal, l.goal_rows(), -1);
  for (int j = 0; j < instance_.n_samples(); ++j) add_term(instance_.sample_group(), j, goal, -1, -1);

  // The linear parts the core owns: +I on x_0, -I on x_{k+1}.
  jac_values_.assign(jac_rows_.size(), 0.0);
  std::fill_n(jac_values_.begin(), l.nx, 1.0);
  for (const Term& t : terms_) {
    if (t.next_state < 0) continue;
    const int nnz = problem_.group(t.group).jacobian_sparsity().nnz();
    std::fill_n(jac_values_.begin() + t.jac_offset + nnz, l.nx, -1.0);
  }
  built_samples_ = instance_.n_samples();
  built_sample_group_ = instance_.sample_group();
}

void ShootingNlp::add_term(int group, int index, std::vector<int> z_index, int row, int next_state) {
  const OcpGroup& g = problem_.group(group);
  Term t{group, index, std::move(z_index)};
  t.row = row;
  t.next_state = next_state;
  t.jac_offset = static_cast<int>(jac_rows_.size());
  const Sparsity& jac = g.jacobian_sparsity();
  const std::vector<int> jac_cols = jac.columns();
  for (int e = 0; e < jac.nnz(); ++e) {
    jac_rows_.push_back(row + jac.row[e]);
    jac_cols_.push_back(t.z_index[jac_cols[e]]);
  }
  for (int i = 0; next_state >= 0 && i < layout_.nx; ++i) {
    jac_rows_.push_back(row + i);
    jac_cols_.push_back(next_state + i);
  }
  // A lower triangle in z may land above the diagonal in w (goal comes first
  // in w, last in z): mirror those entries. Entries repeated across terms (the
  // goal block) are summed by Ipopt's triplet matrices.
  t.hess_offset = static_cast<int>(hess_rows_.size());
  const Sparsity& hess = g.hessian_sparsity();
  const std::vector<int> hess_cols = hess.columns();
  for (int e = 0; e < hess.nnz(); ++e) {
    const int r = t.z_index[hess.row[e]], c = t.z_index[hess_cols[e]];
    hess_rows_.push_back(std::max(r, c));
    hess_cols_.push_back(std::min(r, c));
  }
  terms_.push_back(std::move(t));
}

void ShootingNlp::refresh_term_parameters() {
  for (Term& t : terms_) {
    if (t.group == LANDING_OCP_STAGE) t.q = instance_.stage_params(t.index);
    if (problem_.is_sample_group(t.group)) {
      t.q = &instance_.sample_times()[t.index];
      t.weight = &instance_.sample_weights()[t.index];
    }
  }
}

// Adds the wall time of its scope to `total` (s).
class EvalTimer {
 public:
  explicit EvalTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~EvalTimer() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  EvalTimer(const EvalTimer&) = delete;
  EvalTimer& operator=(const EvalTimer&) = delete;

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

void ShootingNlp::w_bounds(std::vector<double>& lower, std::vector<double>& upper) {
  lower.resize(layout_.n_w());
  upper.resize(layout_.n_w());
  std::vector<double> g_lower(layout_.n_g()), g_upper(layout_.n_g());
  get_bounds_info(layout_.n_w(), lower.data(), upper.data(), layout_.n_g(), g_lower.data(), g_upper.data());
}

const double* ShootingNlp::gather(const Term& t, const double* w) {
  std::vector<double>& z = z_[t.group];
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = w[t.z_index[i]];
  return z.data();
}

bool ShootingNlp::evaluate_values(const double* w) {
  EvalTimer timer(eval_seconds_);
  const double* p = instance_.p().data();
  f_ = 0.0;
  std::fill(costs_.begin(), costs_.end(), 0.0);
  for (int i = 0; i < layout_.nx; ++i) g_[layout_.init_rows() + i] = w[layout_.x(0) + i] - instance_.x_init()[i];
  for (const Term& t : terms_) {
    double l = 0.0;
    double* c = t.row >= 0 ? g_.data() + t.row : nullptr;
    if (!problem_.group(t.group).value({gather(t, w), p, t.q}, {&l, c})) return false;
    f_ += weight(t) * l;
    costs_[problem_.cost_index(t.group)] += weight(t) * l;
    for (int i = 0; t.next_state >= 0 && i < layout_.nx; ++i) c[i] -= w[t.next_state + i];
  }
  values_valid_ = true;
  return true;
}

bool ShootingNlp::evaluate_derivatives(const double* w) {
  EvalTimer timer(eval_seconds_);
  const double* p = instance_.p().data();
  std::fill(grad_f_.begin(), grad_f_.end(), 0.0);
  for (const Term& t : terms_) {
    std::vector<double>& grad = grad_[t.group];
    if (!problem_.group(t.group).derivatives({gather(t, w), p, t.q}, {grad.data(), jac_values_.data() + t.jac_offset})) {
      return false;
    }
    for (std::size_t i = 0; i < grad.size(); ++i) grad_f_[t.z_index[i]] += weight(t) * grad[i];
  }
  derivatives_valid_ = true;
  return true;
}

void ShootingNlp::invalidate_if(bool new_x) {
  if (new_x) values_valid_ = derivatives_valid_ = false;
}

bool ShootingNlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                               IndexStyleEnum& index_style) {
  n = layout_.n_w();
  m = layout_.n_g();
  nnz_jac_g = static_cast<Ipopt::Index>(jac_rows_.size());
  nnz_h_lag = static_cast<Ipopt::Index>(hess_rows_.size());
  index_style = C_STYLE;
  return true;
}

bool ShootingNlp::get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index,
                                  Ipopt::Number* g_l, Ipopt::Number* g_u) {
  const NlpLayout& l = layout_;
  const auto put = [&](Block block, int offset) {
    const Bounds& b = instance_.bounds(block);
    for (std::size_t i = 0; i < b.lower.size(); ++i) {
      x_l[offset + i] = std::max(b.lower[i], -infinity_);
      x_u[offset + i] = std::min(b.upper[i], infinity_);
    }
  };
  put(Block::goal, l.goal());
  // x_0 is pinned by x_0 = x_init; bounding it too would make a measured state
  // just outside the bounds an infeasible problem.
  std::fill_n(x_l + l.x(0), l.nx, -infinity_);
  std::fill_n(x_u + l.x(0), l.nx, infinity_);
  for (int k = 1; k <= l.horizon; ++k) put(Block::state, l.x(k));
  for (int k = 0; k < l.horizon; ++k) put(Block::input, l.u(k));
  // Equalities x_0 - x_init and f - x_{k+1}; every other row is h >= 0.
  std::fill_n(g_l, l.n_g(), 0.0);
  std::fill_n(g_u, l.n_g(), infinity_);
  std::fill_n(g_u + l.init_rows(), l.nx, 0.0);
  for (int k = 0; k < l.horizon; ++k) std::fill_n(g_u + l.stage_rows(k), l.nx, 0.0);
  return true;
}

bool ShootingNlp::get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                                     Ipopt::Number* z_U, Ipopt::Index, bool init_lambda, Ipopt::Number* lambda) {
  if ((init_z || init_lambda) && !start_has_duals_) return false;
  if (init_x) std::copy(start_.w.begin(), start_.w.end(), x);
  if (init_z) {
    std::copy(start_.z_lower.begin(), start_.z_lower.end(), z_L);
    std::copy(start_.z_upper.begin(), start_.z_upper.end(), z_U);
  }
  if (init_lambda) std::copy(start_.lambda.begin(), start_.lambda.end(), lambda);
  return true;
}

bool ShootingNlp::eval_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) {
  invalidate_if(new_x);
  if (!values_valid_ && !evaluate_values(x)) return false;
  obj_value = f_;
  return true;
}

bool ShootingNlp::eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) {
  invalidate_if(new_x);
  if (!derivatives_valid_ && !evaluate_derivatives(x)) return false;
  std::copy(grad_f_.begin(), grad_f_.end(), grad_f);
  return true;
}

bool ShootingNlp::eval_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Number* g) {
  invalidate_if(new_x);
  if (!values_valid_ && !evaluate_values(x)) return false;
  std::copy(g_.begin(), g_.end(), g);
  return true;
}

bool ShootingNlp::eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Index,
                             Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) {
  if (values == nullptr) {
    std::copy(jac_rows_.begin(), jac_rows_.end(), iRow);
    std::copy(jac_cols_.begin(), jac_cols_.end(), jCol);
    return true;
  }
  invalidate_if(new_x);
  if (!derivatives_valid_ && !evaluate_derivatives(x)) return false;
  std::copy(jac_values_.begin(), jac_values_.end(), values);
  return true;
}

bool ShootingNlp::eval_h(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index,
                         const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol,
                         Ipopt::Number* values) {
  if (values == nullptr) {
    std::copy(hess_rows_.begin(), hess_rows_.end(), iRow);
    std::copy(hess_cols_.begin(), hess_cols_.end(), jCol);
    return true;
  }
  invalidate_if(new_x);
  EvalTimer timer(eval_seconds_);
  const double* p = instance_.p().data();
  for (const Term& t : terms_) {
    const double sigma = obj_factor * weight(t);
    const double* lam = t.row >= 0 ? lambda + t.row : nullptr;
    if (!problem_.group(t.group).hessian({gather(t, x), p, t.q, &sigma, lam}, {values + t.hess_offset})) return false;
  }
  return true;
}

void ShootingNlp::finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                                    const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                                    const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                    const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities*) {
  status_ = status;
  iterations_ = ip_data ? ip_data->iter_count() : 0;
  objective_ = obj_value;
  std::copy(x, x + n, solution_.w.begin());
  std::copy(z_L, z_L + n, solution_.z_lower.begin());
  std::copy(z_U, z_U + n, solution_.z_upper.begin());
  std::copy(lambda, lambda + m, solution_.lambda.begin());
  values_valid_ = derivatives_valid_ = false;
  evaluate_values(x);  // the cost of each group (and g) at the solution
  constraint_violation_ = violation_of_g();
}

bool ShootingNlp::evaluate_point(const std::vector<double>& w) {
  values_valid_ = derivatives_valid_ = false;  // Ipopt's caches are of its own iterate
  if (!evaluate_values(w.data())) return false;
  values_valid_ = false;
  objective_ = f_;
  constraint_violation_ = violation_of_g();
  return true;
}

double ShootingNlp::violation_of_g() const {
  double v = 0.0;
  for (double g : g_) v = std::max(v, -g);  // every row is h >= 0 or an equality
  const auto equalities = [&](int row) {
    for (int i = row; i < row + layout_.nx; ++i) v = std::max(v, std::fabs(g_[i]));
  };
  equalities(layout_.init_rows());
  for (int k = 0; k < layout_.horizon; ++k) equalities(layout_.stage_rows(k));
  return v;
}

}  // namespace landing
