#include "block_ldl.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace landing {

namespace {

// 2x2 blocks, row-major: C -= A * B.
inline void subtract_product(const double* a, const double* b, double* c) {
  c[0] -= a[0] * b[0] + a[1] * b[2];
  c[1] -= a[0] * b[1] + a[1] * b[3];
  c[2] -= a[2] * b[0] + a[3] * b[2];
  c[3] -= a[2] * b[1] + a[3] * b[3];
}

}  // namespace

void BlockLdl::order_nodes(const std::vector<std::vector<int>>& neighbours) {
  // Minimum degree on the pivot graph, with the elimination graph kept as
  // bitsets: the graphs here have at most a few thousand pivots and it runs
  // once per structure.
  const int m = nodes_;
  const int words = (m + 63) / 64;
  std::vector<std::uint64_t> adjacency(static_cast<std::size_t>(m) * words, 0), alive(words, 0);
  const auto row = [&](int i) { return adjacency.data() + static_cast<std::size_t>(i) * words; };
  for (int i = 0; i < m; ++i) {
    alive[i / 64] |= std::uint64_t{1} << (i % 64);
    for (int j : neighbours[i]) row(i)[j / 64] |= std::uint64_t{1} << (j % 64);
  }
  std::vector<int> degree(m);
  for (int i = 0; i < m; ++i) degree[i] = static_cast<int>(neighbours[i].size());
  std::vector<int> order, adjacent;
  order.reserve(m);
  for (int step = 0; step < m; ++step) {
    int best = -1;
    for (int i = 0; i < m; ++i) {
      if ((alive[i / 64] >> (i % 64) & 1) && (best < 0 || degree[i] < degree[best])) best = i;
    }
    order.push_back(best);
    alive[best / 64] &= ~(std::uint64_t{1} << (best % 64));
    std::uint64_t* clique = row(best);
    for (int w = 0; w < words; ++w) clique[w] &= alive[w];
    adjacent.clear();
    for (int w = 0; w < words; ++w) {
      for (std::uint64_t bits = clique[w]; bits; bits &= bits - 1) adjacent.push_back(w * 64 + __builtin_ctzll(bits));
    }
    for (int q : adjacent) {
      std::uint64_t* r = row(q);
      int count = 0;
      for (int w = 0; w < words; ++w) {
        r[w] = (r[w] | clique[w]) & alive[w];
        count += __builtin_popcountll(r[w]);
      }
      r[q / 64] &= ~(std::uint64_t{1} << (q % 64));
      degree[q] = count - 1;
    }
  }
  position_.assign(m, 0);
  for (int k = 0; k < m; ++k) position_[order[k]] = k;
}

