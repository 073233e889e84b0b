#include "descent_guard.hpp"

#include <algorithm>
#include <cmath>

namespace landing {

bus::AbortReason abort_reason(GuardVerdict verdict) {
  return verdict == GuardVerdict::off_pad ? bus::AbortReason::off_pad : bus::AbortReason::deck_lost;
}

bool DescentGuard::holds(const std::optional<DeckTrack>& track) const {
  return track && config_.guard_confidence * track->position_std < std::min(half_length(), half_width());
}

GuardVerdict DescentGuard::verdict(const std::optional<DeckTrack>& track, double contact_x, double contact_y) const {
  if (!holds(track)) return GuardVerdict::deck_lost;
  const double dx = contact_x - track->position[0], dy = contact_y - track->position[1];
  const double along = std::cos(track->yaw) * dx + std::sin(track->yaw) * dy;
  const double across = -std::sin(track->yaw) * dx + std::cos(track->yaw) * dy;
  const double spread = config_.guard_confidence * track->position_std;
  const bool on_pad = std::fabs(along) + spread <= half_length() && std::fabs(across) + spread <= half_width();
  return on_pad ? GuardVerdict::clear : GuardVerdict::off_pad;
}

double DescentGuard::floor(GuardVerdict verdict) const {
  return verdict == GuardVerdict::deck_lost ? config_.search_height : config_.guard_height;
}

}  // namespace landing
