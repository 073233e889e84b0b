#include "mpc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "landing_ocp_names.h"

namespace landing {
namespace {

std::vector<std::vector<double>> rows(const std::vector<double>& flat, int width) {
  std::vector<std::vector<double>> out;
  for (std::size_t i = 0; i + width <= flat.size(); i += width) out.emplace_back(flat.begin() + i, flat.begin() + i + width);
  return out;
}

// utime lies more than bus::kMaxLeadUs after clock (>= 0), without overflow.
bool beyond_lead(int64_t utime, int64_t clock) { return utime > clock && utime - clock > bus::kMaxLeadUs; }

// Ipopt may end a little outside a bound (bound_relax_factor, 1e-8 relative).
double bound_slack(double bound) { return 1e-6 * (1.0 + std::fabs(bound)); }

// Clamps an input that is finite and within the bounds' slack into the bounds;
// false (nothing to apply) otherwise.
bool clamp_usable(std::vector<double>& u, const BlockBounds& bounds) {
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double lo = bounds.lower[i], hi = bounds.upper[i];
    if (!std::isfinite(u[i]) || u[i] < lo - bound_slack(lo) || u[i] > hi + bound_slack(hi)) return false;
    u[i] = std::min(hi, std::max(lo, u[i]));
  }
  return true;
}

// VmHWM of this address space, KiB. Not getrusage's ru_maxrss: that survives
// exec and so counts the memory of whatever process forked this one (a Python
// parent's, say).
constexpr int kPeakRssEvery = 50;  // steps between readings of the peak RSS (1 s at 50 Hz)

// The warm solves' options: the scenario's, with max_iter at the per-period budget if there is one.
IpoptOptions warm_ipopt_options(const ControllerSettings& settings) {
  IpoptOptions options = settings.ipopt;
  const int budget = settings.realtime.max_iterations;
  if (budget > 0) {
    const auto it = options.find("max_iter");
    const int* max_iter = it == options.end() ? nullptr : std::get_if<int>(&it->second);
    options["max_iter"] = max_iter ? std::min(*max_iter, budget) : budget;
  }
  return options;
}

long peak_rss_kb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return 0;
}

}  // namespace

MpcController::MpcController(const landing_ocp_descriptor& ocp, const ControllerSettings& settings, Sender self,
                             VehicleHooks hooks)
    : settings_(settings),
      dt_(static_param(settings.param, LANDING_OCP_PARAM_DT).at(0)),
      self_(self),
      hooks_(std::move(hooks)),
      solver_(ocp, settings.horizon_steps, settings.ipopt, warm_ipopt_options(settings)),
      goal_(settings.initial_goal) {
  OcpInstance& instance = solver_.instance();
  for (const auto& [name, values] : settings.param) instance.set_param(name, values);
  instance.set_bounds(Block::state, settings.bounds.x.lower, settings.bounds.x.upper);
  instance.set_bounds(Block::input, settings.bounds.u.lower, settings.bounds.u.upper);
  instance.set_bounds(Block::goal, settings.bounds.goal.lower, settings.bounds.goal.upper);
  peer_.sender = self == Sender::Uav ? Sender::Usv : Sender::Uav;
  std::copy(settings.peer_initial_goal.begin(), settings.peer_initial_goal.end(), peer_.position.begin());
  std::vector<double> after_start(settings.horizon_steps, 1.0);
  after_start[0] = 0.0;  // the tracking sums (13)-(14) (and (18)) start at k = 1
  instance.set_stage_param(LANDING_OCP_STAGE_PARAM_AFTER_START, after_start);
  solver_.set_cold_start(settings.input_guess, settings.initial_goal);
  solver_.check_inertia_against_mumps(settings.check_inertia);
  tilt_at_times_ = tilt_group(false);
  tilt_period_mean_ = tilt_group(true);
  // the tilt field has no phase to time a landing by: a vehicle's OCP may give J_M^tilt no term with it
  if (settings.wave_map != WaveMapKind::none && tilt_at_times_ < 0 && !learned_field()) {
    throw std::invalid_argument(std::string(ocp.vehicle) + " OCP has no tilt term for wave_map " +
                                to_string(settings.wave_map));
  }
  init_wave_map();
  if (settings.solver == Solver::sqp_rti) {
    rti_.emplace(solver_.problem(), settings.horizon_steps, settings.rti.library, sample_slots(),
                 RtiOptions{settings.rti.iterations, settings.rti.bound});
  }
}

