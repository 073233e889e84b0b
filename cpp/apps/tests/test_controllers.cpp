// UavController and UsvController built from the cooperative scenario's real
// params files: first step, reaction to the peer goal, (21), rejected files.
#include <array>
#include <string>
#include <tuple>

#include "IpReturnCodes.hpp"
#include "controller_fixtures.hpp"
#include "ocp_problem.hpp"
#include "landing_conditions.hpp"
#include "params_error.hpp"
#include "uav_controller.hpp"
#include "usv_controller.hpp"
#include "usv_ocp.h"
#include "vehicles.hpp"

using namespace landing;
using namespace landing::test;

namespace {

const landing_ocp_descriptor& uav_ocp() { return ocp_descriptor("uav"); }
const landing_ocp_descriptor& usv_ocp() { return ocp_descriptor("usv"); }

// Both vehicles step here at the prediction step, so that the predicted x_1
// is the next state (a perfect-model closed loop, no simulator needed).
constexpr int64_t kDtUs = 100000;  // us, param.dt of both vehicles

MultirotorState uav_state(const std::vector<double>& x, int64_t utime) {
  MultirotorState s;
  s.utime = utime;
  std::copy(x.begin(), x.begin() + 3, s.position.begin());
  std::copy(x.begin() + 3, x.begin() + 6, s.velocity.begin());
  std::copy(x.begin() + 6, x.begin() + 10, s.quaternion.begin());
  return s;
}

// The inverse of UsvController::reduced_state (roll, pitch, heave at zero).
UsvState usv_state(const std::vector<double>& x, int64_t utime) {
  UsvState s;
  s.utime = utime;
  s.eta = {x[0], x[1], 0.0, 0.0, 0.0, x[2]};
  s.nu = {x[3], x[4], 0.0, 0.0, 0.0, x[5]};
  s.propeller_speed = {x[6], x[7]};
  return s;
}

// with_camera: the multirotor has its camera (camera.enabled), as the scenario sea's has
UavSettings uav_settings_with(bool with_camera) {
  UavSettings settings = uav_settings("uav", uav_ocp());
  settings.deck_track.enabled = with_camera;
  return settings;
}

struct Uav {
  explicit Uav(bool with_camera = false)
      : settings(uav_settings_with(with_camera)), config(settings.controller), controller(uav_ocp(), settings) {}
  UavSettings settings;
  ControllerSettings config;
  UavController controller;
};

struct Usv {
  explicit Usv(const std::string& name = "usv")
      : settings(usv_settings(name, usv_ocp())), config(settings.controller), controller(usv_ocp(), settings) {}
  UsvSettings settings;
  ControllerSettings config;
  UsvController controller;
};

Goal peer_goal(Sender sender, int64_t sequence, const Vec3& position, bool landing_possible = false) {
  Goal g;
  g.sender = sender;
  g.sequence = sequence;
  g.position = position;
  g.landing_possible = landing_possible;
  return g;
}

// Every warm solve gets one iteration (realtime.max_iterations) while the goals travel to meet,
// so each stops at its budget; capped iterates are applied if within max_violation of feasible.
struct BudgetRun {
  ControllerSettings config;
  std::vector<VehicleStep> steps;
};

BudgetRun budget_run(double max_violation) {
  UavSettings settings = uav_settings("uav", uav_ocp());
  settings.controller.realtime.max_iterations = 1;
  settings.controller.realtime.max_violation = max_violation;
  UavController uav(uav_ocp(), settings);
  BudgetRun run{settings.controller, {}};
  MultirotorState state = uav_start();
  run.steps.push_back(uav.step(state));
  CHECK(uav.on_peer_goal(peer_goal(Sender::Usv, 1, {45.0, 0.0, 0.0})));
  for (int k = 1; k <= 5; ++k) {  // at the stages' midpoints: a held plan's stage k is unambiguous
    state = uav_state(run.steps.back().status.predicted_states[1], k * kDtUs + kDtUs / 2);
    run.steps.push_back(uav.step(state));
  }
  return run;
}

// Ipopt may end a little outside a bound (bound_relax_factor); the controller clamps that much.
bool within_relaxed(const std::vector<double>& u, const BlockBounds& b) {
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double slack_lo = 1e-6 * (1 + std::fabs(b.lower[i])), slack_hi = 1e-6 * (1 + std::fabs(b.upper[i]));
    if (!(b.lower[i] - slack_lo <= u[i] && u[i] <= b.upper[i] + slack_hi)) return false;
  }
  return true;
}

bool solved(const Status& s) { return s.mode == Mode::Running && (s.return_status == 0 || s.return_status == 1); }

bool within_goal_bounds(const Vec3& p, const ControllerSettings& c) {
  for (std::size_t i = 0; i < c.bounds.goal.lower.size(); ++i) {
    if (!(c.bounds.goal.lower[i] <= p[i] && p[i] <= c.bounds.goal.upper[i])) return false;
  }
  return true;
}

// The params file `name` with `line` appended, or with the line of `key` removed.
ParamsFile with_line(const std::string& name, const std::string& line) {
  return ParamsFile::parse(params_text(name) + line + "\n", params_paths().at(name));
}

