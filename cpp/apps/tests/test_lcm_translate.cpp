// The LCM edge: plain structs <-> LCM messages, exact, and validated on decode.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "check.hpp"
#include "lcm_translate.hpp"
#include "sent_counts.hpp"

using namespace landing;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// 2^53 + 1: lost if a time ever passes through a double.
constexpr int64_t kUtime = 9007199254740993;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <std::size_t N>
bool same_bits(const std::array<double, N>& a, const std::array<double, N>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * N) == 0;
}

// The message after encoding to bytes and decoding them again; checks that
// both report the full size and that re-encoding gives the same bytes.
template <class Msg>
Msg through_bytes(const Msg& msg) {
  const int size = msg.getEncodedSize();
  std::vector<uint8_t> bytes(size), again(size);
  CHECK(msg.encode(bytes.data(), 0, size) == size);
  Msg decoded;
  CHECK(decoded.decode(bytes.data(), 0, size) == size);
  CHECK(decoded.encode(again.data(), 0, size) == size);
  CHECK(bytes == again);
  return decoded;
}

MultirotorState multirotor_sample() {
  MultirotorState s;
  s.utime = kUtime;
  s.position = {30.123456789012345, -0.0, 4.9999999999999991};
  s.velocity = {-0.8, 1e-310, -1.0 / 3.0};  // a subnormal and a repeating fraction
  const double half = 0.05;                 // rotation of 0.1 rad about (1, 2, 2) / 3
  s.quaternion = {std::cos(half), std::sin(half) / 3, 2 * std::sin(half) / 3, 2 * std::sin(half) / 3};
  return s;
}

UsvState usv_sample() {
  UsvState s;
  s.utime = kUtime;
  s.eta = {12.3, -0.05, 0.02, 0.01, -0.03, M_PI - 1e-15};
  s.nu = {1.5, 0.01, -0.0, 0.0, 0.001, 5e-324};
  s.propeller_speed = {103.93, -101.74};
  s.deck_height = 0.31415926535897931;
  s.measured_attitude = {-0.0123, 0.2718281828459045};
  return s;
}

DeckDetection detection_sample() {
  DeckDetection d;
  d.utime = kUtime;
  d.image_utime = kUtime - 40000;
  d.position = {0.125, -1.0 / 3.0, -2.9000000000000004};
  const double half = 0.02;  // a rotation of 0.04 rad about x
  d.quaternion = {std::cos(half), std::sin(half), 0.0, 0.0};
  d.position_std = 0.039;
  d.range = 2.93;
  return d;
}

// Three support points and the kernel's six hyperparameters, and a tilt field of two windows (the sizes
// are the controller's concern).
WaveMap wave_map_sample() {
  WaveMap m;
  m.utime = kUtime;
  m.model = WaveMap::Model::field;
  m.support = {10.0, 0.1, 11.7, 10.4, -1e-9, 12.1, 10.8, 0.0, 12.5};
  m.weight = {0.4, -0.2, 1.0 / 3.0};
  m.prior_mean = 0.0;
  m.hyper = {0.5, 20.0, 0.5, 2.0, 5.0000000000000009, 1.0};
  m.field_support = {3.3, -0.1, 8.25, 1e-310};
  m.field_weight = {-0.7, 1.0 / 7.0};
  m.field_prior = -4.2;
  m.field_hyper = {1.41, 19.5};
  m.field_factor = {0.9, 0.0, -0.3, 0.95};
  m.n_observations = 3;
  m.fitted_utime = kUtime - 5;
  return m;
}

Goal goal_sample(Sender sender) {
  Goal g;
  g.utime = kUtime;
  g.sender = sender;
  g.sequence = (int64_t{1} << 40) + 7;
  g.position = {20.4, -1e-9, 1.3000000000000003};
  g.heave_amplitude = sender == Sender::Usv ? 0.18000000000000002 : 0.0;
  g.heave_frequency = sender == Sender::Usv ? 0.6283185307179586 : 0.0;
  g.heave_phase = sender == Sender::Usv ? -2.9000000000000004 : 0.0;
  g.landing_possible = sender == Sender::Usv;
  if (sender == Sender::Usv) {  // float32 on the wire: values a float holds exactly
    g.tilt_forecast.step = 0.25;
    g.tilt_forecast.roll = {0.0625, -0.03125};
    g.tilt_forecast.pitch = {-0.125, 0.5};
    g.tilt_forecast.roll_std = {0.015625, 0.0};
    g.tilt_forecast.pitch_std = {0.03125, 0.0625};
  }
  return g;
}

