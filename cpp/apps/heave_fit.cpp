#include "heave_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace landing {
namespace {

constexpr int kGridPoints = 120;    // log-spaced frequencies over the range
constexpr int kGoldenSteps = 30;    // refinement about the best grid point
constexpr double kSecondsPerUs = 1e-6;
// A fit is trusted only if its amplitude stays within this much of half the range
// of the heights seen (else it extrapolates a trend, or a cycle not yet seen: a
// USV speeding up or slowing down meets the waves ever faster or slower), and its
// weighted RMS residual within this fraction of its amplitude.
constexpr double kMaxOvershoot = 1.25;
constexpr double kMaxResidual = 0.1;

struct Fit {
  double residual = std::numeric_limits<double>::infinity();  // weighted sum of squares
  double weight = 0.0;                                        // sum of the weights
  double c = 0.0, a = 0.0, b = 0.0;  // offset, cos and sin coefficients
};

// Solves the 3 x 3 normal equations of [1, cos, sin] by Cramer's rule.
Fit least_squares(const std::deque<std::pair<int64_t, double>>& samples, double w, double memory) {
  const int64_t newest = samples.back().first;
  double n = 0, sc = 0, ss = 0, scc = 0, sss = 0, scs = 0, sy = 0, syc = 0, sys = 0, syy = 0;
  for (const auto& [utime, y] : samples) {
    const double s = (utime - newest) * kSecondsPerUs;
    const double c = std::cos(w * s), si = std::sin(w * s), q = std::exp(s / memory);
    n += q;
    sc += q * c;
    ss += q * si;
    scc += q * c * c;
    sss += q * si * si;
    scs += q * c * si;
    sy += q * y;
    syc += q * y * c;
    sys += q * y * si;
    syy += q * y * y;
  }
  const std::array<std::array<double, 3>, 3> m{{{n, sc, ss}, {sc, scc, scs}, {ss, scs, sss}}};
  const std::array<double, 3> rhs{sy, syc, sys};
  auto det = [](const std::array<std::array<double, 3>, 3>& a) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const double d = det(m);
  if (!(std::fabs(d) > 1e-12 * n * n * n)) return {};  // the frequency cannot be told from a constant here
  std::array<double, 3> x{};
  for (int col = 0; col < 3; ++col) {
    auto replaced = m;
    for (int row = 0; row < 3; ++row) replaced[row][col] = rhs[row];
    x[col] = det(replaced) / d;
  }
  Fit fit;
  fit.weight = n;
  fit.c = x[0];
  fit.a = x[1];
  fit.b = x[2];
  // sum of squared residuals: y'y - x'(M x) with M x = rhs at the solution
  fit.residual = syy - (x[0] * rhs[0] + x[1] * rhs[1] + x[2] * rhs[2]);
  return fit;
}

}  // namespace

std::optional<Harmonic> fit_harmonic(const std::deque<std::pair<int64_t, double>>& samples, double min_frequency,
                                     double max_frequency, double memory) {
  if (static_cast<int>(samples.size()) < kMinHeaveSamples || !(0 < min_frequency && min_frequency < max_frequency)) {
    return std::nullopt;
  }
  const double ratio = std::pow(max_frequency / min_frequency, 1.0 / (kGridPoints - 1));
  double best_w = min_frequency, best_residual = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kGridPoints; ++i) {
    const double w = min_frequency * std::pow(ratio, i);
    const double r = least_squares(samples, w, memory).residual;
    if (r < best_residual) {
      best_residual = r;
      best_w = w;
    }
  }
  // golden section on [best / ratio, best * ratio]
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = std::max(min_frequency, best_w / ratio), hi = std::min(max_frequency, best_w * ratio);
  double x1 = hi - golden * (hi - lo), x2 = lo + golden * (hi - lo);
  double f1 = least_squares(samples, x1, memory).residual, f2 = least_squares(samples, x2, memory).residual;
  for (int i = 0; i < kGoldenSteps; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - golden * (hi - lo);
      f1 = least_squares(samples, x1, memory).residual;
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + golden * (hi - lo);
      f2 = least_squares(samples, x2, memory).residual;
    }
  }
  const double w = f1 < f2 ? x1 : x2;
  const Fit fit = least_squares(samples, w, memory);
  const double amplitude = std::hypot(fit.a, fit.b);
  const auto [lowest, highest] = std::minmax_element(samples.begin(), samples.end(),
                                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  const double seen = 0.5 * (highest->second - lowest->second);  // half the range of the heights
  const double rms = std::sqrt(std::max(0.0, fit.residual) / fit.weight);
  if (!std::isfinite(fit.residual) || !(amplitude > 0) || amplitude > kMaxOvershoot * seen ||
      rms > kMaxResidual * amplitude) {
    return std::nullopt;
  }
  // a cos(w s) + b sin(w s) = A sin(w s + phase): A sin(phase) = a, A cos(phase) = b
  return Harmonic{amplitude, w, std::atan2(fit.a, fit.b)};
}

}  // namespace landing
