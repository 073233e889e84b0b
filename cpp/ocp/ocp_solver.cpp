#include "ocp_solver.hpp"

#include "memo_options_list.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace landing {

namespace {

const IpoptOptions kDefaultOptions = {
    {"linear_solver", std::string("mumps")},
    {"print_level", 0},
    {"sb", std::string("yes")},
};

// A warm start is close to the solution: a small barrier parameter and small
// pushes keep it there (default mu_init 0.1 would undo most of it).
const IpoptOptions kDefaultWarmOptions = {
    {"warm_start_init_point", std::string("yes")},
    {"mu_init", 1e-4},
    {"warm_start_bound_push", 1e-6},
    {"warm_start_mult_bound_push", 1e-6},
};

// linear_solver = "block_ldl" names ours, not Ipopt's: Ipopt keeps its
// default and the solve swaps BlockLdlSolver in.
IpoptOptions without_block_ldl(IpoptOptions options, bool& block_ldl) {
  const auto it = options.find("linear_solver");
  const std::string* name = it == options.end() ? nullptr : std::get_if<std::string>(&it->second);
  block_ldl = name && *name == "block_ldl";
  if (block_ldl) options.erase(it);
  return options;
}

// An IpoptApplication whose options list remembers its answers between solves
// (Ipopt reads every option again at each solve, a large share of a short warm one).
Ipopt::SmartPtr<Ipopt::IpoptApplication> application_with_memo_options() {
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> plain = new Ipopt::IpoptApplication();
  const Ipopt::SmartPtr<Ipopt::OptionsList> options = new MemoOptionsList();
  options->SetJournalist(plain->Jnlst());
  options->SetRegisteredOptions(plain->RegOptions());
  return new Ipopt::IpoptApplication(plain->RegOptions(), options, plain->Jnlst());
}

void copy_block(const std::vector<double>& from, int offset, int size, double* to) {
  std::copy_n(from.begin() + offset, size, to);
}

}  // namespace

bool warm_startable(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::Maximum_WallTime_Exceeded:
    case Ipopt::Feasible_Point_Found:
      return true;
    default:
      return false;
  }
}

OcpSolver::OcpSolver(const landing_ocp_descriptor& descriptor, int horizon, const IpoptOptions& options,
                     const IpoptOptions& warm_options)
    : problem_(descriptor),
      instance_(problem_, horizon),
      app_(application_with_memo_options()),
      cold_input_(problem_.nu(), 0.0),
      cold_goal_(problem_.ngoal(), 0.0) {
  bool block_ldl = false, warm_block_ldl = false;
  const IpoptOptions ipopt_options = without_block_ldl(options, block_ldl);
  const IpoptOptions ipopt_warm_options = without_block_ldl(warm_options, warm_block_ldl);
  if (warm_block_ldl && !block_ldl) throw std::invalid_argument("linear_solver block_ldl must apply to every solve");
  apply_ipopt_options(*app_, kDefaultOptions);
  apply_ipopt_options(*app_, ipopt_options);
  if (app_->Initialize("") != Ipopt::Solve_Succeeded) throw std::runtime_error("Ipopt did not initialise");
  cold_options_ = *app_->Options();
  apply_ipopt_options(*app_, kDefaultWarmOptions);
  apply_ipopt_options(*app_, ipopt_warm_options);
  warm_options_ = *app_->Options();
  *app_->Options() = cold_options_;

  double infinity = 0.0;
  app_->Options()->GetNumericValue("nlp_upper_bound_inf", infinity, "");
  nlp_ = new ShootingNlp(problem_, instance_, infinity);
  const NlpLayout& l = nlp_->layout();
  if (block_ldl) block_ldl_ = new BlockLdlSolver(l);
  result_.w.resize(l.n_w());
  result_.goal.resize(l.ngoal);
  result_.u0.resize(l.nu);
  result_.states.resize((l.horizon + 1) * l.nx);
  result_.inputs.resize(l.horizon * l.nu);
  for (const std::string& name : problem_.cost_names()) result_.costs.push_back({name, 0.0});
}

void OcpSolver::set_cold_start(const std::vector<double>& input, const std::vector<double>& goal) {
  if (static_cast<int>(input.size()) != problem_.nu() || static_cast<int>(goal.size()) != problem_.ngoal()) {
    throw std::invalid_argument("the cold start needs nu inputs and ngoal goal values");
  }
  cold_input_ = input;
  cold_goal_ = goal;
}

void OcpSolver::set_cold_start_point() {
  const NlpLayout& l = nlp_->layout();
  std::vector<double>& w = nlp_->start().w;
  std::copy(cold_goal_.begin(), cold_goal_.end(), w.begin() + l.goal());
  for (int k = 0; k <= l.horizon; ++k) std::copy(instance_.x_init().begin(), instance_.x_init().end(), w.begin() + l.x(k));
  for (int k = 0; k < l.horizon; ++k) std::copy(cold_input_.begin(), cold_input_.end(), w.begin() + l.u(k));
}

