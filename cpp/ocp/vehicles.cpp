#include "vehicles.hpp"

#include <stdexcept>

#include "landing_ocp_vehicles.h"

namespace landing {

const std::vector<std::string>& vehicle_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto descriptor : landing_ocp_vehicle_descriptors) v.push_back(descriptor()->vehicle);
    return v;
  }();
  return names;
}

const landing_ocp_descriptor& ocp_descriptor(const std::string& vehicle) {
  for (const auto descriptor : landing_ocp_vehicle_descriptors) {
    if (vehicle == descriptor()->vehicle) return *descriptor();
  }
  throw std::invalid_argument("unknown vehicle '" + vehicle + "'");
}

}  // namespace landing
