#ifndef PDM_OPERATORS_OPERATORS_HPP
#define PDM_OPERATORS_OPERATORS_HPP
// Discrete differential operators of an orthogonal primal-dual complex
// (2.8-2.17), as Eigen sparse matrices, written once against the Complex
// concept (power diagrams in any D, weighted triangulations of surfaces).
//
//   laplacian(c)      Δ  (n x n),   Δ_ij = -A_ij/l_ij, Δ_ii = Σ_j A_ij/l_ij   (2.17)
//   divergence(c)     D  (n x nD),  D = ∇_q V                                  (2.8/2.9)
//   gradient(c)       G  (nD x n),  G = -diag(V)^-1 D^T                        (2.15)
//   curl(c)           C  (n x 2n in 2D, 3n x 3n in 3D)                          (2.13)
//   dg_laplacian(c)   L = -DG = D diag(V)^-1 D^T (n x n, two-ring stencil)
//
// Vector fields are stacked per site: entry i*D + k is component k of v_i.
// Δ needs only the facets' area and length, so it applies to any Complex;
// laplacian() builds it from triplets, the capacity solver's Newton systems
// with detail::assemble_laplacian (the same matrix, into reused storage);
// D, G, C also use the sites and the facet centroids b_ij.
//
// Density: every operator has an overload taking DensityMeasures m
// (density/measures.hpp); A_ij, b_ij, V_i are then replaced by A_ij^ρ,
// b_ij^ρ, V_i^ρ, giving Δ^ρ = 2∇_w V^ρ and D^ρ = ∇_q V^ρ (3.4).
//
// Boundaries: Neumann by default (the complex's own boundary, no flux). With
// OperatorOptions::dirichlet, f_i = 0 (v_i = 0) is prescribed on the masked
// cells (Prop. 2.4.4): D, G, C lose the masked columns, and the square
// operators become P Δ P + (I - P) with P = diag(1 - mask), symmetric and
// definite as soon as every connected component has a masked cell.
// Periodic domains: a facet seen by i towards q_j + shift contributes with the
// shifted position; the kernel of Δ is the constants, and Δ q equals the
// shift terms Σ_j A_ij/l_ij shift_ij (closedness of each cell).
// Cells of zero volume get zero rows in G and L (never divided by).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/large_vector.hpp"
#include "pdm/density/measures.hpp"

