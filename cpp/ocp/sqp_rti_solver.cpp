#include "sqp_rti_solver.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

extern "C" {
#include "acados_c/ocp_nlp_interface.h"
}

namespace landing {
namespace {

using Clock = std::chrono::steady_clock;

long long microseconds(Clock::duration d) { return std::chrono::duration_cast<std::chrono::microseconds>(d).count(); }

constexpr int kBothPhases = 0, kPreparation = 1, kFeedback = 2;  // acados's rti_phase (ocp_nlp_sqp_rti.h)

}  // namespace

// The generated solver's entry points (acados_template's acados_solver_<name>.h), by name.
struct SqpRtiSolver::Library {
  void* handle = nullptr;
  void* capsule = nullptr;
  int (*free_solver)(void*) = nullptr;
  int (*free_capsule)(void*) = nullptr;
  int (*update_params)(void*, int, double*, int) = nullptr;
  int (*update_params_sparse)(void*, int, int*, double*, int) = nullptr;
  int (*solve)(void*) = nullptr;
  ocp_nlp_config* config = nullptr;
  ocp_nlp_dims* dims = nullptr;
  ocp_nlp_in* in = nullptr;
  ocp_nlp_out* out = nullptr;
  ocp_nlp_solver* solver = nullptr;
  void* opts = nullptr;

  template <class F>
  F symbol(const std::string& path, const std::string& name) {
    void* s = dlsym(handle, name.c_str());
    if (!s) throw std::runtime_error(path + " has no " + name + ": not acados's solver of this OCP");
    return reinterpret_cast<F>(s);
  }
};

SqpRtiSolver::SqpRtiSolver(const OcpProblem& problem, int horizon, const std::string& library,
                           std::vector<RtiSlot> slots, RtiOptions options)
    : problem_(problem),
      layout_(problem, horizon),
      slots_(std::move(slots)),
      options_(options),
      lib_(std::make_unique<Library>()) {
  if (options.iterations < 1) throw std::invalid_argument("sqp_rti: a control period takes at least one iteration");
  lib_->handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib_->handle) throw std::runtime_error("cannot load acados's solver " + library + ": " + dlerror());
  try {
    const std::string prefix = std::string("landing_") + problem.descriptor().vehicle + "_acados_";
    Library& l = *lib_;
    l.capsule = l.symbol<void* (*)()>(library, prefix + "create_capsule")();
    const auto create = l.symbol<int (*)(void*, int, double*)>(library, prefix + "create_with_discretization");
    l.free_solver = l.symbol<int (*)(void*)>(library, prefix + "free");
    l.free_capsule = l.symbol<int (*)(void*)>(library, prefix + "free_capsule");
    l.update_params = l.symbol<int (*)(void*, int, double*, int)>(library, prefix + "update_params");
    l.update_params_sparse =
        l.symbol<int (*)(void*, int, int*, double*, int)>(library, prefix + "update_params_sparse");
    l.solve = l.symbol<int (*)(void*)>(library, prefix + "solve");
    // the time steps it was generated with (acados_ocp.py: one unit a stage, so that acados's cost
    // scaling is 1); a library of another horizon refuses
    if (create(l.capsule, horizon, nullptr) != 0) {
      throw std::runtime_error("acados's solver " + library + " was not generated for N = " + std::to_string(horizon));
    }
    l.config = l.symbol<ocp_nlp_config* (*)(void*)>(library, prefix + "get_nlp_config")(l.capsule);
    l.dims = l.symbol<ocp_nlp_dims* (*)(void*)>(library, prefix + "get_nlp_dims")(l.capsule);
    l.in = l.symbol<ocp_nlp_in* (*)(void*)>(library, prefix + "get_nlp_in")(l.capsule);
    l.out = l.symbol<ocp_nlp_out* (*)(void*)>(library, prefix + "get_nlp_out")(l.capsule);
    l.solver = l.symbol<ocp_nlp_solver* (*)(void*)>(library, prefix + "get_nlp_solver")(l.capsule);
    l.opts = l.symbol<void* (*)(void*)>(library, prefix + "get_nlp_opts")(l.capsule);
  } catch (...) {
    if (lib_->capsule && lib_->free_capsule) lib_->free_capsule(lib_->capsule);
    dlclose(lib_->handle);
    throw;
  }
  plan_.assign(layout_.n_w(), 0.0);
  shift_in_.resize(layout_);
  stage_.resize(layout_.nx + layout_.ngoal);
}

SqpRtiSolver::~SqpRtiSolver() {
  lib_->free_solver(lib_->capsule);
  lib_->free_capsule(lib_->capsule);
  dlclose(lib_->handle);
}

void SqpRtiSolver::seed(const std::vector<double>& w) {
  if (static_cast<int>(w.size()) != layout_.n_w()) throw std::invalid_argument("seed: w has the wrong size");
  plan_ = w;
  write_plan();
  seeded_ = true;
}

