// The warm-start shift on a hand-made primal-dual point.
#include "check.hpp"
#include "primal_dual.hpp"

using namespace landing;

namespace {

// nx = 2, nu = 1, one goal, N = 3, one path constraint per stage, one terminal, one goal constraint.
const NlpLayout kLayout(2, 1, 1, 3, 1, 1, 1);

// x_k[e] = 10 k + e, u_k = 100 + 10 k, costate p_k[e] = 10 k + e + 0.5, path multiplier 200 + 10 k.
PrimalDual hand_made() {
  const NlpLayout& l = kLayout;
  PrimalDual pd;
  pd.resize(l);
  pd.w[l.goal()] = -7;
  for (int k = 0; k <= l.horizon; ++k) {
    for (int e = 0; e < l.nx; ++e) pd.w[l.x(k) + e] = 10 * k + e;
  }
  for (int k = 0; k < l.horizon; ++k) pd.w[l.u(k)] = 100 + 10 * k;
  for (int i = 0; i < l.n_w(); ++i) {
    pd.z_lower[i] = pd.w[i] + 1000;
    pd.z_upper[i] = pd.w[i] + 2000;
  }
  for (int e = 0; e < l.nx; ++e) pd.lambda[l.init_rows() + e] = -(e + 0.5);
  for (int k = 0; k < l.horizon; ++k) {
    for (int e = 0; e < l.nx; ++e) pd.lambda[l.stage_rows(k) + e] = 10 * (k + 1) + e + 0.5;
    pd.lambda[l.stage_rows(k) + l.nx] = 200 + 10 * k;
  }
  pd.lambda[l.terminal_rows()] = -1;
  pd.lambda[l.goal_rows()] = -2;
  return pd;
}

PrimalDual shifted(double stages) {
  PrimalDual out;
  out.resize(kLayout);
  shift_primal_dual(kLayout, hand_made(), stages, out);
  return out;
}

// The hand-made sequences evaluated at k + stages, clamped to the last stage.
double at(double k, double stages, int last) { return k + stages < last ? k + stages : last; }

}  // namespace

TEST(zero_shift_is_the_identity) {
  const PrimalDual in = hand_made(), out = shifted(0.0);
  CHECK(out.w == in.w);
  CHECK(out.z_lower == in.z_lower);
  CHECK(out.z_upper == in.z_upper);
  CHECK(out.lambda == in.lambda);
}

TEST(fractional_shift_interpolates_and_repeats_the_last_stage) {
  for (const double s : {0.2, 1.0, 2.5}) {
    const NlpLayout& l = kLayout;
    const PrimalDual out = shifted(s);
    for (int k = 0; k <= l.horizon; ++k) {
      for (int e = 0; e < l.nx; ++e) {
        const double expected = 10 * at(k, s, l.horizon) + e;
        CHECK_NEAR(out.w[l.x(k) + e], expected, 1e-12);
        CHECK_NEAR(out.z_lower[l.x(k) + e], expected + 1000, 1e-12);
        CHECK_NEAR(out.z_upper[l.x(k) + e], expected + 2000, 1e-12);
      }
    }
    for (int k = 0; k < l.horizon; ++k) {
      CHECK_NEAR(out.w[l.u(k)], 100 + 10 * at(k, s, l.horizon - 1), 1e-12);
      CHECK_NEAR(out.lambda[l.stage_rows(k) + l.nx], 200 + 10 * at(k, s, l.horizon - 1), 1e-12);
    }
    CHECK(out.w[l.goal()] == -7);
    CHECK(out.lambda[l.terminal_rows()] == -1);
    CHECK(out.lambda[l.goal_rows()] == -2);
  }
}

TEST(constraint_multipliers_shift_as_one_costate_sequence) {
  const NlpLayout& l = kLayout;
  const double s = 0.2;
  const PrimalDual out = shifted(s);
  for (int e = 0; e < l.nx; ++e) {
    CHECK_NEAR(out.lambda[l.init_rows() + e], -(10 * s + e + 0.5), 1e-12);
    for (int k = 0; k < l.horizon; ++k) {
      CHECK_NEAR(out.lambda[l.stage_rows(k) + e], 10 * at(k + 1, s, l.horizon) + e + 0.5, 1e-12);
    }
  }
}

TEST(negative_shift_is_rejected) {
  PrimalDual out;
  out.resize(kLayout);
  CHECK_THROWS(shift_primal_dual(kLayout, hand_made(), -0.5, out));
}

RUN_TESTS()