namespace pdm {

template <class Scalar = double>
using SparseMatrix = Eigen::SparseMatrix<Scalar>;

struct OperatorOptions {
  /// dirichlet[i] != 0 prescribes a zero value at cell i (Prop. 2.4.4).
  /// Empty: Neumann everywhere.
  std::span<const char> dirichlet = {};
};

namespace detail {

template <int D, class Scalar>
struct FacetView {
  std::span<const Facet<D, Scalar>> facets;
  std::span<const Scalar> mass;             // A^ρ (empty: A)
  std::span<const Vec<D, Scalar>> centroid;  // b^ρ (empty: b)
  Scalar area(std::size_t k) const { return mass.empty() ? facets[k].area : mass[k]; }
  const Vec<D, Scalar>& center(std::size_t k) const { return centroid.empty() ? facets[k].centroid : centroid[k]; }
};

template <Complex C>
FacetView<C::dimension, typename C::Scalar> facet_view(const C& c) {
  return {c.facets(), {}, {}};
}

template <Complex C>
FacetView<C::dimension, typename C::Scalar> facet_view(const C& c,
                                                       const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                                       bool need_centroids) {
  const std::size_t f = c.facets().size();
  if (m.facet_mass.size() != f)
    throw invalid_input("operators: the density measures have " + std::to_string(m.facet_mass.size()) +
                        " facet masses for " + std::to_string(f) + " facets (measure with MeasureParts::facets)");
  if (need_centroids && m.facet_centroid.size() != f)
    throw invalid_input("operators: the density measures have " + std::to_string(m.facet_centroid.size()) +
                        " facet centroids for " + std::to_string(f) +
                        " facets (measure with MeasureParts::facet_moments)");
  if (m.mass.size() != std::size_t(c.size()))
    throw invalid_input("operators: the density measures have " + std::to_string(m.mass.size()) + " masses for " +
                        std::to_string(c.size()) + " cells");
  return {c.facets(), std::span<const typename C::Scalar>(m.facet_mass),
          need_centroids ? std::span<const Vec<C::dimension, typename C::Scalar>>(m.facet_centroid)
                         : std::span<const Vec<C::dimension, typename C::Scalar>>()};
}

inline void check_mask(std::span<const char> mask, Index n) {
  if (!mask.empty() && Index(mask.size()) != n)
    throw invalid_input("operators: Dirichlet mask has " + std::to_string(mask.size()) + " entries for " +
                        std::to_string(n) + " cells");
}
inline bool masked(std::span<const char> mask, Index i) { return !mask.empty() && mask[i] != 0; }

/// P A P + (I - P) for a square operator.
template <class Scalar>
void apply_dirichlet_square(SparseMatrix<Scalar>& a, std::span<const char> mask) {
  if (mask.empty()) return;
  a.prune([&](Index r, Index c, const Scalar&) { return !masked(mask, r) && !masked(mask, c); });
  std::vector<Eigen::Triplet<Scalar>> t;
  for (Index i = 0; i < Index(mask.size()); ++i)
    if (mask[i]) t.emplace_back(i, i, Scalar(1));
  SparseMatrix<Scalar> id(a.rows(), a.cols());
  id.setFromTriplets(t.begin(), t.end());
  a += id;
}

/// Δ from triplets, as (2.17) reads: each facet of cells i ≠ j with A_ij ≠ 0
/// adds A_ij/l_ij at (i, i) and (j, j) and -A_ij/l_ij at (i, j) and (j, i)
/// (repeated pairs, periodic images, sum). The diagonal is stored for every cell.
template <int D, class Scalar>
SparseMatrix<Scalar> laplacian_from_triplets(Index n, const FacetView<D, Scalar>& v, std::span<const char> mask) {
  check_mask(mask, n);
  std::vector<Eigen::Triplet<Scalar>> t;
  t.reserve(std::size_t(n) + 4 * v.facets.size());
  for (Index i = 0; i < n; ++i) t.emplace_back(i, i, Scalar(0));
  for (std::size_t k = 0; k < v.facets.size(); ++k) {
    const auto& f = v.facets[k];
    const Scalar a = v.area(k);
    if (a == 0 || f.i == f.j) continue;
    const Scalar w = a / f.length;  // (2.17)
    t.emplace_back(f.i, f.j, -w);
    t.emplace_back(f.j, f.i, -w);
    t.emplace_back(f.i, f.i, w);
    t.emplace_back(f.j, f.j, w);
  }
  SparseMatrix<Scalar> l(n, n);
  l.setFromTriplets(t.begin(), t.end());
  apply_dirichlet_square(l, mask);
  return l;
}

/// The Laplacian of the Newton systems: laplacian_from_triplets' matrix (up
/// to the rounding of the diagonal's sum), assembled column by column into `l`
/// (it is rebuilt at every Newton step of the capacity solver, so it avoids
/// the triplet sort and reuses l's storage: fresh pages of a few hundred MB
/// cost more than the assembly at 10^6 cells): each facet adds -A/l off the
/// diagonal at (i, j) and (j, i); the diagonal is minus the column's sum;
/// repeated pairs (periodic images) are merged, self-facets (i = j) cancel.
/// Cell i is row and column number[i] (a permutation; empty: i): with a
/// spatial numbering in the order of the facets, the assembly walks memory
/// nearly in order.
template <int D, class Scalar>
void assemble_laplacian(SparseMatrix<Scalar>& l, Index n, const FacetView<D, Scalar>& v, std::span<const char> mask,
                        std::span<const Index> number = {}) {
  check_mask(mask, n);
  if (!mask.empty() && !number.empty()) throw invalid_input("assemble_laplacian: a Dirichlet mask with a renumbering");
  using StorageIndex = typename SparseMatrix<Scalar>::StorageIndex;
  // The facets' rows and columns, looked up once, in parallel: number[f.i]
  // jumps through memory (the facets come in spatial order, their cells'
  // indices do not), and the two passes below would pay for it twice.
  LargeVector<std::array<StorageIndex, 2>> ends(v.facets.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, v.facets.size(), 8192), [&](const auto& r) {
    for (std::size_t k = r.begin(); k < r.end(); ++k) {
      const auto& f = v.facets[k];
      ends[k] = number.empty() ? std::array{StorageIndex(f.i), StorageIndex(f.j)}
                               : std::array{StorageIndex(number[std::size_t(f.i)]), StorageIndex(number[std::size_t(f.j)])};
    }
  });
  l.resize(n, n);  // keeps the storage
  StorageIndex* outer = l.outerIndexPtr();
  std::fill(outer, outer + n + 1, StorageIndex(1));  // the diagonal
  outer[0] = 0;
  for (std::size_t k = 0; k < v.facets.size(); ++k) {
    if (v.area(k) == 0 || ends[k][0] == ends[k][1]) continue;
    ++outer[ends[k][0] + 1];
    ++outer[ends[k][1] + 1];
  }
  for (Index c = 0; c < n; ++c) outer[c + 1] += outer[c];
  // Room for 1/8 more entries: the next assembly of a nearby diagram (a few
  // more facets) then reuses this storage instead of fresh pages.
  if (l.data().allocatedSize() < Index(outer[n])) l.reserve(Index(outer[n]) + Index(outer[n]) / 8);
  l.resizeNonZeros(Index(outer[n]));
  StorageIndex* rows = l.innerIndexPtr();
  Scalar* vals = l.valuePtr();
  // outer[c] runs over column c while it fills, then is shifted back.
  for (Index c = 0; c < n; ++c) rows[outer[c]] = StorageIndex(c), vals[outer[c]++] = Scalar(0);
  for (std::size_t k = 0; k < v.facets.size(); ++k) {
    const Scalar a = v.area(k);
    const auto [i, j] = ends[k];
    if (a == 0 || i == j) continue;
    const Scalar w = a / v.facets[k].length;  // (2.17)
    rows[outer[i]] = StorageIndex(j), vals[outer[i]++] = -w;
    rows[outer[j]] = StorageIndex(i), vals[outer[j]++] = -w;
  }
  for (Index c = n; c > 0; --c) outer[c] = outer[c - 1];
  outer[0] = 0;
  // Sort each (short) column by row, merge repeated rows and set the
  // diagonal, columns in parallel, each in place; then close the gaps that
  // merging left (periodic domains only: otherwise no pair repeats).
  std::vector<StorageIndex> kept(static_cast<std::size_t>(n));
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 4096), [&](const tbb::blocked_range<Index>& r) {
    for (Index c = r.begin(); c < r.end(); ++c) {
      const StorageIndex b = outer[c], e = outer[c + 1];
      for (StorageIndex x = b + 1; x < e; ++x)  // insertion sort: columns hold ~7 entries
        for (StorageIndex y = x; y > b && rows[y - 1] > rows[y]; --y)
          std::swap(rows[y - 1], rows[y]), std::swap(vals[y - 1], vals[y]);
      StorageIndex out = b, diagonal = -1;
      Scalar sum = 0;
      for (StorageIndex x = b; x < e; ++x) {
        if (out > b && rows[out - 1] == rows[x]) {
          vals[out - 1] += vals[x];
        } else {
          if (rows[x] == StorageIndex(c)) diagonal = out;
          rows[out] = rows[x], vals[out++] = vals[x];
        }
        sum += vals[x];
      }
      vals[diagonal] = -sum;  // Σ_j A_ij/l_ij: the off-diagonal entries, negated
      kept[std::size_t(c)] = out - b;
    }
  });
  StorageIndex out = 0;
  for (Index c = 0; c < n; ++c) {
    const StorageIndex b = outer[c];
    if (out != b) std::copy(rows + b, rows + b + kept[c], rows + out), std::copy(vals + b, vals + b + kept[c], vals + out);
    outer[c] = out;
    out += kept[c];
  }
  outer[n] = out;
  l.resizeNonZeros(Index(out));
  apply_dirichlet_square(l, mask);
}

