#include "uav_controller.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "uav_ocp.h"

namespace landing {
namespace {

Vec3 to_vec3(const std::vector<double>& v) { return {v.at(0), v.at(1), v.at(2)}; }

}  // namespace

VehicleHooks UavController::hooks() {
  VehicleHooks h;
  // The failsafe law's facts (python/landing/models/failsafe.py derives the hold point):
  // where it begins, the deck's crest there, the clearance and the climb speed.
  h.failsafe_reference = [this](const std::vector<double>& x) {
    // the heave here from the paper's wave where it is known, else the USV's measured heave
    const double heave = mpc_.analytic_wave() ? mpc_.eval_aux(LANDING_UAV_AUX_HEAVE_AMPLITUDE, {x[0], x[1], x[2]})
                                              : mpc_.peer().heave_amplitude;
    const double crest = mpc_.peer().position[2] + heave;
    std::vector<double> reference(LANDING_UAV_NFAILSAFE);
    reference[LANDING_UAV_FAILSAFE_START_X] = x[LANDING_UAV_STATE_PX];
    reference[LANDING_UAV_FAILSAFE_START_Y] = x[LANDING_UAV_STATE_PY];
    reference[LANDING_UAV_FAILSAFE_START_Z] = x[LANDING_UAV_STATE_PZ];
    reference[LANDING_UAV_FAILSAFE_CREST] = crest;
    reference[LANDING_UAV_FAILSAFE_CLEARANCE] = failsafe_.height;
    reference[LANDING_UAV_FAILSAFE_CLIMB_SPEED] = failsafe_.climb_speed;
    return reference;
  };
  // Joining mid-run: the goal where the multirotor is, the USV's under it until its goal arrives.
  h.join = [this](const std::vector<double>& x) {
    return std::pair<std::vector<double>, Vec3>{{x[0], x[1], x[2]}, {x[0], x[1], mpc_.settings().peer_initial_goal[2]}};
  };
  return h;
}

UavController::UavController(const landing_ocp_descriptor& ocp, const UavSettings& settings)
    : mpc_(ocp, settings.controller, Sender::Uav, hooks()), landing_(settings.landing), failsafe_(settings.failsafe) {
  OcpInstance& instance = mpc_.instance();
  instance.set_param(LANDING_UAV_PARAM_H_D, {settings.landing.h_d});  // one key, landing.h_d, for (15) and (25)
  instance.set_samples({}, {});
  const int n = settings.controller.horizon_steps;
  std::vector<double> elapsed(n);
  for (int k = 0; k < n; ++k) elapsed[k] = k * mpc_.dt();
  instance.set_stage_param(LANDING_UAV_STAGE_PARAM_ELAPSED, elapsed);
  instance.set_param(LANDING_UAV_PARAM_HORIZON_TIME, {n * mpc_.dt()});
}

Harmonic UavController::deck_heave(const Goal& usv, int64_t utime) {
  return Harmonic{usv.heave_amplitude, usv.heave_frequency, usv.heave_phase}.advanced((utime - usv.utime) *
                                                                                       kSecondsPerMicro);
}

// J_M^tilt of (24) at t_k = t_c + k dt, k = 1..N, once landing (none before it,
// nor after an abort), with f_W as the wave map has it.
void UavController::set_tilt_samples(double t) { mpc_.set_tilt_over_horizon(t, landing_.tilt_weight()); }

// A landing is given up when its plan would meet a deck moving faster than
// abort_deck_speed, or when the controller has fallen back on its failsafe law,
// as long as the multirotor can climb away from the deck: it is above the deck's
// crest, or the deck heaves slower than it may climb. Otherwise the landing is
// committed: a deck rising at up to 1.2 m/s (the paper's wave at x = 7 m) would
// catch it climbing at its 1 m/s.
void UavController::check_abort(const StepOutcome& out, const Goal& usv, const Harmonic& heave, double z) {
  const bool can_climb_away =
      z > usv.position[2] + heave.amplitude || heave.amplitude * heave.frequency < failsafe_.climb_speed;
  if (!landing_.active() || !can_climb_away) return;
  const std::optional<double> speed =
      planned_contact_deck_speed(out.status.predicted_states, LANDING_UAV_STATE_PZ, mpc_.dt(), usv.position[2],
                                 heave);
  const bool rough = speed && std::fabs(*speed) > landing_.config().abort_deck_speed;
  if (rough || out.status.mode == Mode::Failsafe) landing_.abort();
}

// Once landing, the goal's height may move only goal_z_rate per control
// period: the solver then follows the slope of J_M^tilt down to the deck
// instead of stepping across the barrier of h(e_Gz) in one Newton step.
void UavController::bound_goal_height(OcpInstance& ocp) const {
  const BlockBounds& area = mpc_.settings().bounds.goal;
  std::vector<double> lower = area.lower, upper = area.upper;
  if (landing_.active()) {
    const double z = mpc_.goal()[2];
    const double step = landing_.config().goal_z_rate * mpc_.settings().control_period;
    lower[2] = std::max(lower[2], z - step);
    upper[2] = std::min(upper[2], z + step);
  }
  ocp.set_bounds(Block::goal, lower, upper);
}

VehicleStep UavController::step(const MultirotorState& state) {
  std::vector<double> x(state.position.begin(), state.position.end());
  x.insert(x.end(), state.velocity.begin(), state.velocity.end());
  x.insert(x.end(), state.quaternion.begin(), state.quaternion.end());
  mpc_.begin_step(state.utime, x);
  const double t = state.utime * kSecondsPerMicro;
  const Goal& usv = mpc_.peer();
  const Harmonic heave = deck_heave(usv, state.utime);
  landing_.update(t, usv, to_vec3(mpc_.goal()), state.position);

  OcpInstance& ocp = mpc_.instance();
  ocp.set_param(LANDING_UAV_PARAM_PEER_GOAL, {usv.position[0], usv.position[1], usv.position[2]});
  ocp.set_param(LANDING_UAV_PARAM_H_HOLD, {landing_.hold_height(usv)});
  ocp.set_param(LANDING_UAV_PARAM_FLOOR, {landing_.goal_floor(usv)});
  ocp.set_param(LANDING_UAV_PARAM_DECK, {heave.amplitude, heave.frequency, heave.phase});
  set_tilt_samples(t);
  bound_goal_height(ocp);

  StepOutcome out = mpc_.step(state.utime, x);
  check_abort(out, usv, heave, state.position[2]);
  const Vec3 goal = to_vec3(out.goal);
  VehicleStep step = mpc_.vehicle_step(state.utime, std::move(out));
  step.goal.position = goal;
  step.goal.landing_possible = false;
  step.status.tilt_active = landing_.active();
  step.status.landing_attempts = landing_.attempts();
  step.status.aborts = landing_.aborts();
  return step;
}

}  // namespace landing
