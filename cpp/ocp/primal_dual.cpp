#include "primal_dual.hpp"

#include <cmath>
#include <stdexcept>

namespace landing {

namespace {

// Blocks k = 0..count-1 of `size` values at offset(k), each scaled by sign(k).
template <class Offset, class Sign>
void shift_blocks(const double* in, double* out, int count, int size, double stages, Offset offset, Sign sign) {
  for (int k = 0; k < count; ++k) {
    const double t = k + stages;
    int i = static_cast<int>(std::floor(t));
    double a = t - i;
    if (i >= count - 1) {
      i = count - 1;
      a = 0.0;
    }
    const int j = a > 0.0 ? i + 1 : i;
    for (int e = 0; e < size; ++e) {
      const double value = (1.0 - a) * sign(i) * in[offset(i) + e] + a * sign(j) * in[offset(j) + e];
      out[offset(k) + e] = sign(k) * value;
    }
  }
}

}  // namespace

void shift_primal_dual(const NlpLayout& l, const PrimalDual& in, double stages, PrimalDual& out) {
  if (!(stages >= 0.0)) throw std::invalid_argument("the warm-start shift must be >= 0 stages");
  out = in;
  const int N = l.horizon;
  const auto plus = [](int) { return 1.0; };
  const auto x_at = [&](int k) { return l.x(k); };
  const auto u_at = [&](int k) { return l.u(k); };
  for (auto member : {&PrimalDual::w, &PrimalDual::z_lower, &PrimalDual::z_upper}) {
    shift_blocks((in.*member).data(), (out.*member).data(), N + 1, l.nx, stages, x_at, plus);
    shift_blocks((in.*member).data(), (out.*member).data(), N, l.nu, stages, u_at, plus);
  }
  // Costate p_k: rows of x_0 - x_init for k = 0, rows of f_{k-1} - x_k after.
  const auto costate_at = [&](int k) { return k == 0 ? l.init_rows() : l.stage_rows(k - 1); };
  const auto costate_sign = [](int k) { return k == 0 ? -1.0 : 1.0; };
  shift_blocks(in.lambda.data(), out.lambda.data(), N + 1, l.nx, stages, costate_at, costate_sign);
  const auto path_at = [&](int k) { return l.stage_rows(k) + l.nx; };
  shift_blocks(in.lambda.data(), out.lambda.data(), N, l.nh_stage, stages, path_at, plus);
}

}  // namespace landing
