#ifndef PDM_SOLVERS_MULTIGRID_HPP
#define PDM_SOLVERS_MULTIGRID_HPP
// Smoothed-aggregation algebraic multigrid (Vaněk, Mandel & Brezina,
// Computing 56, 1996), the preconditioner of the large Newton systems of the
// capacity solve (2.22): weighted Laplacians Δ^ρ of power diagrams,
// symmetric, diagonally dominant, with non-positive off-diagonal entries, and
// with the constant vector as near-kernel (exact kernel before one weight is
// pinned). A sparse Cholesky factor of a 2D Delaunay graph of n vertices costs
// O(n^1.5) flops and O(n log n) memory; one V-cycle costs a few matrix-vector
// products, and conjugate gradients preconditioned by it converge in a number
// of iterations that does not grow with n.
//
//   strength     j and i are strongly coupled when |a_ij| >= θ max_k |a_ik| and
//                |a_ij| >= θ max_k |a_jk| (k off the diagonal): a Voronoi
//                Laplacian couples two nearly coinciding sites far more
//                strongly than their other neighbours, and such a pair must
//                form an aggregate of its own (the usual test against
//                θ √(a_ii a_jj) puts it into a larger one, and CG then needs
//                twice the iterations);
//   aggregates   greedy, in the matrix's order (the sites' spatial order): a
//                node whose strong neighbours are all free founds an
//                aggregate with them, every other node joins the aggregate of
//                its strongest founded (strong, else any) neighbour, or of a
//                neighbour that joined one, or founds its own; nodes without
//                neighbours are left to the smoother;
//   prolongator  P = (I - ω D_F^-1 A_F) P_0, P_0 the aggregates' indicator
//                vectors, A_F the strong part of A with the weak entries
//                lumped onto the diagonal (A_F 1 = A 1), ω = 4 / (3 λ);
//   coarse       A_c = P^T A P (Galerkin), column by column in parallel, down
//                to a few hundred unknowns, solved there by sparse LDL^T;
//   cycle        V(ν, ν) with damped Jacobi (weight 4 / (3 λ)) before and
//                after the coarse correction: symmetric and positive
//                definite, so usable by CG; λ >= ρ(D^-1 A) (Gershgorin, or
//                1.1 times a power-iteration estimate when that is smaller);
//   refresh      for a nearby matrix of the same size (the next Newton
//                system), the Galerkin operators, diagonals and coarsest
//                factor are recomputed with the old prolongators: less than
//                half a set-up's cost, and nearly a fresh hierarchy's
//                convergence (at 10^6 cells, 10-14 CG iterations to 1e-4
//                against 16-26 with the operators of the previous matrix).
//
// Matrix-vector products and smoothing sweeps run in parallel over rows with
// TBB; every entry is computed by one task in a fixed order, so results do
// not depend on the number of threads. The cycle allocates nothing but the
// coarsest level's solution (a few hundred entries).
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "pdm/core/large_vector.hpp"
#include "pdm/core/types.hpp"

