// The generic OCP solver core: one vehicle's generated OCP, solved by Ipopt.
//
// Design
//   python/landing/ocp/definition.py defines each vehicle's OCP per stage as
//   four function groups (stage, terminal, goal, sample); landing.ocp.codegen
//   exports their values, first derivatives and Lagrangian Hessians (lower
//   triangle) as C, plus a descriptor table (ocp_descriptor.h). Nothing in the
//   generated code depends on the horizon N or on the sample list.
//
//   OcpProblem        wraps the descriptor: one GeneratedFunction (work arrays,
//                     memory slot, sparsity) per generated function, checked
//                     once against the contract.
//   OcpInstance       the run-time data: N, parameter blocks by name, stage
//                     parameters, samples (t_j, weight_j), bounds, x_init.
//   ShootingNlp       the Ipopt::TNLP: the multiple-shooting NLP assembled
//                     term by term (stage k, terminal, goal, sample j); index
//                     arrays are built once per structure, values are written
//                     straight from the generated functions into Ipopt's arrays.
//                     The core owns the linear parts (x_0 - x_init, -x_{k+1}).
//   shift_primal_dual the warm start: the last primal-dual solution moved
//                     forward by a fractional number of stages.
//   OcpSolver         one IpoptApplication (initialised once) per instance;
//                     cold first solve, warm solves after, timing and results.
//                     Its options list (MemoOptionsList) remembers what each
//                     solve's algorithm objects read from it.
//                     Every solve is an OptimizeTNLP: ReOptimizeTNLP re-reads
//                     bounds and starting point too (so it would be correct),
//                     but measured no faster (identical iterates, < 2 %) and it
//                     keeps algorithm objects built from the first solve's options.
//
// Ipopt is the one inside the casadi wheel, built with the pre-C++11 libstdc++
// string ABI: everything that includes these headers is compiled with
// _GLIBCXX_USE_CXX11_ABI=0 (the landing_ocp CMake target says so publicly).
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <IpIpoptApplication.hpp>

#include "block_ldl_solver.hpp"
#include "ipopt_options.hpp"
#include "ocp_instance.hpp"
#include "shooting_nlp.hpp"

namespace landing {

struct CostValue {
  std::string name;  // "track", "coop", "tilt"
  double value = 0.0;
};

struct SolveResult {
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  bool warm = false;  // started from the shifted previous solution
  int iterations = 0;
  long long solve_time_us = 0;  // wall time of the Ipopt call
  long long eval_time_us = 0;   // of which in the generated functions (the rest is Ipopt's own work)
  double objective = 0.0;
  double constraint_violation = 0.0;  // the largest at w (ShootingNlp::constraint_violation)
  std::vector<double> w;       // the primal solution, NlpLayout order
  std::vector<double> goal;    // ngoal
  std::vector<double> u0;      // nu: the input to apply
  std::vector<double> states;  // (N + 1) x nx, row k = x_k
  std::vector<double> inputs;  // N x nu, row k = u_k
  std::vector<CostValue> costs;

  bool success() const { return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level; }
  // Stopped at max_iter, max_cpu_time or max_wall_time: w is Ipopt's last iterate.
  bool capped() const {
    return status == Ipopt::Maximum_Iterations_Exceeded || status == Ipopt::Maximum_CpuTime_Exceeded ||
           status == Ipopt::Maximum_WallTime_Exceeded;
  }
};

class OcpSolver {
 public:
  // `options` apply to every solve (defaults: linear_solver mumps, print_level 0,
  // sb yes; linear_solver block_ldl is BlockLdlSolver); `warm_options` in addition to warm solves only (defaults:
  // warm_start_init_point yes, mu_init 1e-4, warm_start_bound_push 1e-6,
  // warm_start_mult_bound_push 1e-6). Throws std::invalid_argument on an option
  // Ipopt rejects and std::runtime_error if Ipopt does not initialise.
  OcpSolver(const landing_ocp_descriptor& descriptor, int horizon, const IpoptOptions& options = {},
            const IpoptOptions& warm_options = {});
  OcpSolver(const OcpSolver&) = delete;
  OcpSolver& operator=(const OcpSolver&) = delete;