std::vector<RtiSlot> MpcController::sample_slots() const {
  std::vector<RtiSlot> slots;
  std::istringstream text(settings_.rti.slots);
  std::string slot;
  while (text >> slot) {
    if (slot == "none") continue;
    const std::size_t colon = slot.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument("rti.slots: '" + slot + "' is not group:samples");
    slots.push_back({solver_.problem().group_index(slot.substr(0, colon)), std::stoi(slot.substr(colon + 1))});
  }
  return slots;
}

const SolveResult& MpcController::solve(const std::vector<double>& x_init, double shift, Status& s) {
  if (rti_ && !rti_->seeded() && !rti_started_) {  // the first iterations start from the cold guess
    rti_->seed(solver_.cold_point(x_init));
    rti_started_ = true;
  }
  rti_step_ = rti_ && rti_->seeded();
  if (!rti_step_) {
    const SolveResult& r = solver_.solve(x_init, shift);
    if (rti_ && r.success()) rti_->seed(r.w);
    s.solver = StepSolver::ipopt;
    s.return_status = static_cast<int32_t>(r.status);
    s.preparation_time_us = 0;
    return r;
  }
  const RtiResult& step = rti_->solve(solver_.instance(), x_init, shift);
  rti_result_ = solver_.evaluate(x_init, step.w);
  if (!step.success()) {
    rti_result_.status = Ipopt::Error_In_Step_Computation;
    solver_.reset();  // Ipopt's last solution is long gone: its next solve is cold
  }
  rti_result_.warm = true;
  rti_result_.iterations = step.qp_iterations;
  rti_result_.solve_time_us = step.preparation_us + step.feedback_us;
  rti_result_.eval_time_us = 0;
  s.solver = StepSolver::sqp_rti;
  s.return_status = step.status;
  s.preparation_time_us = static_cast<int32_t>(step.preparation_us);
  return rti_result_;
}

bool MpcController::accept_state(int64_t utime, int64_t wall_us) {
  if (utime <= last_state_utime_) return reject(Rejection::stale);
  const int64_t ran = std::max<int64_t>(0, wall_us - clock_wall_us_);
  const int64_t clock = clock_ < 0 ? clock_ : clock_ + std::min(ran, INT64_MAX - clock_);
  if (clock >= 0 && beyond_lead(utime, clock)) return reject(Rejection::future);
  last_state_utime_ = utime;
  clock_ = std::max(clock, utime);
  clock_wall_us_ = wall_us;
  return true;
}

bool MpcController::on_peer_goal(const Goal& goal) {
  if (goal.sender != peer_.sender) return reject(Rejection::sender);
  const BlockBounds& area = settings_.bounds.goal;
  for (std::size_t i = 0; i < std::min(area.lower.size(), goal.position.size()); ++i) {
    if (!(area.lower[i] <= goal.position[i] && goal.position[i] <= area.upper[i])) return reject(Rejection::area);
  }
  if (peer_received_ && (goal.utime < peer_.utime || (goal.utime == peer_.utime && goal.sequence <= peer_.sequence))) {
    return reject(Rejection::stale);
  }
  if (beyond_lead(goal.utime, std::max<int64_t>(clock_, 0))) return reject(Rejection::future);
  peer_ = goal;
  peer_received_ = true;
  return true;
}

namespace {

int block_size(const OcpProblem& problem, const char* name) { return problem.param_block(name).size; }

}  // namespace