namespace pdm {

namespace detail {

/// A rows x cols compressed matrix built column by column in parallel:
/// column(J, entries) appends column J's (row, value) pairs, rows increasing.
/// Fixed blocks of columns, concatenated in order: the result does not
/// depend on the number of threads.
template <class Matrix, class Column>
Matrix by_columns(Index rows, Index cols, Column&& column) {
  using Entry = std::pair<typename Matrix::StorageIndex, typename Matrix::Scalar>;
  constexpr Index block = 512;
  struct Part {
    std::vector<Index> count;
    std::vector<Entry> entries;
  };
  std::vector<Part> parts(static_cast<std::size_t>((cols + block - 1) / block));
  tbb::parallel_for(std::size_t(0), parts.size(), [&](std::size_t b) {
    Part& part = parts[b];
    for (Index J = Index(b) * block; J < std::min(cols, Index(b + 1) * block); ++J) {
      const std::size_t before = part.entries.size();
      column(J, part.entries);
      part.count.push_back(Index(part.entries.size() - before));
    }
  });
  Matrix m(rows, cols);
  std::size_t nnz = 0;
  for (const Part& part : parts) nnz += part.entries.size();
  m.resizeNonZeros(Index(nnz));
  auto* outer = m.outerIndexPtr();
  outer[0] = 0;
  Index J = 0;
  std::size_t at = 0;
  for (const Part& part : parts) {
    for (Index k : part.count) outer[J + 1] = outer[J] + typename Matrix::StorageIndex(k), ++J;
    for (const Entry& e : part.entries) m.innerIndexPtr()[at] = e.first, m.valuePtr()[at] = e.second, ++at;
  }
  return m;
}

/// P^T A P for a symmetric a, p and pt = p^T: column J is
/// Σ_{i in column J of p} p_iJ Σ_{k in column i of a} a_ki (column k of pt),
/// accumulated in that order.
template <class Matrix>
Matrix galerkin_product(const Matrix& a, const Matrix& p, const Matrix& pt) {
  using Scalar = typename Matrix::Scalar;
  using StorageIndex = typename Matrix::StorageIndex;
  const Index nc = p.cols();
  struct Scratch {  // per thread, all zero between columns
    std::vector<Scalar> sum;
    std::vector<char> touched;
    std::vector<StorageIndex> rows;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  return by_columns<Matrix>(nc, nc, [&](Index J, std::vector<std::pair<StorageIndex, Scalar>>& out) {
    auto& [sum, touched, rows] = scratch.local();
    sum.resize(std::size_t(nc), Scalar(0)), touched.resize(std::size_t(nc), 0);
    rows.clear();
    for (typename Matrix::InnerIterator ip(p, J); ip; ++ip)
      for (typename Matrix::InnerIterator ia(a, ip.index()); ia; ++ia) {
        const Scalar w = ip.value() * ia.value();
        for (typename Matrix::InnerIterator it(pt, ia.index()); it; ++it) {
          const StorageIndex I = StorageIndex(it.index());
          if (!touched[I]) touched[I] = 1, rows.push_back(I);
          sum[I] += w * it.value();
        }
      }
    std::sort(rows.begin(), rows.end());
    for (StorageIndex I : rows) out.emplace_back(I, sum[I]), sum[I] = 0, touched[I] = 0;
  });
}

/// The columns of a compressed sparse matrix, each padded with zero entries
/// to a multiple of W, for the products of conjugate gradients and of the
/// V-cycle: the loop over a column then runs in unrolled blocks of W with a
/// trip count that is nearly always the same. On the Laplacians of 2D
/// diagrams (columns of 5-9 entries) the exit of the plain loop is
/// mispredicted at nearly every column, and the padded product is 1.5 times
/// faster at 10^6 cells (docs/performance-notes.md, padded columns). The products are
/// those of the unpadded columns bit for bit (a padding entry adds 0 · v_j,
/// j an index of the same column), in the same order.
template <class Scalar, int W>
struct PaddedColumns {
  using StorageIndex = int;
  Index rows = 0;
  LargeVector<StorageIndex> outer, index;
  LargeVector<Scalar> value;

  template <class Matrix>
  void assign(const Matrix& m) {  // m compressed; keeps this storage when it is large enough
    const Index cols = m.outerSize();
    rows = m.innerSize();
    outer.resize(std::size_t(cols + 1));
    outer[0] = 0;
    for (Index j = 0; j < cols; ++j) {
      const auto count = m.outerIndexPtr()[j + 1] - m.outerIndexPtr()[j];
      outer[j + 1] = outer[j] + StorageIndex((count + W - 1) / W * W);
    }
    index.resize(std::size_t(outer[cols])), value.resize(std::size_t(outer[cols]));
    tbb::parallel_for(tbb::blocked_range<Index>(0, cols, 4096), [&](const tbb::blocked_range<Index>& r) {
      for (Index j = r.begin(); j < r.end(); ++j) {
        StorageIndex k = outer[j];
        for (auto e = m.outerIndexPtr()[j]; e < m.outerIndexPtr()[j + 1]; ++e, ++k)
          index[k] = StorageIndex(m.innerIndexPtr()[e]), value[k] = m.valuePtr()[e];
        for (; k < outer[j + 1]; ++k) index[k] = index[k - 1], value[k] = Scalar(0);
      }
    });
  }
  Index cols() const { return outer.empty() ? 0 : Index(outer.size()) - 1; }
  /// Column j times v, in storage order.
  template <class Vector>
  Scalar dot(Index j, const Vector& v) const {
    const StorageIndex* ix = index.data();
    const Scalar* x = value.data();
    Scalar s = 0;
    for (StorageIndex k = outer[j]; k < outer[j + 1]; k += W)
      for (int l = 0; l < W; ++l) s += x[k + l] * v[ix[k + l]];
    return s;
  }
};

/// Padding of the operators: their 2D columns hold 5-9 entries (level 0) and
/// 8-16 (coarse levels); the prolongators' columns and rows 1-8.
template <class Scalar>
using PaddedOperator = PaddedColumns<Scalar, 8>;
template <class Scalar>
using PaddedTransfer = PaddedColumns<Scalar, 4>;

/// y = a v for a symmetric a (padded, both triangles): y_i = (column i) · v,
/// rows in parallel, each summed in storage order (thread-count independent).
template <class Scalar, int W, class Vector>
void symmetric_times(const PaddedColumns<Scalar, W>& a, const Vector& v, Vector& y) {
  y.resize(a.rows);
  tbb::parallel_for(tbb::blocked_range<Index>(0, a.rows, 4096), [&](const tbb::blocked_range<Index>& r) {
    for (Index i = r.begin(); i < r.end(); ++i) y[i] = a.dot(i, v);
  });
}

/// f(i) for i < n in parallel (f writes entry i only).
template <class F>
void parallel_entries(Index n, F&& f) {
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 4096), [&](const tbb::blocked_range<Index>& r) {
    for (Index i = r.begin(); i < r.end(); ++i) f(i);
  });
}

/// Σ_{i < n} f(i) in parallel, over fixed blocks of indices summed in block
/// order: the same value for every thread count. f may also write entry i of
/// vectors (each i is visited once), which fuses vector updates with the dot
/// products of conjugate gradients (one pass over memory instead of two).
template <class Scalar, class F>
Scalar blocked_sum(Index n, F&& f) {
  constexpr Index block = 4096;
  const Index blocks = (n + block - 1) / block;
  Scalar partial[256];  // up to 2^20 entries on the stack, more in a vector
  std::vector<Scalar> more(blocks > 256 ? std::size_t(blocks) : 0);
  Scalar* part = blocks > 256 ? more.data() : partial;
  tbb::parallel_for(tbb::blocked_range<Index>(0, blocks, 1), [&](const tbb::blocked_range<Index>& r) {
    for (Index b = r.begin(); b < r.end(); ++b) {
      Scalar s = 0;
      for (Index i = b * block; i < std::min(n, (b + 1) * block); ++i) s += f(i);
      part[b] = s;
    }
  });
  Scalar s = 0;
  for (Index b = 0; b < blocks; ++b) s += part[b];
  return s;
}

/// y = a v and returns v · y (a symmetric, both triangles): one pass.
template <class Scalar, int W, class Vector>
Scalar symmetric_times_dot(const PaddedColumns<Scalar, W>& a, const Vector& v, Vector& y) {
  y.resize(a.rows);
  return blocked_sum<Scalar>(a.rows, [&](Index i) {
    y[i] = a.dot(i, v);
    return v[i] * y[i];
  });
}

/// A breadth-first order of the graph of a symmetric sparse matrix (one
/// search per connected component, neighbours in storage order): order[k] is
/// the old index of new index k. Neighbours end up a few "rings" apart, so
/// products and sweeps in this order stay in cache however the rows were
/// numbered (the capacity solve numbers them as the user's sites).
template <class Matrix>
std::vector<Index> breadth_first_order(const Matrix& a) {
  const Index n = a.rows();
  std::vector<Index> order;
  order.reserve(std::size_t(n));
  std::vector<char> seen(std::size_t(n), 0);
  for (Index s = 0; s < n; ++s) {
    if (seen[s]) continue;
    seen[s] = 1;
    order.push_back(s);
    for (std::size_t head = order.size() - 1; head < order.size(); ++head)  // the queue is order's tail
      for (typename Matrix::InnerIterator it(a, order[head]); it; ++it)
        if (!seen[it.index()]) seen[it.index()] = 1, order.push_back(it.index());
  }
  return order;
}

/// b(k, l) = a(order[k], order[l]) for a symmetric a (compressed, both
/// triangles), rank the inverse of order; columns in parallel, rows sorted.
template <class Matrix>
void permute_symmetric(const Matrix& a, const std::vector<Index>& order, const std::vector<Index>& rank, Matrix& b) {
  using StorageIndex = typename Matrix::StorageIndex;
  const Index n = a.rows();
  b.resize(n, n);
  b.resizeNonZeros(a.nonZeros());
  StorageIndex* outer = b.outerIndexPtr();
  outer[0] = 0;
  for (Index l = 0; l < n; ++l) outer[l + 1] = outer[l] + StorageIndex(a.col(order[l]).nonZeros());
  tbb::parallel_for(tbb::blocked_range<Index>(0, n, 2048), [&](const tbb::blocked_range<Index>& r) {
    std::vector<std::pair<StorageIndex, typename Matrix::Scalar>> column;
    for (Index l = r.begin(); l < r.end(); ++l) {
      column.clear();
      for (typename Matrix::InnerIterator it(a, order[l]); it; ++it)
        column.emplace_back(StorageIndex(rank[it.index()]), it.value());
      std::sort(column.begin(), column.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      for (std::size_t k = 0; k < column.size(); ++k)
        b.innerIndexPtr()[outer[l] + k] = column[k].first, b.valuePtr()[outer[l] + k] = column[k].second;
    }
  });
}

}  // namespace detail

template <class Scalar = double>
class AggregationMultigrid {
 public:
  using Matrix = Eigen::SparseMatrix<Scalar>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  struct Options {
    Scalar strength = Scalar(0.25);  ///< θ of the strength test
    int smoothing_steps = 1;         ///< ν: Jacobi sweeps before and after each coarse correction
    Index coarsest_size = 500;       ///< stop coarsening at this many unknowns
    int max_levels = 25;
  };

