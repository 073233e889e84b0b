// The landing conditions (21)-(23), the latch of UavLanding and its abort.
#include <cmath>
#include <optional>
#include <vector>

#include "check.hpp"
#include "landing_conditions.hpp"

using namespace landing;

namespace {

// The cooperative scenario's [landing] values, with a non-zero tilt weight so
// that the switch of tilt_weight() shows.
const UavSettings::Landing kConfig{/*h_d=*/1.0, /*touchdown_hold_height=*/0.0, /*eps2=*/0.1,
                               /*eps3=*/0.2, /*hold_time=*/1.5, /*lambda_m=*/50.0, /*clear_heave=*/true,
                               /*goal_z_rate=*/1.0, /*abort_deck_speed=*/0.15};
constexpr double kPeriod = 0.02;  // s, the multirotor's 50 Hz control period

// A USV goal on a deck 0.3 m up: the holding point is 1.3 m up.
const Vec3 kUsvGoal{20.0, -2.0, 0.3};

// The USV's goal message: it reports (21) or not, and no heave (calm water).
Goal usv_goal(bool possible, const Vec3& position = kUsvGoal, double heave = 0.0) {
  Goal g;
  g.sender = Sender::Usv;
  g.position = position;
  g.heave_amplitude = heave;
  g.landing_possible = possible;
  return g;
}
const Vec3 kHoldingPoint{20.0, -2.0, 1.3};

// What one update sees; by default (21)-(23) all hold.
struct Situation {
  bool usv_possible = true;
  Vec3 own_goal = kHoldingPoint;
  Vec3 position = kHoldingPoint;
};

// Updates once per control period over [from, to), stopping if it latches;
// returns the time of the first update that saw it active (or `to`).
double run(UavLanding& landing, double from, double to, const Situation& s = {}) {
  for (int k = 0;; ++k) {
    const double t = from + k * kPeriod;
    if (t >= to - 1e-12) return to;
    landing.update(t, usv_goal(s.usv_possible), s.own_goal, s.position);
    if (landing.active()) return t;
  }
}

// A situation in which exactly one of (21)-(23) fails.
std::vector<Situation> one_condition_broken() {
  Situation no_21, no_22, no_23;
  no_21.usv_possible = false;
  no_22.own_goal = {kHoldingPoint[0] + 0.11, kHoldingPoint[1], kHoldingPoint[2]};
  no_22.position = no_22.own_goal;  // (23) still holds
  no_23.position = {kHoldingPoint[0], kHoldingPoint[1], kHoldingPoint[2] - 0.21};
  return {no_21, no_22, no_23};
}

}  // namespace

TEST(latches_only_after_hold_time_of_continuous_conditions) {
  UavLanding landing(kConfig);
  CHECK(run(landing, 10.0, 11.5 - kPeriod / 2) == 11.5 - kPeriod / 2);  // every update up to 11.48 s
  CHECK(!landing.active());
  landing.update(11.5, usv_goal(true), kHoldingPoint, kHoldingPoint);
  CHECK(landing.active());
  CHECK_NEAR(landing.active_since(), 11.5, 1e-12);
}

TEST(a_break_in_any_condition_restarts_the_clock) {
  for (const Situation& broken : one_condition_broken()) {
    UavLanding landing(kConfig);
    run(landing, 0.0, 1.4);
    landing.update(1.4, usv_goal(broken.usv_possible), broken.own_goal, broken.position);
    CHECK(!landing.active());
    // Held again from 1.42 s: not latched at 2.90 s (old clock: 1.5 s after 0),
    // latched at 2.92 s (1.5 s after the restart).
    CHECK_NEAR(run(landing, 1.42, 4.0), 2.92, 1e-9);
  }
}

TEST(no_condition_alone_is_enough) {
  for (const Situation& broken : one_condition_broken()) {
    UavLanding landing(kConfig);
    CHECK(run(landing, 0.0, 5.0, broken) == 5.0);
    CHECK(!landing.active());
  }
}

TEST(once_latched_stays_latched_until_aborted) {
  UavLanding landing(kConfig);
  const double since = run(landing, 0.0, 5.0);
  CHECK(landing.active());
  for (const Situation& broken : one_condition_broken()) {
    landing.update(since + 1.0, usv_goal(broken.usv_possible), broken.own_goal, broken.position);
    CHECK(landing.active());
  }
  // Holding again for another hold_time does not latch anew.
  for (int k = 1; k <= 100; ++k) {
    landing.update(since + 1.0 + k * kPeriod, usv_goal(true), kHoldingPoint, kHoldingPoint);
  }
  CHECK(landing.active());
  CHECK(landing.active_since() == since);
  CHECK(landing.attempts() == 1 && landing.aborts() == 0);
}