std::vector<double> OcpSolver::cold_point(const std::vector<double>& x_init) {
  prepare(x_init);
  set_cold_start_point();
  return nlp_->start().w;
}

void OcpSolver::use_options(bool warm) {
  if (warm == options_warm_) return;
  *app_->Options() = warm ? warm_options_ : cold_options_;
  options_warm_ = warm;
}

void OcpSolver::prepare(const std::vector<double>& x_init) {
  instance_.set_initial_state(x_init);
  instance_.check_complete();
  nlp_->prepare();
}

const SolveResult& OcpSolver::solve(const std::vector<double>& x_init, double shift_stages) {
  prepare(x_init);
  const bool warm = has_warm_start_;
  if (warm) {
    shift_primal_dual(nlp_->layout(), nlp_->solution(), shift_stages, nlp_->start());
  } else {
    set_cold_start_point();
  }
  return solve_prepared(warm);
}

const SolveResult& OcpSolver::solve_from(const std::vector<double>& x_init, const PrimalDual& start, bool warm) {
  prepare(x_init);
  const PrimalDual& current = nlp_->start();
  if (start.w.size() != current.w.size() || start.z_lower.size() != current.z_lower.size() ||
      start.z_upper.size() != current.z_upper.size() || start.lambda.size() != current.lambda.size()) {
    throw std::invalid_argument("the start needs " + std::to_string(current.w.size()) + " values of w, z_lower and " +
                                "z_upper and " + std::to_string(current.lambda.size()) + " of lambda");
  }
  nlp_->start() = start;
  return solve_prepared(warm);
}

const SolveResult& OcpSolver::solve_prepared(bool warm) {
  nlp_->set_start_has_duals(warm);
  use_options(warm);
  const auto start = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus status = optimize();
  fill_result(status, warm, std::chrono::steady_clock::now() - start);
  has_warm_start_ = warm_startable(status);
  return result_;
}

Ipopt::ApplicationReturnStatus OcpSolver::optimize() {
  if (Ipopt::IsNull(block_ldl_)) return app_->OptimizeTNLP(nlp_);
  // What OptimizeTNLP does, with our algorithm builder.
  Ipopt::SmartPtr<Ipopt::TNLPAdapter> adapter = new Ipopt::TNLPAdapter(Ipopt::GetRawPtr(nlp_), Ipopt::ConstPtr(app_->Jnlst()));
  Ipopt::SmartPtr<Ipopt::AlgorithmBuilder> builder = new BlockLdlBuilder(block_ldl_);
  block_ldl_->use_adapter(Ipopt::GetRawPtr(adapter));
  const Ipopt::ApplicationReturnStatus status = app_->OptimizeNLP(Ipopt::GetRawPtr(adapter), builder);
  block_ldl_->use_adapter(nullptr);
  return status;
}

void OcpSolver::fill_result(Ipopt::ApplicationReturnStatus status, bool warm,
                            std::chrono::steady_clock::duration elapsed) {
  result_.status = status;
  result_.warm = warm;
  result_.iterations = nlp_->iterations();
  result_.eval_time_us = static_cast<long long>(nlp_->eval_seconds() * 1e6);
  result_.solve_time_us = std::chrono::duration_cast<std::chrono::microseconds>(elapsed).count();
  fill_point(nlp_->solution().w, result_);
}

void OcpSolver::fill_point(const std::vector<double>& w, SolveResult& r) const {
  const NlpLayout& l = nlp_->layout();
  r.objective = nlp_->objective();
  r.constraint_violation = nlp_->constraint_violation();
  r.w = w;
  copy_block(w, l.goal(), l.ngoal, r.goal.data());
  copy_block(w, l.u(0), l.nu, r.u0.data());
  for (int k = 0; k <= l.horizon; ++k) copy_block(w, l.x(k), l.nx, r.states.data() + k * l.nx);
  for (int k = 0; k < l.horizon; ++k) copy_block(w, l.u(k), l.nu, r.inputs.data() + k * l.nu);
  for (std::size_t i = 0; i < r.costs.size(); ++i) r.costs[i].value = nlp_->costs()[i];
}

SolveResult OcpSolver::evaluate(const std::vector<double>& x_init, const std::vector<double>& w) {
  prepare(x_init);
  if (static_cast<int>(w.size()) != nlp_->layout().n_w()) throw std::invalid_argument("evaluate: w has the wrong size");
  SolveResult r = result_;  // sized as every result
  r.status = nlp_->evaluate_point(w) ? Ipopt::Solve_Succeeded : Ipopt::Invalid_Number_Detected;
  fill_point(w, r);
  return r;
}

double OcpSolver::eval_aux(const std::string& name, const std::vector<double>& goal, double t) {
  if (static_cast<int>(goal.size()) != problem_.ngoal()) throw std::invalid_argument("eval_aux: goal has the wrong size");
  double out = 0.0;
  if (!problem_.aux(name)({goal.data(), instance_.p().data(), &t}, {&out})) {
    throw std::runtime_error("auxiliary function '" + name + "' failed");
  }
  return out;
}

}  // namespace landing