  AggregationMultigrid() = default;
  explicit AggregationMultigrid(Options options) : options_(options) {}

  /// Builds the hierarchy of `a`: compressed, symmetric with both triangles
  /// stored, positive diagonal (throws std::invalid_argument otherwise).
  void setup(const Matrix& a) {
    levels_.clear();
    try {
      build(a);
    } catch (...) {
      levels_.clear();
      throw;
    }
  }

  /// Rebuilds the operators of every level for `a` (same size and numbering
  /// as the matrix of the last setup, e.g. the next Newton system) with the
  /// current prolongators: P^T A P on each level, the diagonals, smoothing
  /// weights and the coarsest factor; the aggregates and the prolongator
  /// smoothing stay those of the last setup. The V-cycle is symmetric positive
  /// definite for any SPD `a`; how well it preconditions depends on how close
  /// `a` is to the last setup's matrix (sites that lose or gain a cell make
  /// it worse). Throws std::invalid_argument on a matrix of another size (the
  /// hierarchy unchanged) or with a non-positive diagonal on some level (no
  /// hierarchy left).
  void refresh(const Matrix& a) {
    if (levels_.empty() || a.rows() != size() || a.cols() != size())
      throw std::invalid_argument("AggregationMultigrid::refresh: no hierarchy of this size");
    try {
      levels_[0].a = a;
      levels_[0].a.makeCompressed();
      for (std::size_t l = 0;; ++l) {
        prepare(levels_[l]);
        if (l + 1 == levels_.size()) break;
        levels_[l + 1].a = detail::galerkin_product(levels_[l].a, levels_[l].p, levels_[l].pt);
      }
      factorize_coarsest();
    } catch (...) {
      levels_.clear();
      throw;
    }
  }

