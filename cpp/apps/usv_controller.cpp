#include "usv_controller.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "usv_ocp.h"
#include "world_frame.hpp"

namespace landing {
// The failsafe law (stop) takes no reference. Joining mid-run, the goal is
// where the USV is, and so is the multirotor's until its goal arrives (the
// USV's co-op cost ignores the goal's height).
VehicleHooks UsvController::hooks() {
  VehicleHooks h;
  h.failsafe_reference = [](const std::vector<double>&) { return std::vector<double>{}; };
  h.join = [](const std::vector<double>& x) {
    const WorldXy here = world_xy(x[LANDING_USV_STATE_X], x[LANDING_USV_STATE_Y]);
    return std::pair<std::vector<double>, Vec3>{{here.x, here.y}, {here.x, here.y, 0.0}};
  };
  return h;
}

DeckMotionForecastSettings forecast_settings(const UsvSettings& settings) {
  const UsvSettings::Forecast& f = settings.forecast;
  DeckMotionForecastSettings s;
  s.period = settings.controller.control_period;
  s.lags = f.lags;
  s.lag_stride = f.lag_stride;
  s.horizon_steps = f.horizon_steps;
  s.memory = f.memory;
  s.ridge = f.ridge;
  s.verify_memory = f.verify_memory;
  s.min_verified = f.min_verified;
  s.min_skill = f.min_skill;
  s.warmup = f.warmup;
  return s;
}

UsvController::UsvController(const landing_ocp_descriptor& ocp, const UsvSettings& settings)
    : mpc_(ocp, settings.controller, Sender::Usv, hooks()), settings_(settings) {
  if (settings.forecast.enabled) forecaster_.emplace(forecast_settings(settings));
  set_tilt_samples(0.0);
}

Goal::TiltForecast UsvController::tilt_forecast(const DeckMotionForecast& forecast) const {
  Goal::TiltForecast out;
  const int stride = settings_.forecast.send_stride;
  out.step = stride * forecast.step;
  for (int k = stride; k <= forecast.usable && out.size() < static_cast<std::size_t>(bus::kMaxTiltForecast); k += stride) {
    out.roll.push_back(forecast.mean[k - 1][DeckMotionForecast::kRoll]);
    out.pitch.push_back(forecast.mean[k - 1][DeckMotionForecast::kPitch]);
    out.roll_std.push_back(forecast.std[k - 1][DeckMotionForecast::kRoll]);
    out.pitch_std.push_back(forecast.std[k - 1][DeckMotionForecast::kPitch]);
  }
  return out;
}

void UsvController::set_tilt_samples(double t) {
  const UsvSettings::Tilt& tilt = settings_.tilt;
  if (settings_.strategy == UsvStrategy::calm) {
    // (20) is a term of the goal alone, as the co-operation cost is: it counts as often as that does
    const double stages = static_param(settings_.controller.param, LANDING_USV_PARAM_GOAL_COST_STAGES).at(0);
    mpc_.set_tilt_period_mean(tilt.lambda_s * stages, tilt.period, tilt.samples);
    return;
  }
  // Ride the Wave keeps (20)'s factor lambda_s / (N_W + 1) per sample; Cooperative has no term
  mpc_.set_tilt_over_horizon(t, rides_the_wave() ? tilt.lambda_s / (tilt.samples + 1) : 0.0);
}

Harmonic UsvController::deck_heave(const UsvState& state) {
  const double t = state.utime * kSecondsPerMicro;
  if (mpc_.analytic_wave()) {
    const WorldXy position = world_xy(state.eta[0], state.eta[1]);
    const std::vector<double> here{position.x, position.y};
    return {mpc_.eval_aux(LANDING_USV_AUX_HEAVE_AMPLITUDE, here, t),
            mpc_.eval_aux(LANDING_USV_AUX_HEAVE_FREQUENCY, here, t),
            mpc_.eval_aux(LANDING_USV_AUX_HEAVE_PHASE, here, t)};
  }
  deck_heights_.emplace_back(state.utime, state.deck_height - settings_.deck_height);
  const int64_t oldest = state.utime - static_cast<int64_t>(settings_.heave_window / kSecondsPerMicro);
  while (deck_heights_.front().first < oldest) deck_heights_.pop_front();
  constexpr double kShortestPeriod = 1.0;  // s
  const std::optional<HeaveFit> fit =
      fit_heave(deck_heights_, M_PI / settings_.heave_window, 2 * M_PI / kShortestPeriod, settings_.heave_window / 4);
  if (fit && fit->trusted) return fit->harmonic;
  // An irregular heave: the harmonic nearest its forecast, at the frequency that fits it best.
  if (fit) {
    const std::optional<Harmonic> forecast = forecast_harmonic(deck_heights_, settings_.deck_forecast.order,
                                                               settings_.deck_forecast.span, fit->harmonic.frequency);
    if (forecast) return *forecast;
  }
  // Too little history: the deck at its highest rise of the window, standing still.
  double highest = 0.0;
  for (const auto& sample : deck_heights_) highest = std::max(highest, sample.second);
  return {highest, 0.0, M_PI / 2};
}

bool UsvController::heading_held() const {
  const BlockBounds& b = mpc_.settings().bounds.x;
  return b.lower.at(LANDING_USV_STATE_R) == 0.0 && b.upper.at(LANDING_USV_STATE_R) == 0.0;
}

std::vector<double> UsvController::reduced_state(const UsvState& s) {
  // the plant's state is [eta, nu, propeller speeds] (landing.models.otter.STATE_NAMES)
  std::vector<double> plant(s.eta.begin(), s.eta.end());
  plant.insert(plant.end(), s.nu.begin(), s.nu.end());
  plant.insert(plant.end(), s.propeller_speed.begin(), s.propeller_speed.end());
  std::vector<double> x(LANDING_USV_NX);
  for (int i = 0; i < LANDING_USV_NX; ++i) x[i] = plant.at(usv_state_in_plant[i]);
  return x;
}

VehicleStep UsvController::step(const UsvState& state) {
  const std::vector<double> x = reduced_state(state);
  const WorldXy position = world_xy(state.eta[0], state.eta[1]);
  const double t = state.utime * kSecondsPerMicro;
  // With the learned tilt field: whether the cautious bound at the USV commits a landing, or once
  // the search time is over the median (the Cooperative strategy is blind to the waves, and so to
  // the map)
  bool calm_here = true;
  const bool tilt_term = settings_.strategy == UsvStrategy::calm || rides_the_wave();
  if (mpc_.learned_field() && tilt_term) {
    const double mu = mpc_.eval_aux(LANDING_USV_AUX_TILT_LOG_MEAN, {position.x, position.y}, t);
    const double sigma = mpc_.eval_aux(LANDING_USV_AUX_TILT_LOG_STD, {position.x, position.y}, t);
    const bool searching = t < settings_.field_search_time;
    const double confidence = searching ? settings_.controller.field.confidence : 0.0;
    calm_here = std::exp(mu + confidence * sigma) <= settings_.landing.commit_tilt;
    const bool cautious = calm_here || !searching;
    mpc_.set_field_kappa(cautious ? settings_.controller.field.confidence : -settings_.field_exploration);
  }
  mpc_.begin_step(state.utime, x);
  const Vec3& peer = mpc_.peer().position;
  mpc_.instance().set_param(LANDING_USV_PARAM_PEER_GOAL, {peer[0], peer[1], peer[2]});
  if (rides_the_wave()) set_tilt_samples(state.utime * kSecondsPerMicro);
  StepOutcome out = mpc_.step(state.utime, x);
  const std::vector<double> goal = out.goal;
  VehicleStep step = mpc_.vehicle_step(state.utime, std::move(out));
  if (heading_held()) {
    // With r held at 0 the exact optimum turns both propellers alike; the
    // solver's tolerance leaves them ~1e-4 apart, enough to yaw the real hull
    // until no input keeps r at 0 (at N = 100 the OCP turned infeasible after
    // 5 s). The command is their mean.
    std::vector<double>& n = step.command.input;
    n[0] = n[1] = 0.5 * (n[0] + n[1]);
  }
  // The USV cannot choose its height: its goal's z is its deck's still-water height.
  step.goal.position = {goal.at(0), goal.at(1), settings_.deck_height};
  const Harmonic heave = deck_heave(state);
  step.goal.heave_amplitude = heave.amplitude;
  step.goal.heave_frequency = heave.frequency;
  step.goal.heave_phase = heave.phase;
  // (21) with the USV's world position, and with the learned tilt field only where it commits
  step.goal.landing_possible =
      calm_here && usv_landing_possible(position.x, position.y, goal[0], goal[1], settings_.landing.eps1);
  step.status.tilt_active = tilt_term;
  if (forecaster_) {
    const HullMotion motion{state.utime, state.deck_height - settings_.deck_height, state.measured_attitude[0],
                            state.measured_attitude[1], state.nu[2], state.nu[3], state.nu[4]};
    step.deck_forecast = forecaster_->update(motion);
    step.goal.tilt_forecast = tilt_forecast(*step.deck_forecast);
  }
  return step;
}

}  // namespace landing
