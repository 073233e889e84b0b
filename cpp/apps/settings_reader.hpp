// The row readers of a controller's settings. The reader itself,
// `read_<vehicle>_settings` in landing/controller_settings.hpp, is generated
// from the tables of python/landing/run/settings.py: it calls one of these per
// row, with the row's size and range.
#pragma once

#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "ipopt_options.hpp"
#include "ocp_descriptor.h"
#include "params_file.hpp"

namespace landing {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

// lo <= v <= hi (lo < v if lo_open).
struct Range {
  double lo, hi;
  bool lo_open;
};

struct BlockBounds {
  std::vector<double> lower, upper;
};

// The OCP's static parameter blocks by name, in the descriptor's order.
using StaticParams = std::vector<std::pair<std::string, std::vector<double>>>;

class SettingsReader {
 public:
  SettingsReader(ParamsFile& file, const landing_ocp_descriptor& ocp) : file_(file), ocp_(ocp) {}

  const landing_ocp_descriptor& ocp() const { return ocp_; }

  double number(const std::string& key, Range range);
  int integer(const std::string& key, Range range);
  bool flag(const std::string& key);  // 0 or 1
  // The file's vehicle, which must be the OCP's.
  std::string vehicle(const std::string& key);
  std::string text(const std::string& key);
  std::vector<double> numbers(const std::string& key, int size, Range range);
  // `<key>_lower` and `<key>_upper`, lower <= upper.
  BlockBounds bounds(const std::string& key, int size);
  // `<prefix>.<block>` for every static block of the OCP; its prediction step `dt` must be positive.
  StaticParams params(const std::string& prefix);
  // Every `<prefix>.<name>` line, as Ipopt options.
  IpoptOptions options(const std::string& prefix);

  template <class Enum>
  Enum choice(const std::string& key, std::initializer_list<std::pair<const char*, Enum>> choices) {
    const std::string name = file_.text(key);
    std::string names;
    for (const auto& [text, value] : choices) {
      if (name == text) return value;
      names += (names.empty() ? "" : ", ") + std::string(text);
    }
    file_.fail(key, "unknown value '" + name + "' (" + names + ")");
  }

 private:
  void check(const std::string& key, double value, Range range) const;

  ParamsFile& file_;
  const landing_ocp_descriptor& ocp_;
};

// The values of the static block `name` (std::out_of_range if there is none).
const std::vector<double>& static_param(const StaticParams& params, const std::string& name);

}  // namespace landing
