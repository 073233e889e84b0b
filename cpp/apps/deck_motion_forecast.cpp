#include "deck_motion_forecast.hpp"

#include <cmath>
#include <stdexcept>

#include "plain_types.hpp"

namespace landing {
namespace {

constexpr double kSpacingTolerance = 0.25;  // of a period: a sample further off breaks the lags
constexpr int kOut = DeckMotionForecast::kOutputs;

// Solves (A + ridge I) X = B in place for X (A: n x n symmetric, B: n x m, both row-major) by
// Cholesky; false if the matrix is not positive definite.
bool solve_spd(std::vector<double> a, double ridge, std::vector<double>& b, int n, int m) {
  for (int i = 0; i < n; ++i) a[i * n + i] += ridge;
  for (int j = 0; j < n; ++j) {
    double d = a[j * n + j];
    for (int k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
    if (!(d > 0)) return false;
    const double l = std::sqrt(d);
    a[j * n + j] = l;
    for (int i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (int k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / l;
    }
  }
  for (int c = 0; c < m; ++c) {
    for (int i = 0; i < n; ++i) {  // L z = b
      double s = b[i * m + c];
      for (int k = 0; k < i; ++k) s -= a[i * n + k] * b[k * m + c];
      b[i * m + c] = s / a[i * n + i];
    }
    for (int i = n - 1; i >= 0; --i) {  // L^T x = z
      double s = b[i * m + c];
      for (int k = i + 1; k < n; ++k) s -= a[k * n + i] * b[k * m + c];
      b[i * m + c] = s / a[i * n + i];
    }
  }
  return true;
}

std::array<double, kOut> outputs(const HullMotion& s) { return {s.heave, s.roll, s.pitch}; }

}  // namespace

DeckMotionForecaster::DeckMotionForecaster(const DeckMotionForecastSettings& settings)
    : settings_(settings),
      dim_(kChannels * settings.lags + 1),
      forget_(std::exp(-settings.period / settings.memory)),
      verify_forget_(std::exp(-settings.period / settings.verify_memory)) {
  if (!(settings.period > 0) || settings.lags < 1 || settings.lag_stride < 1 || settings.horizon_steps < 1 ||
      !(settings.memory > 0) || !(settings.verify_memory > 0)) {
    throw std::invalid_argument(
        "deck motion forecast: period, lags, lag_stride, horizon_steps, memory and verify_memory must be positive");
  }
  reset();
}

void DeckMotionForecaster::reset() {
  samples_.clear();
  rows_.clear();
  grams_.clear();
  issued_.clear();
  measured_.clear();
  means_.clear();
  cross_.assign(settings_.horizon_steps, std::vector<double>(dim_ * kOut, 0.0));
  verification_.assign(settings_.horizon_steps, Verification{});
  mean_ = {};
  mean_weight_ = 0.0;
}

DeckMotionForecaster::Row DeckMotionForecaster::regressors() const {
  Row x;
  x.reserve(dim_);
  const int newest = static_cast<int>(samples_.size()) - 1;
  for (int l = 0; l < settings_.lags; ++l) {
    const HullMotion& s = samples_[newest - l * settings_.lag_stride];
    x.insert(x.end(), {s.heave, s.roll, s.pitch, s.heave_rate, s.roll_rate, s.pitch_rate});
  }
  x.push_back(1.0);
  return x;
}

void DeckMotionForecaster::verify(const std::array<double, kOut>& y) {
  for (std::size_t h = 1; h <= issued_.size(); ++h) {
    if (!issued_[h - 1].regressed) continue;
    Verification& v = verification_[h - 1];
    const std::array<double, kOut>& forecast = issued_[h - 1].mean[h - 1];
    for (int o = 0; o < kOut; ++o) {
      const double e = forecast[o] - y[o], p = measured_[h - 1][o] - y[o], c = means_[h - 1][o] - y[o];
      v.forecast[o] = verify_forget_ * v.forecast[o] + e * e;
      v.persistence[o] = verify_forget_ * v.persistence[o] + p * p;
      v.climatology[o] = verify_forget_ * v.climatology[o] + c * c;
    }
    v.weight = verify_forget_ * v.weight + 1.0;
  }
}

ForecastSkill DeckMotionForecaster::skill(int step) const {
  const Verification& v = verification_.at(step - 1);
  ForecastSkill s;
  s.verified = v.weight * settings_.period;
  for (int o = 0; o < kOut; ++o) {
    // a reference that never erred (a deck standing still) leaves nothing to be skilful at
    s.climatology[o] = v.climatology[o] > 0 ? 1.0 - v.forecast[o] / v.climatology[o] : -INFINITY;
    s.persistence[o] = v.persistence[o] > 0 ? 1.0 - v.forecast[o] / v.persistence[o] : -INFINITY;
  }
  return s;
}

std::optional<std::vector<double>> DeckMotionForecaster::coefficients(int h) const {
  // the pairs (x(j), y(j + h)) so far all have j <= t - h: the normal equations of then
  if (static_cast<int>(grams_.size()) <= h) return std::nullopt;
  const std::vector<double>& gram = grams_[h];
  double trace = 0.0;
  for (int i = 0; i < dim_; ++i) trace += gram[i * dim_ + i];
  std::vector<double> b = cross_[h - 1];
  if (!(trace > 0) || !solve_spd(gram, settings_.ridge * trace / dim_, b, dim_, kOut)) return std::nullopt;
  return b;
}

DeckMotionForecast DeckMotionForecaster::update(const HullMotion& sample) {
  if (!samples_.empty()) {
    const double gap = (sample.utime - samples_.back().utime) * kSecondsPerMicro;
    if (!(std::fabs(gap - settings_.period) <= kSpacingTolerance * settings_.period)) reset();
  }
  const std::array<double, kOut> y = outputs(sample);
  verify(y);
  for (std::size_t h = 1; h <= rows_.size() && h <= cross_.size(); ++h) {
    std::vector<double>& c = cross_[h - 1];
    const Row& x = rows_[h - 1];
    for (int i = 0; i < dim_; ++i) {
      for (int o = 0; o < kOut; ++o) c[i * kOut + o] = forget_ * c[i * kOut + o] + x[i] * y[o];
    }
  }
  mean_weight_ = forget_ * mean_weight_ + 1.0;
  for (int o = 0; o < kOut; ++o) mean_[o] += (y[o] - mean_[o]) / mean_weight_;

  samples_.push_back(sample);
  const std::size_t window = static_cast<std::size_t>((settings_.lags - 1) * settings_.lag_stride + 1);
  while (samples_.size() > window) samples_.pop_front();
  const std::size_t kept = static_cast<std::size_t>(settings_.horizon_steps) + 1;
  if (samples_.size() == window) {
    Row x = regressors();
    std::vector<double> gram = grams_.empty() ? std::vector<double>(dim_ * dim_, 0.0) : grams_.front();
    for (int i = 0; i < dim_; ++i) {
      for (int j = 0; j < dim_; ++j) gram[i * dim_ + j] = forget_ * gram[i * dim_ + j] + x[i] * x[j];
    }
    rows_.push_front(std::move(x));
    grams_.push_front(std::move(gram));
    if (rows_.size() > kept) rows_.pop_back();
    if (grams_.size() > kept) grams_.pop_back();
  }

  DeckMotionForecast out;
  out.utime = sample.utime;
  out.step = settings_.period;
  out.mean.assign(settings_.horizon_steps, mean_);  // the climatology where no regression is yet possible
  out.std.assign(settings_.horizon_steps, {});
  out.regressed = !rows_.empty() && mean_weight_ * settings_.period >= settings_.warmup;
  bool usable = true;
  for (int h = 1; h <= settings_.horizon_steps; ++h) {
    const Verification& v = verification_[h - 1];
    if (v.weight > 0) {
      for (int o = 0; o < kOut; ++o) out.std[h - 1][o] = std::sqrt(v.forecast[o] / v.weight);
    }
    const std::optional<std::vector<double>> b = out.regressed ? coefficients(h) : std::nullopt;
    if (b) {
      const Row& x = rows_.front();
      for (int o = 0; o < kOut; ++o) {
        double f = 0.0;
        for (int i = 0; i < dim_; ++i) f += x[i] * (*b)[i * kOut + o];
        out.mean[h - 1][o] = f;
      }
    }
    const ForecastSkill s = skill(h);
    const bool skilful = s.verified >= settings_.min_verified &&
                         s.climatology[DeckMotionForecast::kRoll] > settings_.min_skill &&
                         s.climatology[DeckMotionForecast::kPitch] > settings_.min_skill &&
                         s.persistence[DeckMotionForecast::kRoll] > settings_.min_skill &&
                         s.persistence[DeckMotionForecast::kPitch] > settings_.min_skill;
    usable = usable && b.has_value() && skilful;
    if (usable) out.usable = h;
  }
  issued_.push_front(out);
  measured_.push_front(y);
  means_.push_front(mean_);
  if (issued_.size() > static_cast<std::size_t>(settings_.horizon_steps)) {
    issued_.pop_back();
    measured_.pop_back();
    means_.pop_back();
  }
  return out;
}

}  // namespace landing