std::string params_text_without(const std::string& name, const std::string& key) {
  std::istringstream in(params_text(name));
  std::string text, line;
  while (std::getline(in, line)) {
    if (line.rfind(key + " =", 0) != 0) text += line + "\n";
  }
  return text;
}

ParamsFile without_key(const std::string& name, const std::string& key) {
  return ParamsFile::parse(params_text_without(name, key), params_paths().at(name));
}

}  // namespace

TEST(uav_first_step_gives_a_bounded_command_and_a_goal) {
  Uav uav;
  const MultirotorState start = uav_start();
  const VehicleStep out = uav.controller.step(start);
  CHECK(solved(out.status));
  CHECK(finite(out.command.input) && within(out.command.input, uav.config.bounds.u));
  CHECK(out.command.state_utime == start.utime);
  CHECK(out.goal.sender == Sender::Uav && out.goal.sequence == 1 && !out.goal.landing_possible);
  CHECK(finite({out.goal.position.begin(), out.goal.position.end()}));
  CHECK(within_goal_bounds(out.goal.position, uav.config));
  CHECK(!out.status.tilt_active);
  CHECK(out.status.predicted_states.size() == static_cast<std::size_t>(uav.config.horizon_steps) + 1);
  CHECK_NEAR(out.status.predicted_states[0][2], start.position[2], 1e-9);
}

TEST(usv_first_step_gives_a_bounded_command_and_a_goal_at_deck_height) {
  Usv usv;
  const double deck_height = usv.settings.deck_height;
  const VehicleStep out = usv.controller.step(usv_start());
  CHECK(solved(out.status));
  CHECK(finite(out.command.input) && within(out.command.input, usv.config.bounds.u));
  CHECK(out.goal.sender == Sender::Usv && out.goal.sequence == 1);
  CHECK(finite({out.goal.position.begin(), out.goal.position.end()}));
  CHECK(within_goal_bounds(out.goal.position, usv.config));
  CHECK(out.goal.position[2] == deck_height);
  CHECK(!out.goal.landing_possible);  // the goal is well ahead of a USV at rest at the origin
}

// Both tests: one step with the params file's peer_initial_goal, then a fixed
// peer goal on the other side arrives; in the closed loop after it, every goal
// is nearer to it than the goal before it.

TEST(uav_goal_moves_toward_a_fixed_usv_goal) {
  Uav uav;
  const double h_d = uav.settings.landing.h_d;
  const Vec3 usv_goal{45.0, 0.0, 0.0};  // the file's is at x = 20, ahead of the multirotor
  const Vec3 holding_point{usv_goal[0], usv_goal[1], usv_goal[2] + h_d};
  MultirotorState state = uav_start();
  VehicleStep out = uav.controller.step(state);
  const double before = distance(out.goal.position, holding_point);
  CHECK(uav.controller.on_peer_goal(peer_goal(Sender::Usv, 1, usv_goal)));
  for (int k = 1; k <= 5; ++k) {
    state = uav_state(out.status.predicted_states[1], state.utime + kDtUs);
    out = uav.controller.step(state);
    CHECK(solved(out.status));
    const double now = distance(out.goal.position, holding_point);
    std::printf("  step %d: goal %.3f %.3f %.3f, %.3f m from the holding point (%.3f m before)\n", k,
                out.goal.position[0], out.goal.position[1], out.goal.position[2], now, before);
    CHECK(now < before - 1.0);
  }
}

TEST(a_warm_solve_at_its_iteration_budget_applies_its_iterate_within_the_input_bounds) {
  const BudgetRun run = budget_run(1e3);
  const double h_d = uav_settings("uav", uav_ocp()).landing.h_d;
  const Vec3 holding_point{45.0, 0.0, h_d};
  CHECK(solved(run.steps[0].status) && run.steps[0].status.iterations > 1);  // the cold solve has no budget
  double before = distance(run.steps[0].goal.position, holding_point);
  for (std::size_t k = 1; k < run.steps.size(); ++k) {
    const VehicleStep& out = run.steps[k];
    const Status& s = out.status;
    CHECK(s.capped && s.iterations == 1 && s.return_status == Ipopt::Maximum_Iterations_Exceeded);
    CHECK(s.mode == Mode::Running && s.failures == 0);
    for (const std::vector<double>& u : s.predicted_inputs) CHECK(within_relaxed(u, run.config.bounds.u));
    CHECK(within(out.command.input, run.config.bounds.u));
    for (std::size_t i = 0; i < out.command.input.size(); ++i) {
      CHECK_NEAR(out.command.input[i], s.predicted_inputs[0][i], 1e-5);
    }
    // one iteration a period, each from the last: the goal keeps travelling to meet the peer's
    const double now = distance(out.goal.position, holding_point);
    std::printf("  step %zu: violation %.2e, goal %.3f m from the holding point (%.3f m before)\n", k,
                s.constraint_violation, now, before);
    CHECK(now < before);
    before = now;
  }
}

