#include "usv_controller.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "usv_ocp.h"

namespace landing {
UsvStrategy parse_usv_strategy(ParamsFile& file) {
  const std::string name = file.text("strategy");
  if (name == "cooperative") return UsvStrategy::Cooperative;
  if (name == "calm") return UsvStrategy::Calm;
  if (name == "ride_the_wave") return UsvStrategy::RideTheWave;
  file.fail("strategy", "unknown strategy '" + name + "' (cooperative, calm, ride_the_wave)");
}

// The failsafe law (stop) takes no reference. Joining mid-run, the goal is
// where the USV is (world: NED y flipped), and so is the multirotor's until
// its goal arrives (the USV's co-op cost ignores the goal's height).
VehicleHooks UsvController::hooks() {
  VehicleHooks h;
  h.failsafe_reference = [](const std::vector<double>&) { return std::vector<double>{}; };
  h.join = [](const std::vector<double>& x) {
    return std::pair<std::vector<double>, Vec3>{{x[0], -x[1]}, {x[0], -x[1], 0.0}};
  };
  return h;
}

UsvController::UsvController(const landing_ocp_descriptor& ocp, ParamsFile& file)
    : mpc_(ocp, read_controller_config(file, ocp), Sender::Usv, hooks()),
      deck_height_(file.number("deck_height")),
      eps1_(file.number("landing.eps1")),
      strategy_(parse_usv_strategy(file)),
      lambda_s_(file.number("tilt.lambda_s")),
      tilt_period_(file.number("tilt.period")),
      calm_samples_(file.integer("tilt.samples")),
      heave_window_(file.number("heave_window")) {
  if (lambda_s_ < 0 || tilt_period_ <= 0 || calm_samples_ < 1) {
    file.fail("tilt", "lambda_s >= 0, period > 0 and samples >= 1 are required");
  }
  if (!(heave_window_ > 0)) file.fail("heave_window", "must be positive");
  file.finish();
  set_tilt_samples(0.0);
}

void UsvController::set_tilt_samples(double t) {
  if (strategy_ == UsvStrategy::Calm) {
    mpc_.set_tilt_period_mean(lambda_s_, tilt_period_, calm_samples_);
    return;
  }
  // Ride the Wave keeps (20)'s factor lambda_s / (N_W + 1) per sample; Cooperative has no term
  mpc_.set_tilt_over_horizon(t, strategy_ == UsvStrategy::RideTheWave ? lambda_s_ / (calm_samples_ + 1) : 0.0);
}

Harmonic UsvController::deck_heave(const UsvState& state) {
  const double t = state.utime * kSecondsPerMicro;
  if (mpc_.config().wave_map == WaveMapKind::known) {
    const std::vector<double> here{state.eta[0], -state.eta[1]};  // world: NED y flipped
    return {mpc_.eval_aux("heave_amplitude", here, t), mpc_.eval_aux("heave_frequency", here, t),
            mpc_.eval_aux("heave_phase", here, t)};
  }
  deck_heights_.emplace_back(state.utime, state.deck_height - deck_height_);
  const int64_t oldest = state.utime - static_cast<int64_t>(heave_window_ / kSecondsPerMicro);
  while (deck_heights_.front().first < oldest) deck_heights_.pop_front();
  constexpr double kShortestPeriod = 1.0;  // s
  const std::optional<Harmonic> fit =
      fit_harmonic(deck_heights_, M_PI / heave_window_, 2 * M_PI / kShortestPeriod, heave_window_ / 4);
  if (fit) return *fit;
  // No harmonic to trust: the deck at its highest rise of the window, standing still.
  double highest = 0.0;
  for (const auto& sample : deck_heights_) highest = std::max(highest, sample.second);
  return {highest, 0.0, M_PI / 2};
}

bool UsvController::heading_held() const {
  const BlockBounds& b = mpc_.config().state_bounds;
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
  mpc_.begin_step(state.utime, x);
  const Vec3& peer = mpc_.peer().position;
  mpc_.instance().set_param("peer_goal", {peer[0], peer[1], peer[2]});
  if (strategy_ == UsvStrategy::RideTheWave) set_tilt_samples(state.utime * kSecondsPerMicro);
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
  step.goal.position = {goal.at(0), goal.at(1), deck_height_};
  const Harmonic heave = deck_heave(state);
  step.goal.heave_amplitude = heave.amplitude;
  step.goal.heave_frequency = heave.frequency;
  step.goal.heave_phase = heave.phase;
  // (21) with the USV's world position (NED y points the other way).
  step.goal.landing_possible = usv_landing_possible(state.eta[0], -state.eta[1], goal[0], goal[1], eps1_);
  step.status.tilt_active = strategy_ != UsvStrategy::Cooperative;
  return step;
}

}  // namespace landing
