// The deck-motion forecast: exact on a motion it can represent, restarted by a gap, and on a
// hull's recorded motion on the sea (tests/data/sea_hull_motion.csv) better than persistence and
// the climatology, and honest about its own skill.
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "check.hpp"
#include "deck_motion_forecast.hpp"
#include "params_file.hpp"
#include "usv_controller.hpp"
#include "vehicles.hpp"

using namespace landing;

namespace {

constexpr int64_t kPeriodUs = 100000;  // the USV's 10 Hz
constexpr int kRoll = DeckMotionForecast::kRoll, kPitch = DeckMotionForecast::kPitch;

std::vector<HullMotion> recorded(const std::string& path) {
  std::ifstream file(path);
  std::string line;
  std::getline(file, line);  // the header
  std::vector<HullMotion> motion;
  while (std::getline(file, line)) {
    std::stringstream row(line);
    std::array<double, 7> v{};
    for (double& x : v) {
      std::string cell;
      std::getline(row, cell, ',');
      x = std::stod(cell);
    }
    motion.push_back({std::llround(v[0] * 1e6), v[1], v[2], v[3], v[4], v[5], v[6]});
  }
  return motion;
}

// Two components, as a hull on a swell and a shorter sea might move (the rates are the derivatives).
HullMotion harmonic(int k) {
  const double t = k * kPeriodUs * 1e-6;
  return {k * kPeriodUs,
          0.3 * std::sin(1.8 * t),
          0.05 * std::sin(1.8 * t + 1.0) + 0.02 * std::sin(3.1 * t),
          0.04 * std::cos(1.8 * t),
          0.54 * std::cos(1.8 * t),
          0.09 * std::cos(1.8 * t + 1.0) + 0.062 * std::cos(3.1 * t),
          -0.072 * std::sin(1.8 * t)};
}

// Offline verification: sums of the squared errors of the forecast, of persistence and of the
// recording's own mean, per output.
struct Scores {
  std::array<double, 3> forecast{}, persistence{}, climatology{};
};

std::string g_recording;

// The ridge (forecast.ridge) shrinks the regression a little: within 5 % of each amplitude.
// Two harmonics in one channel take more lags than the scenario's model has.
DeckMotionForecastSettings two_harmonics() {
  DeckMotionForecastSettings s;
  s.period = kPeriodUs * 1e-6;
  s.lags = 5;
  s.lag_stride = 2;
  s.horizon_steps = 50;
  s.memory = 60.0;
  s.ridge = 1e-2;
  s.verify_memory = 30.0;
  s.min_verified = 3.0;
  s.warmup = 10.0;
  return s;
}

std::string g_params;  // usv_mpc's params file of Ride the Wave on the sea

// The scenario's model: the sea scenario's [forecast], as usv_mpc reads it.
DeckMotionForecastSettings scenario_settings() {
  ParamsFile file = ParamsFile::read(g_params);
  return forecast_settings(read_usv_settings(file, ocp_descriptor("usv")));
}

}  // namespace

TEST(a_motion_of_two_harmonics_is_forecast_five_seconds_ahead_to_within_five_percent) {
  DeckMotionForecaster f(two_harmonics());
  DeckMotionForecast last;
  for (int k = 0; k < 600; ++k) last = f.update(harmonic(k));
  for (int h = 1; h <= 50; ++h) {
    const HullMotion truth = harmonic(599 + h);
    CHECK(std::fabs(last.mean[h - 1][0] - truth.heave) < 0.05 * 0.3);
    CHECK(std::fabs(last.mean[h - 1][kRoll] - truth.roll) < 0.05 * 0.07);
    CHECK(std::fabs(last.mean[h - 1][kPitch] - truth.pitch) < 0.05 * 0.04);
  }
  // Usable at every horizon: even at the pitch's period (3.5 s), where persisting a lone harmonic
  // is nearly exact, the forecast of a motion it can represent is closer.
  CHECK(last.usable == 50);
  CHECK(f.skill(50).climatology[kRoll] > 0.85 && f.skill(50).climatology[kPitch] > 0.85);
}

TEST(a_gap_in_the_samples_starts_the_forecast_over) {
  DeckMotionForecaster f(two_harmonics());
  for (int k = 0; k < 300; ++k) f.update(harmonic(k));
  CHECK(f.skill(10).verified > 1.0);
  const HullMotion late = harmonic(305);  // four states lost
  const DeckMotionForecast after = f.update(late);
  CHECK((after.usable) == (0));
  CHECK((f.skill(10).verified) == (0.0));
  CHECK((after.std[0][kRoll]) == (0.0));
}

TEST(on_the_recorded_sea_the_forecast_beats_persistence_and_the_climatology_one_and_two_seconds_ahead) {
  const std::vector<HullMotion> motion = recorded(g_recording);
  CHECK(motion.size() >= 1400);
  DeckMotionForecaster f(scenario_settings());
  std::vector<DeckMotionForecast> issued;
  for (const HullMotion& m : motion) issued.push_back(f.update(m));
  std::array<double, 3> mean{};
  const std::size_t from = 400;  // 40 s: the forecast has a minute's memory, the hull settles in ~10 s
  for (std::size_t i = from; i < motion.size(); ++i) {
    mean[0] += motion[i].heave / (motion.size() - from);
    mean[1] += motion[i].roll / (motion.size() - from);
    mean[2] += motion[i].pitch / (motion.size() - from);
  }
  for (int step : {10, 20}) {  // 1 s and 2 s
    Scores s;
    for (std::size_t i = from; i + step < motion.size(); ++i) {
      const HullMotion& then = motion[i + step];
      const std::array<double, 3> truth{then.heave, then.roll, then.pitch};
      const std::array<double, 3> now{motion[i].heave, motion[i].roll, motion[i].pitch};
      for (int o = 0; o < 3; ++o) {
        s.forecast[o] += std::pow(issued[i].mean[step - 1][o] - truth[o], 2);
        s.persistence[o] += std::pow(now[o] - truth[o], 2);
        s.climatology[o] += std::pow(mean[o] - truth[o], 2);
      }
    }
    for (int o = 0; o < 3; ++o) {
      const double vs_persistence = 1 - s.forecast[o] / s.persistence[o];
      const double vs_climatology = 1 - s.forecast[o] / s.climatology[o];
      std::printf("  %.0f s ahead, output %d: skill %.2f against persistence, %.2f against the climatology\n",
                  step * 0.1, o, vs_persistence, vs_climatology);
      // measured on this recording: 0.89-0.94 and 0.65-0.83 at 1 s; 0.57-0.90 and 0.16-0.68 at 2 s
      CHECK(vs_persistence > (step == 10 ? 0.6 : 0.3));
      CHECK(vs_climatology > (step == 10 ? 0.5 : 0.1));
    }
  }
  // Its own verification finds it skilful at 1 s, so the goal would carry that far, and its
  // stated error there is a fraction of the roll's 4 deg rms.
  const ForecastSkill online = f.skill(10);
  CHECK(online.climatology[kRoll] > 0.5 && online.climatology[kPitch] > 0.5);
  CHECK(issued.back().usable >= 10);
  CHECK(issued.back().std[9][kRoll] > 0 && issued.back().std[9][kRoll] < 0.05);
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SEA_HULL_MOTION_CSV USV_PARAMS\n", argv[0]);
    return 2;
  }
  g_recording = argv[1];
  g_params = argv[2];
  return landing::test::run_all();
}
