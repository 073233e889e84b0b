// The multirotor's track of the USV's pad from its camera: it converges on a moving pad within
// the noise it states, predicts through a dropout with an uncertainty that grows, and takes no
// detection older than the last.
#include <cmath>
#include <cstdio>
#include <random>

#include "check.hpp"
#include "deck_tracker.hpp"

using namespace landing;

namespace {

constexpr double kRate = 25.0;  // Hz, camera.rate
constexpr double kStd = 0.04;   // m, a detection's std at a few metres
// a heaving deck's acceleration is ~1 m/s^2 (0.3 m at 2 rad/s: 1.2); a USV sails at up to 2 m/s
const DeckTrackerSettings kSettings{1.0, 2.0};

// A pad sailing at 1 m/s north while heaving 0.3 m at 2 rad/s.
Vec3 pad(double t) { return {10.0 + 1.0 * t, -2.0, 0.3 + 0.3 * std::sin(2.0 * t)}; }
Vec3 pad_velocity(double t) { return {1.0, 0.0, 0.6 * std::cos(2.0 * t)}; }

// Tracks the pad over [0, seconds) with seeded noise, skipping images in [gap_from, gap_to).
DeckTracker tracked(double seconds, double gap_from = -1, double gap_to = -1) {
  DeckTracker tracker{kSettings};
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, kStd);
  for (int k = 0; k < static_cast<int>(seconds * kRate); ++k) {
    const double t = k / kRate;
    if (t >= gap_from && t < gap_to) continue;
    Vec3 seen = pad(t);
    for (double& v : seen) v += noise(rng);
    CHECK(tracker.update(t, seen, kStd, 0.0));
  }
  return tracker;
}

}  // namespace

TEST(nothing_is_tracked_before_the_first_detection) {
  const DeckTracker tracker{kSettings};
  CHECK(!tracker.at(1.0));
}

TEST(the_track_converges_on_a_moving_heaving_pad_within_its_stated_std) {
  const double end = 10.0 - 1.0 / kRate;
  const DeckTracker tracker = tracked(10.0);
  const DeckTrack track = *tracker.at(end);
  double error = 0.0;
  for (int i = 0; i < 3; ++i) error = std::max(error, std::fabs(track.position[i] - pad(end)[i]));
  std::printf("  position error %.4f m, std %.4f m; velocity %.3f %.3f %.3f against %.3f %.3f %.3f\n", error,
              track.position_std, track.velocity[0], track.velocity[1], track.velocity[2], pad_velocity(end)[0],
              pad_velocity(end)[1], pad_velocity(end)[2]);
  CHECK(track.position_std < kStd);  // many detections beat one
  CHECK(error < 4 * track.position_std + 0.02);  // the heave's curvature is what the model lacks
  CHECK_NEAR(track.velocity[0], 1.0, 0.1);
  CHECK_NEAR(track.velocity[1], 0.0, 0.1);
}

TEST(through_a_dropout_it_predicts_on_and_its_uncertainty_grows) {
  const DeckTracker tracker = tracked(6.0, 5.0, 6.0);  // nothing from 5 s on
  const double last = 5.0 - 1.0 / kRate;
  CHECK_NEAR(tracker.at(5.5)->age, 5.5 - last, 1e-12);
  double previous = 0.0;
  for (double t : {last, 5.25, 5.5, 5.75, 6.0}) {
    const DeckTrack track = *tracker.at(t);
    CHECK(track.position_std > previous);
    previous = track.position_std;
    // the pad sails on at 1 m/s north, and the track with it
    CHECK_NEAR(track.position[0], pad(t)[0], 3 * track.position_std + 0.05);
  }
  std::printf("  std %.3f m at the last detection, %.3f m a second later\n", tracker.at(last)->position_std,
              previous);
}

TEST(a_detection_older_than_the_last_changes_nothing) {
  DeckTracker tracker = tracked(2.0);
  const DeckTrack before = *tracker.at(2.0);
  CHECK(!tracker.update(1.0, {50.0, 50.0, 50.0}, kStd, 1.0));
  const DeckTrack after = *tracker.at(2.0);
  for (int i = 0; i < 3; ++i) CHECK(after.position[i] == before.position[i]);
  CHECK(after.yaw == before.yaw);
  // the same time again is news, and its heading the track's
  CHECK(tracker.update(2.0 - 1.0 / kRate, pad(2.0 - 1.0 / kRate), kStd, 0.3));
  CHECK_NEAR(tracker.at(2.0)->yaw, 0.3, 0.0);
}

RUN_TESTS()