/// The divergence (2.9), one facet at a time, from both sides: with
/// c = A/l and q_j' = q_j + shift (b in i's frame),
///   D_ij += c (q_j' - b)^T, D_ii -= c (q_i - b)^T,
///   D_ji += c (q_i - b)^T,  D_jj -= c (q_j' - b)^T.
/// Assembled column block by column block: block s (the D columns of v_s)
/// holds, for every facet of s, r = c (q_s - b) at the row of the other site
/// and -r summed at row s. The facets are bucketed by site in facet order and
/// each block is sorted and merged on its own (in parallel), so sums run in
/// facet order whatever the thread count; entries that are exactly zero are
/// not stored.
template <Complex C>
SparseMatrix<typename C::Scalar> assemble_divergence(const C& c, const FacetView<C::dimension, typename C::Scalar>& v,
                                                     std::span<const char> mask) {
  constexpr int D = C::dimension;
  using Scalar = typename C::Scalar;
  using Point = Vec<D, Scalar>;
  check_mask(mask, c.size());
  const Index n = c.size();
  struct Entry {
    Index row;
    Point r;
  };
  // Bucket s: one slot for row s, then one per facet of s (the other site's row).
  std::vector<Index> first(std::size_t(n) + 1, 0);
  for (std::size_t k = 0; k < v.facets.size(); ++k)
    if (v.area(k) != 0) ++first[std::size_t(v.facets[k].i) + 1], ++first[std::size_t(v.facets[k].j) + 1];
  for (Index s = 0; s < n; ++s) first[std::size_t(s) + 1] += first[std::size_t(s)] + 1;
  std::vector<Entry> entry(static_cast<std::size_t>(first[std::size_t(n)]));
  std::vector<Index> next(first.begin(), first.end() - 1);
  for (Index s = 0; s < n; ++s) entry[std::size_t(next[std::size_t(s)]++)] = {s, Point::Zero()};
  for (std::size_t k = 0; k < v.facets.size(); ++k) {
    const auto& f = v.facets[k];
    const Scalar a = v.area(k);
    if (a == 0) continue;
    const Scalar w = a / f.length;
    const Point& b = v.center(k);
    const Point ri = w * (Point(c.site(f.i)) - b), rj = w * (Point(c.site(f.j)) + f.shift - b);
    entry[std::size_t(next[std::size_t(f.i)]++)] = {f.j, ri};  // D_ji += r_i (block i, row j)
    entry[std::size_t(next[std::size_t(f.j)]++)] = {f.i, rj};  // D_ij += r_j (block j, row i)
  }
  // Per block: the diagonal -Σ r in facet order, rows sorted (stably, so that
  // two facets between the same sites, periodic images, add in facet order),
  // duplicates merged; then the non-zeros per column.
  std::vector<Index> size(std::size_t(n), 0), column_count(std::size_t(n) * D + 1, 0);
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 1024), [&](const tbb::blocked_range<Index>& range) {
    for (Index s = range.begin(); s < range.end(); ++s) {
      Entry* e = entry.data() + first[std::size_t(s)];
      const Index m = first[std::size_t(s) + 1] - first[std::size_t(s)];
      for (Index k = 1; k < m; ++k) e[0].r -= e[k].r;
      std::stable_sort(e, e + m, [](const Entry& x, const Entry& y) { return x.row < y.row; });
      Index kept = 0;
      for (Index k = 0; k < m; ++k)
        if (kept > 0 && e[kept - 1].row == e[k].row)
          e[kept - 1].r += e[k].r;
        else
          e[kept++] = e[k];
      size[std::size_t(s)] = kept;
      if (masked(mask, s)) continue;
      for (Index k = 0; k < kept; ++k)
        for (int d = 0; d < D; ++d) column_count[std::size_t(s * D + d) + 1] += e[k].r[d] != 0;
    }
  });
  for (std::size_t col = 0; col < std::size_t(n) * D; ++col) column_count[col + 1] += column_count[col];
  SparseMatrix<Scalar> out(n, n * D);
  out.resizeNonZeros(column_count.back());
  std::copy(column_count.begin(), column_count.end(), out.outerIndexPtr());
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 1024), [&](const tbb::blocked_range<Index>& range) {
    for (Index s = range.begin(); s < range.end(); ++s) {
      if (masked(mask, s)) continue;
      const Entry* e = entry.data() + first[std::size_t(s)];
      for (int d = 0; d < D; ++d) {
        Index at = column_count[std::size_t(s * D + d)];
        for (Index k = 0; k < size[std::size_t(s)]; ++k)
          if (e[k].r[d] != 0) out.innerIndexPtr()[at] = int(e[k].row), out.valuePtr()[at++] = e[k].r[d];
      }
    }
  });
  return out;
}