bool same(const MultirotorState& a, const MultirotorState& b) {
  return a.utime == b.utime && same_bits(a.position, b.position) && same_bits(a.velocity, b.velocity) &&
         same_bits(a.quaternion, b.quaternion);
}

bool same(const UsvState& a, const UsvState& b) {
  return a.utime == b.utime && same_bits(a.eta, b.eta) && same_bits(a.nu, b.nu) &&
         same_bits(a.propeller_speed, b.propeller_speed) && same_bits(a.deck_height, b.deck_height) &&
         same_bits(a.measured_attitude, b.measured_attitude);
}

bool same(const WaveMap& a, const WaveMap& b) {
  auto same_vector = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), sizeof(double) * x.size()) == 0;
  };
  return a.utime == b.utime && a.model == b.model && same_vector(a.support, b.support) &&
         same_vector(a.weight, b.weight) && same_bits(a.prior_mean, b.prior_mean) && same_vector(a.hyper, b.hyper) &&
         same_vector(a.field_support, b.field_support) && same_vector(a.field_weight, b.field_weight) &&
         same_bits(a.field_prior, b.field_prior) && same_vector(a.field_hyper, b.field_hyper) &&
         same_vector(a.field_factor, b.field_factor) && a.n_observations == b.n_observations &&
         a.fitted_utime == b.fitted_utime;
}

bool same(const DeckDetection& a, const DeckDetection& b) {
  return a.utime == b.utime && a.image_utime == b.image_utime && same_bits(a.position, b.position) &&
         same_bits(a.quaternion, b.quaternion) && same_bits(a.position_std, b.position_std) &&
         same_bits(a.range, b.range);
}

bool same(const Goal& a, const Goal& b) {
  return a.utime == b.utime && a.sender == b.sender && a.sequence == b.sequence && same_bits(a.position, b.position) &&
         same_bits(a.heave_amplitude, b.heave_amplitude) && same_bits(a.heave_frequency, b.heave_frequency) &&
         same_bits(a.heave_phase, b.heave_phase) && a.landing_possible == b.landing_possible &&
         same_bits(a.tilt_forecast.step, b.tilt_forecast.step) && a.tilt_forecast.roll == b.tilt_forecast.roll &&
         a.tilt_forecast.pitch == b.tilt_forecast.pitch && a.tilt_forecast.roll_std == b.tilt_forecast.roll_std &&
         a.tilt_forecast.pitch_std == b.tilt_forecast.pitch_std;
}

// Every double of a message, to corrupt one at a time.
std::vector<double*> doubles(landing_msgs::multirotor_state_t& m) {
  std::vector<double*> out;
  for (double& v : m.position) out.push_back(&v);
  for (double& v : m.velocity) out.push_back(&v);
  for (double& v : m.quaternion) out.push_back(&v);
  return out;
}

std::vector<double*> doubles(landing_msgs::usv_state_t& m) {
  std::vector<double*> out;
  for (double& v : m.eta) out.push_back(&v);
  for (double& v : m.nu) out.push_back(&v);
  for (double& v : m.propeller_speed) out.push_back(&v);
  out.push_back(&m.deck_height);
  for (double& v : m.measured_attitude) out.push_back(&v);
  return out;
}

std::vector<double*> doubles(landing_msgs::wave_map_t& m) {
  std::vector<double*> out;
  for (auto& point : m.support) {
    for (double& v : point) out.push_back(&v);
  }
  for (double& v : m.weight) out.push_back(&v);
  out.push_back(&m.prior_mean);
  for (double& v : m.hyper) out.push_back(&v);
  for (auto& point : m.field_support) {
    for (double& v : point) out.push_back(&v);
  }
  for (double& v : m.field_weight) out.push_back(&v);
  out.push_back(&m.field_prior);
  for (double& v : m.field_hyper) out.push_back(&v);
  for (auto& row : m.field_factor) {  // the field's variance: a NaN there is rejected as in its mean
    for (double& v : row) out.push_back(&v);
  }
  return out;
}

std::vector<double*> doubles(landing_msgs::deck_detection_t& m) {
  std::vector<double*> out;
  for (double& v : m.position) out.push_back(&v);
  for (double& v : m.quaternion) out.push_back(&v);
  out.push_back(&m.position_std);
  out.push_back(&m.range);
  return out;
}

std::vector<double*> doubles(landing_msgs::artificial_goal_t& m) {
  return {&m.position[0], &m.position[1], &m.position[2], &m.heave_amplitude, &m.heave_frequency, &m.heave_phase};
}