TEST(a_capped_iterate_further_from_feasible_than_max_violation_is_a_failed_solve) {
  const BudgetRun run = budget_run(0.0);
  const std::vector<std::vector<double>>& plan = run.steps[0].status.predicted_inputs;
  for (std::size_t k = 1; k < run.steps.size(); ++k) {
    const VehicleStep& out = run.steps[k];
    CHECK(out.status.capped && out.status.constraint_violation > 0.0);
    CHECK(out.status.mode == Mode::HoldPrevious && out.status.failures == static_cast<int>(k));
    for (std::size_t i = 0; i < out.command.input.size(); ++i) CHECK_NEAR(out.command.input[i], plan[k][i], 1e-6);
    CHECK(out.goal.position == run.steps[0].goal.position);  // the last success's goal stays in force
  }
}

TEST(usv_goal_moves_toward_a_fixed_uav_goal) {
  Usv usv;
  const Vec3 uav_goal{-30.0, 0.0, 1.0};  // the file's is at x = 35, ahead of the USV
  UsvState state = usv_start();
  VehicleStep out = usv.controller.step(state);
  const double before = std::fabs(out.goal.position[0] - uav_goal[0]);  // W_s pulls x only (y weight 0)
  CHECK(usv.controller.on_peer_goal(peer_goal(Sender::Uav, 1, uav_goal)));
  for (int k = 1; k <= 5; ++k) {
    state = usv_state(out.status.predicted_states[1], state.utime + kDtUs);
    out = usv.controller.step(state);
    CHECK(solved(out.status));
    const double now = std::fabs(out.goal.position[0] - uav_goal[0]);
    std::printf("  step %d: status %d, goal x %.3f, %.3f m from the multirotor goal (%.3f m before)\n", k, out.status.return_status, out.goal.position[0],
                now, before);
    CHECK(now < before - 1.0);
  }
}

TEST(usv_at_its_goal_off_the_axis_reports_landing_possible) {
  // World y = -3 is NED y = +3: a sign slip in (21) would put the USV 6 m off.
  Usv usv;
  UsvState state = usv_start();
  state.eta[0] = 20.0;
  state.eta[1] = 3.0;
  CHECK(usv.controller.on_peer_goal(peer_goal(Sender::Uav, 1, {20.0, -3.0, 1.0})));
  const VehicleStep out = usv.controller.step(state);
  CHECK(solved(out.status));
  CHECK_NEAR(out.goal.position[0], 20.0, 0.05);
  CHECK_NEAR(out.goal.position[1], -3.0, 0.05);
  CHECK(out.goal.landing_possible);
}

TEST(usv_with_its_heading_held_turns_both_propellers_alike) {
  // Propellers spinning unequally make a yaw moment; the OCP, holding r at 0,
  // answers with unequal commands to cancel it. The planar controller commands
  // one speed for both (their mean), which evens out the propellers instead.
  Usv usv;
  UsvState state = usv_start();
  state.propeller_speed = {60.0, 40.0};
  const VehicleStep out = usv.controller.step(state);
  CHECK(solved(out.status));
  CHECK(out.command.input.at(0) == out.command.input.at(1));
  CHECK(finite(out.command.input) && within(out.command.input, usv.config.bounds.u));
}

TEST(reduced_usv_state_is_x_y_psi_u_v_r_and_the_propellers) {
  UsvState s;
  s.eta = {1, 2, 3, 4, 5, 6};
  s.nu = {7, 8, 9, 10, 11, 12};
  s.propeller_speed = {13, 14};
  CHECK(UsvController::reduced_state(s) == (std::vector<double>{1, 2, 6, 7, 8, 12, 13, 14}));
}

TEST(peer_goals_from_itself_or_not_newer_are_rejected_and_counted) {
  Uav uav;
  CHECK(!uav.controller.on_peer_goal(peer_goal(Sender::Uav, 1, {20, 0, 0})));
  CHECK(uav.controller.on_peer_goal(peer_goal(Sender::Usv, 5, {20, 0, 0})));
  CHECK(!uav.controller.on_peer_goal(peer_goal(Sender::Usv, 5, {21, 0, 0})));
  CHECK(!uav.controller.on_peer_goal(peer_goal(Sender::Usv, 4, {21, 0, 0})));
  CHECK(uav.controller.on_peer_goal(peer_goal(Sender::Usv, 6, {21, 0, 0})));
  uav.controller.count_rejected(Rejection::malformed);  // as the node does for a message it could not decode
  MultirotorState state = uav_start();
  state.utime = 40000;
  const VehicleStep out = uav.controller.step(state);
  Rejections expected{};
  expected[static_cast<int>(Rejection::sender)] = 1;
  expected[static_cast<int>(Rejection::stale)] = 2;
  expected[static_cast<int>(Rejection::malformed)] = 1;
  CHECK(out.status.rejections == expected);
  CHECK_NEAR(out.status.peer_goal_age, 0.04, 1e-12);
}

// The pad 0.5 m ahead, 0.25 m right and 4 m below the body (level at uav_start: world [30.5, -0.25, 1]),
// in an image taken at `state`, published a latency (40 ms) later.
DeckDetection detection_at(const MultirotorState& state) {
  DeckDetection seen;
  seen.image_utime = state.utime;
  seen.utime = state.utime + 40000;
  seen.position = {0.5, -0.25, -4.0};
  seen.position_std = 0.05;
  seen.range = 4.04;
  return seen;
}

