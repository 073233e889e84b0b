// The deck's heave as one harmonic, fitted to the heights the USV measured:
// what the USV sends with its goal when it has no wave model (wave_map learned
// or none), so that the multirotor can predict the deck over its horizon.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>

namespace landing {

// heave(s) = amplitude sin(frequency s + phase), s seconds after the time the phase is at.
struct Harmonic {
  double amplitude = 0.0;  // m
  double frequency = 0.0;  // rad/s
  double phase = 0.0;      // rad

  double height(double s) const { return amplitude * std::sin(frequency * s + phase); }  // m
  double rate(double s) const { return amplitude * frequency * std::cos(frequency * s + phase); }  // m/s
  // The same heave with its phase at s seconds on.
  Harmonic advanced(double s) const { return {amplitude, frequency, phase + frequency * s}; }
};

// The harmonic of best fit to the heave, and whether it may be trusted.
struct HeaveFit {
  Harmonic harmonic;
  bool trusted = false;  // false: the heights are no harmonic (see heave_fit.cpp)
};

// Weighted least squares of height = c + a cos(w s) + b sin(w s) over the
// samples (utime us, height m), s measured from the newest sample (the phase is
// at that sample), each weighted by exp(s / memory) (memory in s: a decelerating
// USV meets the waves ever more slowly, so the newest heights count most), for w
// within [min_frequency, max_frequency] rad/s: a grid, then a golden-section
// search about its best point. The offset c (the hull's trim) is left out of the
// result. Untrusted when the fit's amplitude overshoots what was seen, or its
// residual is large; None with fewer than kMinHeaveSamples samples or a
// frequency range that is empty.
std::optional<HeaveFit> fit_heave(const std::deque<std::pair<int64_t, double>>& samples, double min_frequency,
                                  double max_frequency, double memory);

// fit_heave's harmonic when it may be trusted.
std::optional<Harmonic> fit_harmonic(const std::deque<std::pair<int64_t, double>>& samples, double min_frequency,
                                     double max_frequency, double memory);

// An irregular sea is no one harmonic, but the hull's response to it is narrow-band
// and predictable a second or so ahead. The heave over the next `span` s, forecast
// by an autoregressive model of order `order` (least squares over the samples, their
// mean removed), as the harmonic at `frequency` (rad/s) nearest the newest height
// and that forecast, its phase at the newest sample. None when the samples are fewer
// than kForecastSamplesPerOrder per order or not evenly spaced (a state lost on the
// way), or the model is singular (a deck standing still).
std::optional<Harmonic> forecast_harmonic(const std::deque<std::pair<int64_t, double>>& samples, int order,
                                          double span, double frequency);

inline constexpr int kMinHeaveSamples = 8;
inline constexpr int kForecastSamplesPerOrder = 4;

}  // namespace landing
