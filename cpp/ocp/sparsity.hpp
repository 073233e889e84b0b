// Compressed-column sparsity of a CasADi-generated function's argument or result.
#pragma once

#include <vector>

#include "ocp_descriptor.h"

namespace landing {

struct Sparsity {
  int nrow = 0;
  int ncol = 0;
  std::vector<int> colind;  // ncol + 1 column starts
  std::vector<int> row;     // row of each nonzero

  // Reads CasADi's encoding {nrow, ncol, colind..., row...}, including the
  // compact form {nrow, ncol, 1} that CasADi 3.7 emits for dense matrices.
  static Sparsity from_casadi(const landing_casadi_int* encoded);

  int nnz() const { return static_cast<int>(row.size()); }
  bool is_dense() const { return nnz() == nrow * ncol; }
  bool is_dense_column(int n) const { return ncol == 1 && nrow == n && is_dense(); }
  bool is_lower_triangular() const;
  // Column of each nonzero, in nonzero order.
  std::vector<int> columns() const;
};

}  // namespace landing
