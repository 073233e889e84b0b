// The descent guard: below landing.guard_height above the deck's crest, the
// multirotor goes down only while its camera's track of the pad places the
// plan's contact on the pad, guard_confidence of the track's std inside its
// edge less touchdown.footprint_margin. A track too uncertain to place any
// contact on the pad has lost the deck; the multirotor then climbs to
// landing.search_height, where its view covers more water, until it sees the
// pad again. A contact the track places too near the edge holds it at the
// guard height while it moves over the pad.
#pragma once

#include <optional>

#include "deck_tracker.hpp"
#include "landing/channels.hpp"
#include "landing/controller_settings.hpp"
#include "plain_types.hpp"

namespace landing {

enum class GuardVerdict { clear, deck_lost, off_pad };

// The abort reason a guard verdict other than clear counts as.
bus::AbortReason abort_reason(GuardVerdict verdict);

class DescentGuard {
 public:
  explicit DescentGuard(const UavSettings::Landing& config) : config_(config) {}

  // Whether the track (none: never seen) holds the deck at all.
  bool holds(const std::optional<DeckTrack>& track) const;
  // The verdict on a contact at world x, y `contact` by the track carried on to the contact's time.
  GuardVerdict verdict(const std::optional<DeckTrack>& track, double contact_x, double contact_y) const;
  // m above the deck's crest: the lowest the multirotor's goal may go under a verdict other than clear.
  double floor(GuardVerdict verdict) const;

 private:
  // m: how far from the pad's centre a contact may lie along its bow axis and across it
  double half_length() const { return config_.deck_length / 2 - config_.footprint_margin; }
  double half_width() const { return config_.deck_width / 2 - config_.footprint_margin; }

  UavSettings::Landing config_;
};

}  // namespace landing
