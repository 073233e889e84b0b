// The assembled derivatives against finite differences of the assembled values.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "check.hpp"
#include "scenarios.hpp"
#include "shooting_nlp.hpp"
#include "vehicles.hpp"

using namespace landing;

namespace {

using Vector = std::vector<double>;

// Dense views of what the NLP hands Ipopt.
class DenseNlp {
 public:
  DenseNlp(const std::string& vehicle, int horizon, const Vector& sample_times)
      : problem_(ocp_descriptor(vehicle)), instance_(problem_, horizon) {
    const test::Start start = vehicle == "uav" ? test::configure_uav(instance_) : test::configure_usv(instance_);
    instance_.set_initial_state(start.x_init);
    instance_.set_samples(sample_times, Vector(sample_times.size(), 30.0));
    nlp_ = new ShootingNlp(problem_, instance_, 1e19);
    nlp_->prepare();
    nlp_->get_nlp_info(n_, m_, nnz_jac_, nnz_hess_, style_);
  }

  int n() const { return n_; }
  int m() const { return m_; }

  double f(const Vector& w) {
    double value = 0.0;
    CHECK(nlp_->eval_f(n_, w.data(), true, value));
    return value;
  }
  Vector grad(const Vector& w) {
    Vector out(n_);
    CHECK(nlp_->eval_grad_f(n_, w.data(), true, out.data()));
    return out;
  }
  Vector g(const Vector& w) {
    Vector out(m_);
    CHECK(nlp_->eval_g(n_, w.data(), true, m_, out.data()));
    return out;
  }
  // Row-major m x n.
  Vector jacobian(const Vector& w) {
    std::vector<int> rows(nnz_jac_), cols(nnz_jac_);
    Vector values(nnz_jac_), dense(m_ * n_, 0.0);
    CHECK(nlp_->eval_jac_g(n_, nullptr, false, m_, nnz_jac_, rows.data(), cols.data(), nullptr));
    CHECK(nlp_->eval_jac_g(n_, w.data(), true, m_, nnz_jac_, nullptr, nullptr, values.data()));
    for (int e = 0; e < nnz_jac_; ++e) dense[rows[e] * n_ + cols[e]] += values[e];
    return dense;
  }
  // Row-major n x n, both triangles.
  Vector hessian(const Vector& w, double sigma, const Vector& lambda) {
    std::vector<int> rows(nnz_hess_), cols(nnz_hess_);
    Vector values(nnz_hess_), dense(n_ * n_, 0.0);
    CHECK(nlp_->eval_h(n_, nullptr, false, 0, m_, nullptr, false, nnz_hess_, rows.data(), cols.data(), nullptr));
    CHECK(nlp_->eval_h(n_, w.data(), true, sigma, m_, lambda.data(), true, nnz_hess_, nullptr, nullptr, values.data()));
    for (int e = 0; e < nnz_hess_; ++e) {
      CHECK(rows[e] >= cols[e]);
      dense[rows[e] * n_ + cols[e]] += values[e];
      if (rows[e] != cols[e]) dense[cols[e] * n_ + rows[e]] += values[e];
    }
    return dense;
  }
  // sigma grad f + J' lambda.
  Vector lagrangian_gradient(const Vector& w, double sigma, const Vector& lambda) {
    Vector out = grad(w);
    const Vector jac = jacobian(w);
    for (int j = 0; j < n_; ++j) {
      out[j] *= sigma;
      for (int i = 0; i < m_; ++i) out[j] += jac[i * n_ + j] * lambda[i];
    }
    return out;
  }

 private:
  OcpProblem problem_;
  OcpInstance instance_;
  Ipopt::SmartPtr<ShootingNlp> nlp_;
  Ipopt::Index n_ = 0, m_ = 0, nnz_jac_ = 0, nnz_hess_ = 0;
  Ipopt::TNLP::IndexStyleEnum style_ = Ipopt::TNLP::C_STYLE;
};

// Central difference of `fn` (R^n -> R^k) along w_j, as column j of a row-major k x n matrix.
template <class Fn>
Vector central_differences(Fn fn, const Vector& w, int k) {
  const int n = static_cast<int>(w.size());
  Vector out(k * n);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * std::max(1.0, std::fabs(w[j]));
    Vector plus = w, minus = w;
    plus[j] += h;
    minus[j] -= h;
    const Vector a = fn(plus), b = fn(minus);
    for (int i = 0; i < k; ++i) out[i * n + j] = (a[i] - b[i]) / (2 * h);
  }
  return out;
}

// max |a - b| relative to the largest entry of b.
double relative_error(const Vector& a, const Vector& b) {
  double err = 0.0, scale = 1.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    err = std::max(err, std::fabs(a[i] - b[i]));
    scale = std::max(scale, std::fabs(b[i]));
  }
  return err / scale;
}

Vector random_vector(std::mt19937& rng, int n, double sd) {
  std::normal_distribution<double> normal(0.0, sd);
  Vector v(n);
  for (double& x : v) x = normal(rng);
  return v;
}

void check_against_finite_differences(const std::string& vehicle, int horizon, const Vector& sample_times) {
  DenseNlp nlp(vehicle, horizon, sample_times);
  std::mt19937 rng(7);
  const Vector w = random_vector(rng, nlp.n(), 1.0);
  const Vector lambda = random_vector(rng, nlp.m(), 1.0);
  const double sigma = 0.7;
  const auto f = [&](const Vector& x) { return Vector{nlp.f(x)}; };
  const auto g = [&](const Vector& x) { return nlp.g(x); };
  const auto lagrangian_gradient = [&](const Vector& x) { return nlp.lagrangian_gradient(x, sigma, lambda); };
  const std::string label = vehicle + " N=" + std::to_string(horizon) + " samples=" + std::to_string(sample_times.size());
  const double grad_error = relative_error(nlp.grad(w), central_differences(f, w, 1));
  const double jac_error = relative_error(nlp.jacobian(w), central_differences(g, w, nlp.m()));
  const double hess_error = relative_error(nlp.hessian(w, sigma, lambda), central_differences(lagrangian_gradient, w, nlp.n()));
  std::printf("  %s: gradient %.1e, Jacobian %.1e, Hessian %.1e\n", label.c_str(), grad_error, jac_error, hess_error);
  CHECK(grad_error < 1e-7);
  CHECK(jac_error < 1e-7);
  CHECK(hess_error < 1e-7);
}

}  // namespace

TEST(uav_derivatives_match_finite_differences) {
  check_against_finite_differences("uav", 1, {});
  check_against_finite_differences("uav", 4, {0.3, 1.1});
}

TEST(usv_derivatives_match_finite_differences) {
  check_against_finite_differences("usv", 1, {0.5});
  check_against_finite_differences("usv", 4, {});
}

TEST(initial_state_rows_are_x0_minus_x_init) {
  DenseNlp nlp("uav", 2, {});
  Vector w(nlp.n(), 0.0);
  const Vector g = nlp.g(w);
  const Vector x_init = {30, 0, 5, 0, 0, 0, 1, 0, 0, 0};
  for (int i = 0; i < 10; ++i) CHECK_NEAR(g[i], -x_init[i], 0.0);
}

RUN_TESTS()