int rejected(const Status& s, Rejection why) { return s.rejections[static_cast<int>(why)]; }

TEST(the_multirotor_tracks_the_pad_its_camera_sees_through_its_state_at_the_image) {
  Uav uav{true};
  UavController& c = uav.controller;
  MultirotorState state = uav_start();  // level at [30, 0, 5]
  state.utime = 1000000;
  c.accept_state(state.utime, 0);
  CHECK(!c.step(state).status.deck_tracked);  // nothing seen yet
  const DeckDetection seen = detection_at(state);
  CHECK(c.on_deck_detection(seen));
  CHECK(!c.on_deck_detection(seen));  // the same again: stale
  DeckDetection ahead = seen;
  ahead.utime = state.utime + 3000000;  // beyond the lead after the clock: future
  CHECK(!c.on_deck_detection(ahead));
  DeckDetection before = seen;
  before.utime = seen.utime + 20000;
  before.image_utime = state.utime - 2000000;  // older than any state kept: not taken in, not counted
  CHECK(!c.on_deck_detection(before));
  state.utime += 20000;
  c.accept_state(state.utime, 20000);
  const Status status = c.step(state).status;
  CHECK(status.deck_tracked);
  const Vec3 expected{30.5, -0.25, 1.0};
  for (int i = 0; i < 3; ++i) CHECK_NEAR(status.deck_track_position[i], expected[i], 1e-9);
  // one detection carried 20 ms on: its std, the velocity's (camera.track_initial_speed) and the acceleration's
  const double v0 = uav.settings.deck_track.initial_speed_std, a = uav.settings.deck_track.acceleration_std;
  CHECK_NEAR(status.deck_track_std, std::sqrt(0.05 * 0.05 + std::pow(0.02 * v0, 2) + a * a * std::pow(0.02, 4) / 4),
             1e-12);
  CHECK_NEAR(status.deck_track_age, 0.02, 1e-9);
  CHECK(rejected(status, Rejection::stale) == 1 && rejected(status, Rejection::future) == 1);
}

TEST(a_multirotor_without_a_camera_takes_no_detection) {
  Uav uav;  // the paper's multirotor: camera.enabled false
  UavController& c = uav.controller;
  MultirotorState state = uav_start();
  state.utime = 1000000;
  c.accept_state(state.utime, 0);
  c.step(state);
  const DeckDetection seen = detection_at(state);
  CHECK(!c.on_deck_detection(seen));
  state.utime += 20000;
  c.accept_state(state.utime, 20000);
  CHECK(!c.step(state).status.deck_tracked);
}

TEST(a_detection_turns_into_the_world_with_the_body_s_attitude_at_the_image) {
  Uav uav{true};
  UavController& c = uav.controller;
  MultirotorState state = uav_start();
  state.utime = 1000000;
  state.quaternion = {std::cos(M_PI / 4), 0.0, 0.0, std::sin(M_PI / 4)};  // yawed 90 deg: body x is world y
  c.accept_state(state.utime, 0);
  c.step(state);
  const DeckDetection seen = detection_at(state);
  CHECK(c.on_deck_detection(seen));
  state.utime += 20000;
  c.accept_state(state.utime, 20000);
  const Status status = c.step(state).status;
  const Vec3 expected{30.25, 0.5, 1.0};  // ahead is world +y, right is world +x
  for (int i = 0; i < 3; ++i) CHECK_NEAR(status.deck_track_position[i], expected[i], 1e-9);
}

TEST(a_state_must_be_newer_than_the_last_and_at_most_the_lead_after_the_clock) {
  Uav uav;
  UavController& c = uav.controller;
  const int64_t w = 1000000000;                 // us, wall time on a steady clock
  CHECK(!c.accept_state(-1, w));                // before the run
  CHECK(c.accept_state(5000000, w));            // the first state: a controller joining mid-run
  CHECK(!c.accept_state(5000000, w));           // the same again
  CHECK(!c.accept_state(4980000, w));           // older
  CHECK(!c.accept_state(5000000 + bus::kMaxLeadUs + 1, w));  // beyond the lead
  CHECK(!c.accept_state(INT64_MAX, w));
  CHECK(c.accept_state(5000000 + bus::kMaxLeadUs, w));       // the rejected ones moved nothing
  // The clock runs on with the wall clock: after a 10 s stall (a paused process, states lost
  // meanwhile) the run's present is not the future. The old states still queued come first.
  const int64_t clock = 5000000 + bus::kMaxLeadUs;
  CHECK(c.accept_state(clock + 20000, w + 10000000));
  CHECK(c.accept_state(clock + 10000000 + bus::kMaxLeadUs, w + 10000000));
  CHECK(!c.accept_state(clock + 10000000 + 2 * bus::kMaxLeadUs + 1, w + 10000000));
  const Status s = c.ready_status(0);
  CHECK(rejected(s, Rejection::stale) == 3 && rejected(s, Rejection::future) == 3);
}