// Returns how many of the corrupted messages from_lcm did not reject as non_finite (should be 0).
template <class Msg>
int accepted_with_a_non_finite_field(const Msg& valid) {
  int accepted = 0;
  const std::size_t fields = [&] { Msg m = valid; return doubles(m).size(); }();
  for (std::size_t i = 0; i < fields; ++i) {
    for (double bad : {kNan, kInf, -kInf}) {
      Msg m = valid;
      *doubles(m)[i] = bad;
      const auto checked = from_lcm(m);
      if (checked || checked.reason() != Rejection::non_finite) {
        std::printf("  field %zu = %g accepted, or rejected for another reason\n", i, bad);
        ++accepted;
      }
    }
  }
  return accepted;
}

template <class Msg>
std::vector<uint8_t> bytes_of(const Msg& msg) {
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

template <class Msg>
Rejection decode_rejection(const std::vector<uint8_t>& bytes) {
  const Checked<Msg> msg = decode<Msg>(bytes.data(), static_cast<int>(bytes.size()));
  CHECK(!msg);
  return msg.reason();
}

}  // namespace

TEST(multirotor_state_round_trip_is_exact) {
  const MultirotorState s = multirotor_sample();
  const auto direct = from_lcm(to_lcm(s));
  CHECK(direct && same(*direct, s));
  const auto wire = from_lcm(through_bytes(to_lcm(s)));
  CHECK(wire && same(*wire, s));
}

TEST(usv_state_round_trip_is_exact) {
  const UsvState s = usv_sample();
  const auto direct = from_lcm(to_lcm(s));
  CHECK(direct && same(*direct, s));
  const auto wire = from_lcm(through_bytes(to_lcm(s)));
  CHECK(wire && same(*wire, s));
}

TEST(goal_round_trip_is_exact_for_both_senders) {
  for (Sender sender : {Sender::Uav, Sender::Usv}) {
    const Goal g = goal_sample(sender);
    const auto direct = from_lcm(to_lcm(g));
    CHECK(direct && same(*direct, g));
    const auto wire = from_lcm(through_bytes(to_lcm(g)));
    CHECK(wire && same(*wire, g));
  }
}

TEST(wave_map_round_trip_is_exact) {
  const WaveMap m = wave_map_sample();
  const auto direct = from_lcm(to_lcm(m));
  CHECK(direct && same(*direct, m));
  const auto wire = from_lcm(through_bytes(to_lcm(m)));
  CHECK(wire && same(*wire, m));
}

TEST(deck_detection_round_trip_is_exact) {
  const DeckDetection d = detection_sample();
  const auto direct = from_lcm(to_lcm(d));
  CHECK(direct && same(*direct, d));
  const auto wire = from_lcm(through_bytes(to_lcm(d)));
  CHECK(wire && same(*wire, d));
}

TEST(a_deck_detection_off_unit_length_with_a_bad_std_range_or_image_time_is_rejected) {
  const landing_msgs::deck_detection_t valid = to_lcm(detection_sample());
  auto rejection = [&](auto edit) {
    landing_msgs::deck_detection_t m = valid;
    edit(m);
    const auto checked = from_lcm(m);
    CHECK(!checked);
    return checked.reason();
  };
  CHECK(rejection([](auto& m) { m.quaternion[0] *= 1.01; }) == Rejection::quaternion);
  CHECK(rejection([](auto& m) { m.position_std = 0.0; }) == Rejection::field);
  CHECK(rejection([](auto& m) { m.range = -1e-9; }) == Rejection::field);
  CHECK(rejection([](auto& m) { m.image_utime = m.utime + 1; }) == Rejection::field);
  CHECK(rejection([](auto& m) { m.image_utime = -1; }) == Rejection::field);
  landing_msgs::deck_detection_t same_time = valid;
  same_time.image_utime = same_time.utime;  // no latency at all
  CHECK(from_lcm(same_time).has_value());
}

TEST(a_nan_or_infinite_field_is_rejected) {
  CHECK(accepted_with_a_non_finite_field(to_lcm(detection_sample())) == 0);
  CHECK(accepted_with_a_non_finite_field(to_lcm(multirotor_sample())) == 0);
  CHECK(accepted_with_a_non_finite_field(to_lcm(usv_sample())) == 0);
  CHECK(accepted_with_a_non_finite_field(to_lcm(goal_sample(Sender::Usv))) == 0);
  CHECK(accepted_with_a_non_finite_field(to_lcm(wave_map_sample())) == 0);
}

