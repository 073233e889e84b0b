#include "controller_config.hpp"

namespace landing {
namespace {

BlockBounds read_bounds(ParamsFile& file, const std::string& block, int size) {
  BlockBounds b{file.numbers("bounds." + block + "_lower", size), file.numbers("bounds." + block + "_upper", size)};
  for (int i = 0; i < size; ++i) {
    if (!(b.lower[i] <= b.upper[i])) {
      file.fail("bounds." + block, "lower bound above upper bound at index " + std::to_string(i));
    }
  }
  return b;
}

}  // namespace

ControllerConfig read_controller_config(ParamsFile& file, const landing_ocp_descriptor& ocp) {
  ControllerConfig c;
  c.vehicle = file.text("vehicle");
  if (c.vehicle != ocp.vehicle) {
    file.fail("vehicle", "the file is for '" + c.vehicle + "', this controller is '" + ocp.vehicle + "'");
  }
  c.horizon_steps = file.integer("horizon_steps");
  if (c.horizon_steps < 1) file.fail("horizon_steps", "must be at least 1");
  c.control_period = file.number("control_period");
  if (!(c.control_period > 0)) file.fail("control_period", "must be positive");
  c.step_delay = file.number("step_delay");
  if (!(c.step_delay >= 0)) file.fail("step_delay", "must not be negative");
  c.initial_goal = file.numbers("initial_goal", ocp.ngoal);
  c.peer_initial_goal = file.numbers("peer_initial_goal", 3);
  c.input_guess = file.numbers("input_guess", ocp.nu);
  for (int i = 0; i < ocp.n_params; ++i) {
    const landing_ocp_param_block& block = ocp.params[i];
    if (block.live) continue;
    c.static_params.emplace_back(block.name, file.numbers(std::string("param.") + block.name, block.size));
  }
  for (const auto& [name, values] : c.static_params) {
    if (name == "dt") c.dt = values[0];
  }
  if (!(c.dt > 0)) file.fail("param.dt", "the prediction step must be positive");
  c.state_bounds = read_bounds(file, "x", ocp.nx);
  c.input_bounds = read_bounds(file, "u", ocp.nu);
  c.goal_bounds = read_bounds(file, "goal", ocp.ngoal);
  for (const auto& [name, text] : file.take_prefix("ipopt.")) c.ipopt[name] = parse_ipopt_option(text);
  c.record_problems = file.integer("record_problems") != 0;
  c.check_inertia = file.integer("check_inertia") != 0;
  const std::string map = file.text("wave_map");
  if (map == "known") {
    c.wave_map = WaveMapKind::known;
  } else if (map == "learned") {
    c.wave_map = WaveMapKind::learned;
  } else if (map == "none") {
    c.wave_map = WaveMapKind::none;
  } else {
    file.fail("wave_map", "unknown wave map '" + map + "' (known, learned, none)");
  }
  return c;
}

void apply_config(const ControllerConfig& config, OcpInstance& instance) {
  for (const auto& [name, values] : config.static_params) instance.set_param(name, values);
  instance.set_bounds(Block::state, config.state_bounds.lower, config.state_bounds.upper);
  instance.set_bounds(Block::input, config.input_bounds.lower, config.input_bounds.upper);
  instance.set_bounds(Block::goal, config.goal_bounds.lower, config.goal_bounds.upper);
}

}  // namespace landing
