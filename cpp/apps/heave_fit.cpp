#include "heave_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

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
constexpr double kSpacingTolerance = 0.05;  // of the first gap: the samples a forecast takes are a period apart
constexpr double kSingularPivot = 1e-12;    // of the largest diagonal term
constexpr double kRidge = 1e-9;             // of the largest diagonal term, added to each
constexpr double kStillHeave = 1e-6;        // m RMS: a deck that moves less stands still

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

std::optional<HeaveFit> fit_heave(const std::deque<std::pair<int64_t, double>>& samples, double min_frequency,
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
  const bool trusted = std::isfinite(fit.residual) && amplitude > 0 && amplitude <= kMaxOvershoot * seen &&
                       rms <= kMaxResidual * amplitude;
  // a cos(w s) + b sin(w s) = A sin(w s + phase): A sin(phase) = a, A cos(phase) = b
  return HeaveFit{Harmonic{amplitude, w, std::atan2(fit.a, fit.b)}, trusted};
}

std::optional<Harmonic> fit_harmonic(const std::deque<std::pair<int64_t, double>>& samples, double min_frequency,
                                     double max_frequency, double memory) {
  const std::optional<HeaveFit> fit = fit_heave(samples, min_frequency, max_frequency, memory);
  if (!fit || !fit->trusted) return std::nullopt;
  return fit->harmonic;
}

std::optional<Harmonic> forecast_harmonic(const std::deque<std::pair<int64_t, double>>& samples, int order,
                                          double span, double frequency) {
  const int n = static_cast<int>(samples.size());
  if (order < 1 || n < kForecastSamplesPerOrder * order || !(span > 0) || !(frequency > 0)) return std::nullopt;
  const double dt = (samples[1].first - samples[0].first) * kSecondsPerUs;
  for (int i = 1; i < n; ++i) {
    const double gap = (samples[i].first - samples[i - 1].first) * kSecondsPerUs;
    if (!(std::fabs(gap - dt) <= kSpacingTolerance * dt)) return std::nullopt;
  }
  std::vector<double> x(n);
  double mean = 0.0;
  for (const auto& sample : samples) mean += sample.second / n;
  for (int i = 0; i < n; ++i) x[i] = samples[i].second - mean;
  // x_t = sum_k c_k x_{t-1-k}: the normal equations, solved by Gaussian elimination with partial pivoting
  std::vector<std::vector<double>> m(order, std::vector<double>(order + 1, 0.0));
  for (int t = order; t < n; ++t) {
    for (int j = 0; j < order; ++j) {
      for (int k = 0; k < order; ++k) m[j][k] += x[t - 1 - j] * x[t - 1 - k];
      m[j][order] += x[t - 1 - j] * x[t];
    }
  }
  double scale = 0.0;
  for (int j = 0; j < order; ++j) scale = std::max(scale, m[j][j]);
  if (!(scale > kStillHeave * kStillHeave * n)) return std::nullopt;  // the deck stands still
  // a heave of fewer than order / 2 components makes them singular: a ridge picks the smallest model
  for (int j = 0; j < order; ++j) m[j][j] += kRidge * scale;
  for (int col = 0; col < order; ++col) {
    int pivot = col;
    for (int row = col + 1; row < order; ++row) {
      if (std::fabs(m[row][col]) > std::fabs(m[pivot][col])) pivot = row;
    }
    if (!(std::fabs(m[pivot][col]) > kSingularPivot * scale)) return std::nullopt;
    std::swap(m[col], m[pivot]);
    for (int row = 0; row < order; ++row) {
      if (row == col) continue;
      const double f = m[row][col] / m[col][col];
      for (int k = col; k <= order; ++k) m[row][k] -= f * m[col][k];
    }
  }
  std::vector<double> c(order);
  for (int j = 0; j < order; ++j) c[j] = m[j][order] / m[j][j];
  // the newest height and the forecast, then a cos(w s) + b sin(w s) through them by least squares
  const int steps = std::max(1, static_cast<int>(std::ceil(span / dt - 1e-9)));
  std::vector<double> history(x.end() - order, x.end());  // oldest first
  double cc = 0, cs = 0, ss = 0, yc = 0, ys = 0;
  auto add = [&](double s, double y) {
    const double co = std::cos(frequency * s), si = std::sin(frequency * s);
    cc += co * co;
    cs += co * si;
    ss += si * si;
    yc += y * co;
    ys += y * si;
  };
  add(0.0, samples.back().second);
  for (int step = 1; step <= steps; ++step) {
    double next = 0.0;
    for (int k = 0; k < order; ++k) next += c[k] * history[history.size() - 1 - k];
    history.push_back(next);
    add(step * dt, next + mean);
  }
  const double det = cc * ss - cs * cs;
  if (!(std::fabs(det) > kSingularPivot * (cc + ss) * (cc + ss))) return std::nullopt;
  const double a = (yc * ss - ys * cs) / det, b = (ys * cc - yc * cs) / det;
  return Harmonic{std::hypot(a, b), frequency, std::atan2(a, b)};
}

}  // namespace landing
