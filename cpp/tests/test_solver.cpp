// The solver: warm starts, resets, setters and options.
#include <numeric>
#include <string>
#include <vector>

#include "check.hpp"
#include "memo_options_list.hpp"
#include "ocp_solver.hpp"
#include "scenarios.hpp"
#include "vehicles.hpp"

using namespace landing;

namespace {

const IpoptOptions kOptions = {{"tol", 1e-8}, {"max_iter", 500}};

struct UsvSolver {
  explicit UsvSolver(const IpoptOptions& options = kOptions) : solver(ocp_descriptor("usv"), 20, options) {
    start = test::configure_usv(solver.instance());
    solver.set_cold_start(start.cold_input, start.cold_goal);
  }
  // The state the last solution predicts one stage ahead, nudged.
  std::vector<double> next_state() const {
    const std::vector<double>& s = solver.result().states;
    std::vector<double> x(s.begin() + 8, s.begin() + 16);
    x[0] += 0.01;
    return x;
  }
  OcpSolver solver;
  test::Start start;
};

}  // namespace

TEST(warm_solve_from_a_moved_state_takes_fewer_iterations) {
  UsvSolver usv;
  const SolveResult cold = usv.solver.solve(usv.start.x_init, 1.0);
  CHECK(cold.success());
  CHECK(!cold.warm);
  const SolveResult warm = usv.solver.solve(usv.next_state(), 1.0);
  CHECK(warm.success());
  CHECK(warm.warm);
  std::printf("  cold %d iterations (%lld us), warm %d iterations (%lld us)\n", cold.iterations, cold.solve_time_us,
              warm.iterations, warm.solve_time_us);
  CHECK(warm.iterations < cold.iterations);
}

TEST(reset_makes_the_next_solve_cold_and_repeatable) {
  UsvSolver usv;
  const SolveResult first = usv.solver.solve(usv.start.x_init, 1.0);
  usv.solver.solve(usv.next_state(), 1.0);
  usv.solver.reset();
  const SolveResult again = usv.solver.solve(usv.start.x_init, 1.0);
  CHECK(!again.warm);
  CHECK(again.iterations == first.iterations);
  CHECK(again.w == first.w);
}

TEST(result_blocks_are_views_of_the_solution) {
  UsvSolver usv;
  usv.solver.instance().set_samples({0.0, 2.5}, {1e3, 1e3});
  const SolveResult r = usv.solver.solve(usv.start.x_init, 1.0);
  const NlpLayout& l = usv.solver.layout();
  CHECK(r.success());
  CHECK(r.goal == std::vector<double>(r.w.begin(), r.w.begin() + l.ngoal));
  CHECK(r.u0 == std::vector<double>(r.w.begin() + l.u(0), r.w.begin() + l.u(0) + l.nu));
  CHECK(std::vector<double>(r.inputs.begin(), r.inputs.begin() + l.nu) == r.u0);
  CHECK(std::vector<double>(r.states.end() - l.nx, r.states.end()) ==
        std::vector<double>(r.w.end() - l.nx, r.w.end()));
  for (int i = 0; i < l.nx; ++i) CHECK_NEAR(r.states[i], usv.start.x_init[i], 1e-8);
  double total = 0.0;
  for (const CostValue& c : r.costs) total += c.value;
  CHECK_NEAR(total, r.objective, 1e-9 * r.objective);
  CHECK(r.costs[2].name == "tilt" && r.costs[2].value > 0.0);
}

TEST(setters_reject_unknown_names_and_wrong_sizes) {
  UsvSolver usv;
  OcpInstance& instance = usv.solver.instance();
  CHECK_THROWS(instance.set_param("no_such_block", {1.0}));
  CHECK_THROWS(instance.set_param("Q", {1.0}));
  CHECK_THROWS(instance.set_stage_param("no_such_param", std::vector<double>(20, 1.0)));
  CHECK_THROWS(instance.set_stage_param("after_start", std::vector<double>(19, 1.0)));
  CHECK_THROWS(instance.set_samples({0.0, 1.0}, {1.0}));
  CHECK_THROWS(instance.set_bounds(Block::input, {0.0}, {1.0, 1.0}));
  CHECK_THROWS(instance.set_bounds(Block::goal, {0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}));
  CHECK_THROWS(usv.solver.set_cold_start({0.0}, {0.0, 0.0}));
  CHECK_THROWS(usv.solver.solve({0.0, 0.0}, 1.0));
}

