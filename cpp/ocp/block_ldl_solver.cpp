#include "block_ldl_solver.hpp"

#include <cmath>
#include <stdexcept>

#include <IpCompoundSymMatrix.hpp>
#include <IpExpansionMatrix.hpp>
#include <IpIpoptData.hpp>
#include <IpTripletHelper.hpp>

namespace landing {

namespace {

// A pivot block this much smaller than what formed it counts as singular.
constexpr double kPivotTolerance = 1e-12;

}  // namespace

bool BlockLdlSolver::InitializeImpl(const Ipopt::OptionsList& options, const std::string& prefix) {
  pattern_checked_ = false;
  factorised_ = false;
  options_ = &options;
  prefix_ = prefix;
  mumps_ready_ = false;
  on_mumps_ = false;
  factorisations_since_init_ = 0;
  return true;
}

Ipopt::SymLinearSolver& BlockLdlSolver::mumps() {
  if (!has_fallback() || !options_) throw std::logic_error("block_ldl: no MUMPS to fall back on");
  if (!mumps_ready_) {
    if (!mumps_->Initialize(Jnlst(), IpNLP(), IpData(), IpCq(), *options_, prefix_)) {
      throw std::runtime_error("block_ldl: MUMPS did not initialise");
    }
    mumps_ready_ = true;
  }
  return *mumps_;
}

Ipopt::Index BlockLdlSolver::NumberOfNegEVals() const {
  return on_mumps_ ? mumps_->NumberOfNegEVals() : ldl_.negative_eigenvalues();
}

bool BlockLdlSolver::hand_over_to_mumps() {
  if (!has_fallback() || !fallback_allowed_) return false;
  on_mumps_ = true;
  ++counts_.fallbacks;
  return true;
}

bool BlockLdlSolver::IncreaseQuality() {
  if (on_mumps_) return mumps_->IncreaseQuality();
  return hand_over_to_mumps();
}

void BlockLdlSolver::compare_with_mumps(const Ipopt::SymMatrix& a,
                                        const std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs,
                                        const std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& solutions) {
  std::vector<Ipopt::SmartPtr<const Ipopt::Vector>> b(rhs.begin(), rhs.begin() + 1);
  std::vector<Ipopt::SmartPtr<Ipopt::Vector>> x{solutions[0]->MakeNew()};
  const Ipopt::ESymSolverStatus status = mumps().MultiSolve(a, b, x, false, 0);
  if ((status == Ipopt::SYMSOLVER_SINGULAR) != !factorised_) {
    ++counts_.singular_mismatches;
  } else if (factorised_) {
    ++counts_.inertias_compared;
    if (mumps_->NumberOfNegEVals() != ldl_.negative_eigenvalues()) ++counts_.inertia_mismatches;
  }
}

std::vector<int> BlockLdlSolver::pair_pivots(const Ipopt::SymMatrix& a) const {
  const auto* kkt = dynamic_cast<const Ipopt::CompoundSymMatrix*>(&a);
  if (!kkt || kkt->NComps_Dim() != 4 || !adapter_) {
    throw std::logic_error("block_ldl: expected Ipopt's augmented system [x, s, c, d] of a TNLP");
  }
  int size[4];
  for (int b = 0; b < 4; ++b) size[b] = kkt->GetComp(b, b)->NRows();
  const int os = size[0], oc = os + size[1], od = oc + size[2];
  Ipopt::SmartPtr<const Ipopt::ExpansionMatrix> x_full, x_lower, x_upper, c_g, d_g;
  adapter_->GetPermutationMatrices(x_full, x_lower, x_upper, c_g, d_g);

  std::vector<int> x_of_w(layout_.n_w(), -1);
  for (int i = 0; i < size[0]; ++i) x_of_w[Ipopt::IsValid(x_full) ? x_full->ExpandedPosIndices()[i] : i] = i;
  std::vector<int> partner(a.Dim(), -1);
  const auto pair = [&](int i, int j) {
    partner[i] = j;
    partner[j] = i;
  };
  for (int r = 0; r < size[2]; ++r) {
    const int w = layout_.defined_variable(c_g->ExpandedPosIndices()[r]);
    const int x = w >= 0 ? x_of_w[w] : -1;
    if (x >= 0 && partner[x] < 0) pair(x, oc + r);
  }
  for (int r = 0; r < size[3]; ++r) pair(os + r, od + r);
  // Rows whose variable is fixed: the free variable they weigh most.
  std::vector<int> best(size[2], -1);
  std::vector<double> weight(size[2], 0.0);
  for (std::size_t e = 0; e < rows_.size(); ++e) {
    const int r = rows_[e] - oc, x = cols_[e];
    if (r < 0 || r >= size[2] || x >= os || partner[oc + r] >= 0 || partner[x] >= 0) continue;
    if (std::abs(values_[e]) > weight[r]) {
      weight[r] = std::abs(values_[e]);
      best[r] = x;
    }
  }
  for (int r = 0; r < size[2]; ++r) {
    if (best[r] >= 0 && partner[best[r]] < 0) pair(best[r], oc + r);
  }
  return partner;
}

void BlockLdlSolver::prepare(const Ipopt::SymMatrix& a) {
  const int entries = Ipopt::TripletHelper::GetNumberEntries(a);
  const bool same_size = entries == static_cast<int>(values_.size()) && a.Dim() == ldl_.size();
  values_.resize(entries);
  Ipopt::TripletHelper::FillValues(entries, a, values_.data());
  if (pattern_checked_ && same_size) return;
  triplet_rows_.resize(entries);
  triplet_cols_.resize(entries);
  Ipopt::TripletHelper::FillRowCol(entries, a, triplet_rows_.data(), triplet_cols_.data());
  std::vector<int> rows(triplet_rows_.begin(), triplet_rows_.end()), cols(triplet_cols_.begin(), triplet_cols_.end());
  for (int e = 0; e < entries; ++e) {  // Ipopt's triplets count from 1
    --rows[e];
    --cols[e];
  }
  const bool same_pattern = same_size && rows == rows_ && cols == cols_;
  rows_ = std::move(rows);
  cols_ = std::move(cols);
  // The pairing is kept while the pattern (which the fixed variables shape)
  // stands: a fallback pair chosen by value would otherwise flip from solve to
  // solve and redo the analysis each time (the USV's did, 270 of 293 solves).
  if (!same_pattern) {
    partner_ = pair_pivots(a);
    ldl_.analyse(a.Dim(), rows_, cols_, partner_);
    work_.resize(a.Dim());
  }
  pattern_checked_ = true;
}

Ipopt::ESymSolverStatus BlockLdlSolver::MultiSolve(const Ipopt::SymMatrix& a,
                                                   std::vector<Ipopt::SmartPtr<const Ipopt::Vector>>& rhs,
                                                   std::vector<Ipopt::SmartPtr<Ipopt::Vector>>& solutions,
                                                   bool check_inertia, Ipopt::Index negative_expected) {
  if (on_mumps_) return mumps().MultiSolve(a, rhs, solutions, check_inertia, negative_expected);
  if (!factorised_ || a.GetTag() != factorised_tag_) {
    if (++factorisations_since_init_ == hand_over_at_ && hand_over_to_mumps()) {
      return mumps().MultiSolve(a, rhs, solutions, check_inertia, negative_expected);
    }
    Ipopt::TimedTask& timer = IpData().TimingStats().LinearSystemFactorization();
    timer.Start();
    prepare(a);
    factorised_ = ldl_.factor(values_.data(), kPivotTolerance);
    factorised_tag_ = a.GetTag();
    ++counts_.factorisations;
    timer.End();
    if (compare_inertia_ && !rhs.empty()) compare_with_mumps(a, rhs, solutions);
    if (!factorised_) return Ipopt::SYMSOLVER_SINGULAR;
  }
  if (check_inertia && ldl_.negative_eigenvalues() != negative_expected) return Ipopt::SYMSOLVER_WRONG_INERTIA;
  Ipopt::TimedTask& timer = IpData().TimingStats().LinearSystemBackSolve();
  timer.Start();
  for (std::size_t i = 0; i < rhs.size(); ++i) {
    Ipopt::TripletHelper::FillValuesFromVector(a.Dim(), *rhs[i], work_.data());
    ldl_.solve(work_.data());
    Ipopt::TripletHelper::PutValuesInVector(a.Dim(), work_.data(), *solutions[i]);
  }
  timer.End();
  return Ipopt::SYMSOLVER_SUCCESS;
}

}  // namespace landing