TEST(a_wave_map_with_a_hyperparameter_not_positive_a_negative_count_or_an_unknown_model_is_rejected) {
  const auto rejected_as_field = [](const landing_msgs::wave_map_t& msg) {
    const auto checked = from_lcm(msg);
    return !checked && checked.reason() == Rejection::field;
  };
  for (bool field : {false, true}) {
    const std::size_t n = field ? wave_map_sample().field_hyper.size() : wave_map_sample().hyper.size();
    for (std::size_t i = 0; i < n; ++i) {
      for (double bad : {0.0, -1e-300, -5.0}) {
        landing_msgs::wave_map_t msg = to_lcm(wave_map_sample());
        (field ? msg.field_hyper : msg.hyper)[i] = bad;
        CHECK(rejected_as_field(msg));
      }
    }
  }
  landing_msgs::wave_map_t msg = to_lcm(wave_map_sample());
  msg.n_observations = -1;
  CHECK(rejected_as_field(msg));
  msg = to_lcm(wave_map_sample());
  msg.model = 3;
  CHECK(rejected_as_field(msg));
}

TEST(a_wave_map_whose_counts_disagree_with_its_arrays_does_not_decode) {
  std::vector<uint8_t> bytes = bytes_of(to_lcm(wave_map_sample()));
  bytes.resize(bytes.size() - 9);  // the last support points, weights or hyperparameters cut off
  CHECK(decode_rejection<landing_msgs::wave_map_t>(bytes) == Rejection::malformed);
}

TEST(a_quaternion_off_unit_length_by_more_than_1e_3_is_rejected) {
  const landing_msgs::multirotor_state_t unit = to_lcm(multirotor_sample());
  auto scaled = [&](double factor) {
    landing_msgs::multirotor_state_t m = unit;
    for (double& q : m.quaternion) q *= factor;
    return from_lcm(m).has_value();
  };
  CHECK(scaled(1.0 + 0.9e-3) && scaled(1.0 - 0.9e-3));
  CHECK(!scaled(1.0 + 1.1e-3) && !scaled(1.0 - 1.1e-3));
  CHECK(!scaled(0.0));
  CHECK(scaled(-1.0));  // -q is the same rotation
  landing_msgs::multirotor_state_t m = unit;
  m.quaternion[0] *= 2;
  CHECK(from_lcm(m).reason() == Rejection::quaternion);
}

TEST(a_goal_from_an_unknown_sender_is_rejected) {
  landing_msgs::artificial_goal_t m = to_lcm(goal_sample(Sender::Uav));
  for (int8_t sender : {int8_t{0}, int8_t{3}, int8_t{-1}, int8_t{127}}) {
    m.sender = sender;
    const auto goal = from_lcm(m);
    CHECK(!goal && goal.reason() == Rejection::sender);
  }
}

TEST(a_goal_with_a_negative_heave_amplitude_or_frequency_is_rejected) {
  for (double landing_msgs::artificial_goal_t::*field :
       {&landing_msgs::artificial_goal_t::heave_amplitude, &landing_msgs::artificial_goal_t::heave_frequency}) {
    landing_msgs::artificial_goal_t m = to_lcm(goal_sample(Sender::Usv));
    m.*field = -1e-300;
    const auto goal = from_lcm(m);
    CHECK(!goal && goal.reason() == Rejection::field);
    m.*field = 0.0;
    CHECK(from_lcm(m));
  }
}

TEST(a_goal_whose_tilt_forecast_is_too_long_stepless_negative_or_not_finite_is_rejected) {
  const landing_msgs::artificial_goal_t good = to_lcm(goal_sample(Sender::Usv));
  CHECK(from_lcm(good));
  landing_msgs::artificial_goal_t m = good;
  m.tilt_forecast_count = bus::kMaxTiltForecast + 1;
  m.roll_forecast.assign(m.tilt_forecast_count, 0.0f);
  m.pitch_forecast = m.roll_forecast_std = m.pitch_forecast_std = m.roll_forecast;
  CHECK(from_lcm(m).reason() == Rejection::field);
  m = good;
  m.tilt_forecast_step = 0.0f;
  CHECK(from_lcm(m).reason() == Rejection::field);
  m = good;
  m.pitch_forecast_std[1] = -1e-6f;
  CHECK(from_lcm(m).reason() == Rejection::field);
  m = good;
  m.roll_forecast[0] = std::numeric_limits<float>::quiet_NaN();
  CHECK(from_lcm(m).reason() == Rejection::non_finite);
}