TEST(an_abort_waits_for_the_conditions_to_hold_anew_and_counts_the_next_attempt) {
  UavLanding landing(kConfig);
  const double first = run(landing, 0.0, 5.0);
  landing.abort(bus::AbortReason::deck_speed);
  CHECK(!landing.active() && landing.attempts() == 1 && landing.aborts() == 1);
  CHECK(landing.hold_height(usv_goal(true)) == kConfig.h_d);  // back to waiting above the deck
  CHECK(landing.tilt_weight() == 0.0);
  // (21)-(23) held before the abort count for nothing: hold_time from the next update
  CHECK_NEAR(run(landing, first + kPeriod, 10.0), first + kPeriod + kConfig.hold_time, 1e-9);
  CHECK(landing.attempts() == 2 && landing.aborts() == 1);
  landing.abort(bus::AbortReason::deck_speed);
  landing.abort(bus::AbortReason::deck_speed);  // no landing under way: nothing to give up
  CHECK(landing.aborts() == 2);
}

TEST(the_planned_contact_is_the_first_predicted_state_on_or_below_the_deck) {
  const Harmonic heave{0.5, 1.0, 0.0};  // the deck 0.5 sin(s) m about still water at z = 0.2 m
  const double dt = 0.1;
  auto plan = [&](double above) {  // heights `above` the deck at k = 0..20, crossing it at k = 10
    std::vector<std::vector<double>> states;
    for (int k = 0; k <= 20; ++k) states.push_back({0, 0, 0.2 + heave.height(k * dt) + above * (10 - k) / 10});
    return states;
  };
  const std::optional<double> speed = planned_contact_deck_speed(plan(0.3), 2, dt, 0.2, heave);
  CHECK(speed.has_value());
  CHECK_NEAR(*speed, 0.5 * std::cos(1.0), 1e-12);  // at k = 10, s = 1 s
  std::vector<std::vector<double>> above = plan(0.3);
  for (auto& row : above) row[2] += 0.31;
  CHECK(!planned_contact_deck_speed(above, 2, dt, 0.2, heave).has_value());
  std::vector<std::vector<double>> measured_below = plan(0.3);
  measured_below[0][2] = -5.0;  // x_0 is the measured state, not the plan
  CHECK_NEAR(*planned_contact_deck_speed(measured_below, 2, dt, 0.2, heave), 0.5 * std::cos(1.0), 1e-12);
}

TEST(each_condition_holds_up_to_its_own_tolerance) {
  Situation edge;  // (22) 0.09 m < eps2, (23) 0.19 m < eps3 (but > eps2)
  edge.own_goal = {kHoldingPoint[0] + 0.09, kHoldingPoint[1], kHoldingPoint[2]};
  edge.position = {edge.own_goal[0], edge.own_goal[1], edge.own_goal[2] - 0.19};
  UavLanding landing(kConfig);
  CHECK_NEAR(run(landing, 0.0, 5.0, edge), 1.5, 1e-9);
}

TEST(hold_height_and_tilt_weight_switch_at_the_latch) {
  UavLanding landing(kConfig);
  CHECK(landing.hold_height(usv_goal(true)) == kConfig.h_d);
  CHECK(landing.tilt_weight() == 0.0);
  run(landing, 0.0, 5.0);
  CHECK(landing.active());
  CHECK(landing.hold_height(usv_goal(true)) == kConfig.touchdown_hold_height);
  CHECK(landing.tilt_weight() == kConfig.lambda_m);
}

// Ride the Wave on a sea: latched, it waits above the crest; committed, it descends; a forecast
// that turns against the contact sends it back to the wait, counted, and still latched.
TEST(with_forecast_timing_the_latch_waits_above_the_crest_until_the_commit) {
  UavSettings::Landing config = kConfig;
  config.forecast_timing = true;
  config.wait_height = 0.15;
  UavLanding landing(config);
  run(landing, 0.0, 5.0);
  const Goal heaving = usv_goal(true, kUsvGoal, 0.4);
  CHECK(landing.active() && landing.waiting() && !landing.descending());
  CHECK(std::fabs(landing.hold_height(heaving) - (0.15 + 0.4)) < 1e-12);  // wait_height above the crest
  CHECK(landing.tilt_weight() == 0.0);
  landing.commit();
  CHECK(landing.descending());
  CHECK(std::fabs(landing.hold_height(heaving) - (config.touchdown_hold_height - 0.4)) < 1e-12);
  CHECK(landing.tilt_weight() == config.lambda_m);
  landing.abort(bus::AbortReason::tilt_forecast);
  CHECK(landing.waiting() && landing.attempts() == 1);
  CHECK(landing.abort_counts()[static_cast<int>(bus::AbortReason::tilt_forecast)] == 1);
  landing.abort(bus::AbortReason::tilt_forecast);  // not descending: nothing to stop
  CHECK(landing.aborts() == 1);
  landing.abort(bus::AbortReason::failsafe);  // unlatched, as without forecast timing
  CHECK(!landing.active() && !landing.waiting());
}

