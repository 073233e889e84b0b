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
#pragma once

#include <string>
#include <vector>

#include <IpAlgBuilder.hpp>
#include <IpSymLinearSolver.hpp>
#include <IpTNLPAdapter.hpp>

#include "block_ldl.hpp"
#include "nlp_layout.hpp"

namespace landing {

class BlockLdlSolver : public Ipopt::SymLinearSolver {
 public:
  explicit BlockLdlSolver(const NlpLayout& layout) : layout_(layout) {}

  // The adapter of the solve about to run (nullptr after it).
  void use_adapter(const Ipopt::TNLPAdapter* adapter) { adapter_ = adapter; }

  bool InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) override;
  Ipopt::ESymSolverStatus MultiSolve(const Ipopt::SymMatrix& a, std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs,
                                     std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& solutions, bool check_inertia,
                                     Ipopt::Index negative_expected) override;
  Ipopt::Index NumberOfNegEVals() const override { return ldl_.negative_eigenvalues(); }
  bool IncreaseQuality() override { return false; }  // no pivot tolerance to raise
  bool ProvidesInertia() const override { return true; }

 private:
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
};

// Ipopt's algorithm with BlockLdlSolver in place of the linear solver its
// options name.
class BlockLdlBuilder : public Ipopt::AlgorithmBuilder {
 public:
  explicit BlockLdlBuilder(const Ipopt::SmartPtr<BlockLdlSolver>& solver) : solver_(solver) {}
  Ipopt::SmartPtr<Ipopt::SymLinearSolver> SymLinearSolverFactory(const Ipopt::Journalist&, const Ipopt::OptionsList&,
                                                                 const std::string&) override {
    return Ipopt::GetRawPtr(solver_);
  }

 private:
  Ipopt::SmartPtr<BlockLdlSolver> solver_;
};

}  // namespace landing
