// A primal-dual point of the NLP in Ipopt's conventions.
#pragma once

#include <vector>

#include "nlp_layout.hpp"

namespace landing {

struct PrimalDual {
  std::vector<double> w;        // primal, NlpLayout order
  std::vector<double> z_lower;  // bound multipliers, one per variable (0 where unbounded)
  std::vector<double> z_upper;
  std::vector<double> lambda;   // constraint multipliers, NlpLayout row order

  void resize(const NlpLayout& layout) {
    w.resize(layout.n_w());
    z_lower.resize(layout.n_w());
    z_upper.resize(layout.n_w());
    lambda.resize(layout.n_g());
  }
};

// `in` shifted forward by `stages` (>= 0, fractional): every stage-indexed
// block k of `out` is `in` interpolated linearly at k + stages, the last stage
// repeated beyond the end; the goal and the terminal/goal multipliers are kept.
// x_{k} and the multipliers of x_0 - x_init and f_k - x_{k+1} are shifted as one
// costate sequence p_k (p_0 = -lambda_init, p_{k+1} = lambda_dyn_k), since
// that is what they are at a solution.
void shift_primal_dual(const NlpLayout& layout, const PrimalDual& in, double stages, PrimalDual& out);

}  // namespace landing