void BlockLdl::analyse(int n, const std::vector<int>& rows, const std::vector<int>& cols,
                       const std::vector<int>& partner) {
  if (rows.size() != cols.size() || static_cast<int>(partner.size()) != n) {
    throw std::invalid_argument("BlockLdl::analyse: rows, cols and partner do not fit n");
  }
  n_ = n;
  // Pivots in the order of their first variable.
  std::vector<int> node_of(n, -1), lane_of(n, 0), first;
  for (int i = 0; i < n; ++i) {
    const int j = partner[i];
    if (j >= n || (j >= 0 && (j == i || partner[j] != i))) {
      throw std::invalid_argument("BlockLdl::analyse: partner of " + std::to_string(i) + " is not mutual");
    }
    if (node_of[i] >= 0) continue;
    node_of[i] = static_cast<int>(first.size());
    first.push_back(i);
    if (j >= 0) {
      node_of[j] = node_of[i];
      lane_of[j] = 1;
    }
  }
  nodes_ = static_cast<int>(first.size());
  std::vector<std::vector<int>> neighbours(nodes_);
  for (std::size_t e = 0; e < rows.size(); ++e) {
    if (rows[e] < 0 || rows[e] >= n || cols[e] < 0 || cols[e] >= n) {
      throw std::invalid_argument("BlockLdl::analyse: entry " + std::to_string(e) + " is outside the matrix");
    }
    const int a = node_of[rows[e]], b = node_of[cols[e]];
    if (a == b) continue;
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  for (std::vector<int>& list : neighbours) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  order_nodes(neighbours);

  var_.assign(2 * nodes_, -1);
  for (int i = 0; i < n; ++i) var_[2 * position_[node_of[i]] + lane_of[i]] = i;

  // Block pattern of the permuted upper triangle, and where each entry goes.
  std::vector<std::vector<int>> column_rows(nodes_);
  for (std::size_t e = 0; e < rows.size(); ++e) {
    const int p = position_[node_of[rows[e]]], q = position_[node_of[cols[e]]];
    column_rows[std::max(p, q)].push_back(std::min(p, q));
  }
  a_start_.assign(nodes_ + 1, 0);
  a_rows_.clear();
  for (int k = 0; k < nodes_; ++k) {
    std::vector<int>& list = column_rows[k];
    list.push_back(k);  // every pivot block is stored, even if empty
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    a_rows_.insert(a_rows_.end(), list.begin(), list.end());
    a_start_[k + 1] = static_cast<int>(a_rows_.size());
  }
  a_values_.assign(4 * a_rows_.size(), 0.0);
  slot_.assign(rows.size(), 0);
  mirror_.assign(rows.size(), -1);
  for (std::size_t e = 0; e < rows.size(); ++e) {
    int r = rows[e], c = cols[e];
    if (position_[node_of[r]] > position_[node_of[c]]) std::swap(r, c);
    const int i = position_[node_of[r]], k = position_[node_of[c]];
    const int block = static_cast<int>(
        std::lower_bound(a_rows_.begin() + a_start_[k], a_rows_.begin() + a_start_[k + 1], i) - a_rows_.begin());
    slot_[e] = 4 * block + 2 * lane_of[r] + lane_of[c];
    if (i == k && lane_of[r] != lane_of[c]) mirror_[e] = 4 * block + 2 * lane_of[c] + lane_of[r];
  }
  symbolic();
}

void BlockLdl::symbolic() {
  // The elimination tree and the rows of each block row of L: the nodes met
  // walking up the tree from each entry of A's block column (Liu's algorithm).
  const int m = nodes_;
  parent_.assign(m, -1);
  std::vector<int> flag(m, -1), count(m, 0), reach;
  const auto walk = [&](int k) {
    reach.clear();
    flag[k] = k;
    for (int p = a_start_[k]; p < a_start_[k + 1]; ++p) {
      for (int i = a_rows_[p]; flag[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        reach.push_back(i);
        flag[i] = k;
      }
    }
    // Ascending is a topological order: a node's descendants come before it.
    std::sort(reach.begin(), reach.end());
  };
  for (int k = 0; k < m; ++k) {
    walk(k);
    for (int i : reach) ++count[i];
  }
  l_start_.assign(m + 1, 0);
  for (int k = 0; k < m; ++k) l_start_[k + 1] = l_start_[k] + count[k];
  l_rows_.assign(l_start_[m], 0);
  row_start_.assign(m + 1, 0);
  row_nodes_.clear();
  row_slots_.clear();
  std::fill(flag.begin(), flag.end(), -1);
  std::fill(count.begin(), count.end(), 0);
  for (int k = 0; k < m; ++k) {
    walk(k);
    for (int i : reach) {
      const int p = l_start_[i] + count[i]++;
      l_rows_[p] = k;
      row_nodes_.push_back(i);
      row_slots_.push_back(p);
    }
    row_start_[k + 1] = static_cast<int>(row_nodes_.size());
  }
  l_values_.assign(4 * static_cast<std::size_t>(l_start_[m]), 0.0);
  d_inverse_.assign(4 * static_cast<std::size_t>(m), 0.0);
  y_.assign(4 * static_cast<std::size_t>(m), 0.0);
  x_.assign(2 * static_cast<std::size_t>(m), 0.0);
}

bool BlockLdl::factor(const double* values, double tolerance) {
  std::fill(a_values_.begin(), a_values_.end(), 0.0);
  for (std::size_t e = 0; e < slot_.size(); ++e) {
    a_values_[slot_[e]] += values[e];
    if (mirror_[e] >= 0) a_values_[mirror_[e]] += values[e];
  }
  const int m = nodes_;
  std::fill(y_.begin(), y_.end(), 0.0);  // a failed factorisation may leave it dirty
  negative_ = 0;
  for (int k = 0; k < m; ++k) {
    // Block row k of L by a sparse triangular solve with block column k of A.
    for (int p = a_start_[k]; p < a_start_[k + 1]; ++p) {
      double* y = &y_[4 * a_rows_[p]];
      const double* a = &a_values_[4 * p];
      for (int c = 0; c < 4; ++c) y[c] += a[c];
    }
    double d[4] = {y_[4 * k], y_[4 * k + 1], y_[4 * k + 2], y_[4 * k + 3]};
    std::fill_n(y_.begin() + 4 * k, 4, 0.0);
    // How large the terms that formed each entry were: a pivot much smaller
    // than them is lost to cancellation.
    double size[4] = {std::abs(d[0]), std::abs(d[1]), std::abs(d[2]), std::abs(d[3])};
    for (int r = row_start_[k]; r < row_start_[k + 1]; ++r) {
      const int i = row_nodes_[r], slot = row_slots_[r];
      double* yi = &y_[4 * i];
      const double z[4] = {yi[0], yi[1], yi[2], yi[3]};  // D_i L_ki'
      std::fill_n(yi, 4, 0.0);
      for (int p = l_start_[i]; p < slot; ++p) subtract_product(&l_values_[4 * p], z, &y_[4 * l_rows_[p]]);
      const double* di = &d_inverse_[4 * i];
      double* lki = &l_values_[4 * slot];
      lki[0] = z[0] * di[0] + z[2] * di[2];  // L_ki = z' D_i^-1
      lki[1] = z[0] * di[1] + z[2] * di[3];
      lki[2] = z[1] * di[0] + z[3] * di[2];
      lki[3] = z[1] * di[1] + z[3] * di[3];
      double update[4] = {0, 0, 0, 0};
      subtract_product(lki, z, update);
      for (int c = 0; c < 4; ++c) {
        d[c] += update[c];
        size[c] = std::max(size[c], std::abs(update[c]));
      }
    }
    // The pivot block's eigenvalues give its inertia.
    const bool pair = var_[2 * k + 1] >= 0;
    double* inverse = &d_inverse_[4 * k];
    if (!pair) {
      if (!(std::abs(d[0]) > tolerance * size[0])) return false;
      negative_ += d[0] < 0;
      inverse[0] = 1.0 / d[0];
      inverse[1] = inverse[2] = 0.0;
      inverse[3] = 1.0;  // the empty lane stays zero in every block
      continue;
    }
    const double a = d[0], b = 0.5 * (d[1] + d[2]), c = d[3];
    const double mean = 0.5 * (a + c), radius = std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    const double big = mean >= 0 ? mean + radius : mean - radius;
    const double det = a * c - b * b;
    // [h b; b 0] with h >> |b| is fine (its small eigenvalue -b^2/h is exact);
    // singular is a determinant lost against the products that form it.
    const double size_b = std::max(size[1], size[2]);
    if (!(std::abs(det) > tolerance * (size[0] * size[3] + size_b * size_b))) return false;
    const double small = det / big;
    negative_ += (big < 0) + (small < 0);
    inverse[0] = c / det;
    inverse[1] = inverse[2] = -b / det;
    inverse[3] = a / det;
  }
  return true;
}

void BlockLdl::solve(double* b) const {
  const int m = nodes_;
  for (int i = 0; i < 2 * m; ++i) x_[i] = var_[i] >= 0 ? b[var_[i]] : 0.0;
  for (int i = 0; i < m; ++i) {
    const double xi0 = x_[2 * i], xi1 = x_[2 * i + 1];
    for (int p = l_start_[i]; p < l_start_[i + 1]; ++p) {
      const double* l = &l_values_[4 * p];
      double* xl = &x_[2 * l_rows_[p]];
      xl[0] -= l[0] * xi0 + l[1] * xi1;
      xl[1] -= l[2] * xi0 + l[3] * xi1;
    }
  }
  for (int k = 0; k < m; ++k) {
    const double* di = &d_inverse_[4 * k];
    const double x0 = x_[2 * k], x1 = x_[2 * k + 1];
    x_[2 * k] = di[0] * x0 + di[1] * x1;
    x_[2 * k + 1] = di[2] * x0 + di[3] * x1;
  }
  for (int i = m - 1; i >= 0; --i) {
    double xi0 = x_[2 * i], xi1 = x_[2 * i + 1];
    for (int p = l_start_[i]; p < l_start_[i + 1]; ++p) {
      const double* l = &l_values_[4 * p];
      const double* xl = &x_[2 * l_rows_[p]];
      xi0 -= l[0] * xl[0] + l[2] * xl[1];
      xi1 -= l[1] * xl[0] + l[3] * xl[1];
    }
    x_[2 * i] = xi0;
    x_[2 * i + 1] = xi1;
  }
  for (int i = 0; i < 2 * m; ++i) {
    if (var_[i] >= 0) b[var_[i]] = x_[i];
  }
}

}  // namespace landing