TEST(condition_22_is_measured_from_h_d_above_the_usv_goal) {
  // The multirotor goal on the USV goal itself is h_d away from the holding point.
  Situation on_the_usv_goal;
  on_the_usv_goal.own_goal = kUsvGoal;
  on_the_usv_goal.position = kUsvGoal;
  UavLanding on_deck(kConfig);
  CHECK(run(on_deck, 0.0, 5.0, on_the_usv_goal) == 5.0);

  // Within eps2 of the holding point in any direction, including the deck height.
  for (const Vec3 offset : {Vec3{0.09, 0, 0}, Vec3{0, -0.09, 0}, Vec3{0, 0, 0.09}}) {
    Situation near;
    near.own_goal = {kHoldingPoint[0] + offset[0], kHoldingPoint[1] + offset[1], kHoldingPoint[2] + offset[2]};
    near.position = near.own_goal;
    UavLanding landing(kConfig);
    CHECK(run(landing, 0.0, 5.0, near) < 5.0);
  }
  Situation above_calm_water;  // h_d above a goal at z = 0 instead of the deck's 0.3 m
  above_calm_water.own_goal = {kUsvGoal[0], kUsvGoal[1], kConfig.h_d};
  above_calm_water.position = above_calm_water.own_goal;
  UavLanding landing(kConfig);
  CHECK(run(landing, 0.0, 5.0, above_calm_water) == 5.0);
}

TEST(with_clear_heave_the_holding_point_rises_by_the_heave_at_the_usv_goal) {
  const Goal heaving = usv_goal(true, kUsvGoal, 0.5);
  UavLanding clearing(kConfig);
  CHECK_NEAR(clearing.hold_height(heaving), kConfig.h_d + 0.5, 1e-12);
  const Vec3 raised{kHoldingPoint[0], kHoldingPoint[1], kHoldingPoint[2] + 0.5};
  for (int k = 0; k <= 75; ++k) clearing.update(k * kPeriod, heaving, kHoldingPoint, kHoldingPoint);
  CHECK(!clearing.active());  // h_d above still water is 0.5 m below where (15) now holds it
  for (int k = 0; k <= 75; ++k) clearing.update(2.0 + k * kPeriod, heaving, raised, raised);
  CHECK(clearing.active());
  // landing, the goal heads for the deck's trough and (17) lets it go there
  CHECK_NEAR(clearing.hold_height(heaving), kConfig.touchdown_hold_height - 0.5, 1e-12);
  CHECK_NEAR(clearing.goal_floor(heaving), 0.5, 1e-12);

  UavSettings::Landing literal = kConfig;
  literal.clear_heave = false;  // the paper's holding point, h_d above the still-water goal
  UavLanding paper(literal);
  CHECK(paper.hold_height(heaving) == kConfig.h_d);
  CHECK(paper.goal_floor(heaving) == 0.0);
}

TEST(the_goal_floor_stays_at_the_trough_after_an_abort) {
  const Goal heaving = usv_goal(true, kUsvGoal, 0.5);
  UavLanding clearing(kConfig);
  run(clearing, 0.0, 5.0);
  clearing.abort(bus::AbortReason::deck_speed);
  CHECK(!clearing.active());
  CHECK_NEAR(clearing.goal_floor(heaving), 0.5, 1e-12);  // it may be climbing back from below still water
}

TEST(condition_21_uses_the_horizontal_distance_up_to_eps1) {
  CHECK(usv_landing_possible(20.06, -1.93, 20.0, -2.0, 0.1));  // 0.092 m away
  CHECK(!usv_landing_possible(20.0, -2.11, 20.0, -2.0, 0.1));
  CHECK(!usv_landing_possible(19.89, -2.0, 20.0, -2.0, 0.1));
}

RUN_TESTS()
