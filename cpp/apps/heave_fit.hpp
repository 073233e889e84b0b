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

// Weighted least squares of height = c + a cos(w s) + b sin(w s) over the
// samples (utime us, height m), s measured from the newest sample (the phase is
// at that sample), each weighted by exp(s / memory) (memory in s: a decelerating
// USV meets the waves ever more slowly, so the newest heights count most), for w
// within [min_frequency, max_frequency] rad/s: a grid, then a golden-section
// search about its best point. The offset c (the hull's trim) is left out of the
// result. None with fewer than kMinHeaveSamples samples, or when the heights are
// no harmonic (see heave_fit.cpp: the fit's amplitude overshoots what was seen,
// or its residual is large).
std::optional<Harmonic> fit_harmonic(const std::deque<std::pair<int64_t, double>>& samples, double min_frequency,
                                     double max_frequency, double memory);

inline constexpr int kMinHeaveSamples = 8;

}  // namespace landing
