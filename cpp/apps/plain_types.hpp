// Plain structs for what crosses the bus, so the controller core is written
// and tested without LCM. lcm_translate.hpp converts at the edge.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "landing/channels.hpp"  // bus::Rejection and the bus's bounds, generated from landing.bus.channels

namespace landing {

// Every utime is simulation time in microseconds.
inline constexpr double kSecondsPerMicro = 1e-6;

using Vec3 = std::array<double, 3>;

struct MultirotorState {
  int64_t utime = 0;                      // us, simulation time
  Vec3 position{};                        // m, world (x north, y west, z up)
  Vec3 velocity{};                        // m/s, world
  std::array<double, 4> quaternion{1, 0, 0, 0};  // qw, qx, qy, qz: body -> world
};

// What the multirotor's downward camera saw of the USV's pad (deck_detection_t.lcm).
struct DeckDetection {
  int64_t utime = 0;                      // us, when it was published
  int64_t image_utime = 0;                // us, the image's time, at most utime
  Vec3 position{};                        // m, the pad's centre in the camera (= body) frame
  std::array<double, 4> quaternion{1, 0, 0, 0};  // qw, qx, qy, qz: pad -> camera
  double position_std = 0.0;              // m, of each coordinate of position, > 0
  double range = 0.0;                     // m, >= 0
};

struct UsvState {
  int64_t utime = 0;
  std::array<double, 6> eta{};  // NED x, y, z (m); phi, theta, psi (rad)
  std::array<double, 6> nu{};   // body u, v, w (m/s); p, q, r (rad/s)
  std::array<double, 2> propeller_speed{};  // rad/s, actual
  double deck_height = 0.0;     // m, world z of the deck
  std::array<double, 2> measured_attitude{};  // rad, roll and pitch as the IMU measures them
};

// The learned wave map (wave_map_t.lcm), both models' fields. Periodic: f_W(x, y, t) =
// prior_mean + sum_i weight[i] k((x, y, t), support point i; hyper). Field: log E[phi^2] with
// the mean field_prior + sum_i field_weight[i] k_s((x, y), field support point i) and the
// variance s^2 - |field_factor k_s|^2 (python/landing/wavemap/field.py).
struct WaveMap {
  enum class Model : int8_t { periodic = 1, field = 2 };
  int64_t utime = 0;             // us, newest observation
  Model model = Model::periodic;
  std::vector<double> support;   // 3 per point: x, y (m, world), t (s)
  std::vector<double> weight;    // one per point
  double prior_mean = 0.0;       // m^2/s^2
  std::vector<double> hyper;     // landing.wavemap.kernel.HYPER_NAMES, each > 0
  std::vector<double> field_support;  // 2 per window: x, y (m, world)
  std::vector<double> field_weight;   // one per window
  double field_prior = 0.0;           // log rad^2
  std::vector<double> field_hyper;    // landing.wavemap.field.HYPER_NAMES, each > 0
  std::vector<double> field_factor;   // windows x windows, row-major
  int32_t n_observations = 0;
  int64_t fitted_utime = 0;      // us
};

enum class Sender : int8_t { Uav = 1, Usv = 2 };

struct Goal {
  int64_t utime = 0;
  Sender sender = Sender::Uav;
  int64_t sequence = 0;
  Vec3 position{};  // m, world
  // The deck's heave about its still-water height (position[2]), s seconds after
  // utime: heave_amplitude sin(heave_frequency s + heave_phase).
  double heave_amplitude = 0.0;  // m, >= 0
  double heave_frequency = 0.0;  // rad/s, >= 0
  double heave_phase = 0.0;      // rad, at utime
  bool landing_possible = false;
  // The USV's forecast of its deck's roll and pitch (rad), point k at (k + 1) step s after utime, as
  // far as its verified skill allows; the std is each horizon's verified RMSE. Empty: none.
  struct TiltForecast {
    double step = 0.0;  // s
    std::vector<double> roll, pitch, roll_std, pitch_std;
    std::size_t size() const { return roll.size(); }
  } tilt_forecast;
};

// A decision of the multirotor's forecast timing (landing_decision_t.lcm).
struct LandingDecision {
  enum class Kind : int8_t { commit = 1, abort = 2 };
  int64_t utime = 0;             // us, of the multirotor state
  Kind kind = Kind::commit;
  int64_t forecast_utime = 0;    // us, the USV goal that carried the forecast ...
  int64_t forecast_sequence = 0; // ... and its sequence
  double window_start = 0.0, window_end = 0.0;  // s after utime
  double tilt_limit = 0.0;       // rad
  double confidence = 0.0;       // -
  std::vector<double> tilt_bound;  // rad, at each forecast point in the window
  double max_tilt_bound = 0.0;   // rad; infinite when the forecast did not reach the window
};

// A command answers one state message (state_utime); `input` is the OCP input:
// multirotor [thrust (m/s^2), wx, wy, wz (rad/s)], USV [n1, n2] (rad/s).
struct Command {
  int64_t utime = 0;
  int64_t state_utime = 0;
  std::vector<double> input;
};

enum class Mode : int8_t { Ready = 0, Running = 1, HoldPrevious = 2, Failsafe = 3, Stopped = 4 };
// The solver of a step and what it gave (controller_status_t's SOLVER_* and OUTCOME_*).
enum class StepSolver : int8_t { ipopt = 0, sqp_rti = 1 };
enum class Outcome : int8_t { solved = 0, capped = 1, failed = 2 };

using bus::Rejection;
// Messages rejected since the start, per reason (indexed by Rejection).
using Rejections = std::array<int32_t, bus::kRejectionCount>;

struct Status {
  int64_t utime = 0;
  int64_t state_utime = -1;
  Sender vehicle = Sender::Uav;
  Mode mode = Mode::Ready;
  int32_t solve_time_us = 0;
  StepSolver solver = StepSolver::ipopt;
  Outcome outcome = Outcome::solved;
  int32_t iterations = 0;
  int32_t return_status = 0;       // the solver's own (Ipopt's ApplicationReturnStatus, or acados's)
  int32_t preparation_time_us = 0;  // sqp_rti: of solve_time_us, the preparation phase
  bool capped = false;              // stopped at its iteration or wall-time cap
  double constraint_violation = 0;  // the largest, at the solution or iterate (the constraints' units)
  int32_t failures = 0;
  Rejections rejections{};
  bool tilt_active = false;
  int32_t landing_attempts = 0;  // multirotor: landings begun and given up
  int32_t aborts = 0;
  std::array<int32_t, bus::kAbortReasonCount> abort_reasons{};  // the aborts per bus::AbortReason
  bool guard_holding = false;  // multirotor: the descent guard holds it up now
  double peer_goal_age = -1.0;  // s
  std::vector<std::string> cost_names;
  std::vector<double> cost_values;
  std::vector<std::vector<double>> predicted_states;  // N + 1 rows of nx
  std::vector<std::vector<double>> predicted_inputs;  // N rows of nu
  double prediction_dt = 0.0;  // s
  int32_t eval_time_us = 0;    // of solve_time_us, in the generated functions
  int64_t peak_rss_kb = 0;     // the process's peak resident memory so far
  int32_t linear_solver_fallbacks = 0;  // block_ldl: solves handed to MUMPS since the start
  int32_t inertia_checks = 0;           // with ocp.check_inertia: factorisations compared with MUMPS's
  int32_t inertia_mismatches = 0;       // ... both factorised, with another inertia
  int32_t singular_mismatches = 0;      // ... only one of them found singular
  bool deck_tracked = false;            // multirotor: its camera has seen the USV's pad
  Vec3 deck_track_position{};           // m, world: the tracked pad now
  Vec3 deck_track_velocity{};           // m/s, world
  double deck_track_std = 0.0;          // m, the largest std of the position's components
  double deck_track_age = 0.0;          // s since the last detection taken in
  bool deck_track_held = false;         // the track places the pad well enough for the descent guard
};

// One solved problem with its start point (see ocp_problem_t.lcm).
struct Problem {
  int64_t utime = 0;
  Sender vehicle = Sender::Uav;
  int horizon = 0;
  std::vector<double> x_init, p, stage_params, sample_times, sample_weights, w_lower, w_upper;
  std::string sample_group;  // the OCP group of the samples (ocp_descriptor.h)
  bool warm = false;
  std::vector<double> w_start, z_lower_start, z_upper_start, lambda_start;
  std::vector<double> w_end;  // where the solve ended
};

}  // namespace landing
