// The multiple-shooting NLP of definition.py as an Ipopt::TNLP, assembled from
// the per-group generated functions for the instance's horizon and samples.
#pragma once

#include <vector>

#include <IpTNLP.hpp>

#include "nlp_layout.hpp"
#include "ocp_instance.hpp"
#include "primal_dual.hpp"

namespace landing {

class ShootingNlp : public Ipopt::TNLP {
 public:
  // `infinity`: Ipopt's nlp_upper_bound_inf; infinite bounds are passed as +-infinity.
  ShootingNlp(OcpProblem& problem, const OcpInstance& instance, double infinity);

  // Call after changing the instance and before solving or evaluating.
  // Returns true if the sparsity structure changed (the number of samples or their group).
  bool prepare();
  const NlpLayout& layout() const { return layout_; }

  // The point get_starting_point hands to Ipopt; duals only if `start_has_duals`.
  PrimalDual& start() { return start_; }
  void set_start_has_duals(bool has) { start_has_duals_ = has; }

  // What finalize_solution received, and the objective of each cost name at it.
  const PrimalDual& solution() const { return solution_; }
  Ipopt::SolverReturn status() const { return status_; }
  int iterations() const { return iterations_; }
  double objective() const { return objective_; }
  const std::vector<double>& costs() const { return costs_; }
  // The largest violation of the constraints there: |g| of the equalities, max(0, -h) of h >= 0.
  double constraint_violation() const { return constraint_violation_; }
  // Wall time spent in the generated functions since the last prepare(), s.
  double eval_seconds() const { return eval_seconds_; }
  // Sets objective(), costs() and constraint_violation() to their values at w (false if the
  // generated code failed there).
  bool evaluate_point(const std::vector<double>& w);
  // The bounds on w that get_bounds_info hands to Ipopt.
  void w_bounds(std::vector<double>& lower, std::vector<double>& upper);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj_value) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad_f) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele_jac,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele_hess, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number* z_L,
                         const Ipopt::Number* z_U, Ipopt::Index m, const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities* ip_cq) override;

 private:
  // One instance of a group: stage k, the terminal, the goal or sample j.
  struct Term {
    int group;
    int index;                 // k for a stage, j for a sample
    std::vector<int> z_index;  // position in w of each entry of z
    const double* q = nullptr;
    const double* weight = nullptr;  // sample weight; nullptr means 1
    int row = -1;         // first row of c in g
    int next_state = -1;  // w index of x_{k+1}, for the dynamics rows
    int jac_offset = 0;   // first Jacobian nonzero of the group function
    int hess_offset = 0;
  };

  void build_terms();
  void add_term(int group, int index, std::vector<int> z_index, int row, int next_state);
  void refresh_term_parameters();
  const double* gather(const Term& term, const double* w);
  bool evaluate_values(const double* w);
  bool evaluate_derivatives(const double* w);
  double violation_of_g() const;
  void invalidate_if(bool new_x);
  double weight(const Term& term) const { return term.weight ? *term.weight : 1.0; }

  OcpProblem& problem_;
  const OcpInstance& instance_;
  const double infinity_;
  NlpLayout layout_;
  int built_samples_ = -1;
  int built_sample_group_ = -1;
  std::vector<Term> terms_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;

  std::vector<std::vector<double>> z_;     // gathered z per group
  std::vector<std::vector<double>> grad_;  // dl/dz per group
  bool values_valid_ = false, derivatives_valid_ = false;
  double f_ = 0.0;
  std::vector<double> g_, grad_f_, jac_values_, costs_;

  PrimalDual start_, solution_;
  bool start_has_duals_ = false;
  double eval_seconds_ = 0.0;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  int iterations_ = 0;
  double objective_ = 0.0;
  double constraint_violation_ = 0.0;
};

}  // namespace landing