TEST(a_peer_goal_outside_the_area_is_rejected_in_the_components_of_the_receivers_goal) {
  Uav uav;  // its goal is x, y, z: the USV goal's z (the deck height) is checked too
  const BlockBounds& area = uav.config.bounds.goal;
  int64_t sequence = 1;
  for (int axis = 0; axis < 3; ++axis) {
    for (double outside : {area.lower[axis] - 1e-9, area.upper[axis] + 1e-9, 1e300}) {
      Vec3 p{20, 0, 0};
      p[axis] = outside;
      CHECK(!uav.controller.on_peer_goal(peer_goal(Sender::Usv, ++sequence, p)));
    }
  }
  CHECK(rejected(uav.controller.ready_status(0), Rejection::area) == 9);
  Vec3 corner{area.upper[0], area.lower[1], area.upper[2]};
  CHECK(uav.controller.on_peer_goal(peer_goal(Sender::Usv, ++sequence, corner)));  // the bounds are inside

  Usv usv;  // its goal is x, y: a multirotor goal's z is not its concern
  CHECK(usv.controller.on_peer_goal(peer_goal(Sender::Uav, 1, {20, 0, area.upper[2] + 1})));
  CHECK(!usv.controller.on_peer_goal(peer_goal(Sender::Uav, 2, {20, usv.config.bounds.goal.upper[1] + 1, 0})));
  CHECK(rejected(usv.controller.ready_status(0), Rejection::area) == 1);
}

TEST(a_peer_goal_older_than_the_last_or_ahead_of_the_clock_is_rejected) {
  Uav uav;
  auto at = [](int64_t utime, int64_t sequence, double x) {
    Goal g = peer_goal(Sender::Usv, sequence, {x, 0, 0});
    g.utime = utime;
    return g;
  };
  // before the first state the clock is 0
  CHECK(!uav.controller.on_peer_goal(at(bus::kMaxLeadUs + 1, 1, 20)));
  CHECK(uav.controller.on_peer_goal(at(bus::kMaxLeadUs, 1, 20)));
  CHECK(uav.controller.accept_state(3000000, 0));
  CHECK(uav.controller.on_peer_goal(at(3000000 + bus::kMaxLeadUs, 2, 21)));
  CHECK(!uav.controller.on_peer_goal(at(3000000 + bus::kMaxLeadUs + 1, 3, 22)));
  CHECK(!uav.controller.on_peer_goal(at(3000000, 9, 23)));  // a newer sequence does not make an older goal new
  CHECK(!uav.controller.on_peer_goal(at(INT64_MAX, 10, 23)));
  // A newer time does (a peer controller that restarted counts its goals from 1 again);
  // and the goal at INT64_MAX was not taken as the last one.
  CHECK(uav.controller.accept_state(3020000, 0));
  CHECK(uav.controller.on_peer_goal(at(3000000 + bus::kMaxLeadUs + 1, 1, 24)));
  const Status s = uav.controller.ready_status(0);
  CHECK(rejected(s, Rejection::future) == 3 && rejected(s, Rejection::stale) == 1);
}

TEST(a_controller_starting_mid_run_takes_its_goals_from_its_first_state) {
  // A restart at t = 5 s, 23 m short of the scenario's initial goal (x = 35 m)
  // and 13 m from the USV's (x = 20 m), before any peer goal has arrived.
  Uav uav;
  MultirotorState state = uav_start();
  state.utime = 5000000;
  state.position = {7.0, 0.0, 2.0};
  const VehicleStep out = uav.controller.step(state);
  CHECK(solved(out.status));
  CHECK(std::fabs(out.goal.position[0] - 7.0) < 0.5);

  Usv usv;
  UsvState boat = usv_start();
  boat.utime = 5000000;
  boat.eta[0] = 7.0;
  const VehicleStep usv_out = usv.controller.step(boat);
  CHECK(solved(usv_out.status));
  CHECK(std::fabs(usv_out.goal.position[0] - 7.0) < 0.5);
}

TEST(a_params_file_for_the_other_vehicle_is_rejected) {
  ParamsFile usv_file = params("usv");
  CHECK(contains(params_error([&] { read_uav_settings(usv_file, uav_ocp()); }), "vehicle"));
  ParamsFile uav_file = params("uav");
  CHECK(contains(params_error([&] { read_usv_settings(uav_file, usv_ocp()); }), "vehicle"));
}

TEST(a_params_file_with_an_unknown_key_is_rejected) {
  for (const std::string vehicle : {"uav", "usv"}) {
    ParamsFile file = with_line(vehicle, "landing.eps4 = 0.1");
    const std::string message = params_error([&] {
      if (vehicle == "uav") read_uav_settings(file, uav_ocp());
      else read_usv_settings(file, usv_ocp());
    });
    CHECK(contains(message, params_paths().at(vehicle)) && contains(message, "landing.eps4"));
  }
}