TEST(an_incomplete_instance_is_not_solved) {
  OcpSolver solver(ocp_descriptor("usv"), 10);
  CHECK_THROWS(solver.solve(std::vector<double>(8, 0.0), 1.0));
  solver.instance().set_param("Q", {1, 1});
  CHECK_THROWS(solver.solve(std::vector<double>(8, 0.0), 1.0));
}

TEST(options_ipopt_rejects_are_errors) {
  const landing_ocp_descriptor& usv = ocp_descriptor("usv");
  CHECK_THROWS(OcpSolver(usv, 5, {{"no_such_option", 1}}));
  CHECK_THROWS(OcpSolver(usv, 5, {{"tol", -1.0}}));
  CHECK_THROWS(OcpSolver(usv, 5, {{"max_iter", 1.5}}));
  CHECK_THROWS(OcpSolver(usv, 5, {}, {{"mu_init", std::string("small")}}));
  CHECK_THROWS(OcpSolver(usv, 5, {{"linear_solver", std::string("no_such_solver")}}));
  // block_ldl is one solver object for all solves: warm solves alone cannot take it.
  CHECK_THROWS(OcpSolver(usv, 5, {}, {{"linear_solver", std::string("block_ldl")}}));
  OcpSolver accepts_an_integer_tolerance(usv, 5, {{"tol", 1}});
  OcpSolver accepts_block_ldl(usv, 5, {{"linear_solver", std::string("block_ldl")}});
}

TEST(solving_from_a_recorded_start_repeats_the_solve) {
  UsvSolver usv;
  usv.solver.solve(usv.start.x_init, 1.0);
  const std::vector<double> x = usv.next_state();
  const SolveResult warm = usv.solver.solve(x, 1.0);
  const PrimalDual start = usv.solver.start();
  const SolveResult again = usv.solver.solve_from(x, start, true);
  CHECK(again.warm);
  CHECK(again.iterations == warm.iterations);
  CHECK(again.w == warm.w);
  PrimalDual short_start = start;
  short_start.lambda.pop_back();
  CHECK_THROWS(usv.solver.solve_from(x, short_start, true));
}

TEST(a_forced_hand_over_sends_the_rest_of_each_solve_to_mumps_unless_fallbacks_are_off) {
  constexpr long kAt = 3;  // a cold solve factorises more often than that
  IpoptOptions block_ldl = kOptions;
  block_ldl["linear_solver"] = std::string("block_ldl");
  UsvSolver handed(block_ldl), declined(block_ldl);
  handed.solver.hand_over_linear_solver_at(kAt);
  declined.solver.hand_over_linear_solver_at(kAt);
  declined.solver.allow_linear_solver_fallback(false);
  for (long solves = 1; solves <= 2; ++solves) {
    handed.solver.reset();
    declined.solver.reset();
    CHECK(handed.solver.solve(handed.start.x_init, 1.0).success());
    CHECK(declined.solver.solve(declined.start.x_init, 1.0).success());
    const LinearSolverCounts counts = handed.solver.linear_solver_counts();
    CHECK(counts.fallbacks == solves);
    CHECK(counts.factorisations == solves * (kAt - 1));  // none by block_ldl once handed over
    CHECK(declined.solver.linear_solver_counts().fallbacks == 0);
  }
}

TEST(remembered_options_follow_every_change_of_the_list) {
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
  MemoOptionsList options;
  options.SetRegisteredOptions(app->RegOptions());
  double tol = 0.0;
  CHECK(!options.GetNumericValue("tol", tol, ""));  // the default, not set
  CHECK(tol == 1e-8);
  options.SetNumericValue("tol", 1e-4);
  CHECK(options.GetNumericValue("tol", tol, "") && tol == 1e-4);
  std::string strategy;
  options.GetStringValue("mu_strategy", strategy, "");
  CHECK(strategy == "monotone");
  options.SetStringValue("mu_strategy", "adaptive");
  options.GetStringValue("mu_strategy", strategy, "resto.");
  CHECK(strategy == "adaptive");
  Ipopt::OptionsList other(options);
  other.SetNumericValue("tol", 1e-6);
  options = other;
  CHECK(options.GetNumericValue("tol", tol, "") && tol == 1e-6);
  options.clear();
  CHECK(!options.GetNumericValue("tol", tol, "") && tol == 1e-8);
  int rejected = 0;  // Ipopt's exception each time: nothing is remembered for an unknown option
  for (int i = 0; i < 2; ++i) {
    try {
      options.GetNumericValue("no_such_option", tol, "");
    } catch (const Ipopt::IpoptException&) {
      ++rejected;
    }
  }
  CHECK(rejected == 2);
}

RUN_TESTS()
