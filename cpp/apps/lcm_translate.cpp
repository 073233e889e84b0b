#include "lcm_translate.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>

namespace landing {
namespace {

template <class Range>
bool finite(const Range& values) {
  return std::all_of(std::begin(values), std::end(values), [](double v) { return std::isfinite(v); });
}

template <std::size_t N>
std::array<double, N> to_array(const double (&values)[N]) {
  std::array<double, N> out{};
  std::copy(std::begin(values), std::end(values), out.begin());
  return out;
}

template <std::size_t N>
void copy_to(const std::array<double, N>& from, double (&to)[N]) {
  std::copy(from.begin(), from.end(), std::begin(to));
}

bool unit(const std::array<double, 4>& q) {
  double norm2 = 0.0;
  for (double v : q) norm2 += v * v;
  return std::fabs(std::sqrt(norm2) - 1.0) <= bus::kQuaternionNormTolerance;
}

}  // namespace

Checked<MultirotorState> from_lcm(const landing_msgs::multirotor_state_t& msg) {
  MultirotorState s;
  s.utime = msg.utime;
  s.position = to_array(msg.position);
  s.velocity = to_array(msg.velocity);
  s.quaternion = to_array(msg.quaternion);
  if (!finite(s.position) || !finite(s.velocity) || !finite(s.quaternion)) return Rejection::non_finite;
  if (!unit(s.quaternion)) return Rejection::quaternion;
  return s;
}

Checked<DeckDetection> from_lcm(const landing_msgs::deck_detection_t& msg) {
  DeckDetection d;
  d.utime = msg.utime;
  d.image_utime = msg.image_utime;
  d.position = to_array(msg.position);
  d.quaternion = to_array(msg.quaternion);
  d.position_std = msg.position_std;
  d.range = msg.range;
  if (!finite(d.position) || !finite(d.quaternion) || !std::isfinite(d.position_std) || !std::isfinite(d.range)) {
    return Rejection::non_finite;
  }
  if (!unit(d.quaternion)) return Rejection::quaternion;
  if (d.position_std <= 0 || d.range < 0 || d.image_utime < 0 || d.image_utime > d.utime) return Rejection::field;
  return d;
}

landing_msgs::deck_detection_t to_lcm(const DeckDetection& d) {
  landing_msgs::deck_detection_t msg;
  msg.utime = d.utime;
  msg.image_utime = d.image_utime;
  copy_to(d.position, msg.position);
  copy_to(d.quaternion, msg.quaternion);
  msg.position_std = d.position_std;
  msg.range = d.range;
  return msg;
}

Checked<UsvState> from_lcm(const landing_msgs::usv_state_t& msg) {
  UsvState s;
  s.utime = msg.utime;
  s.eta = to_array(msg.eta);
  s.nu = to_array(msg.nu);
  s.propeller_speed = to_array(msg.propeller_speed);
  s.deck_height = msg.deck_height;
  s.measured_attitude = to_array(msg.measured_attitude);
  if (!finite(s.eta) || !finite(s.nu) || !finite(s.propeller_speed) || !std::isfinite(s.deck_height) ||
      !finite(s.measured_attitude)) {
    return Rejection::non_finite;
  }
  return s;
}

Checked<Goal> from_lcm(const landing_msgs::artificial_goal_t& msg) {
  Goal g;
  g.utime = msg.utime;
  g.sequence = msg.sequence;
  g.position = to_array(msg.position);
  g.heave_amplitude = msg.heave_amplitude;
  g.heave_frequency = msg.heave_frequency;
  g.heave_phase = msg.heave_phase;
  g.landing_possible = msg.landing_possible;
  if (!finite(g.position) || !std::isfinite(g.heave_amplitude) || !std::isfinite(g.heave_frequency) ||
      !std::isfinite(g.heave_phase)) {
    return Rejection::non_finite;
  }
  if (msg.sender != landing_msgs::artificial_goal_t::SENDER_UAV &&
      msg.sender != landing_msgs::artificial_goal_t::SENDER_USV) {
    return Rejection::sender;
  }
  g.sender = static_cast<Sender>(msg.sender);
  if (g.heave_amplitude < 0 || g.heave_frequency < 0) return Rejection::field;
  Goal::TiltForecast& f = g.tilt_forecast;
  f.step = msg.tilt_forecast_step;
  f.roll.assign(msg.roll_forecast.begin(), msg.roll_forecast.end());
  f.pitch.assign(msg.pitch_forecast.begin(), msg.pitch_forecast.end());
  f.roll_std.assign(msg.roll_forecast_std.begin(), msg.roll_forecast_std.end());
  f.pitch_std.assign(msg.pitch_forecast_std.begin(), msg.pitch_forecast_std.end());
  if (!std::isfinite(f.step) || !finite(f.roll) || !finite(f.pitch) || !finite(f.roll_std) || !finite(f.pitch_std)) {
    return Rejection::non_finite;
  }
  const auto negative = [](const std::vector<double>& v) {
    return std::any_of(v.begin(), v.end(), [](double x) { return x < 0; });
  };
  if (msg.tilt_forecast_count < 0 || msg.tilt_forecast_count > bus::kMaxTiltForecast ||
      (msg.tilt_forecast_count > 0 && !(f.step > 0)) || negative(f.roll_std) || negative(f.pitch_std)) {
    return Rejection::field;
  }
  return g;
}

namespace {

template <typename Rows>
std::vector<double> flattened(const Rows& rows) {
  std::vector<double> flat;
  for (const auto& row : rows) flat.insert(flat.end(), row.begin(), row.end());
  return flat;
}

template <typename Row>
std::vector<Row> rows_of(const std::vector<double>& flat, std::size_t width) {
  std::vector<Row> rows;
  if (width == 0) return rows;
  for (std::size_t i = 0; i + width <= flat.size(); i += width) {
    rows.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i), flat.begin() + static_cast<std::ptrdiff_t>(i + width));
  }
  return rows;
}