/// Cross-product matrix: a × v = X(a) v (2D: a scalar, X is 1 x 2).
template <int D, class Scalar>
auto cross_matrix(const Vec<D, Scalar>& a) {
  if constexpr (D == 2) {
    Eigen::Matrix<Scalar, 1, 2> x;
    x << -a[1], a[0];
    return x;
  } else {
    Mat<3, Scalar> x;
    x << 0, -a[2], a[1], a[2], 0, -a[0], -a[1], a[0], 0;
    return x;
  }
}

/// (2.13) [Cv]_i = Σ_j A_ij/l_ij ((q_j - b_ij) × v_j - (q_i - b_ij) × v_i).
template <Complex C>
SparseMatrix<typename C::Scalar> assemble_curl(const C& c, const FacetView<C::dimension, typename C::Scalar>& v,
                                               std::span<const char> mask) {
  constexpr int D = C::dimension;
  static_assert(D == 2 || D == 3, "curl is defined in 2D and 3D");
  constexpr int R = D == 2 ? 1 : 3;  // rows per cell
  using Scalar = typename C::Scalar;
  using Point = Vec<D, Scalar>;
  check_mask(mask, c.size());
  std::vector<Eigen::Triplet<Scalar>> t;
  auto add = [&](Index row, Index col, const auto& x) {
    if (masked(mask, col)) return;
    for (int r = 0; r < R; ++r)
      for (int k = 0; k < D; ++k)
        if (x(r, k) != 0) t.emplace_back(row * R + r, col * D + k, x(r, k));
  };
  for (std::size_t k = 0; k < v.facets.size(); ++k) {
    const auto& f = v.facets[k];
    const Scalar a = v.area(k);
    if (a == 0) continue;
    const Scalar w = a / f.length;
    const Point& b = v.center(k);
    const auto xi = cross_matrix<D, Scalar>(Point(w * (Point(c.site(f.i)) - b)));
    const auto xj = cross_matrix<D, Scalar>(Point(w * (Point(c.site(f.j)) + f.shift - b)));
    add(f.i, f.j, xj);
    add(f.i, f.i, (-xi).eval());
    add(f.j, f.i, xi);
    add(f.j, f.j, (-xj).eval());
  }
  SparseMatrix<Scalar> m(c.size() * R, c.size() * D);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

/// -diag(V)^-1 D^T, zero rows for cells with V_i = 0, zero columns for masked cells.
template <int D, class Scalar, class Volume>
SparseMatrix<Scalar> gradient_from_divergence(const SparseMatrix<Scalar>& div, Index n, Volume&& volume,
                                              std::span<const char> mask) {
  check_mask(mask, n);
  SparseMatrix<Scalar> g = -SparseMatrix<Scalar>(div.transpose());
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> s(n * D);
  for (Index i = 0; i < n; ++i) {
    const Scalar vi = volume(i);
    for (int k = 0; k < D; ++k) s[i * D + k] = vi != 0 ? Scalar(1) / vi : Scalar(0);
  }
  g = s.asDiagonal() * g;
  if (!mask.empty()) g.prune([&](Index, Index col, const Scalar&) { return !masked(mask, col); });
  return g;
}

}  // namespace detail

