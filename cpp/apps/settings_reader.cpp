#include "settings_reader.hpp"

#include <sstream>
#include <stdexcept>

#include "landing_ocp_names.h"

namespace landing {

void SettingsReader::check(const std::string& key, double value, Range range) const {
  const bool above = range.lo_open ? value > range.lo : value >= range.lo;
  if (above && value <= range.hi) return;
  std::ostringstream what;
  what.precision(17);
  what << value << " lies outside " << (range.lo_open ? "(" : "[") << range.lo << ", " << range.hi << "]";
  file_.fail(key, what.str());
}

double SettingsReader::number(const std::string& key, Range range) {
  const double v = file_.number(key);
  check(key, v, range);
  return v;
}

int SettingsReader::integer(const std::string& key, Range range) {
  const int v = file_.integer(key);
  check(key, v, range);
  return v;
}

bool SettingsReader::flag(const std::string& key) {
  const int v = file_.integer(key);
  if (v != 0 && v != 1) file_.fail(key, "expected 0 or 1");
  return v == 1;
}

std::string SettingsReader::vehicle(const std::string& key) {
  const std::string v = file_.text(key);
  if (v != ocp_.vehicle) file_.fail(key, "the file is for '" + v + "', this controller is '" + ocp_.vehicle + "'");
  return v;
}

std::string SettingsReader::text(const std::string& key) { return file_.text(key); }

std::vector<double> SettingsReader::numbers(const std::string& key, int size, Range range) {
  std::vector<double> v = file_.numbers(key, size);
  for (double x : v) check(key, x, range);
  return v;
}

BlockBounds SettingsReader::bounds(const std::string& key, int size) {
  BlockBounds b{file_.numbers(key + "_lower", size), file_.numbers(key + "_upper", size)};
  for (int i = 0; i < size; ++i) {
    if (!(b.lower[i] <= b.upper[i])) file_.fail(key, "lower bound above upper bound at index " + std::to_string(i));
  }
  return b;
}

StaticParams SettingsReader::params(const std::string& prefix) {
  StaticParams params;
  for (int i = 0; i < ocp_.n_params; ++i) {
    const landing_ocp_param_block& block = ocp_.params[i];
    if (!block.live) params.emplace_back(block.name, file_.numbers(prefix + "." + block.name, block.size));
  }
  if (!(static_param(params, LANDING_OCP_PARAM_DT)[0] > 0)) {
    file_.fail(prefix + "." + LANDING_OCP_PARAM_DT, "the prediction step must be positive");
  }
  return params;
}

IpoptOptions SettingsReader::options(const std::string& prefix) {
  IpoptOptions options;
  for (const auto& [name, text] : file_.take_prefix(prefix + ".")) options[name] = parse_ipopt_option(text);
  return options;
}

const std::vector<double>& static_param(const StaticParams& params, const std::string& name) {
  for (const auto& [block, values] : params) {
    if (block == name) return values;
  }
  throw std::out_of_range("no static parameter block '" + name + "'");
}

}  // namespace landing