TEST(decode_tells_bytes_of_another_type_from_bytes_that_do_not_decode) {
  using State = landing_msgs::multirotor_state_t;
  const std::vector<uint8_t> valid = bytes_of(to_lcm(multirotor_sample()));
  const Checked<State> decoded = decode<State>(valid.data(), static_cast<int>(valid.size()));
  CHECK(decoded && same(*from_lcm(*decoded), multirotor_sample()));

  CHECK(decode_rejection<State>({}) == Rejection::fingerprint);
  CHECK(decode_rejection<State>({valid.begin(), valid.begin() + 7}) == Rejection::fingerprint);
  CHECK(decode_rejection<State>(bytes_of(to_lcm(usv_sample()))) == Rejection::fingerprint);
  std::vector<uint8_t> flipped = valid;
  flipped[3] ^= 0x10;
  CHECK(decode_rejection<State>(flipped) == Rejection::fingerprint);
  for (std::size_t size : {std::size_t{8}, std::size_t{9}, valid.size() - 1}) {
    CHECK(decode_rejection<State>({valid.begin(), valid.begin() + size}) == Rejection::malformed);
  }
}

TEST(status_and_commands_carry_their_dimensions) {
  Status s;
  s.utime = kUtime;
  s.state_utime = kUtime - 1;
  s.vehicle = Sender::Usv;
  s.mode = Mode::HoldPrevious;
  s.cost_names = {"track", "coop", "tilt"};
  s.cost_values = {812.5, 40.1, 0.0};
  s.predicted_states = std::vector<std::vector<double>>(21, std::vector<double>(8, 0.5));
  s.predicted_inputs = std::vector<std::vector<double>>(20, {60.0, -61.5});
  s.prediction_dt = 0.1;
  const landing_msgs::controller_status_t m = through_bytes(to_lcm(s));
  CHECK(m.n_costs == 3 && m.cost_names == s.cost_names && m.cost_values == s.cost_values);
  CHECK(m.n_predicted == 21 && m.state_dim == 8 && m.predicted_states == s.predicted_states);
  CHECK(m.n_inputs == 20 && m.input_dim == 2 && m.predicted_inputs == s.predicted_inputs);
  CHECK(m.vehicle == landing_msgs::artificial_goal_t::SENDER_USV);
  CHECK(m.mode == landing_msgs::controller_status_t::MODE_HOLD_PREVIOUS);

  SentCounts sent({"UAV_GOAL", "UAV_STATUS"});
  sent.count("UAV_STATUS");
  sent.count("UAV_STATUS");
  sent.count("UAV_GOAL");
  landing_msgs::controller_status_t stamped = to_lcm(s);
  sent.stamp(stamped);
  const landing_msgs::controller_status_t counts = through_bytes(stamped);
  CHECK(counts.n_sent_channels == 2 && counts.sent_channels == std::vector<std::string>({"UAV_GOAL", "UAV_STATUS"}));
  CHECK(counts.sent == std::vector<int32_t>({1, 2}));
  CHECK(through_bytes(to_lcm(s)).n_sent_channels == 0);

  const landing_msgs::controller_status_t ready = through_bytes(to_lcm(Status{}));
  CHECK(ready.n_predicted == 0 && ready.state_dim == 0 && ready.n_inputs == 0 && ready.input_dim == 0);
  CHECK(ready.rejected_messages == 0 && ready.rejections == std::vector<int32_t>(bus::kRejectionCount, 0));

  Status counted;
  counted.rejections[static_cast<int>(Rejection::stale)] = 7;
  counted.rejections[static_cast<int>(Rejection::area)] = 2;
  const landing_msgs::controller_status_t rejections = through_bytes(to_lcm(counted));
  CHECK(rejections.rejected_messages == 9 && rejections.n_rejection_reasons == bus::kRejectionCount);
  for (int i = 0; i < bus::kRejectionCount; ++i) {
    CHECK(rejections.rejection_reasons[i] == bus::kRejectionNames[i]);
    CHECK(rejections.rejections[i] == counted.rejections[i]);
  }
  CHECK(rejections.rejection_reasons[static_cast<int>(Rejection::stale)] == "stale");

  const Command c{kUtime, kUtime - 2, {9.7, 0.01, -0.12, 0.0}};
  const landing_msgs::multirotor_command_t uav = through_bytes(to_multirotor_command(c));
  CHECK(uav.utime == kUtime && uav.state_utime == kUtime - 2);
  CHECK(uav.thrust == 9.7 && uav.body_rate[0] == 0.01 && uav.body_rate[1] == -0.12 && uav.body_rate[2] == 0.0);
  const landing_msgs::usv_command_t usv = through_bytes(to_usv_command({kUtime, kUtime - 2, {80.0, -79.5}}));
  CHECK(usv.propeller_speed[0] == 80.0 && usv.propeller_speed[1] == -79.5);
}

RUN_TESTS()