// acados's stage k holds [x_k, goal] and u_k; every stage takes the one goal of the plan.
void SqpRtiSolver::write_plan() {
  const NlpLayout& l = layout_;
  std::vector<double>& z = stage_;
  std::copy(plan_.begin() + l.goal(), plan_.begin() + l.goal() + l.ngoal, z.begin() + l.nx);
  for (int k = 0; k <= l.horizon; ++k) {
    std::copy(plan_.begin() + l.x(k), plan_.begin() + l.x(k) + l.nx, z.begin());
    ocp_nlp_out_set(lib_->config, lib_->dims, lib_->out, k, "x", z.data());
    if (k < l.horizon) ocp_nlp_out_set(lib_->config, lib_->dims, lib_->out, k, "u", plan_.data() + l.u(k));
  }
}

void SqpRtiSolver::read_plan() {
  const NlpLayout& l = layout_;
  std::vector<double>& z = stage_;
  for (int k = 0; k <= l.horizon; ++k) {
    ocp_nlp_out_get(lib_->config, lib_->dims, lib_->out, k, "x", z.data());
    std::copy(z.begin(), z.begin() + l.nx, plan_.begin() + l.x(k));
    if (k < l.horizon) ocp_nlp_out_get(lib_->config, lib_->dims, lib_->out, k, "u", plan_.data() + l.u(k));
  }
  std::copy(z.begin() + l.nx, z.end(), plan_.begin() + l.goal());  // the last stage's: its goal rows bind it
}

void SqpRtiSolver::write_parameters(const OcpInstance& instance) {
  const int np = problem_.np(), ns = problem_.ns();
  int size = np + ns;
  for (const RtiSlot& s : slots_) size += 2 * s.capacity;
  std::vector<double>& values = values_;
  values.assign(size, 0.0);
  std::copy(instance.p().begin(), instance.p().end(), values.begin());
  int offset = np + ns;
  const int samples = instance.n_samples();
  bool placed = samples == 0;
  for (const RtiSlot& s : slots_) {
    if (s.group == instance.sample_group() && samples > 0) {
      if (samples > s.capacity) {
        throw std::invalid_argument("sqp_rti: " + std::to_string(samples) + " samples of group " +
                                    problem_.group(s.group).info.name + " exceed its slot of " +
                                    std::to_string(s.capacity) + " (rti.slots)");
      }
      std::copy(instance.sample_times().begin(), instance.sample_times().end(), values.begin() + offset);
      std::copy(instance.sample_weights().begin(), instance.sample_weights().end(),
                values.begin() + offset + s.capacity);
      placed = true;
    }
    offset += 2 * s.capacity;
  }
  if (!placed) {
    throw std::invalid_argument(std::string("sqp_rti: acados's solver has no slot for the samples of group ") +
                                problem_.group(instance.sample_group()).info.name);
  }
  // Each stage's functions keep their own copy of the parameters: only what changed is sent (most
  // of p, the wave map's blocks above all, stays as it was from one period to the next). A library
  // generated for other slots ends the process at the first write, printing both counts (acados's
  // update_params): the slots here and landing.ocp.acados_ocp.sample_slots must agree.
  const bool first = written_.empty();
  if (first) written_.assign(layout_.horizon + 1, {});
  for (int k = 0; k <= layout_.horizon; ++k) {
    if (k < layout_.horizon) {
      std::copy(instance.stage_params(k), instance.stage_params(k) + ns, values.begin() + np);
    } else {
      std::fill(values.begin() + np, values.begin() + np + ns, 0.0);
    }
    std::vector<double>& written = written_[k];
    if (first) {
      lib_->update_params(lib_->capsule, k, values.data(), size);
      written = values;
      continue;
    }
    changed_index_.clear();
    changed_value_.clear();
    for (int i = 0; i < size; ++i) {
      if (values[i] != written[i]) {
        changed_index_.push_back(i);
        changed_value_.push_back(values[i]);
        written[i] = values[i];
      }
    }
    if (!changed_index_.empty()) {
      lib_->update_params_sparse(lib_->capsule, k, changed_index_.data(), changed_value_.data(),
                                 static_cast<int>(changed_index_.size()));
    }
  }
}

// acados_ocp.py bounds the entries of each block with a finite side, an infinite side clipped:
// the inputs at stages 0..N-1, the states at 1..N-1, the states and the goal at N.
void SqpRtiSolver::append_bounded(const Bounds& b, BoundedSides& out) const {
  for (std::size_t i = 0; i < b.lower.size(); ++i) {
    if (!std::isfinite(b.lower[i]) && !std::isfinite(b.upper[i])) continue;
    out.lower.push_back(std::max(b.lower[i], -options_.bound));
    out.upper.push_back(std::min(b.upper[i], options_.bound));
  }
}

