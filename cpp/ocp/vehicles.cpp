#include "vehicles.hpp"

#include <stdexcept>

#include "uav_ocp.h"
#include "usv_ocp.h"

namespace landing {

namespace {

const landing_ocp_descriptor* const kDescriptors[] = {uav_ocp_descriptor(), usv_ocp_descriptor()};

}  // namespace

const std::vector<std::string>& vehicle_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const landing_ocp_descriptor* d : kDescriptors) v.push_back(d->vehicle);
    return v;
  }();
  return names;
}

const landing_ocp_descriptor& ocp_descriptor(const std::string& vehicle) {
  for (const landing_ocp_descriptor* d : kDescriptors) {
    if (vehicle == d->vehicle) return *d;
  }
  throw std::invalid_argument("unknown vehicle '" + vehicle + "'");
}

}  // namespace landing