  // Parameters, stage parameters, samples and bounds are set on the instance.
  OcpInstance& instance() { return instance_; }
  const OcpProblem& problem() const { return problem_; }
  OcpProblem& problem() { return problem_; }
  const NlpLayout& layout() const { return nlp_->layout(); }
  // The point the last solve started from, and whether it carried multipliers (a warm start).
  const PrimalDual& start() const { return nlp_->start(); }
  bool started_warm() const { return result_.warm; }
  // The bounds on w of the last solve.
  void w_bounds(std::vector<double>& lower, std::vector<double>& upper) { nlp_->w_bounds(lower, upper); }

  // The cold start: x_k = x_init, u_k = input, goal = goal (default zeros).
  void set_cold_start(const std::vector<double>& input, const std::vector<double>& goal);
  // The next solve is cold.
  void reset() { has_warm_start_ = false; }
  // The cold start's primal point for x_init (NlpLayout order), what a cold solve starts from.
  std::vector<double> cold_point(const std::vector<double>& x_init);

  // With block_ldl: also factorise every KKT system with MUMPS and compare the inertias
  // (counts()); without it, a no-op.
  void check_inertia_against_mumps(bool on) {
    if (Ipopt::IsValid(block_ldl_)) block_ldl_->check_inertia_against_mumps(on);
  }
  // With block_ldl: whether a request for quality hands the solve to MUMPS (default on).
  void allow_linear_solver_fallback(bool on) {
    if (Ipopt::IsValid(block_ldl_)) block_ldl_->allow_fallback(on);
  }
  // With block_ldl, for tests: each solve handed to MUMPS at its k-th factorisation, as a request for
  // quality would hand it (0: never; see BlockLdlSolver::hand_over_at_factorisation).
  void hand_over_linear_solver_at(long factorisation) {
    if (Ipopt::IsValid(block_ldl_)) block_ldl_->hand_over_at_factorisation(factorisation);
  }
  // What block_ldl did so far (all zero with Ipopt's own linear solver).
  LinearSolverCounts linear_solver_counts() const {
    return Ipopt::IsValid(block_ldl_) ? block_ldl_->counts() : LinearSolverCounts{};
  }

  // Solves from x_init. A warm solve starts from the previous solution shifted
  // by `shift_stages` (control period / prediction step). After a solve that
  // left no usable iterate (see warm_startable) the next solve is cold.
  const SolveResult& solve(const std::vector<double>& x_init, double shift_stages);
  // Solves from x_init starting at `start` (a recorded problem's point; with its multipliers and the
  // warm options if `warm`). Throws std::invalid_argument if `start` does not fit the layout.
  const SolveResult& solve_from(const std::vector<double>& x_init, const PrimalDual& start, bool warm);
  const SolveResult& result() const { return result_; }
  // The auxiliary function `name` of the problem at `goal`, the instance's parameters and time t (s).
  double eval_aux(const std::string& name, const std::vector<double>& goal, double t = 0.0);
  // Another solver's plan `w` (NlpLayout order) for x_init as this one reports its own solutions:
  // its objective, costs, constraint violation, goal, inputs and states, with `status`, `warm`,
  // `iterations` and the times left to the caller.
  SolveResult evaluate(const std::vector<double>& x_init, const std::vector<double>& w);
  // The primal-dual point of the last solve (what the next warm start shifts).
  const PrimalDual& primal_dual() const { return nlp_->solution(); }

 private:
  void set_cold_start_point();
  void prepare(const std::vector<double>& x_init);
  const SolveResult& solve_prepared(bool warm);
  void use_options(bool warm);
  Ipopt::ApplicationReturnStatus optimize();
  void fill_result(Ipopt::ApplicationReturnStatus status, bool warm, std::chrono::steady_clock::duration elapsed);
  void fill_point(const std::vector<double>& w, SolveResult& r) const;

  OcpProblem problem_;
  OcpInstance instance_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  Ipopt::SmartPtr<ShootingNlp> nlp_;
  Ipopt::SmartPtr<BlockLdlSolver> block_ldl_;  // null: Ipopt's own linear solver
  Ipopt::OptionsList cold_options_, warm_options_;
  bool options_warm_ = false;
  bool has_warm_start_ = false;
  std::vector<double> cold_input_, cold_goal_;
  SolveResult result_;
};

// Whether Ipopt's last iterate is a sensible start for the next solve.
bool warm_startable(Ipopt::ApplicationReturnStatus status);

}  // namespace landing