// Before any map: the periodic map's weights 0 everywhere, so f_W = 0; the field
// at its prior log E[phi^2] = 0 (1 rad^2, rougher than any sea) with its full
// uncertainty, so that its upper bound is the same everywhere and commits no
// landing; hyperparameters 1 keep the kernels finite.
void MpcController::init_wave_map() {
  const OcpProblem& problem = solver_.problem();
  WaveMap empty;
  empty.support.assign(block_size(problem, LANDING_OCP_PARAM_MAP_SUPPORT), 0.0);
  empty.weight.assign(block_size(problem, LANDING_OCP_PARAM_MAP_WEIGHTS), 0.0);
  empty.hyper.assign(block_size(problem, LANDING_OCP_PARAM_MAP_HYPER), 1.0);
  empty.field_support.assign(block_size(problem, LANDING_OCP_PARAM_FIELD_SUPPORT), 0.0);
  empty.field_weight.assign(block_size(problem, LANDING_OCP_PARAM_FIELD_WEIGHTS), 0.0);
  empty.field_hyper.assign(block_size(problem, LANDING_OCP_PARAM_FIELD_HYPER), 1.0);
  empty.field_factor.assign(block_size(problem, LANDING_OCP_PARAM_FIELD_FACTOR), 0.0);
  write_wave_map(empty);
  set_field_kappa(settings_.field.confidence);
}

void MpcController::set_field_kappa(double kappa) { solver_.instance().set_param(LANDING_OCP_PARAM_FIELD_KAPPA, {kappa}); }

void MpcController::write_wave_map(const WaveMap& map) {
  OcpInstance& instance = solver_.instance();
  instance.set_param(LANDING_OCP_PARAM_MAP_SUPPORT, map.support);
  instance.set_param(LANDING_OCP_PARAM_MAP_WEIGHTS, map.weight);
  instance.set_param(LANDING_OCP_PARAM_MAP_PRIOR, {map.prior_mean});
  instance.set_param(LANDING_OCP_PARAM_MAP_HYPER, map.hyper);
  instance.set_param(LANDING_OCP_PARAM_FIELD_SUPPORT, map.field_support);
  instance.set_param(LANDING_OCP_PARAM_FIELD_WEIGHTS, map.field_weight);
  instance.set_param(LANDING_OCP_PARAM_FIELD_PRIOR, {map.field_prior});
  instance.set_param(LANDING_OCP_PARAM_FIELD_HYPER, map.field_hyper);
  instance.set_param(LANDING_OCP_PARAM_FIELD_FACTOR, map.field_factor);
}

bool MpcController::on_wave_map(const WaveMap& map) {
  const OcpProblem& problem = solver_.problem();
  const auto sized = [&](const std::vector<double>& v, const char* block) {
    return static_cast<int>(v.size()) == block_size(problem, block);
  };
  if (!sized(map.support, LANDING_OCP_PARAM_MAP_SUPPORT) || !sized(map.weight, LANDING_OCP_PARAM_MAP_WEIGHTS) ||
      !sized(map.hyper, LANDING_OCP_PARAM_MAP_HYPER) || !sized(map.field_support, LANDING_OCP_PARAM_FIELD_SUPPORT) ||
      !sized(map.field_weight, LANDING_OCP_PARAM_FIELD_WEIGHTS) ||
      !sized(map.field_hyper, LANDING_OCP_PARAM_FIELD_HYPER) ||
      !sized(map.field_factor, LANDING_OCP_PARAM_FIELD_FACTOR)) {
    return reject(Rejection::field);
  }
  const WaveMap::Model model =
      settings_.learning_model == LearningModel::field ? WaveMap::Model::field : WaveMap::Model::periodic;
  if (settings_.wave_map == WaveMapKind::learned && map.model != model) return reject(Rejection::field);
  if (!admit(map.utime, wave_map_utime_)) return false;
  if (settings_.wave_map == WaveMapKind::learned) write_wave_map(map);
  return true;
}

bool MpcController::admit(int64_t utime, std::optional<int64_t>& last) {
  if (last && utime <= *last) return reject(Rejection::stale);
  if (beyond_lead(utime, std::max<int64_t>(clock_, 0))) return reject(Rejection::future);
  last = utime;
  return true;
}

int MpcController::tilt_group(bool period_mean) const {
  const std::string map = to_string(settings_.wave_map), model = to_string(settings_.wave_model);
  const std::string learning = to_string(settings_.learning_model);
  int any_model = -1;
  for (const landing_ocp_tilt_group& g : landing_ocp_tilt_groups) {
    const int which = solver_.problem().find_group(g.name);
    if (which < 0 || map != g.wave_map || (g.period_mean != 0) != period_mean) continue;
    if (g.learning && learning != g.learning) continue;
    if (!g.wave_model) any_model = which;
    if (g.wave_model && model == g.wave_model) return which;
  }
  return any_model;
}

