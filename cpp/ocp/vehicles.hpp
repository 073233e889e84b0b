// The OCP descriptors of every vehicle, by name (for tools and tests; a
// controller links only its own ocp_<vehicle> and calls <vehicle>_ocp_descriptor()).
#pragma once

#include <string>
#include <vector>

#include "ocp_descriptor.h"

namespace landing {

const std::vector<std::string>& vehicle_names();
// Throws std::invalid_argument for an unknown vehicle.
const landing_ocp_descriptor& ocp_descriptor(const std::string& vehicle);

}  // namespace landing