bool all_positive(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return x > 0; });
}

}  // namespace

Checked<WaveMap> from_lcm(const landing_msgs::wave_map_t& msg) {
  WaveMap m;
  m.utime = msg.utime;
  m.support = flattened(msg.support);
  m.weight = msg.weight;
  m.prior_mean = msg.prior_mean;
  m.hyper = msg.hyper;
  m.field_support = flattened(msg.field_support);
  m.field_weight = msg.field_weight;
  m.field_prior = msg.field_prior;
  m.field_hyper = msg.field_hyper;
  m.field_factor = flattened(msg.field_factor);
  m.n_observations = msg.n_observations;
  m.fitted_utime = msg.fitted_utime;
  if (!finite(m.support) || !finite(m.weight) || !std::isfinite(m.prior_mean) || !finite(m.hyper) ||
      !finite(m.field_support) || !finite(m.field_weight) || !std::isfinite(m.field_prior) ||
      !finite(m.field_hyper) || !finite(m.field_factor)) {
    return Rejection::non_finite;
  }
  const bool known_model = msg.model == landing_msgs::wave_map_t::MODEL_PERIODIC ||
                           msg.model == landing_msgs::wave_map_t::MODEL_FIELD;
  if (!known_model || !all_positive(m.hyper) || !all_positive(m.field_hyper) || m.n_observations < 0) {
    return Rejection::field;
  }
  m.model = static_cast<WaveMap::Model>(msg.model);
  return m;
}

landing_msgs::wave_map_t to_lcm(const WaveMap& m) {
  landing_msgs::wave_map_t msg;
  msg.utime = m.utime;
  msg.model = static_cast<int8_t>(m.model);
  msg.n_support = static_cast<int32_t>(m.weight.size());
  msg.support = rows_of<std::vector<double>>(m.support, 3);
  msg.weight = m.weight;
  msg.prior_mean = m.prior_mean;
  msg.n_hyper = static_cast<int32_t>(m.hyper.size());
  msg.hyper = m.hyper;
  msg.n_field = static_cast<int32_t>(m.field_weight.size());
  msg.field_support = rows_of<std::vector<double>>(m.field_support, 2);
  msg.field_weight = m.field_weight;
  msg.field_prior = m.field_prior;
  msg.n_field_hyper = static_cast<int32_t>(m.field_hyper.size());
  msg.field_hyper = m.field_hyper;
  msg.field_factor = rows_of<std::vector<double>>(m.field_factor, m.field_weight.size());
  msg.n_observations = m.n_observations;
  msg.fitted_utime = m.fitted_utime;
  return msg;
}

landing_msgs::multirotor_state_t to_lcm(const MultirotorState& s) {
  landing_msgs::multirotor_state_t msg;
  msg.utime = s.utime;
  copy_to(s.position, msg.position);
  copy_to(s.velocity, msg.velocity);
  copy_to(s.quaternion, msg.quaternion);
  return msg;
}