  /// x = M^-1 b, one V-cycle from x = 0 (M symmetric positive definite).
  void apply(const Vector& b, Vector& x) {
    if (levels_.empty() || b.size() != levels_[0].a.rows())
      throw std::invalid_argument("AggregationMultigrid::apply: no hierarchy of this size");
    x.resize(b.size());
    cycle(0, b, x);
  }

  bool empty() const { return levels_.empty(); }
  Index size() const { return levels_.empty() ? 0 : levels_[0].a.rows(); }
  int levels() const { return int(levels_.size()); }
  Index level_size(int l) const { return levels_[l].a.rows(); }
  /// Operator of level l (0: the matrix given to setup).
  const Matrix& level_matrix(int l) const { return levels_[l].a; }
  /// Prolongation from level l + 1 to level l.
  const Matrix& prolongation(int l) const { return levels_[l].p; }
  /// Σ_l nnz(A_l) / nnz(A_0): the cost of a cycle in fine-level sweeps, about.
  double operator_complexity() const {
    double s = 0;
    for (const Level& l : levels_) s += double(l.a.nonZeros());
    return levels_.empty() ? 0 : s / double(levels_[0].a.nonZeros());
  }

 private:
  struct Level {
    Matrix a, p, pt;  // a: this level's operator; p: prolongation to it from the next level; pt = p^T
    detail::PaddedOperator<Scalar> fast_a;  // a, p, pt padded for the cycle's products
    detail::PaddedTransfer<Scalar> fast_p, fast_pt;
    Vector inv_diag, x, b, r;
    Scalar lambda = 0, jacobi_weight = 0;  // λ >= ρ(D^-1 A), about; Jacobi's weight 4 / (3 λ)
  };