TEST(a_params_file_missing_a_key_is_rejected) {
  for (const auto& [vehicle, key] : {std::pair<std::string, std::string>{"uav", "landing.eps2"},
                                     {"usv", "deck_height"}, {"usv", "param.wave"}, {"uav", "bounds.u_upper"}}) {
    ParamsFile file = without_key(vehicle, key);
    const std::string message = params_error([&] {
      if (vehicle == "uav") read_uav_settings(file, uav_ocp());
      else read_usv_settings(file, usv_ocp());
    });
    CHECK(contains(message, params_paths().at(vehicle)) && contains(message, key));
  }
}

// Each row is read with its table's range and kind (python/landing/run/settings.py).
TEST(a_params_file_with_a_value_outside_its_row_is_rejected) {
  const std::vector<std::array<std::string, 3>> cases = {{"uav", "landing.goal_z_rate", "0.0"},
                                                         {"uav", "check_inertia", "2"},
                                                         {"uav", "param.dt", "0.0"},
                                                         {"usv", "strategy", "fastest"},
                                                         {"usv", "tilt.samples", "0"},
                                                         {"usv", "horizon_steps", "20.5"}};
  for (const auto& [vehicle, key, value] : cases) {
    ParamsFile file = ParamsFile::parse(params_text_without(vehicle, key) + key + " = " + value + "\n",
                                        params_paths().at(vehicle));
    const std::string message = params_error([&] {
      if (vehicle == "uav") read_uav_settings(file, uav_ocp());
      else read_usv_settings(file, usv_ocp());
    });
    CHECK(contains(message, params_paths().at(vehicle)) && contains(message, key));
  }
}

// A learned map of the OCP's size: one bump of f_W (height 1 m^2/s^2, 2 m wide) at (x, 0), the
// other support points with weight 0.
WaveMap bump_at(double x, int64_t utime) {
  const OcpProblem problem(usv_ocp());
  const int points = problem.param_block("map_weights").size;
  WaveMap m;
  m.utime = utime;
  m.support.assign(3 * points, 0.0);
  m.support[0] = x;
  m.weight.assign(points, 0.0);
  m.weight[0] = 1.0;
  m.hyper = {1.0, 2.0, 1e-3, 1.0, 5.0, 1.0};  // landing.wavemap.kernel.HYPER_NAMES
  const int windows = problem.param_block("field_weights").size;
  m.field_support.assign(2 * windows, 0.0);
  m.field_weight.assign(windows, 0.0);
  m.field_hyper = {1.0, 20.0};  // landing.wavemap.field.HYPER_NAMES
  m.field_factor.assign(windows * windows, 0.0);
  return m;
}

TEST(a_wave_map_of_another_size_not_newer_or_ahead_of_the_clock_is_rejected) {
  Usv usv{"usv_calm_learned"};
  UsvController& c = usv.controller;
  WaveMap fewer = bump_at(20.0, 0);
  fewer.weight.pop_back();
  fewer.support.resize(fewer.support.size() - 3);
  WaveMap more_hyper = bump_at(20.0, 0);
  more_hyper.hyper.push_back(1.0);
  CHECK(!c.on_wave_map(fewer));
  CHECK(!c.on_wave_map(more_hyper));
  CHECK(!c.on_wave_map(bump_at(20.0, bus::kMaxLeadUs + 1)));  // the clock is 0 before the first state
  CHECK(c.on_wave_map(bump_at(20.0, 500000)));
  CHECK(!c.on_wave_map(bump_at(21.0, 500000)));
  CHECK(!c.on_wave_map(bump_at(21.0, 400000)));
  CHECK(c.on_wave_map(bump_at(21.0, 600000)));
  const Status s = c.ready_status(0);
  CHECK(rejected(s, Rejection::field) == 2 && rejected(s, Rejection::future) == 1 && rejected(s, Rejection::stale) == 2);
}

TEST(the_learned_map_moves_the_calm_goal_off_rough_water_and_the_known_map_ignores_it) {
  const double x0 = [] {
    Usv blank{"usv_calm_learned"};  // no map yet: f_W = 0 everywhere
    return blank.controller.step(usv_start()).goal.position[0];
  }();
  // Rough water 1.5 m beyond that goal (on the bump's slope) pushes the goal back.
  Usv learned{"usv_calm_learned"};
  CHECK(learned.controller.on_wave_map(bump_at(x0 + 1.5, 0)));
  const VehicleStep moved = learned.controller.step(usv_start());
  CHECK(solved(moved.status));
  std::printf("  goal x without a map %.3f m, with a bump of f_W at %.3f m: %.3f m\n", x0, x0 + 1.5,
              moved.goal.position[0]);
  CHECK(moved.goal.position[0] < x0 - 0.5);

  Usv known{"usv_calm_known"}, known_with_map{"usv_calm_known"};
  CHECK(known_with_map.controller.on_wave_map(bump_at(x0 + 1.5, 0)));  // accepted, and not used
  CHECK(known.controller.step(usv_start()).goal.position == known_with_map.controller.step(usv_start()).goal.position);
}

