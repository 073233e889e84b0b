// MpcController's failure policy, through the real controllers: a failed solve
// replays the last successful plan for up to kMaxHeldSolves solves, then the
// OCP's failsafe law (python/landing/models/failsafe.py); nothing else reaches
// the actuators.
#include <string>
#include <vector>

#include "IpReturnCodes.hpp"
#include "controller_fixtures.hpp"
#include "uav_controller.hpp"
#include "usv_controller.hpp"
#include "vehicles.hpp"

using namespace landing;
using namespace landing::test;

namespace {

constexpr int64_t kDtUs = 100000;  // us, the prediction step (param.dt) of both vehicles

const landing_ocp_descriptor& uav_ocp() { return ocp_descriptor("uav"); }
const landing_ocp_descriptor& usv_ocp() { return ocp_descriptor("usv"); }

bool success(const Status& s) {
  return s.return_status == Ipopt::Solve_Succeeded || s.return_status == Ipopt::Solved_To_Acceptable_Level;
}

// No plan survives from 30 m/s: the speed bound (10 m/s) holds from x_1 on and
// one step changes the speed by at most (20 + g) dt ~ 3 m/s.
MultirotorState too_fast(int64_t utime) {
  MultirotorState s = uav_start();
  s.utime = utime;
  s.velocity = {30.0, 0.0, 0.0};
  return s;
}

// One success at t = 0, kMaxHeldSolves + 2 failures at the midpoints of the
// plan's stages (so the stage to replay is unambiguous), one success, one failure.
struct FailureRun {
  ControllerSettings config;
  std::vector<std::vector<double>> plan;  // the inputs of the first (successful) solve
  std::vector<VehicleStep> steps;
};

const FailureRun& failure_run() {
  static const FailureRun run = [] {
    FailureRun r;
    const UavSettings settings = uav_settings("uav", uav_ocp());
    r.config = settings.controller;
    UavController uav(uav_ocp(), settings);
    r.steps.push_back(uav.step(uav_start()));
    r.plan = r.steps[0].status.predicted_inputs;
    int64_t utime = kDtUs / 2;
    for (int j = 0; j < kMaxHeldSolves + 2; ++j, utime += kDtUs) r.steps.push_back(uav.step(too_fast(utime)));
    MultirotorState calm = uav_start();
    calm.utime = utime;
    r.steps.push_back(uav.step(calm));
    r.steps.push_back(uav.step(too_fast(utime + kDtUs / 2)));
    return r;
  }();
  return run;
}

}  // namespace

TEST(every_solve_failing_from_the_start_gives_the_failsafe_input) {
  const std::vector<std::pair<std::string, const landing_ocp_descriptor*>> vehicles = {{"uav", &uav_ocp()},
                                                                                       {"usv", &usv_ocp()}};
  for (const auto& [vehicle, ocp] : vehicles) {
    const std::string name = vehicle + "_max_iter_1";
    const ControllerSettings cfg =
        vehicle == "uav" ? uav_settings(name, *ocp).controller : usv_settings(name, *ocp).controller;
    CHECK(cfg.ipopt.at("max_iter") == IpoptOption(1));
    std::vector<VehicleStep> steps;
    if (vehicle == "uav") {
      UavController uav(*ocp, uav_settings(name, *ocp));
      for (int k = 0; k < kMaxHeldSolves + 3; ++k) {
        MultirotorState s = uav_start();
        s.utime = k * 20000;
        steps.push_back(uav.step(s));
      }
    } else {
      UsvController usv(*ocp, usv_settings(name, *ocp));
      for (int k = 0; k < kMaxHeldSolves + 3; ++k) {
        UsvState s = usv_start();
        s.utime = k * kDtUs;
        steps.push_back(usv.step(s));
      }
    }
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const Status& s = steps[k].status;
      CHECK(s.return_status == Ipopt::Maximum_Iterations_Exceeded);
      CHECK(s.iterations == 1);
      CHECK(s.mode == Mode::Failsafe);  // no plan yet to replay
      CHECK(s.failures == static_cast<int>(k) + 1);
      CHECK(steps[k].command.input == cfg.input_guess);
      CHECK(finite(steps[k].command.input) && within(steps[k].command.input, cfg.bounds.u));
    }
    // Before any success the goal sent is the initial one.
    CHECK(steps.back().goal.position[0] == cfg.initial_goal[0] && steps.back().goal.position[1] == cfg.initial_goal[1]);
  }
}