void MpcController::set_tilt_samples(const std::vector<double>& times, const std::vector<double>& weights) {
  if (tilt_at_times_ < 0) {
    solver_.instance().set_samples({}, {});
  } else {
    solver_.instance().set_samples(times, weights, tilt_at_times_);
  }
}

void MpcController::set_tilt_period_mean(double weight, double period, int n_w) {
  if (tilt_period_mean_ >= 0) {
    solver_.instance().set_samples({0.0}, {weight}, tilt_period_mean_);
    return;
  }
  std::vector<double> times;
  for (int j = 0; j <= n_w; ++j) times.push_back(j * period / n_w);
  set_tilt_samples(times, std::vector<double>(times.size(), weight / (n_w + 1)));
}

void MpcController::set_tilt_over_horizon(double t, double weight) {
  std::vector<double> times, weights;
  if (weight > 0) {
    for (int k = 1; k <= settings_.horizon_steps; ++k) times.push_back(t + k * dt_);
    weights.assign(times.size(), weight);
  }
  set_tilt_samples(times, weights);
}

double MpcController::peer_goal_age(int64_t utime) const {
  return peer_received_ ? (utime - peer_.utime) * kSecondsPerMicro : -1.0;
}

std::vector<double> MpcController::held_input(int64_t utime, const std::vector<double>& x_init) {
  const int nu = static_cast<int>(settings_.input_guess.size());
  if (plan_inputs_.empty() || consecutive_failures_ > kMaxHeldSolves) {
    if (!failsafe_reference_) failsafe_reference_ = hooks_.failsafe_reference(x_init);
    std::vector<double> u = solver_.problem().failsafe(x_init, *failsafe_reference_);
    const bool finite = std::all_of(u.begin(), u.end(), [](double v) { return std::isfinite(v); });
    return finite ? u : settings_.input_guess;
  }
  const int steps = static_cast<int>(plan_inputs_.size()) / nu;
  const int k = std::clamp(static_cast<int>((utime - plan_utime_) * kSecondsPerMicro / dt_), 0, steps - 1);
  return {plan_inputs_.begin() + k * nu, plan_inputs_.begin() + (k + 1) * nu};
}

Problem MpcController::record_problem(int64_t utime, const std::vector<double>& x_init) {
  const OcpInstance& instance = solver_.instance();
  const PrimalDual& start = solver_.start();
  Problem p;
  p.utime = utime;
  p.vehicle = self_;
  p.horizon = instance.horizon();
  p.x_init = x_init;
  p.p = instance.p();
  const int ns = solver_.problem().ns();
  p.stage_params.assign(instance.stage_params(0), instance.stage_params(0) + ns * instance.horizon());
  p.sample_times = instance.sample_times();
  p.sample_weights = instance.sample_weights();
  p.sample_group = solver_.problem().group(instance.sample_group()).info.name;
  solver_.w_bounds(p.w_lower, p.w_upper);
  if (rti_step_) {  // the plan the real-time iteration started from, without multipliers
    p.warm = false;
    p.w_start = rti_->start();
    p.z_lower_start.assign(start.z_lower.size(), 0.0);
    p.z_upper_start.assign(start.z_upper.size(), 0.0);
    p.lambda_start.assign(start.lambda.size(), 0.0);
    return p;
  }
  p.warm = solver_.started_warm();
  p.w_start = start.w;
  p.z_lower_start = start.z_lower;
  p.z_upper_start = start.z_upper;
  p.lambda_start = start.lambda;
  return p;
}

void MpcController::fill_prediction(const SolveResult& r, Status& status) const {
  for (const CostValue& c : r.costs) {
    status.cost_names.push_back(c.name);
    status.cost_values.push_back(c.value);
  }
  status.predicted_states = rows(r.states, solver_.problem().nx());
  status.predicted_inputs = rows(r.inputs, solver_.problem().nu());
  status.prediction_dt = dt_;
}