// ------------------------------------------------------------------ Laplacian
/// Staggered Laplacian Δ = 2∇_w V (2.17). Needs only the facets' A_ij and l_ij.
template <Complex C>
SparseMatrix<typename C::Scalar> laplacian(const C& c, const OperatorOptions& opt = {}) {
  return detail::laplacian_from_triplets(c.size(), detail::facet_view(c), opt.dirichlet);
}
/// Density-weighted Laplacian Δ^ρ = 2∇_w V^ρ, Δ^ρ_ij = -A^ρ_ij / l_ij (3.4).
template <Complex C>
SparseMatrix<typename C::Scalar> laplacian(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                           const OperatorOptions& opt = {}) {
  return detail::laplacian_from_triplets(c.size(), detail::facet_view(c, m, false), opt.dirichlet);
}

// ----------------------------------------------------------------- divergence
/// Divergence D = ∇_q V (2.8), n x nD.
template <Complex C>
SparseMatrix<typename C::Scalar> divergence(const C& c, const OperatorOptions& opt = {}) {
  return detail::assemble_divergence(c, detail::facet_view(c), opt.dirichlet);
}
/// D^ρ = ∇_q V^ρ, with A^ρ_ij and b^ρ_ij.
template <Complex C>
SparseMatrix<typename C::Scalar> divergence(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                            const OperatorOptions& opt = {}) {
  return detail::assemble_divergence(c, detail::facet_view(c, m, true), opt.dirichlet);
}

