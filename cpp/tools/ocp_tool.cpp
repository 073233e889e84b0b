// ocp_tool eval|solve|bench FILE [flags]: the assembled NLP of a problem file
// (see problem_file.hpp) at a point, its solution, or warm re-solve timings;
// ocp_tool replay FILE... [flags]: recorded problems solved again from their
// start points. With block_ldl, --check-inertia also factorises every KKT
// system with MUMPS and compares the inertias, --no-fallback keeps Ipopt's
// requests for quality from reaching MUMPS, and --hand-over-at K (for tests)
// hands each solve to MUMPS at its K-th factorisation as such a request would;
// the solve's counts are printed.
// Output: one `key values...` line per quantity, numbers in %.17g.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "ocp_solver.hpp"
#include "problem_file.hpp"
#include "vehicles.hpp"

namespace landing {
namespace {

template <class T>
void print(const char* key, const std::vector<T>& values) {
  std::printf("%s", key);
  for (const T& v : values) std::printf(" %.17g", static_cast<double>(v));
  std::printf("\n");
}

void print(const char* key, double value) { std::printf("%s %.17g\n", key, value); }

// f, grad f, g, the Jacobian and the Hessian triplets at `point`.
int evaluate(const ProblemFile& file) {
  OcpProblem problem(ocp_descriptor(file.vehicle));
  OcpInstance instance(problem, file.horizon);
  configure_instance(file, instance);
  instance.check_complete();
  Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(problem, instance, 1e19);
  nlp->prepare();
  Ipopt::Index n, m, nnz_jac, nnz_hess;
  Ipopt::TNLP::IndexStyleEnum style;
  nlp->get_nlp_info(n, m, nnz_jac, nnz_hess, style);
  if (static_cast<int>(file.point.size()) != n || static_cast<int>(file.lambda.size()) != m) {
    throw std::runtime_error("point needs " + std::to_string(n) + " values and lambda " + std::to_string(m));
  }
  const double* x = file.point.data();
  double f = 0.0;
  std::vector<double> grad(n), g(m), jac(nnz_jac), hess(nnz_hess);
  std::vector<int> jac_rows(nnz_jac), jac_cols(nnz_jac), hess_rows(nnz_hess), hess_cols(nnz_hess);
  const bool ok = nlp->eval_f(n, x, true, f) && nlp->eval_grad_f(n, x, false, grad.data()) &&
                  nlp->eval_g(n, x, false, m, g.data()) &&
                  nlp->eval_jac_g(n, nullptr, false, m, nnz_jac, jac_rows.data(), jac_cols.data(), nullptr) &&
                  nlp->eval_jac_g(n, x, false, m, nnz_jac, nullptr, nullptr, jac.data()) &&
                  nlp->eval_h(n, nullptr, false, 0.0, m, nullptr, false, nnz_hess, hess_rows.data(), hess_cols.data(),
                              nullptr) &&
                  nlp->eval_h(n, x, false, file.obj_factor, m, file.lambda.data(), true, nnz_hess, nullptr, nullptr,
                              hess.data());
  if (!ok) throw std::runtime_error("an evaluation failed");
  print("f", f);
  print("grad_f", grad);
  print("g", g);
  print("jac_rows", jac_rows);
  print("jac_cols", jac_cols);
  print("jac_values", jac);
  print("hess_rows", hess_rows);
  print("hess_cols", hess_cols);
  print("hess_values", hess);
  return 0;
}

// The command line's flags for block_ldl.
struct LinearSolverFlags {
  bool check_inertia = false;
  bool fallback = true;
  long hand_over_at = 0;  // never
};

std::unique_ptr<OcpSolver> make_solver(const ProblemFile& file, const LinearSolverFlags& flags) {
  auto solver = std::make_unique<OcpSolver>(ocp_descriptor(file.vehicle), file.horizon, file.options,
                                            file.warm_options);
  configure_instance(file, solver->instance());
  solver->set_cold_start(file.cold_input, file.cold_goal);
  solver->check_inertia_against_mumps(flags.check_inertia);
  solver->allow_linear_solver_fallback(flags.fallback);
  solver->hand_over_linear_solver_at(flags.hand_over_at);
  return solver;
}

void print_linear_solver(const OcpSolver& solver) {
  const LinearSolverCounts c = solver.linear_solver_counts();
  print("factorisations", static_cast<double>(c.factorisations));
  print("linear_solver_fallbacks", static_cast<double>(c.fallbacks));
  print("inertias_compared", static_cast<double>(c.inertias_compared));
  print("inertia_mismatches", static_cast<double>(c.inertia_mismatches));
  print("singular_mismatches", static_cast<double>(c.singular_mismatches));
}

int solve(const ProblemFile& file, const LinearSolverFlags& flags) {
  std::unique_ptr<OcpSolver> solver = make_solver(file, flags);
  const SolveResult& r = solver->solve(file.x_init, 0.0);
  print("status", static_cast<double>(r.status));
  print("iterations", static_cast<double>(r.iterations));
  print("solve_time_us", static_cast<double>(r.solve_time_us));
  print("objective", r.objective);
  print("w", r.w);
  print("goal", r.goal);
  print("u0", r.u0);
  for (const CostValue& c : r.costs) print(("cost_" + c.name).c_str(), c.value);
  print("z_lower", solver->primal_dual().z_lower);
  print("z_upper", solver->primal_dual().z_upper);
  print("lambda", solver->primal_dual().lambda);
  print_linear_solver(*solver);
  return r.success() ? 0 : 1;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// A cold solve, then `repeats` warm solves, each from the state the last
// solution predicts `shift` stages ahead (a plant that matches the model).
int bench(const ProblemFile& file, const LinearSolverFlags& flags) {
  std::unique_ptr<OcpSolver> solver = make_solver(file, flags);
  const NlpLayout& l = solver->layout();
  std::vector<double> x = file.x_init, times, iterations;
  const SolveResult& cold = solver->solve(x, 0.0);
  print("cold_status", static_cast<double>(cold.status));
  print("cold_iterations", static_cast<double>(cold.iterations));
  print("cold_time_us", static_cast<double>(cold.solve_time_us));
  int failures = cold.success() ? 0 : 1;
  for (int i = 0; i < file.repeats; ++i) {
    const int k = static_cast<int>(file.shift);
    const double a = file.shift - k;
    const std::vector<double>& s = solver->result().states;
    for (int e = 0; e < l.nx; ++e) x[e] = (1 - a) * s[k * l.nx + e] + a * s[std::min(k + 1, l.horizon) * l.nx + e];
    const SolveResult& r = solver->solve(x, file.shift);
    times.push_back(static_cast<double>(r.solve_time_us));
    iterations.push_back(r.iterations);
    failures += r.success() ? 0 : 1;
  }
  print("warm_time_us", times);
  print("warm_iterations", iterations);
  print("warm_median_time_us", median(times));
  print("warm_median_iterations", median(iterations));
  print("failures", static_cast<double>(failures));
  print_linear_solver(*solver);
  return failures == 0 ? 0 : 1;
}

void check_same_solver(const ProblemFile& file, const ProblemFile& first, const std::string& path) {
  if (file.vehicle != first.vehicle || file.horizon != first.horizon || file.options != first.options ||
      file.warm_options != first.warm_options) {
    throw std::runtime_error(path + ": another vehicle, horizon or Ipopt options than the first file");
  }
}

// Recorded problems (one vehicle, horizon and options), solved in order by one solver as the
// controller solved them, each from its recorded start: once for its result, then `repeats` more
// times (the file's), whose median is its time.
int replay(const std::vector<std::string>& paths, const LinearSolverFlags& flags) {
  const ProblemFile first = read_problem_file(paths.front());
  std::unique_ptr<OcpSolver> solver = make_solver(first, flags);
  std::vector<double> status, iterations, times, u0;
  int failures = 0;
  for (const std::string& path : paths) {
    const ProblemFile file = read_problem_file(path);
    check_same_solver(file, first, path);
    configure_instance(file, solver->instance());
    const SolveResult& r = solver->solve_from(file.x_init, file.start, file.start_warm);
    status.push_back(r.status);
    iterations.push_back(r.iterations);
    u0.insert(u0.end(), r.u0.begin(), r.u0.end());
    failures += r.success() ? 0 : 1;
    std::vector<double> repeated;
    for (int i = 0; i < file.repeats; ++i) {
      repeated.push_back(static_cast<double>(solver->solve_from(file.x_init, file.start, file.start_warm).solve_time_us));
    }
    times.push_back(repeated.empty() ? static_cast<double>(solver->result().solve_time_us) : median(repeated));
  }
  print("status", status);
  print("iterations", iterations);
  print("solve_time_us", times);
  print("u0", u0);
  print("failures", static_cast<double>(failures));
  print_linear_solver(*solver);
  return 0;
}

}  // namespace
}  // namespace landing

namespace {

// A factorisation's number, counted from 1; 0 if `text` is none.
long factorisation_number(const char* text) {
  char* end = nullptr;
  const long k = std::strtol(text, &end, 10);
  return *text != '\0' && *end == '\0' && k >= 1 ? k : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string flags_usage = "[--check-inertia] [--no-fallback] [--hand-over-at K]";
  const std::string usage = "usage: ocp_tool eval|solve|bench PROBLEM_FILE " + flags_usage +
                            "\n       ocp_tool replay PROBLEM_FILE... " + flags_usage + "\n";
  landing::LinearSolverFlags flags;
  std::vector<std::string> files;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--check-inertia") {
      flags.check_inertia = true;
    } else if (arg == "--no-fallback") {
      flags.fallback = false;
    } else if (arg == "--hand-over-at") {
      flags.hand_over_at = i + 1 < argc ? factorisation_number(argv[++i]) : 0;
      if (flags.hand_over_at == 0) {
        std::fputs(usage.c_str(), stderr);
        return 2;
      }
    } else if (arg.rfind("--", 0) == 0) {
      std::fputs(usage.c_str(), stderr);
      return 2;
    } else {
      files.push_back(arg);
    }
  }
  const std::string command = argc > 1 ? argv[1] : "";
  if (files.empty() || (command != "replay" && files.size() != 1)) {
    std::fputs(usage.c_str(), stderr);
    return 2;
  }
  try {
    if (command == "replay") return landing::replay(files, flags);
    const landing::ProblemFile file = landing::read_problem_file(files.front());
    if (command == "eval") return landing::evaluate(file);
    if (command == "solve") return landing::solve(file, flags);
    if (command == "bench") return landing::bench(file, flags);
    std::fputs(usage.c_str(), stderr);
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ocp_tool: %s\n", e.what());
    return 1;
  }
}