void MpcController::begin_step(int64_t utime, const std::vector<double>& x_init) {
  if (last_utime_ >= 0 || utime == 0) return;  // step() sets last_utime_: this runs once
  auto [goal, peer] = hooks_.join(x_init);
  goal_ = goal;
  if (!peer_received_) peer_.position = peer;
  solver_.set_cold_start(settings_.input_guess, goal_);
}

StepOutcome MpcController::step(int64_t utime, const std::vector<double>& x_init) {
  const double shift = last_utime_ < 0 ? 0.0 : (utime - last_utime_) * kSecondsPerMicro / dt_;
  last_utime_ = utime;
  StepOutcome out;
  Status& s = out.status;
  const SolveResult& r = solve(x_init, shift, s);
  s.utime = utime;
  s.state_utime = utime;
  s.vehicle = self_;
  s.solve_time_us = static_cast<int32_t>(r.solve_time_us);
  s.eval_time_us = static_cast<int32_t>(r.eval_time_us);
  // Reading /proc costs 15 us; the peak settles after the first solves.
  if (steps_++ % kPeakRssEvery == 0) peak_rss_kb_ = peak_rss_kb();
  s.peak_rss_kb = peak_rss_kb_;
  if (settings_.record_problems) {
    out.problem = record_problem(utime, x_init);
    out.problem->w_end = r.w;
  }
  s.iterations = r.iterations;
  s.outcome = r.success() ? Outcome::solved : r.capped() ? Outcome::capped : Outcome::failed;
  s.capped = r.capped();
  s.constraint_violation = r.constraint_violation;
  const LinearSolverCounts linear = solver_.linear_solver_counts();
  s.linear_solver_fallbacks = static_cast<int32_t>(linear.fallbacks);
  s.inertia_checks = static_cast<int32_t>(linear.inertias_compared + linear.singular_mismatches);
  s.inertia_mismatches = static_cast<int32_t>(linear.inertia_mismatches);
  s.singular_mismatches = static_cast<int32_t>(linear.singular_mismatches);
  s.peer_goal_age = peer_goal_age(utime);

  std::vector<double> u0 = r.u0;
  // A capped warm iterate, once a solve has converged (there is a plan), is the best this period can
  // give: applied if it is close enough to feasible. A capped solve that never descended from a
  // converged one (a cold start, or warm starts from it) fails.
  const bool continues_a_plan = r.warm && !plan_inputs_.empty();
  const bool usable = r.success() || (r.capped() && continues_a_plan &&
                                      r.constraint_violation <= settings_.realtime.max_violation);
  if (usable && clamp_usable(u0, settings_.bounds.u)) {
    consecutive_failures_ = 0;
    failsafe_reference_.reset();
    goal_ = r.goal;
    plan_inputs_ = r.inputs;
    plan_utime_ = utime;
    out.command.input = u0;
    s.mode = Mode::Running;
  } else {
    ++failures_;
    ++consecutive_failures_;
    out.command.input = held_input(utime, x_init);
    // A converged plan sits within Ipopt's bound relaxation; the actuators get it inside the bounds.
    for (std::size_t i = 0; i < out.command.input.size(); ++i) {
      out.command.input[i] = std::clamp(out.command.input[i], settings_.bounds.u.lower[i], settings_.bounds.u.upper[i]);
    }
    s.mode = consecutive_failures_ > kMaxHeldSolves || plan_inputs_.empty() ? Mode::Failsafe : Mode::HoldPrevious;
  }
  fill_prediction(r, s);
  s.failures = failures_;
  s.rejections = rejections_;
  out.command.utime = utime;
  out.command.state_utime = utime;
  out.goal = goal_;
  return out;
}

VehicleStep MpcController::vehicle_step(int64_t utime, StepOutcome&& out) {
  VehicleStep step;
  step.command = std::move(out.command);
  step.status = std::move(out.status);
  step.problem = std::move(out.problem);
  step.goal.utime = utime;
  step.goal.sender = self_;
  step.goal.sequence = ++sequence_;
  return step;
}

Status MpcController::ready_status(int64_t utime) const {
  Status s;
  s.utime = utime;
  s.vehicle = self_;
  s.mode = Mode::Ready;
  s.rejections = rejections_;
  return s;
}

}  // namespace landing