// ------------------------------------------------------------------- gradient
/// Gradient G = -diag(V)^-1 D^T (2.15), nD x n.
template <Complex C>
SparseMatrix<typename C::Scalar> gradient(const C& c, const OperatorOptions& opt = {}) {
  return detail::gradient_from_divergence<C::dimension, typename C::Scalar>(
      divergence(c), c.size(), [&](Index i) { return c.is_hidden(i) ? 0 : c.volume(i); }, opt.dirichlet);
}
template <Complex C>
SparseMatrix<typename C::Scalar> gradient(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                          const OperatorOptions& opt = {}) {
  return detail::gradient_from_divergence<C::dimension, typename C::Scalar>(
      divergence(c, m), c.size(), [&](Index i) { return m.mass[i]; }, opt.dirichlet);
}

// ----------------------------------------------------------------------- curl
/// Curl (2.13): n x 2n in 2D (scalar curl per cell), 3n x 3n in 3D.
template <Complex C>
  requires(C::dimension == 2 || C::dimension == 3)
SparseMatrix<typename C::Scalar> curl(const C& c, const OperatorOptions& opt = {}) {
  return detail::assemble_curl(c, detail::facet_view(c), opt.dirichlet);
}
template <Complex C>
  requires(C::dimension == 2 || C::dimension == 3)
SparseMatrix<typename C::Scalar> curl(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                      const OperatorOptions& opt = {}) {
  return detail::assemble_curl(c, detail::facet_view(c, m, true), opt.dirichlet);
}

// ---------------------------------------------------------------- L = -D G
/// L = -DG = D diag(V)^-1 D^T: consistent with D and G, PSD, two-ring stencil.
template <Complex C>
SparseMatrix<typename C::Scalar> dg_laplacian(const C& c, const OperatorOptions& opt = {}) {
  SparseMatrix<typename C::Scalar> l = -(divergence(c) * gradient(c));
  detail::apply_dirichlet_square(l, opt.dirichlet);
  return l;
}
template <Complex C>
SparseMatrix<typename C::Scalar> dg_laplacian(const C& c, const DensityMeasures<C::dimension, typename C::Scalar>& m,
                                              const OperatorOptions& opt = {}) {
  SparseMatrix<typename C::Scalar> l = -(divergence(c, m) * gradient(c, m));
  detail::apply_dirichlet_square(l, opt.dirichlet);
  return l;
}

/// Cells touching ∂Ω (V_i ∩ ∂Ω of positive measure): the usual Dirichlet mask.
template <EmbeddedComplex C>
std::vector<char> boundary_mask(const C& c) {
  std::vector<char> mask(c.size(), 0);
  for (Index i = 0; i < c.size(); ++i) mask[i] = !c.is_hidden(i) && c.boundary_area(i) > 0;
  return mask;
}

}  // namespace pdm

#endif  // PDM_OPERATORS_OPERATORS_HPP
