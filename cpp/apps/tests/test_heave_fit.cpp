// The deck's heave sent with the USV's goal: one harmonic fitted to a regular heave,
// and the harmonic nearest an autoregressive forecast of an irregular one.
#include <cmath>
#include <cstdint>
#include <deque>
#include <utility>

#include "check.hpp"
#include "heave_fit.hpp"

using namespace landing;

namespace {

using Samples = std::deque<std::pair<int64_t, double>>;
constexpr int64_t kPeriodUs = 100000;  // the USV's 10 Hz
constexpr double kWindow = 10.0;       // s, learning.heave_window

// Two components: no one harmonic, but an AR(4) process exactly.
double irregular(double t) { return 0.3 * std::sin(1.7 * t) + 0.15 * std::sin(2.6 * t + 1.0); }

Samples sampled(double (*deck)(double), int count, int64_t start_us = 0) {
  Samples s;
  for (int k = 0; k < count; ++k) s.emplace_back(start_us + k * kPeriodUs, deck((start_us + k * kPeriodUs) * 1e-6));
  return s;
}

std::optional<HeaveFit> fit(const Samples& s) { return fit_heave(s, M_PI / kWindow, 2 * M_PI, kWindow / 4); }

// RMS over the next second of (predicted - deck), the prediction's phase at the newest sample.
double rms_ahead(const Harmonic& h, double (*deck)(double), double now) {
  double sum = 0.0;
  for (int k = 0; k <= 10; ++k) sum += std::pow(h.height(0.1 * k) - deck(now + 0.1 * k), 2);
  return std::sqrt(sum / 11);
}

}  // namespace

TEST(an_irregular_heave_is_no_harmonic_to_trust_but_its_forecast_predicts_the_next_second) {
  const Samples s = sampled(irregular, 101);
  const std::optional<HeaveFit> f = fit(s);
  CHECK(f.has_value() && !f->trusted);
  const std::optional<Harmonic> forecast = forecast_harmonic(s, 8, 1.0, f->harmonic.frequency);
  CHECK(forecast.has_value());
  double still = 0.0;  // the deck standing at still water
  for (int k = 0; k <= 10; ++k) still += std::pow(irregular(10.0 + 0.1 * k), 2) / 11;
  const double err = rms_ahead(*forecast, irregular, 10.0);
  CHECK(err < 0.02);                // about 6 mm over a 0.22 m RMS heave
  CHECK(err < 0.1 * std::sqrt(still));
}

TEST(a_regular_heave_forecast_is_that_harmonic) {
  auto regular = [](double t) { return 0.4 * std::sin(0.8 * t + 0.3); };
  const Samples s = sampled(+regular, 101);
  const std::optional<Harmonic> forecast = forecast_harmonic(s, 8, 1.0, 0.8);
  CHECK(forecast.has_value());
  // to the model's ridge (a harmonic makes the order-8 normal equations singular)
  CHECK_NEAR(forecast->amplitude, 0.4, 1e-5);
  CHECK_NEAR(forecast->height(0.0), regular(10.0), 1e-5);
  CHECK_NEAR(forecast->rate(0.5), 0.4 * 0.8 * std::cos(0.8 * 10.5 + 0.3), 1e-5);
}

TEST(no_forecast_from_too_few_uneven_or_standing_samples) {
  const Samples enough = sampled(irregular, 4 * 8);
  CHECK(forecast_harmonic(enough, 8, 1.0, 2.0).has_value());
  const Samples few = sampled(irregular, 4 * 8 - 1);
  CHECK(!forecast_harmonic(few, 8, 1.0, 2.0).has_value());
  Samples gap = sampled(irregular, 60);
  gap.erase(gap.begin() + 30);  // a state lost on the way: the samples are no longer a period apart
  CHECK(!forecast_harmonic(gap, 8, 1.0, 2.0).has_value());
  Samples flat;
  for (int k = 0; k < 60; ++k) flat.emplace_back(k * kPeriodUs, 0.05);
  CHECK(!forecast_harmonic(flat, 8, 1.0, 2.0).has_value());
  CHECK(!forecast_harmonic(enough, 0, 1.0, 2.0).has_value());
  CHECK(!forecast_harmonic(enough, 8, 0.0, 2.0).has_value());
}

RUN_TESTS()