TEST(failures_after_a_success_replay_the_plan_then_fail_safe) {
  const FailureRun& run = failure_run();
  const std::vector<VehicleStep>& steps = run.steps;
  CHECK(steps[0].status.mode == Mode::Running && success(steps[0].status));
  for (int j = 0; j < kMaxHeldSolves + 2; ++j) {
    const VehicleStep& out = steps[1 + j];
    CHECK(!success(out.status));
    CHECK(out.status.failures == j + 1);
    CHECK(out.goal.position == steps[0].goal.position);  // the goal of the last success stays in force
    if (j < kMaxHeldSolves) {
      CHECK(out.status.mode == Mode::HoldPrevious);
      for (std::size_t i = 0; i < out.command.input.size(); ++i) CHECK_NEAR(out.command.input[i], run.plan[j][i], 1e-6);
    } else {
      // the failsafe law: hold where the failsafe began, so brake the 30 m/s towards +x
      CHECK(out.status.mode == Mode::Failsafe);
      CHECK(finite(out.command.input) && within(out.command.input, run.config.bounds.u));
      CHECK(out.command.input[2] < 0.0);  // pitch rate: tilt the thrust towards -x
    }
  }
  // A success ends the failsafe and restarts the count of held solves.
  const VehicleStep& recovered = steps[kMaxHeldSolves + 3];
  CHECK(recovered.status.mode == Mode::Running && success(recovered.status));
  CHECK(recovered.status.failures == kMaxHeldSolves + 2);
  const VehicleStep& held_again = steps.back();  // half a stage after the recovery
  CHECK(held_again.status.mode == Mode::HoldPrevious);
  CHECK(held_again.status.failures == kMaxHeldSolves + 3);
  const std::vector<double>& new_plan_u0 = recovered.status.predicted_inputs[0];
  for (std::size_t i = 0; i < new_plan_u0.size(); ++i) CHECK_NEAR(held_again.command.input[i], new_plan_u0[i], 1e-6);
}

TEST(every_command_is_finite_and_within_the_input_bounds) {
  const FailureRun& run = failure_run();
  for (std::size_t k = 0; k < run.steps.size(); ++k) {
    const VehicleStep& out = run.steps[k];
    const bool ok = finite(out.command.input) && within(out.command.input, run.config.bounds.u);
    if (!ok) std::printf("  step %zu, mode %d\n", k, static_cast<int>(out.status.mode));
    CHECK(ok);
  }
}

// solver = sqp_rti: the real-time iterations start from the cold guess; a QP that has no solution
// (from 30 m/s) fails the step, the plan is replayed, and Ipopt's cold solve gives the next plan.
TEST(a_real_time_iteration_whose_qp_has_no_solution_is_a_failed_solve) {
  const UavSettings settings = uav_settings("uav_rti", uav_ocp());
  CHECK(settings.controller.solver == Solver::sqp_rti);
  UavController uav(uav_ocp(), settings);
  const VehicleStep first = uav.step(uav_start());
  CHECK(first.status.solver == StepSolver::sqp_rti && first.status.outcome == Outcome::solved);
  MultirotorState next = uav_start();
  next.utime = kDtUs / 5;
  const VehicleStep rti = uav.step(next);
  CHECK(rti.status.solver == StepSolver::sqp_rti && rti.status.outcome == Outcome::solved);
  CHECK(rti.status.mode == Mode::Running && rti.status.iterations > 0 && rti.status.preparation_time_us > 0);
  const std::vector<std::vector<double>> plan = rti.status.predicted_inputs;
  const VehicleStep failed = uav.step(too_fast(kDtUs / 5 + kDtUs / 2));  // half a stage after the RTI step
  CHECK(failed.status.solver == StepSolver::sqp_rti && failed.status.outcome == Outcome::failed);
  CHECK(failed.status.mode == Mode::HoldPrevious && failed.status.failures == 1);
  for (std::size_t i = 0; i < failed.command.input.size(); ++i) CHECK_NEAR(failed.command.input[i], plan[0][i], 1e-6);
  MultirotorState again = uav_start();
  again.utime = kDtUs;
  CHECK(uav.step(again).status.solver == StepSolver::ipopt);  // the next plan is Ipopt's
}

RUN_TESTS_WITH_PARAMS("uav", "uav_max_iter_1", "usv_max_iter_1", "uav_rti")