landing_msgs::usv_state_t to_lcm(const UsvState& s) {
  landing_msgs::usv_state_t msg;
  msg.utime = s.utime;
  copy_to(s.eta, msg.eta);
  copy_to(s.nu, msg.nu);
  copy_to(s.propeller_speed, msg.propeller_speed);
  msg.deck_height = s.deck_height;
  copy_to(s.measured_attitude, msg.measured_attitude);
  return msg;
}

landing_msgs::artificial_goal_t to_lcm(const Goal& g) {
  landing_msgs::artificial_goal_t msg;
  msg.utime = g.utime;
  msg.sender = static_cast<int8_t>(g.sender);
  msg.sequence = g.sequence;
  copy_to(g.position, msg.position);
  msg.heave_amplitude = g.heave_amplitude;
  msg.heave_frequency = g.heave_frequency;
  msg.heave_phase = g.heave_phase;
  msg.landing_possible = g.landing_possible;
  const Goal::TiltForecast& f = g.tilt_forecast;
  msg.tilt_forecast_count = static_cast<int8_t>(f.size());
  msg.tilt_forecast_step = static_cast<float>(f.step);
  msg.roll_forecast.assign(f.roll.begin(), f.roll.end());
  msg.pitch_forecast.assign(f.pitch.begin(), f.pitch.end());
  msg.roll_forecast_std.assign(f.roll_std.begin(), f.roll_std.end());
  msg.pitch_forecast_std.assign(f.pitch_std.begin(), f.pitch_std.end());
  return msg;
}

landing_msgs::deck_forecast_t to_lcm(const DeckMotionForecast& f) {
  landing_msgs::deck_forecast_t msg;
  msg.utime = f.utime;
  msg.step = static_cast<float>(f.step);
  msg.count = static_cast<int16_t>(f.mean.size());
  std::vector<float>* means[] = {&msg.heave, &msg.roll, &msg.pitch};
  std::vector<float>* stds[] = {&msg.heave_std, &msg.roll_std, &msg.pitch_std};
  for (int o = 0; o < DeckMotionForecast::kOutputs; ++o) {
    for (std::size_t k = 0; k < f.mean.size(); ++k) {
      means[o]->push_back(static_cast<float>(f.mean[k][o]));
      stds[o]->push_back(static_cast<float>(f.std[k][o]));
    }
  }
  msg.usable = static_cast<int16_t>(f.usable);
  return msg;
}

landing_msgs::landing_decision_t to_lcm(const LandingDecision& d) {
  constexpr double kDeg = 180.0 / M_PI;
  landing_msgs::landing_decision_t msg;
  msg.utime = d.utime;
  msg.decision = static_cast<int8_t>(d.kind);
  msg.forecast_utime = d.forecast_utime;
  msg.forecast_sequence = d.forecast_sequence;
  msg.window_start = static_cast<float>(d.window_start);
  msg.window_end = static_cast<float>(d.window_end);
  msg.tilt_limit = static_cast<float>(d.tilt_limit * kDeg);
  msg.confidence = static_cast<float>(d.confidence);
  msg.count = static_cast<int8_t>(d.tilt_bound.size());
  for (double b : d.tilt_bound) msg.tilt_bound.push_back(static_cast<float>(b * kDeg));
  msg.max_tilt_bound = static_cast<float>(d.max_tilt_bound * kDeg);
  return msg;
}

