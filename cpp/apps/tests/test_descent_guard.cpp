// The descent guard's verdict on a planned contact: clear on the pad, off_pad near its edge (in
// the pad's own axes, whatever its heading), deck_lost without a track or with one too uncertain
// to place any contact on the pad; and the floor each verdict holds the goal at.
#include <cmath>

#include "check.hpp"
#include "descent_guard.hpp"

using namespace landing;

namespace {

// The Otter's pad, 2 x 1.08 m, with cooperative.toml's guard: 0.1 m margin, 2 std.
UavSettings::Landing config() {
  UavSettings::Landing c;
  c.guard_height = 0.5;
  c.search_height = 4.0;
  c.guard_confidence = 2.0;
  c.footprint_margin = 0.1;
  c.deck_length = 2.0;
  c.deck_width = 1.08;
  return c;
}

DeckTrack track_at(double x, double y, double std, double yaw) {
  DeckTrack t;
  t.position = {x, y, 0.0};
  t.position_std = std;
  t.yaw = yaw;
  return t;
}

}  // namespace

TEST(a_contact_on_the_pad_is_clear_one_past_its_margin_is_off_pad) {
  const DescentGuard guard{config()};
  const std::optional<DeckTrack> track = track_at(10.0, -2.0, 0.05, 0.0);
  // along the bow axis the pad reaches 1.0 - 0.1 margin - 2 * 0.05 = 0.8 m from its centre
  CHECK(guard.verdict(track, 10.79, -2.0) == GuardVerdict::clear);
  CHECK(guard.verdict(track, 10.81, -2.0) == GuardVerdict::off_pad);
  // across it 0.54 - 0.1 - 0.1 = 0.34 m
  CHECK(guard.verdict(track, 10.0, -2.0 + 0.33) == GuardVerdict::clear);
  CHECK(guard.verdict(track, 10.0, -2.0 - 0.35) == GuardVerdict::off_pad);
}

TEST(the_pad_s_axes_turn_with_its_heading) {
  const DescentGuard guard{config()};
  const std::optional<DeckTrack> track = track_at(0.0, 0.0, 0.05, M_PI / 2);  // bow towards world +y
  CHECK(guard.verdict(track, 0.0, 0.79) == GuardVerdict::clear);
  CHECK(guard.verdict(track, 0.79, 0.0) == GuardVerdict::off_pad);
  CHECK(guard.verdict(track, 0.33, 0.0) == GuardVerdict::clear);
}

TEST(without_a_track_or_with_one_too_uncertain_the_deck_is_lost) {
  const DescentGuard guard{config()};
  CHECK(!guard.holds(std::nullopt));
  CHECK(guard.verdict(std::nullopt, 0.0, 0.0) == GuardVerdict::deck_lost);
  // 2 std must fit in the pad's half-width less the margin, 0.44 m
  CHECK(guard.holds(track_at(0.0, 0.0, 0.21, 0.0)));
  CHECK(!guard.holds(track_at(0.0, 0.0, 0.23, 0.0)));
  CHECK(guard.verdict(track_at(0.0, 0.0, 0.23, 0.0), 0.0, 0.0) == GuardVerdict::deck_lost);
  // a track that holds but spreads over most of the pad leaves little room: off_pad
  CHECK(guard.verdict(track_at(0.0, 0.0, 0.21, 0.0), 0.0, 0.05) == GuardVerdict::off_pad);
}

TEST(a_lost_deck_lifts_the_goal_to_the_search_height_an_edge_holds_it_at_the_guard) {
  const DescentGuard guard{config()};
  CHECK_NEAR(guard.floor(GuardVerdict::deck_lost), 4.0, 0.0);
  CHECK_NEAR(guard.floor(GuardVerdict::off_pad), 0.5, 0.0);
  CHECK(abort_reason(GuardVerdict::deck_lost) == bus::AbortReason::deck_lost);
  CHECK(abort_reason(GuardVerdict::off_pad) == bus::AbortReason::off_pad);
}

RUN_TESTS()
