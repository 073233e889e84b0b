// What the controller tests share: the params files named on their command
// line (add_test passes the files landing.run.controller_params wrote into the
// build tree), the cooperative scenario's start, and checks on commands.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "check.hpp"
#include "landing/controller_settings.hpp"
#include "params_file.hpp"
#include "plain_types.hpp"

namespace landing::test {

inline std::map<std::string, std::string>& params_paths() {
  static std::map<std::string, std::string> paths;
  return paths;
}

inline ParamsFile params(const std::string& name) { return ParamsFile::read(params_paths().at(name)); }

inline std::string params_text(const std::string& name) {
  std::ifstream in(params_paths().at(name));
  if (!in) throw std::runtime_error(params_paths().at(name) + ": cannot be opened");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The settings of the controller whose params file is `name`.
inline UavSettings uav_settings(const std::string& name, const landing_ocp_descriptor& ocp) {
  ParamsFile file = params(name);
  return read_uav_settings(file, ocp);
}

inline UsvSettings usv_settings(const std::string& name, const landing_ocp_descriptor& ocp) {
  ParamsFile file = params(name);
  return read_usv_settings(file, ocp);
}

// main(): argv[1..] are the params files called `names`, in that order.
inline int run_with_params(int argc, char** argv, const std::vector<std::string>& names) {
  if (argc != static_cast<int>(names.size()) + 1) {
    std::fprintf(stderr, "usage: %s", argv[0]);
    for (const std::string& n : names) std::fprintf(stderr, " %s.params", n.c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }
  for (std::size_t i = 0; i < names.size(); ++i) params_paths()[names[i]] = argv[i + 1];
  return run_all();
}

// cooperative.toml: the multirotor hovers at [30, 0, 5] (level), the USV
// rests at the origin heading north.
inline MultirotorState uav_start() {
  MultirotorState s;
  s.position = {30.0, 0.0, 5.0};
  return s;
}

inline UsvState usv_start() { return UsvState{}; }

inline bool finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// Within the bounds exactly: what reaches the actuators must not exceed them.
inline bool within(const std::vector<double>& u, const BlockBounds& bounds) {
  if (u.size() != bounds.lower.size()) return false;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (!(bounds.lower[i] <= u[i] && u[i] <= bounds.upper[i])) {
      std::printf("  input %zu = %.17g outside [%.17g, %.17g]\n", i, u[i], bounds.lower[i], bounds.upper[i]);
      return false;
    }
  }
  return true;
}

}  // namespace landing::test

#define RUN_TESTS_WITH_PARAMS(...) \
  int main(int argc, char** argv) { return landing::test::run_with_params(argc, argv, {__VA_ARGS__}); }