  void build(const Matrix& a) {  // setup's body
    if (a.rows() != a.cols()) throw std::invalid_argument("AggregationMultigrid: the matrix is not square");
    levels_.reserve(std::size_t(std::max(1, options_.max_levels)));  // Eigen 3.4's sparse matrices do not move
    Matrix current = a;
    current.makeCompressed();
    for (;;) {
      Level& level = levels_.emplace_back();
      level.a.swap(current);
      const Index n = level.a.rows();
      prepare(level);
      if (n <= options_.coarsest_size || int(levels_.size()) >= options_.max_levels) break;
      if (!coarsen(level)) break;
      current = detail::galerkin_product(level.a, level.p, level.pt);
    }
    factorize_coarsest();
  }
  /// The inverse diagonal, smoothing weight and work vectors of a level whose
  /// operator is set.
  static void prepare(Level& level) {
    const Index n = level.a.rows();
    level.inv_diag.resize(n);
    for (Index i = 0; i < n; ++i) {
      const Scalar d = level.a.coeff(i, i);
      if (!(d > 0)) throw std::invalid_argument("AggregationMultigrid: non-positive diagonal entry");
      level.inv_diag[i] = 1 / d;
    }
    level.fast_a.assign(level.a);
    level.lambda = spectral_radius_bound(level);
    level.jacobi_weight = Scalar(4) / (3 * level.lambda);
    level.x.setZero(n), level.b.setZero(n), level.r.setZero(n);
  }
  void factorize_coarsest() {
    coarsest_.compute(levels_.back().a);
    if (coarsest_.info() != Eigen::Success)
      throw std::invalid_argument("AggregationMultigrid: the coarsest matrix cannot be factorized");
  }

  template <class F>
  static void rows(Index n, F&& f) {
    detail::parallel_entries(n, f);
  }

