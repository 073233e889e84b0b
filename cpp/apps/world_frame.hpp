// The world frame (x north, y west, z up) and the USV's NED state (x north,
// y east; Fossen's): horizontal positions differ in the sign of y
// (landing.models.otter.world_xy).
#pragma once

namespace landing {

struct WorldXy {
  double x = 0.0;  // m, north
  double y = 0.0;  // m, west
};

inline WorldXy world_xy(double north, double east) { return {north, -east}; }

}  // namespace landing