// Writes `sides` at `stage` where they differ from what the stage holds; the first time, checks
// that the library was generated with as many bounded entries there.
void SqpRtiSolver::write_sides(int stage, bool inputs, const BoundedSides& sides) {
  const char* lower = inputs ? "lbu" : "lbx";
  const char* upper = inputs ? "ubu" : "ubx";
  BoundedSides& held = (inputs ? input_bounds_written_ : state_bounds_written_)[stage];
  if (!held.checked) {
    const int expected = ocp_nlp_dims_get_from_attr(lib_->config, lib_->dims, lib_->out, stage, lower);
    if (expected != static_cast<int>(sides.lower.size())) {
      throw std::invalid_argument("sqp_rti: stage " + std::to_string(stage) + " has " +
                                  std::to_string(sides.lower.size()) + " bounded entries, and acados's solver " +
                                  std::to_string(expected) + ": it was generated for other bounds (rti.library)");
    }
    held.checked = true;
  }
  if (sides.lower.empty()) return;
  if (held.lower != sides.lower) {
    held.lower = sides.lower;
    ocp_nlp_constraints_model_set(lib_->config, lib_->dims, lib_->in, stage, lower, held.lower.data());
  }
  if (held.upper != sides.upper) {
    held.upper = sides.upper;
    ocp_nlp_constraints_model_set(lib_->config, lib_->dims, lib_->in, stage, upper, held.upper.data());
  }
}

void SqpRtiSolver::write_bounds(const OcpInstance& instance) {
  const int n = layout_.horizon;
  if (input_bounds_written_.empty()) {
    input_bounds_written_.assign(n + 1, {});
    state_bounds_written_.assign(n + 1, {});
  }
  for (BoundedSides* b : {&inputs_, &states_, &terminal_}) {
    b->lower.clear();
    b->upper.clear();
  }
  append_bounded(instance.bounds(Block::input), inputs_);
  append_bounded(instance.bounds(Block::state), states_);
  append_bounded(instance.bounds(Block::state), terminal_);
  append_bounded(instance.bounds(Block::goal), terminal_);
  for (int k = 0; k < n; ++k) write_sides(k, true, inputs_);
  for (int k = 1; k < n; ++k) write_sides(k, false, states_);
  write_sides(n, false, terminal_);
}

void SqpRtiSolver::count_qp_iterations() {
  ocp_nlp_get(lib_->config, lib_->solver, "qp_status", &result_.qp_status);
  // acados's statistics: one column per iteration (0 and this one), row 2 the QP's iterations
  int rows = 0, columns = 0;
  ocp_nlp_get(lib_->config, lib_->solver, "stat_n", &rows);
  ocp_nlp_get(lib_->config, lib_->solver, "stat_m", &columns);
  const int iterations = std::min(columns, 2);
  statistics_.assign((rows + 1) * std::max(iterations, 1), 0.0);
  ocp_nlp_get(lib_->config, lib_->solver, "statistics", statistics_.data());
  if (rows >= 2 && iterations > 1) result_.qp_iterations += static_cast<int>(statistics_[2 * iterations + 1]);
}

const RtiResult& SqpRtiSolver::solve(const OcpInstance& instance, const std::vector<double>& x_init,
                                     double shift_stages) {
  if (!seeded_) throw std::logic_error("sqp_rti: a real-time iteration needs a plan to start from (seed)");
  const auto start = Clock::now();
  if (shift_stages > 0.0) {  // the plan alone: acados keeps its multipliers
    shift_in_.w = plan_;
    shift_primal_dual(layout_, shift_in_, shift_stages, shift_out_);
    plan_ = shift_out_.w;
    write_plan();
  }
  start_ = plan_;
  write_parameters(instance);
  write_bounds(instance);
  int phase = kPreparation;
  ocp_nlp_solver_opts_set(lib_->config, lib_->opts, "rti_phase", &phase);
  int status = lib_->solve(lib_->capsule);
  const auto prepared = Clock::now();
  result_.qp_status = result_.qp_iterations = 0;
  if (status == ACADOS_READY || status == ACADOS_SUCCESS) {  // the first preparation is READY, later ones SUCCESS
    std::vector<double> x0 = x_init;
    ocp_nlp_constraints_model_set(lib_->config, lib_->dims, lib_->in, 0, "lbx", x0.data());
    ocp_nlp_constraints_model_set(lib_->config, lib_->dims, lib_->in, 0, "ubx", x0.data());
    phase = kFeedback;
    ocp_nlp_solver_opts_set(lib_->config, lib_->opts, "rti_phase", &phase);
    status = lib_->solve(lib_->capsule);
    count_qp_iterations();
    if (options_.iterations > 1) {
      phase = kBothPhases;  // the further steps of the period linearise at the state itself
      ocp_nlp_solver_opts_set(lib_->config, lib_->opts, "rti_phase", &phase);
    }
    for (int i = 1; i < options_.iterations && status == ACADOS_SUCCESS && result_.qp_status == 0; ++i) {
      status = lib_->solve(lib_->capsule);
      count_qp_iterations();
    }
  }
  const auto done = Clock::now();
  result_.status = status;
  result_.preparation_us = microseconds(prepared - start);
  result_.feedback_us = microseconds(done - prepared);
  read_plan();
  result_.w = plan_;
  bool finite = true;
  for (double v : plan_) finite = finite && std::isfinite(v);
  if (!finite) result_.status = -1;
  if (!result_.success()) seeded_ = false;  // the next step starts again from a converged plan
  return result_;
}

}  // namespace landing