  /// An upper estimate of ρ(D^-1 A): the Gershgorin bound max_i Σ_j |a_ij| / a_ii,
  /// or 1.1 times 15 power iterations when that is smaller (on coarse
  /// levels, whose off-diagonal entries have both signs, Gershgorin is
  /// pessimistic and would damp the smoother too much).
  static Scalar spectral_radius_bound(Level& level) {
    const Index n = level.a.rows();
    const Scalar gershgorin = tbb::parallel_reduce(
        tbb::blocked_range<Index>(0, n, 4096), Scalar(0),
        [&](const tbb::blocked_range<Index>& r, Scalar m) {
          for (Index i = r.begin(); i < r.end(); ++i) {
            Scalar row = 0;
            for (typename Matrix::InnerIterator it(level.a, i); it; ++it) row += std::abs(it.value());
            m = std::max(m, row * level.inv_diag[i]);
          }
          return m;
        },
        [](Scalar x, Scalar y) { return std::max(x, y); });  // exact: any order gives the same maximum
    // Power iterations on D^-1 A, each one pass: w = D^-1 A (v / ‖v‖) and ‖w‖².
    Vector& v = level.x;
    Vector& w = level.r;
    v.resize(n), w.resize(n);
    Scalar norm = std::sqrt(detail::blocked_sum<Scalar>(n, [&](Index i) {
      v[i] = Scalar((std::uint64_t(i) * 2654435761u) % 1024) / 1024 - Scalar(0.5);
      return v[i] * v[i];
    }));
    Scalar estimate = 0;
    for (int k = 0; k < 15 && norm > 0; ++k) {
      const Scalar scale = 1 / norm;
      norm = std::sqrt(detail::blocked_sum<Scalar>(n, [&](Index i) {
        w[i] = scale * level.inv_diag[i] * level.fast_a.dot(i, v);
        return w[i] * w[i];
      }));
      estimate = norm;
      v.swap(w);
    }
    return std::min(gershgorin, Scalar(1.1) * estimate > 0 ? Scalar(1.1) * estimate : gershgorin);
  }

