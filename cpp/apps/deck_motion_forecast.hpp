// The USV's forecast of its own deck's motion on a sea: heave, roll and pitch a few seconds ahead,
// with the error it has measured on its own past forecasts.
//
// The hull filters the sea into a narrow band, and its heave, roll and pitch are three linear
// responses to the same waves: each one's future is best told from all three's recent past. The
// forecast at each horizon h (in control periods) is a direct linear regression
//     y(t + h) = B_h^T x(t),  x(t) = [m(t), m(t - s), ..., m(t - (lags - 1) s), 1],
// m the measured [heave, roll, pitch, w, p, q] (the deck's height and the IMU's attitude and body
// rates), y = [heave, roll, pitch]. B_h is the ridge least squares over every past pair
// (x(j), y(j + h)), each weighted by exp(-age / memory), from running normal equations: a sample
// costs one rank-one update per horizon, and each step solves one small Cholesky per horizon.
//
// Each forecast is verified when its time comes: per horizon, the exponentially weighted mean
// square of its error, and of the errors of the two references, persistence (y(t) held) and the
// climatology (y's running mean). skill = 1 - MSE / MSE_reference. A horizon is usable while roll's
// and pitch's skill against both references is above min_skill, with min_verified s of verified
// forecasts behind it; the usable points are those up to the first horizon that is not. Until the
// regression holds `warmup` s of samples it forecasts the climatology, unverified and unused: the
// first seconds' fits, on too few samples and a hull still settling, are wild, and verified they
// would hide for many seconds how good the forecast has become.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace landing {

// One sample of the hull's measured motion, at the USV's control period.
struct HullMotion {
  int64_t utime = 0;  // us
  double heave = 0;   // m, the deck above its still-water height
  double roll = 0;    // rad
  double pitch = 0;   // rad
  double heave_rate = 0, roll_rate = 0, pitch_rate = 0;  // m/s, rad/s: body w, p, q
};

// Every member must be set (usv_controller.hpp's forecast_settings takes them from [forecast]).
struct DeckMotionForecastSettings {
  double period = 0.0;         // s, between samples (the USV's control period), > 0
  int lags = 0;                // samples of each channel regressed on, >= 1 ...
  int lag_stride = 0;          // ... this many periods apart, >= 1
  int horizon_steps = 0;       // forecast points, one period apart, >= 1
  double memory = 0.0;         // s, of the regression's weights, > 0
  double ridge = 0.0;          // -, relative to the normal equations' mean diagonal
  double verify_memory = 0.0;  // s, of the verification's weights, > 0
  double min_verified = 0.0;   // s of verified forecasts before a horizon may be usable
  double min_skill = 0.0;      // -, a usable horizon's skill is above this
  double warmup = 0.0;         // s of samples in the regression (weighted) before it forecasts
};

// The forecast from one sample: point k (0-based) is (k + 1) period s after utime.
struct DeckMotionForecast {
  static constexpr int kHeave = 0, kRoll = 1, kPitch = 2, kOutputs = 3;
  int64_t utime = 0;
  double step = 0.0;                               // s
  std::vector<std::array<double, kOutputs>> mean;  // m, rad, rad
  std::vector<std::array<double, kOutputs>> std;   // verified RMSE; 0 until verified
  int usable = 0;  // points from the first whose roll and pitch may be used
  bool regressed = false;  // from the regression; else the climatology (warming up), never verified
};

// Verified skill at one horizon (1 - MSE / MSE_reference), per output.
struct ForecastSkill {
  std::array<double, DeckMotionForecast::kOutputs> climatology{};
  std::array<double, DeckMotionForecast::kOutputs> persistence{};
  double verified = 0.0;  // s of verified forecasts (weighted count times the period)
};

class DeckMotionForecaster {
 public:
  explicit DeckMotionForecaster(const DeckMotionForecastSettings& settings);

  // Takes in the newest sample and forecasts from it. A sample not one period after the last (a
  // state lost, or a restart) starts the regression and the verification over.
  DeckMotionForecast update(const HullMotion& sample);
  ForecastSkill skill(int step) const;  // step: 1 .. horizon_steps

  static constexpr int kChannels = 6;

 private:
  using Row = std::vector<double>;
  struct Verification {  // per horizon, exponentially weighted sums of squared errors
    std::array<double, DeckMotionForecast::kOutputs> forecast{}, persistence{}, climatology{};
    double weight = 0.0;
  };
  void reset();
  Row regressors() const;
  void verify(const std::array<double, DeckMotionForecast::kOutputs>& y);
  std::optional<std::vector<double>> coefficients(int h) const;  // B_h, d x 3 row-major

  DeckMotionForecastSettings settings_;
  int dim_;                                  // regressors, with the constant
  double forget_, verify_forget_;            // per sample
  std::deque<HullMotion> samples_;           // the lag window, oldest first
  std::deque<Row> rows_;                     // x(t - h), h = 0 .. horizon (newest first)
  std::deque<std::vector<double>> grams_;    // the normal equations' matrix at each of those times
  std::vector<std::vector<double>> cross_;   // per horizon: sum x(j) y(j + h)^T, d x 3
  std::deque<DeckMotionForecast> issued_;    // the forecasts of the last horizon steps, newest first
  std::deque<std::array<double, DeckMotionForecast::kOutputs>> measured_;  // y then, newest first
  std::deque<std::array<double, DeckMotionForecast::kOutputs>> means_;     // running mean then
  std::array<double, DeckMotionForecast::kOutputs> mean_{};
  double mean_weight_ = 0.0;  // the samples' weights summed (the regression's too)
  std::vector<Verification> verification_;  // per horizon
};

}  // namespace landing
