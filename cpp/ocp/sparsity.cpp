#include "sparsity.hpp"

namespace landing {

Sparsity Sparsity::from_casadi(const landing_casadi_int* encoded) {
  Sparsity s;
  s.nrow = static_cast<int>(encoded[0]);
  s.ncol = static_cast<int>(encoded[1]);
  s.colind.resize(s.ncol + 1);
  // colind[0] is always 0 in the full encoding, so a 1 there marks the compact dense form.
  const bool compact_dense = encoded[2] == 1;
  for (int c = 0; c <= s.ncol; ++c) {
    s.colind[c] = compact_dense ? c * s.nrow : static_cast<int>(encoded[2 + c]);
  }
  s.row.resize(s.colind[s.ncol]);
  for (int k = 0; k < s.nnz(); ++k) {
    s.row[k] = compact_dense ? k % s.nrow : static_cast<int>(encoded[3 + s.ncol + k]);
  }
  return s;
}

bool Sparsity::is_lower_triangular() const {
  const std::vector<int> cols = columns();
  for (int k = 0; k < nnz(); ++k) {
    if (row[k] < cols[k]) return false;
  }
  return nrow == ncol;
}

std::vector<int> Sparsity::columns() const {
  std::vector<int> cols(nnz());
  for (int c = 0; c < ncol; ++c) {
    for (int k = colind[c]; k < colind[c + 1]; ++k) cols[k] = c;
  }
  return cols;
}

}  // namespace landing