landing_msgs::controller_status_t to_lcm(const Status& s) {
  landing_msgs::controller_status_t msg;
  msg.utime = s.utime;
  msg.state_utime = s.state_utime;
  msg.vehicle = static_cast<int8_t>(s.vehicle);
  msg.mode = static_cast<int8_t>(s.mode);
  msg.solve_time_us = s.solve_time_us;
  msg.solver = static_cast<int8_t>(s.solver);
  msg.outcome = static_cast<int8_t>(s.outcome);
  msg.iterations = s.iterations;
  msg.return_status = s.return_status;
  msg.preparation_time_us = s.preparation_time_us;
  msg.capped = s.capped;
  msg.constraint_violation = s.constraint_violation;
  msg.failures = s.failures;
  msg.rejected_messages = std::accumulate(s.rejections.begin(), s.rejections.end(), int32_t{0});
  msg.n_rejection_reasons = bus::kRejectionCount;
  msg.rejection_reasons.assign(std::begin(bus::kRejectionNames), std::end(bus::kRejectionNames));
  msg.rejections.assign(s.rejections.begin(), s.rejections.end());
  msg.tilt_active = s.tilt_active;
  msg.landing_attempts = s.landing_attempts;
  msg.aborts = s.aborts;
  msg.n_abort_reasons = bus::kAbortReasonCount;
  msg.abort_reasons.assign(std::begin(bus::kAbortReasonNames), std::end(bus::kAbortReasonNames));
  msg.aborts_by_reason.assign(s.abort_reasons.begin(), s.abort_reasons.end());
  msg.guard_holding = s.guard_holding;
  msg.peer_goal_age = s.peer_goal_age;
  msg.n_costs = static_cast<int32_t>(s.cost_names.size());
  msg.cost_names = s.cost_names;
  msg.cost_values = s.cost_values;
  msg.n_predicted = static_cast<int32_t>(s.predicted_states.size());
  msg.state_dim = s.predicted_states.empty() ? 0 : static_cast<int32_t>(s.predicted_states[0].size());
  msg.predicted_states = s.predicted_states;
  msg.n_inputs = static_cast<int32_t>(s.predicted_inputs.size());
  msg.input_dim = s.predicted_inputs.empty() ? 0 : static_cast<int32_t>(s.predicted_inputs[0].size());
  msg.predicted_inputs = s.predicted_inputs;
  msg.prediction_dt = s.prediction_dt;
  msg.eval_time_us = s.eval_time_us;
  msg.peak_rss_kb = s.peak_rss_kb;
  msg.linear_solver_fallbacks = s.linear_solver_fallbacks;
  msg.inertia_checks = s.inertia_checks;
  msg.inertia_mismatches = s.inertia_mismatches;
  msg.singular_mismatches = s.singular_mismatches;
  msg.deck_tracked = s.deck_tracked;
  copy_to(s.deck_track_position, msg.deck_track_position);
  copy_to(s.deck_track_velocity, msg.deck_track_velocity);
  msg.deck_track_std = s.deck_track_std;
  msg.deck_track_age = s.deck_track_age;
  msg.deck_track_held = s.deck_track_held;
  msg.n_sent_channels = 0;  // the process's counts: SentCounts::stamp at the edge that publishes
  return msg;
}

landing_msgs::ocp_problem_t to_lcm(const Problem& p) {
  landing_msgs::ocp_problem_t msg;
  msg.utime = p.utime;
  msg.vehicle = static_cast<int8_t>(p.vehicle);
  msg.horizon = p.horizon;
  msg.nx = static_cast<int32_t>(p.x_init.size());
  msg.x_init = p.x_init;
  msg.np = static_cast<int32_t>(p.p.size());
  msg.p = p.p;
  msg.n_stage_values = static_cast<int32_t>(p.stage_params.size());
  msg.stage_params = p.stage_params;
  msg.n_samples = static_cast<int32_t>(p.sample_times.size());
  msg.sample_times = p.sample_times;
  msg.sample_weights = p.sample_weights;
  msg.sample_group = p.sample_group;
  msg.n_w = static_cast<int32_t>(p.w_lower.size());
  msg.w_lower = p.w_lower;
  msg.w_upper = p.w_upper;
  msg.warm = p.warm;
  msg.w_start = p.w_start;
  msg.z_lower_start = p.z_lower_start;
  msg.z_upper_start = p.z_upper_start;
  msg.n_g = static_cast<int32_t>(p.lambda_start.size());
  msg.lambda_start = p.lambda_start;
  msg.w_end = p.w_end;
  return msg;
}

landing_msgs::multirotor_command_t to_multirotor_command(const Command& c) {
  landing_msgs::multirotor_command_t msg;
  msg.utime = c.utime;
  msg.state_utime = c.state_utime;
  msg.thrust = c.input.at(0);
  for (int i = 0; i < 3; ++i) msg.body_rate[i] = c.input.at(1 + i);
  return msg;
}

landing_msgs::usv_command_t to_usv_command(const Command& c) {
  landing_msgs::usv_command_t msg;
  msg.utime = c.utime;
  msg.state_utime = c.state_utime;
  for (int i = 0; i < 2; ++i) msg.propeller_speed[i] = c.input.at(i);
  return msg;
}

}  // namespace landing
