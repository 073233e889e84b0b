// BlockLdl on saddle-point matrices shaped like an OCP's KKT system, checked
// against a dense product (residual) and against inertias known by construction.
#include <random>

#include "block_ldl.hpp"
#include "check.hpp"

using namespace landing;

namespace {

// A symmetric matrix as lower-triangle triplets plus its pairing.
struct Kkt {
  int n = 0;
  std::vector<int> rows, cols, partner;
  std::vector<double> values;

  void add(int r, int c, double v) {
    rows.push_back(std::max(r, c));
    cols.push_back(std::min(r, c));
    values.push_back(v);
  }
  std::vector<double> times(const std::vector<double>& x) const {
    std::vector<double> y(n, 0.0);
    for (std::size_t e = 0; e < values.size(); ++e) {
      y[rows[e]] += values[e] * x[cols[e]];
      if (rows[e] != cols[e]) y[cols[e]] += values[e] * x[rows[e]];
    }
    return y;
  }
};

// A chain of `stages` stages of nx states and nu inputs, x_{k+1} = A x_k + B u_k
// (random A, B), x_0 pinned, a goal variable coupled to every state, states
// without Hessian (`hessian_free`) and H = diag(h). Constraint rows come last.
Kkt ocp_like(int stages, int nx, int nu, double h, bool hessian_free, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int per = nx + nu, n_w = 1 + stages * per + nx, n_g = (stages + 1) * nx;
  Kkt k;
  k.n = n_w + n_g;
  k.partner.assign(k.n, -1);
  const auto x = [&](int s) { return 1 + s * per; };
  k.add(0, 0, h);
  for (int s = 0; s <= stages; ++s) {
    for (int e = 0; e < nx; ++e) {
      if (!hessian_free || e % 2 == 0) k.add(x(s) + e, x(s) + e, h);
      k.add(x(s) + e, 0, 0.01 * u(random));  // coupling to the goal
    }
    for (int e = 0; s < stages && e < nu; ++e) k.add(x(s) + nx + e, x(s) + nx + e, h);
  }
  for (int e = 0; e < nx; ++e) {  // x_0 - x_init = 0
    k.add(n_w + e, x(0) + e, 1.0);
    k.partner[n_w + e] = x(0) + e;
    k.partner[x(0) + e] = n_w + e;
  }
  for (int s = 0; s < stages; ++s) {
    for (int e = 0; e < nx; ++e) {
      const int row = n_w + (s + 1) * nx + e;
      for (int j = 0; j < per; ++j) k.add(row, x(s) + j, (j == e ? 1.0 : 0.0) + 0.05 * u(random));
      k.add(row, x(s + 1) + e, -1.0);
      k.partner[row] = x(s + 1) + e;
      k.partner[x(s + 1) + e] = row;
    }
  }
  return k;
}

double max_residual(const Kkt& k, BlockLdl& ldl, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> b(k.n);
  for (double& v : b) v = u(random);
  std::vector<double> x = b;
  ldl.solve(x.data());
  const std::vector<double> ax = k.times(x);
  double worst = 0.0;
  for (int i = 0; i < k.n; ++i) worst = std::max(worst, std::abs(ax[i] - b[i]));
  return worst;
}

}  // namespace

TEST(solves_an_ocp_kkt_system_with_hessian_free_states) {
  const Kkt k = ocp_like(20, 10, 4, 2.0, true, 1);
  BlockLdl ldl;
  ldl.analyse(k.n, k.rows, k.cols, k.partner);
  CHECK(ldl.factor(k.values.data(), 1e-12));
  CHECK(max_residual(k, ldl, 2) < 1e-9);
  // H > 0 on the null space of J (x_0 is pinned, every other x follows from u):
  // one negative eigenvalue per constraint.
  CHECK(ldl.negative_eigenvalues() == 21 * 10);
}

TEST(counts_the_negative_curvature_of_an_indefinite_hessian) {
  // H = -I: n_w - 210 free directions (inputs and goal) of negative curvature.
  const Kkt k = ocp_like(20, 10, 4, -1.0, false, 3);
  BlockLdl ldl;
  ldl.analyse(k.n, k.rows, k.cols, k.partner);
  CHECK(ldl.factor(k.values.data(), 1e-12));
  CHECK(max_residual(k, ldl, 4) < 1e-9);
  CHECK(ldl.negative_eigenvalues() == 21 * 10 + 20 * 4 + 1);
}

TEST(refactorises_new_values_on_the_same_pattern) {
  Kkt k = ocp_like(8, 4, 2, 1.0, true, 5);
  BlockLdl ldl;
  ldl.analyse(k.n, k.rows, k.cols, k.partner);
  CHECK(ldl.factor(k.values.data(), 1e-12));
  for (double& v : k.values) v *= 3.0;
  CHECK(ldl.factor(k.values.data(), 1e-12));
  CHECK(max_residual(k, ldl, 6) < 1e-9);
}

TEST(reports_a_singular_matrix) {
  Kkt k = ocp_like(5, 4, 2, 1.0, false, 7);
  // A second copy of the first constraint row: J loses rank.
  k.n += 1;
  k.partner.push_back(-1);
  const std::size_t entries = k.values.size();
  const int first_row = 1 + 5 * 6 + 4;
  for (std::size_t e = 0; e < entries; ++e) {
    if (k.rows[e] == first_row) k.add(k.n - 1, k.cols[e], k.values[e]);
  }
  BlockLdl ldl;
  ldl.analyse(k.n, k.rows, k.cols, k.partner);
  CHECK(!ldl.factor(k.values.data(), 1e-12));
}

TEST(rejects_a_partner_that_is_not_mutual) {
  BlockLdl ldl;
  CHECK_THROWS(ldl.analyse(3, {0, 1, 2}, {0, 1, 2}, {1, 2, -1}));
  CHECK_THROWS(ldl.analyse(2, {0, 5}, {0, 1}, {-1, -1}));
}

int main() { return landing::test::run_all(); }
