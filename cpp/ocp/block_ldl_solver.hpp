// BlockLdl as Ipopt's symmetric linear solver (Ipopt option value
// linear_solver = "block_ldl", handled by OcpSolver).
//
// Ipopt's augmented system has the blocks [x, s, c, d]: variables, slacks,
// equality rows, inequality rows. Each equality row is paired with the
// variable it defines (NlpLayout::defined_variable, mapped through the
// TNLPAdapter because Ipopt drops fixed variables) and each inequality row
// with its slack. An equality row whose variable was dropped pairs with the
// free variable it weighs most. The pattern, pairing and ordering are kept
// across solves and redone only if the pattern changes.
//
// Its pivots are static: no numerical pivoting. When Ipopt asks for a more
// accurate solve (IncreaseQuality: its residual stayed poor after iterative
// refinement), the solver hands the rest of that solve to MUMPS, Ipopt's own
// solver as the options name it, and counts the fallback. With the inertia
// check on, every factorisation is also done by MUMPS and the two numbers of
// negative eigenvalues compared (for tests and ocp_tool; it costs a MUMPS
// factorisation each time). For tests, the hand-over can also be forced at a
// given factorisation of each solve: no KKT system needs it by construction,
// and when one does is up to rounding.
#pragma once

#include <string>
#include <vector>

#include <IpAlgBuilder.hpp>
#include <IpSymLinearSolver.hpp>
#include <IpTNLPAdapter.hpp>

#include "block_ldl.hpp"
#include "nlp_layout.hpp"

namespace landing {

// What the linear solver did since its construction.
struct LinearSolverCounts {
  long factorisations = 0;       // by block_ldl
  long fallbacks = 0;            // solves handed to MUMPS on Ipopt's request for quality
  long inertias_compared = 0;    // with the inertia check on: factorisations both solvers did
  long inertia_mismatches = 0;   // ... whose numbers of negative eigenvalues differ
  long singular_mismatches = 0;  // ... or that only one of them found singular
};

class BlockLdlSolver : public Ipopt::SymLinearSolver {
 public:
  explicit BlockLdlSolver(const NlpLayout& layout) : layout_(layout) {}

  // The adapter of the solve about to run (nullptr after it).
  void use_adapter(const Ipopt::TNLPAdapter* adapter) { adapter_ = adapter; }
  // MUMPS, as Ipopt's AlgorithmBuilder makes it; set once.
  bool has_fallback() const { return Ipopt::IsValid(mumps_); }
  void set_fallback(const Ipopt::SmartPtr<Ipopt::SymLinearSolver>& mumps) { mumps_ = mumps; }
  void check_inertia_against_mumps(bool on) { compare_inertia_ = on; }
  // Off: IncreaseQuality declines, as block_ldl alone would (to measure what the fallback buys).
  void allow_fallback(bool on) { fallback_allowed_ = on; }
  // For tests: the k-th factorisation (k >= 1) since the solver's initialisation for a solve is handed to
  // MUMPS as a request for quality would hand it (so allow_fallback applies); 0: never.
  void hand_over_at_factorisation(long k) { hand_over_at_ = k; }
  const LinearSolverCounts& counts() const { return counts_; }

  bool InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) override;
  Ipopt::ESymSolverStatus MultiSolve(const Ipopt::SymMatrix& a, std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs,
                                     std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& solutions, bool check_inertia,
                                     Ipopt::Index negative_expected) override;
  Ipopt::Index NumberOfNegEVals() const override;
  // First the hand-over to MUMPS, then MUMPS's own pivot tolerance.
  bool IncreaseQuality() override;
  bool ProvidesInertia() const override { return true; }

 private:
  // MUMPS initialised for this solve (once per solve, when first needed).
  Ipopt::SymLinearSolver& mumps();
  // The rest of the solve goes to MUMPS, counted as a fallback; false if there is none or it is not allowed.
  bool hand_over_to_mumps();
  void compare_with_mumps(const Ipopt::SymMatrix& a, const std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs,
                          const std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& solutions);
  // Reads the pattern and values of `a`; re-analyses if pattern or pairing changed.
  void prepare(const Ipopt::SymMatrix& a);
  std::vector<int> pair_pivots(const Ipopt::SymMatrix& a) const;

  const NlpLayout layout_;
  const Ipopt::TNLPAdapter* adapter_ = nullptr;
  BlockLdl ldl_;
  std::vector<int> rows_, cols_, partner_;
  std::vector<Ipopt::Index> triplet_rows_, triplet_cols_;
  std::vector<double> values_, work_;
  bool pattern_checked_ = false;  // in this solve
  bool factorised_ = false;
  Ipopt::TaggedObject::Tag factorised_tag_ = 0;
  Ipopt::SmartPtr<Ipopt::SymLinearSolver> mumps_;
  const Ipopt::OptionsList* options_ = nullptr;  // of the solve running, for MUMPS's initialisation
  std::string prefix_;
  bool mumps_ready_ = false;     // initialised in this solve
  bool on_mumps_ = false;        // this solve was handed to MUMPS
  bool compare_inertia_ = false;
  bool fallback_allowed_ = true;
  long hand_over_at_ = 0;
  long factorisations_since_init_ = 0;
  LinearSolverCounts counts_;
};

// Ipopt's algorithm with BlockLdlSolver in place of the linear solver its
// options name.
class BlockLdlBuilder : public Ipopt::AlgorithmBuilder {
 public:
  explicit BlockLdlBuilder(const Ipopt::SmartPtr<BlockLdlSolver>& solver) : solver_(solver) {}
  Ipopt::SmartPtr<Ipopt::SymLinearSolver> SymLinearSolverFactory(const Ipopt::Journalist& jnlst,
                                                                 const Ipopt::OptionsList& options,
                                                                 const std::string& prefix) override {
    // the options name MUMPS (block_ldl is not Ipopt's): its fallback, made once per process
    if (!solver_->has_fallback()) solver_->set_fallback(AlgorithmBuilder::SymLinearSolverFactory(jnlst, options, prefix));
    return Ipopt::GetRawPtr(solver_);
  }

 private:
  Ipopt::SmartPtr<BlockLdlSolver> solver_;
};

}  // namespace landing
