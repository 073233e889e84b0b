#include "uav_controller.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "uav_ocp.h"

namespace landing {
namespace {

Vec3 to_vec3(const std::vector<double>& v) { return {v.at(0), v.at(1), v.at(2)}; }

constexpr int64_t kStateMemoryUs = 1000000;  // the states kept to put a detection into the world

// v turned by the unit quaternion q = [qw, qx, qy, qz] (from its frame into the one q maps to).
Vec3 rotate(const std::array<double, 4>& q, const Vec3& v) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {(1 - 2 * (y * y + z * z)) * v[0] + 2 * (x * y - w * z) * v[1] + 2 * (x * z + w * y) * v[2],
          2 * (x * y + w * z) * v[0] + (1 - 2 * (x * x + z * z)) * v[1] + 2 * (y * z - w * x) * v[2],
          2 * (x * z - w * y) * v[0] + 2 * (y * z + w * x) * v[1] + (1 - 2 * (x * x + y * y)) * v[2]};
}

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
    : mpc_(ocp, settings.controller, Sender::Uav, hooks()),
      landing_(settings.landing),
      failsafe_(settings.failsafe),
      sees_deck_(settings.deck_track.enabled),
      deck_tracker_(DeckTrackerSettings{settings.deck_track.acceleration_std, settings.deck_track.initial_speed_std}),
      guard_(settings.landing) {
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
bool UavController::can_climb_away(const Goal& usv, const Harmonic& heave, double z) const {
  return z > crest(usv, heave) || heave.amplitude * heave.frequency < failsafe_.climb_speed;
}

void UavController::check_abort(const StepOutcome& out, const Goal& usv, const Harmonic& heave, double z) {
  if (!landing_.active() || !can_climb_away(usv, heave, z)) return;
  const std::optional<double> speed =
      planned_contact_deck_speed(out.status.predicted_states, LANDING_UAV_STATE_PZ, mpc_.dt(), usv.position[2],
                                 heave);
  if (speed && std::fabs(*speed) > landing_.config().abort_deck_speed) {
    landing_.abort(bus::AbortReason::deck_speed);
  } else if (out.status.mode == Mode::Failsafe) {
    landing_.abort(bus::AbortReason::failsafe);
  }
}

std::optional<double> UavController::planned_contact_time(double t, const Goal& usv, const Harmonic& heave) const {
  const double start = (plan_utime_ * kSecondsPerMicro) - t;
  const std::optional<std::size_t> k =
      planned_contact(plan_, LANDING_UAV_STATE_PZ, mpc_.dt(), usv.position[2], heave, start);
  if (!k) return std::nullopt;
  return std::max(0.0, start + *k * mpc_.dt());
}

double UavController::time_to_contact(double t, const Goal& usv, const Harmonic& heave) const {
  const double end = (plan_utime_ * kSecondsPerMicro) - t + (plan_.size() - 1) * mpc_.dt();
  return planned_contact_time(t, usv, heave).value_or(std::max(0.0, end));
}

// The contact relative to the pad as the multirotor and the pad, each at its velocity now, will be
// when the last plan meets the deck (the plan's own x, y take its goal as standing still, where a
// moving pad's goal moves on with it).
GuardVerdict UavController::guard_verdict(double t, const MultirotorState& state,
                                          const std::optional<DeckTrack>& track, const Goal& usv,
                                          const Harmonic& heave) const {
  if (plan_.empty() || !guard_.holds(track)) return GuardVerdict::deck_lost;
  const double ahead = time_to_contact(t, usv, heave);
  const double x = state.position[0] + (state.velocity[0] - track->velocity[0]) * ahead;
  const double y = state.position[1] + (state.velocity[1] - track->velocity[1]) * ahead;
  return guard_.verdict(track, x, y);
}

// A stop is counted when the floor begins to hold the goal up (it would reach it within this step),
// and again when it holds it for another reason; a hold lasts while its verdict does.
std::optional<double> UavController::guard_floor(std::optional<GuardVerdict> verdict, const Goal& usv,
                                                 const Harmonic& heave) {
  if (!verdict || *verdict == GuardVerdict::clear) {
    holding_for_.reset();
    return std::nullopt;
  }
  const double floor = crest(usv, heave) + guard_.floor(*verdict);
  if (holding_for_ == verdict) return floor;  // held until the verdict changes, as the crest moves the floor
  if (mpc_.goal()[2] - goal_z_step() > floor) {
    holding_for_.reset();
  } else {
    landing_.count_stop(abort_reason(*verdict));
    holding_for_ = verdict;
  }
  return floor;
}

// The guard's floor lifts the goal at that rate too.
void UavController::bound_goal_height(OcpInstance& ocp, std::optional<double> floor) const {
  const BlockBounds& area = mpc_.settings().bounds.goal;
  std::vector<double> lower = area.lower, upper = area.upper;
  if (landing_.active()) {
    const double z = mpc_.goal()[2];
    lower[2] = std::max(lower[2], z - goal_z_step());
    upper[2] = std::min(upper[2], z + goal_z_step());
    if (floor) lower[2] = std::min(std::max(lower[2], *floor), upper[2]);
  }
  ocp.set_bounds(Block::goal, lower, upper);
}

LandingDecision UavController::judge(double t, const Goal& usv, double start, double end, double limit) const {
  const UavSettings::Landing& c = landing_.config();
  const Goal::TiltForecast& f = usv.tilt_forecast;
  LandingDecision d;
  d.utime = static_cast<int64_t>(std::llround(t / kSecondsPerMicro));
  d.forecast_utime = usv.utime;
  d.forecast_sequence = usv.sequence;
  d.window_start = start;
  d.window_end = end;
  d.tilt_limit = limit;
  d.confidence = c.quiescent_confidence;
  const double age = t - usv.utime * kSecondsPerMicro;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double ahead = (k + 1) * f.step - age;
    if (ahead < start - 0.5 * f.step || ahead > end + 0.5 * f.step) continue;
    const double roll = std::fabs(f.roll[k]) + c.quiescent_confidence * f.roll_std[k];
    const double pitch = std::fabs(f.pitch[k]) + c.quiescent_confidence * f.pitch_std[k];
    d.tilt_bound.push_back(std::hypot(roll, pitch));
  }
  const double reach = f.size() * f.step - age;  // s after t: the forecast's last point
  const bool reaches = !d.tilt_bound.empty() && reach >= end - 0.5 * f.step;
  d.max_tilt_bound = reaches ? *std::max_element(d.tilt_bound.begin(), d.tilt_bound.end()) : INFINITY;
  return d;
}

// s from now until a multirotor at height z, at rest, descending as fast as the flare lets it
// (v_td + its height above the deck / tau_f closer each second), meets the deck (the USV's heave);
// at most kFlareHorizon s.
double UavController::flare_contact(double z, const Goal& usv, const Harmonic& heave) const {
  constexpr double kStep = 0.01, kFlareHorizon = 5.0;  // s
  const std::vector<double>& flare = static_param(mpc_.settings().param, LANDING_UAV_PARAM_FLARE);
  const double speed = flare.at(0), time_constant = flare.at(1);
  double s = 0.0;
  while (s < kFlareHorizon) {
    const double deck = usv.position[2] + heave.height(s);
    if (z <= deck) break;
    z += (heave.rate(s) - speed - (z - deck) / time_constant) * kStep;
    s += kStep;
  }
  return s;
}

// Waiting over the crest, it commits once the forecast keeps the tilt under quiescent_tilt through
// the quiescent window, and the contact the flare would make comes within that window on a deck
// heaving slower than abort_deck_speed (else that plan would be aborted); descending, while it can still climb away, it waits again once the newest
// forecast reaches the plan's contact and no longer keeps the tilt there under abort_tilt.
std::optional<LandingDecision> UavController::time_the_touchdown(double t, const MultirotorState& state,
                                                                 const Goal& usv, const Harmonic& heave) {
  const UavSettings::Landing& c = landing_.config();
  if (landing_.waiting()) {
    const double wait = crest(usv, heave) + c.wait_height;
    const bool at_wait = std::fabs(state.position[2] - wait) <= c.eps3 && std::fabs(mpc_.goal()[2] - wait) <= c.eps2;
    if (!at_wait) return std::nullopt;
    const double contact = flare_contact(state.position[2], usv, heave);
    // the contact within the window the forecast vouches for, on a deck slow enough not to abort on
    if (contact > c.quiescent_window || std::fabs(heave.rate(contact)) > c.abort_deck_speed) return std::nullopt;
    LandingDecision d = judge(t, usv, 0.0, c.quiescent_window, c.quiescent_tilt);
    if (!(d.max_tilt_bound <= c.quiescent_tilt)) return std::nullopt;
    landing_.commit();
    d.kind = LandingDecision::Kind::commit;
    return d;
  }
  if (!landing_.descending() || !can_climb_away(usv, heave, state.position[2])) return std::nullopt;
  const std::optional<double> contact = planned_contact_time(t, usv, heave);
  if (!contact) return std::nullopt;
  LandingDecision d = judge(t, usv, *contact, *contact, c.abort_tilt);
  if (!std::isfinite(d.max_tilt_bound) || d.max_tilt_bound <= c.abort_tilt) return std::nullopt;
  landing_.abort(bus::AbortReason::tilt_forecast);
  d.kind = LandingDecision::Kind::abort;
  return d;
}

bool UavController::on_deck_detection(const DeckDetection& detection) {
  if (!mpc_.admit(detection.utime, detection_utime_)) return false;
  // the newest state at or before the image (the camera is fixed to the body)
  const auto after = std::find_if(recent_states_.rbegin(), recent_states_.rend(),
                                  [&](const MultirotorState& s) { return s.utime <= detection.image_utime; });
  if (after == recent_states_.rend()) return false;
  const Vec3 offset = rotate(after->quaternion, detection.position);
  const Vec3 pad{after->position[0] + offset[0], after->position[1] + offset[1], after->position[2] + offset[2]};
  // the pad's bow axis: its x axis turned into the camera (body) frame, then into the world
  const Vec3 bow = rotate(after->quaternion, rotate(detection.quaternion, {1.0, 0.0, 0.0}));
  return deck_tracker_.update(detection.image_utime * kSecondsPerMicro, pad, detection.position_std,
                              std::atan2(bow[1], bow[0]));
}

VehicleStep UavController::step(const MultirotorState& state) {
  if (sees_deck_) {
    recent_states_.push_back(state);
    while (recent_states_.front().utime < state.utime - kStateMemoryUs) recent_states_.pop_front();
  }
  std::vector<double> x(state.position.begin(), state.position.end());
  x.insert(x.end(), state.velocity.begin(), state.velocity.end());
  x.insert(x.end(), state.quaternion.begin(), state.quaternion.end());
  mpc_.begin_step(state.utime, x);
  const double t = state.utime * kSecondsPerMicro;
  const Goal& usv = mpc_.peer();
  const Harmonic heave = deck_heave(usv, state.utime);
  landing_.update(t, usv, to_vec3(mpc_.goal()), state.position);
  std::optional<LandingDecision> decision;
  if (landing_.config().forecast_timing) decision = time_the_touchdown(t, state, usv, heave);
  // Only a landing under way that can still climb away is guarded. Its flare closes on the USV
  // goal, which the co-operation costs agree on, until the guard finds that goal's contact off the
  // pad the camera sees; from then on, while the track holds the pad, on the tracked pad.
  const std::optional<DeckTrack> pad = deck_tracker_.at(t);
  std::optional<GuardVerdict> verdict;
  if (sees_deck_ && landing_.descending() && can_climb_away(usv, heave, state.position[2])) {
    verdict = guard_verdict(t, state, pad, usv, heave);
  }
  closes_on_track_ = landing_.active() && (closes_on_track_ || verdict == GuardVerdict::off_pad);
  const bool on_track = closes_on_track_ && guard_.holds(pad);
  const Vec3 deck = on_track ? Vec3{pad->position[0], pad->position[1], usv.position[2]} : usv.position;
  const std::optional<double> floor = guard_floor(verdict, usv, heave);

  OcpInstance& ocp = mpc_.instance();
  ocp.set_param(LANDING_UAV_PARAM_PEER_GOAL, {deck[0], deck[1], deck[2]});
  ocp.set_param(LANDING_UAV_PARAM_H_HOLD, {landing_.hold_height(usv)});
  ocp.set_param(LANDING_UAV_PARAM_FLOOR, {landing_.goal_floor(usv)});
  ocp.set_param(LANDING_UAV_PARAM_DECK, {heave.amplitude, heave.frequency, heave.phase});
  set_tilt_samples(t);
  bound_goal_height(ocp, floor);

  StepOutcome out = mpc_.step(state.utime, x);
  check_abort(out, usv, heave, state.position[2]);
  if (sees_deck_ || landing_.config().forecast_timing) {  // the guard's next verdict and the timing read it
    plan_ = out.status.predicted_states;
    plan_utime_ = state.utime;
  }
  const Vec3 goal = to_vec3(out.goal);
  VehicleStep step = mpc_.vehicle_step(state.utime, std::move(out));
  step.goal.position = goal;
  step.goal.landing_possible = false;
  step.status.tilt_active = landing_.descending();
  step.status.landing_attempts = landing_.attempts();
  step.status.aborts = landing_.aborts();
  step.status.abort_reasons = landing_.abort_counts();
  step.status.guard_holding = holding_for_.has_value();
  step.decision = std::move(decision);
  if (pad) {
    step.status.deck_tracked = true;
    step.status.deck_track_position = pad->position;
    step.status.deck_track_velocity = pad->velocity;
    step.status.deck_track_std = pad->position_std;
    step.status.deck_track_age = pad->age;
    step.status.deck_track_held = guard_.holds(pad);
  }
  return step;
}

}  // namespace landing
