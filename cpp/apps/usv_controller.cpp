#include "usv_controller.hpp"

namespace landing {

UsvController::UsvController(const landing_ocp_descriptor& ocp, ParamsFile& file)
    : mpc_(ocp, read_controller_config(file, ocp), Sender::Usv),
      deck_height_(file.number("deck_height")),
      eps1_(file.number("landing.eps1")),
      strategy_(file.text("strategy")) {
  if (strategy_ != "cooperative") throw ParamsError("strategy: unknown strategy '" + strategy_ + "'");
  file.finish();
  mpc_.instance().set_samples({}, {});
}

std::vector<double> UsvController::reduced_state(const UsvState& s) {
  return {s.eta[0], s.eta[1], s.eta[5], s.nu[0], s.nu[1], s.nu[5], s.propeller_speed[0], s.propeller_speed[1]};
}

VehicleStep UsvController::step(const UsvState& state) {
  const Vec3& peer = mpc_.peer_goal();
  mpc_.instance().set_param("peer_goal", {peer[0], peer[1], peer[2]});
  StepOutcome out = mpc_.step(state.utime, reduced_state(state));

  VehicleStep step;
  step.command = out.command;
  step.goal.utime = state.utime;
  step.goal.sender = Sender::Usv;
  step.goal.sequence = mpc_.next_goal_sequence();
  // The USV cannot choose its height: its goal's z is its deck's still-water height.
  step.goal.position = {out.goal.at(0), out.goal.at(1), deck_height_};
  // (21) with the USV's world position (NED y points the other way).
  step.goal.landing_possible = usv_landing_possible(state.eta[0], -state.eta[1], out.goal[0], out.goal[1], eps1_);
  step.status = out.status;
  return step;
}

}  // namespace landing