TEST(the_calm_term_takes_the_wave_model_s_own_sample_group_else_the_wave_map_s) {
  const auto group = [](const std::string& params, WaveModel model) {
    UsvSettings settings = usv_settings(params, usv_ocp());
    settings.controller.wave_model = model;
    settings.controller.record_problems = true;
    UsvController usv(usv_ocp(), settings);
    return usv.step(usv_start()).problem.value().sample_group;
  };
  // the known map's period mean on the paper's wave: no group of its own, N_W + 1 samples of f_W at t
  CHECK(group("usv_calm_known", WaveModel::paper) == LANDING_USV_SAMPLE_GROUP_TILT_KNOWN);
  CHECK(group("usv_calm_known", WaveModel::sea) == LANDING_USV_SAMPLE_GROUP_TILT_KNOWN_SEA_PERIOD_MEAN);
  CHECK(group("usv_calm_learned", WaveModel::paper) == LANDING_USV_SAMPLE_GROUP_TILT_LEARNED_PERIOD_MEAN);
}

TEST(without_the_known_map_the_usv_sends_the_heave_fitted_to_its_measured_deck) {
  Usv learned{"usv_calm_learned"};  // learning.heave_window = 10 s
  UsvState s = usv_start();
  auto deck = [](double t) { return 0.03 - 0.4 * std::sin(0.8 * t + 0.3); };  // 3 cm of trim: left out
  Goal goal;
  for (int k = 0; k <= 80; ++k) {  // 8 s at the USV's 10 Hz: a whole period
    s.utime = k * 100000;
    s.deck_height = deck(k * 0.1);
    goal = learned.controller.step(s).goal;
  }
  CHECK_NEAR(goal.heave_amplitude, 0.4, 1e-6);
  CHECK_NEAR(goal.heave_frequency, 0.8, 1e-6);
  const Harmonic sent{goal.heave_amplitude, goal.heave_frequency, goal.heave_phase};
  for (double ahead : {0.0, 0.7, 2.0}) CHECK_NEAR(sent.height(ahead), deck(8.0 + ahead) - 0.03, 1e-5);
  // half a period seen: no harmonic to trust yet, the deck standing at its highest rise
  Usv fresh{"usv_calm_learned"};
  for (int k = 0; k <= 30; ++k) {
    s.utime = k * 100000;
    s.deck_height = deck(k * 0.1);
    goal = fresh.controller.step(s).goal;
  }
  CHECK(goal.heave_frequency == 0.0);
  double highest = 0.0;
  for (int k = 0; k <= 30; ++k) highest = std::max(highest, deck(k * 0.1));
  CHECK_NEAR(goal.heave_amplitude, highest, 1e-12);
  const Harmonic standing{goal.heave_amplitude, goal.heave_frequency, goal.heave_phase};
  CHECK_NEAR(standing.height(1.0), highest, 1e-12);
  CHECK(standing.rate(1.0) == 0.0);

  Usv known{"usv_calm_known"};  // the analytic wave where the USV is, whatever its deck does
  UsvState k = usv_start();
  k.utime = 1500000;
  k.eta[0] = 12.0;
  k.deck_height = 5.0;
  const Goal at_12 = known.controller.step(k).goal;
  CHECK_NEAR(at_12.heave_amplitude, 0.05 * 28.0, 1e-9);
  CHECK_NEAR(at_12.heave_frequency, M_PI / 5, 1e-12);
  // A_W = -(1/20)(x - 40) sin(pi/5 (t + 2x)) at x = 12 m, from t = 1.5 s on
  const Harmonic wave{at_12.heave_amplitude, at_12.heave_frequency, at_12.heave_phase};
  for (double ahead : {0.0, 1.3}) {
    CHECK_NEAR(wave.height(ahead), -0.05 * (12.0 - 40.0) * std::sin(M_PI / 5 * (1.5 + ahead + 24.0)), 1e-9);
  }
}

// A learned tilt field of the OCP's size whose one window at (0, 0) measured E[tilt^2] = e2 (rad^2), to
// a log std of 0.1 there (prior log E[tilt^2] 0, s = 1, l = 20 m), the other slots unused.
WaveMap field_measured(double e2, int64_t utime) {
  WaveMap m = bump_at(0.0, utime);
  m.weight.assign(m.weight.size(), 0.0);
  m.model = WaveMap::Model::field;
  m.field_weight[0] = std::log(e2);  // mu(0, 0) = prior + weight s^2 = log e2
  m.field_factor[0] = std::sqrt(1.0 - 0.01);  // sigma(0, 0)^2 = s^2 - (factor s^2)^2 = 0.01
  return m;
}

double field_kappa(const VehicleStep& step) {
  const OcpProblem problem(usv_ocp());
  return step.problem.value().p.at(problem.param_block(LANDING_USV_PARAM_FIELD_KAPPA).offset);
}

