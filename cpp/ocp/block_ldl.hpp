// A sparse symmetric indefinite LDL^T factorisation whose pivots are chosen
// before any value is known: each pivot is one variable or a pair of them.
//
// An interior-point KKT matrix [H J'; J -D] is a saddle point: a constraint
// row has no diagonal of its own, and in an OCP many states have no Hessian
// either, so 1x1 pivots in a fixed order meet zeros. Pairing each constraint
// with the variable it defines (x_{k+1} for f_k - x_{k+1} = 0, the slack for
// an inequality) makes each such pivot a 2x2 block [h b; b -d] with b = -1,
// never singular. This is the block elimination of a Riccati recursion, here
// in a minimum-degree order so that the goal variables, coupled to every
// stage, come last. With the pivots fixed, the pattern of L is known after
// `analyse` and `factor` does arithmetic only: no allocation, no search.
#pragma once

#include <vector>

namespace landing {

class BlockLdl {
 public:
  // The nonzeros of a symmetric n x n matrix, 0-based, each once from either
  // triangle (repeats are summed). partner[i] = j (with partner[j] = i) pairs
  // i and j into one 2x2 pivot; -1 makes i a 1x1 pivot.
  void analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols, const std::vector<int>& partner);

  // Factorises the matrix with these values, in the order of analyse's
  // entries. False if a pivot block has an eigenvalue below `tolerance` times
  // the size of what formed it (the matrix is numerically singular).
  bool factor(const double* values, double tolerance);

  // Negative eigenvalues of the factorised matrix: by Sylvester's law of
  // inertia, those of the pivot blocks.
  int negative_eigenvalues() const { return negative_; }

  // Overwrites b (length n) with the solution of A x = b.
  void solve(double* b) const;

  int size() const { return n_; }

 private:
  void order_nodes(const std::vector<std::vector<int>>& neighbours);
  void symbolic();

  int n_ = 0;      // scalar size
  int nodes_ = 0;  // pivots
  // Node k (in elimination order) holds scalars var_[2k], var_[2k + 1] (-1: none).
  std::vector<int> var_;
  std::vector<int> position_;  // node (analyse's numbering) -> place in the order
  // The upper block triangle of the permuted matrix by block columns, 2x2 each
  // (row-major: [row lane][column lane]).
  std::vector<int> a_start_, a_rows_;
  std::vector<double> a_values_;
  // Entry e of analyse adds its value to a_values_[slot_[e]] and, for the two
  // lanes of one pivot, to its mirror (-1: none).
  std::vector<int> slot_, mirror_;
  // The elimination tree and L by block columns (rows ascending).
  std::vector<int> parent_, l_start_, l_rows_;
  std::vector<double> l_values_, d_inverse_;
  // L by block rows: row k has the columns row_nodes_[row_start_[k]..], ascending,
  // with their blocks at l_values_[4 * row_slots_[..]].
  std::vector<int> row_start_, row_nodes_, row_slots_;
  std::vector<double> y_;  // workspace of factor()
  mutable std::vector<double> x_;  // workspace of solve()
  int negative_ = 0;
};

}  // namespace landing