  /// Aggregates and smoothed prolongator of `level`; false when coarsening
  /// would not reduce the size enough to be worth a level.
  bool coarsen(Level& level) {
    using StorageIndex = typename Matrix::StorageIndex;
    const Matrix& a = level.a;
    const Index n = a.rows();
    const Scalar theta = options_.strength;
    std::vector<Scalar> largest(n, Scalar(0));  // max_{k != i} |a_ik|
    rows(n, [&](Index i) {
      for (typename Matrix::InnerIterator it(a, i); it; ++it)
        if (it.index() != i) largest[i] = std::max(largest[i], std::abs(it.value()));
    });
    std::vector<char> strong(std::size_t(a.nonZeros()));  // per stored entry
    rows(n, [&](Index i) {
      for (Index k = a.outerIndexPtr()[i]; k < a.outerIndexPtr()[i + 1]; ++k) {
        const Index j = a.innerIndexPtr()[k];
        strong[k] = j != i && std::abs(a.valuePtr()[k]) >= theta * std::max(largest[i], largest[j]);
      }
    });
    auto entries_of = [&](Index i) { return std::pair(a.outerIndexPtr()[i], a.outerIndexPtr()[i + 1]); };
    const StorageIndex* index = a.innerIndexPtr();
    constexpr Index free = -1, alone = -2;
    std::vector<Index> agg(n, free);
    Index count = 0;
    for (Index i = 0; i < n; ++i) {  // founders
      if (agg[i] != free) continue;
      bool any = false, all_free = true;
      const auto [begin, end] = entries_of(i);
      for (Index k = begin; k < end; ++k)
        if (strong[k]) any = true, all_free = all_free && agg[index[k]] == free;
      if (!any) {
        agg[i] = alone;
        continue;
      }
      if (!all_free) continue;
      agg[i] = count;
      for (Index k = begin; k < end; ++k)
        if (strong[k]) agg[index[k]] = count;
      ++count;
    }
    if (count == 0) return false;
    std::vector<Index> joined = agg;
    rows(n, [&](Index i) {  // the others join their strongest founded neighbour
      if (agg[i] != free && agg[i] != alone) return;
      Scalar best = 0;
      const auto [begin, end] = entries_of(i);
      for (Index k = begin; k < end; ++k) {
        const Index j = index[k];
        if (j != i && agg[j] >= 0 && std::abs(a.valuePtr()[k]) > best) best = std::abs(a.valuePtr()[k]), joined[i] = agg[j];
      }
    });
    for (Index i = 0; i < n; ++i) {  // the rest (no founded neighbour): a joined neighbour's, or a new aggregate
      if (joined[i] >= 0) continue;
      Scalar best = 0;
      const auto [begin, end] = entries_of(i);
      for (Index k = begin; k < end; ++k)
        if (index[k] != i && joined[index[k]] >= 0 && std::abs(a.valuePtr()[k]) > best)
          best = std::abs(a.valuePtr()[k]), joined[i] = joined[index[k]];
      if (joined[i] >= 0) continue;
      for (Index k = begin; k < end; ++k)
        if (index[k] != i && a.valuePtr()[k] != 0) joined[i] = count;
      if (joined[i] >= 0) ++count;  // else no neighbours: left to the smoother
    }
    if (double(count) > 0.75 * double(n)) return false;

    // Smoothed prolongator, built by rows (the columns of pt), with the
    // diagonal of the filtered matrix A_F.
    const Scalar omega = Scalar(4) / (3 * level.lambda);
    tbb::enumerable_thread_specific<std::vector<std::pair<StorageIndex, Scalar>>> scratch;
    level.pt = detail::by_columns<Matrix>(count, n, [&](Index i, std::vector<std::pair<StorageIndex, Scalar>>& out) {
      if (joined[i] < 0) return;
      auto& row = scratch.local();
      row.clear();
      const Scalar diag = 1 / level.inv_diag[i];
      Scalar lumped = diag;
      const auto [begin, end] = entries_of(i);
      for (Index k = begin; k < end; ++k)
        if (index[k] != i && !strong[k]) lumped += a.valuePtr()[k];
      if (!(lumped > 0)) lumped = diag;  // not an M-matrix row: no lumping
      for (Index k = begin; k < end; ++k)
        if (strong[k]) row.emplace_back(StorageIndex(joined[index[k]]), -omega * a.valuePtr()[k] / lumped);
      // (I - ω D_F^-1 A_F) P_0, diagonal part; P_0 alone for a row without strong entries
      row.emplace_back(StorageIndex(joined[i]), row.empty() ? Scalar(1) : 1 - omega);
      std::sort(row.begin(), row.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
      for (std::size_t k = 0; k < row.size(); ++k) {
        if (k > 0 && row[k].first == row[k - 1].first)
          out.back().second += row[k].second;
        else
          out.push_back(row[k]);
      }
    });
    level.p = Matrix(level.pt.transpose());
    level.fast_p.assign(level.p), level.fast_pt.assign(level.pt);
    return true;
  }

  // One V-cycle on level l from x = 0 (level 0 works on the caller's vectors,
  // the others on their level's b and x).
  void cycle(std::size_t l, const Vector& b, Vector& x) {
    Level& level = levels_[l];
    if (l + 1 == levels_.size()) {
      x = coarsest_.solve(b);
      return;
    }
    const Index n = level.a.rows();
    const Scalar omega = level.jacobi_weight;
    // Pre-smoothing from x = 0: the first sweep is x = ω D^-1 b.
    rows(n, [&](Index i) { x[i] = omega * level.inv_diag[i] * b[i]; });
    for (int s = 1; s < options_.smoothing_steps; ++s) sweep(level, b, x);
    rows(n, [&](Index i) { level.r[i] = b[i] - level.fast_a.dot(i, x); });
    Level& next = levels_[l + 1];
    rows(next.a.rows(), [&](Index j) { next.b[j] = level.fast_p.dot(j, level.r); });
    cycle(l + 1, next.b, next.x);
    rows(n, [&](Index i) { x[i] += level.fast_pt.dot(i, next.x); });
    for (int s = 0; s < options_.smoothing_steps; ++s) sweep(level, b, x);
  }
  /// One damped Jacobi sweep on x (through level.r).
  void sweep(Level& level, const Vector& b, Vector& x) {
    const Scalar omega = level.jacobi_weight;
    rows(level.a.rows(), [&](Index i) {
      level.r[i] = x[i] + omega * level.inv_diag[i] * (b[i] - level.fast_a.dot(i, x));
    });
    x.swap(level.r);
  }

  Options options_;
  std::vector<Level> levels_;
  Eigen::SimplicialLDLT<Matrix, Eigen::Lower> coarsest_;
};


}  // namespace pdm

#endif  // PDM_SOLVERS_MULTIGRID_HPP