TEST(with_the_learned_field_the_usv_searches_then_commits_only_where_the_cautious_bound_is_below_the_limit) {
  // the multirotor's goal above the USV, which stands at its own goal's place: (21) holds there
  const Goal above = peer_goal(Sender::Uav, 1, {0.0, 0.0, 1.0});
  for (const auto& [e2, commits] : {std::pair{0.03, false}, std::pair{1e-3, true}}) {
    Usv usv{"usv_calm_field"};
    CHECK(usv.controller.on_peer_goal(above) && usv.controller.on_wave_map(field_measured(e2, 0)));
    UsvState s = usv_start();
    VehicleStep step;
    for (int k = 0; k <= 3; ++k) {
      s.utime = k * 100000;
      step = usv.controller.step(s);
      // committed in calm enough water: the cautious bound, kappa = learning.confidence; else the
      // search's, kappa = -learning.exploration
      CHECK_NEAR(field_kappa(step), commits ? usv.config.field.confidence : -usv.settings.field_exploration, 1e-12);
    }
    std::printf("  E[tilt^2] %.3f measured here (commit below %.4f): landing possible %d, goal %.2f %.2f\n", e2,
                usv.settings.landing.commit_tilt, step.goal.landing_possible, step.goal.position[0],
                step.goal.position[1]);
    CHECK(step.goal.landing_possible == commits);
  }
}

TEST(once_its_search_time_is_over_the_usv_commits_on_the_median_and_stays_on_water_it_measured) {
  const Goal above = peer_goal(Sender::Uav, 1, {0.0, 0.0, 1.0});
  Usv probe{"usv_calm_field"};
  const double limit = probe.settings.landing.commit_tilt;
  const int64_t over = static_cast<int64_t>(probe.settings.field_search_time * 1e6);
  // measured just under the limit: its cautious bound (sigma 0.1 here, kappa 2) is over it, its median not
  const double near_limit = 0.95 * limit;
  CHECK(near_limit * std::exp(2 * 0.1) > limit);
  for (const auto& [e2, utime, commits] : {std::tuple{near_limit, int64_t{0}, false}, std::tuple{near_limit, over, true},
                                           std::tuple{3 * limit, over, false}}) {
    Usv usv{"usv_calm_field"};
    CHECK(usv.controller.on_peer_goal(above) && usv.controller.on_wave_map(field_measured(e2, 0)));
    UsvState s = usv_start();
    VehicleStep step;
    for (int k = 0; k <= 3; ++k) {
      s.utime = utime + k * 100000;
      step = usv.controller.step(s);
    }
    const bool searching = utime < over;
    std::printf("  E[tilt^2] %.4f at %.1f s (limit %.4f): landing possible %d, kappa %.1f\n", e2, 1e-6 * utime, limit,
                step.goal.landing_possible, field_kappa(step));
    CHECK(step.goal.landing_possible == commits);
    // after the search the cautious bound, whether it commits or not: water it measured
    CHECK_NEAR(field_kappa(step), searching ? -usv.settings.field_exploration : usv.config.field.confidence, 1e-12);
  }
}

// On a sea the USV forecasts its deck's motion each step and its goal carries the roll and pitch of
// every send_stride-th point as far as the forecast is usable; Ride the Wave there has no tilt term.
TEST(on_a_sea_the_usv_sends_the_usable_part_of_its_deck_forecast_with_its_goal) {
  Usv ride{"usv_sea_ride"};
  CHECK(ride.settings.forecast.enabled);
  UsvState s = usv_start();
  VehicleStep step;
  for (int k = 0; k <= 400; ++k) {  // 40 s of a regular roll and pitch at the USV's 10 Hz
    const double t = k * 0.1;
    s.utime = k * 100000;
    s.deck_height = 0.2 * std::sin(1.8 * t);
    s.measured_attitude = {0.05 * std::sin(1.8 * t + 1.0), 0.04 * std::cos(1.8 * t)};
    s.nu = {0.0, 0.0, -0.36 * std::cos(1.8 * t), 0.09 * std::cos(1.8 * t + 1.0), -0.072 * std::sin(1.8 * t), 0.0};
    step = ride.controller.step(s);
    CHECK(step.deck_forecast.has_value());
  }
  CHECK(!step.status.tilt_active);
  const DeckMotionForecast& f = *step.deck_forecast;
  const int stride = ride.settings.forecast.send_stride;
  const Goal::TiltForecast& sent = step.goal.tilt_forecast;
  CHECK(f.usable >= stride);
  CHECK(sent.size() == std::min<std::size_t>(f.usable / stride, bus::kMaxTiltForecast));
  CHECK_NEAR(sent.step, stride * 0.1, 1e-12);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    CHECK(sent.roll[k] == f.mean[(k + 1) * stride - 1][DeckMotionForecast::kRoll]);
    CHECK(sent.pitch_std[k] == f.std[(k + 1) * stride - 1][DeckMotionForecast::kPitch]);
    // a second ahead it knows a regular roll to within a tenth of its amplitude
    const double ahead = 40.0 + (k + 1) * sent.step;
    if ((k + 1) * sent.step <= 1.0) CHECK_NEAR(sent.roll[k], 0.05 * std::sin(1.8 * ahead + 1.0), 0.005);
  }
  Usv paper{"usv"};  // the paper's wave: no forecast
  CHECK(!paper.controller.step(usv_start()).deck_forecast);
}

RUN_TESTS_WITH_PARAMS("uav", "usv", "usv_calm_known", "usv_calm_learned", "usv_calm_field", "usv_sea_ride")
