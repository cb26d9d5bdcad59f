#pragma once
// Thin adapters over CGAL's regular triangulations (2D, 3D, dD), exposing the
// one thing pdm needs: the finite full cells as tuples of input indices.
// Everything downstream (dual measures, clipping) is dimension-generic.
#include <CGAL/Epick_d.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_face_base_2.h>
#include <CGAL/Regular_triangulation_vertex_base_2.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure.h>
#include <CGAL/Triangulation_vertex.h>
#include <CGAL/Triangulation_full_cell.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <numeric>
#include <span>
#include <utility>
#include <vector>

#include "pdm/core/large_vector.hpp"
#include "pdm/core/types.hpp"

namespace pdm {

/// Default traits: CGAL's Epick kernel (exact predicates, double constructions).
template <int D>
struct EpickTraits {
  using Scalar = double;
  using Kernel = std::conditional_t<(D <= 3), CGAL::Epick, CGAL::Epick_d<CGAL::Dimension_tag<D>>>;
};

template <int D>
using Simplex = std::array<Index, D + 1>;

/// Common output of every adapter.
template <int D>
struct TriangulationCells {
  int dimension = -1;                 ///< affine dimension of the triangulation
  /// Finite full cells with a vertex below keep_below, vertex indices
  /// ascending, cells in lexicographic order: the order is canonical (it does
  /// not depend on CGAL's storage, hence not on the number of threads), and
  /// for spatially sorted indices nearby cells are nearby in memory. (An
  /// extraction without adjacency leaves the cells in CGAL's order.)
  LargeVector<Simplex<D>> cells;
  std::vector<char> present;          ///< present[k]: point k is a vertex
  std::vector<char> on_hull;          ///< on_hull[k]: vertex k touches an infinite cell
  /// 2D/3D: orientation[c] = ±1, the sign of the orientation of cells[c] in
  /// ascending vertex order (CGAL's finite cells are positively oriented).
  LargeVector<signed char> orientation;
  /// 2D/3D: adjacent[c][k] = the cell across the face of cells[c] opposite its
  /// vertex cells[c][k]; -1 when that cell is infinite or was not extracted.
  LargeVector<Simplex<D>> adjacent;
};

namespace detail {
/// Puts the cells in lexicographic order: a counting sort by the smallest
/// vertex, then a sort of each (small) bucket; orientation and adjacency follow.
template <int D>
void sort_cells(TriangulationCells<D>& out, Index total) {
  const std::size_t m = out.cells.size();
  LargeVector<Index> start(std::size_t(total) + 1, 0);
  for (const auto& c : out.cells) ++start[std::size_t(c[0]) + 1];
  for (std::size_t v = 0; v < std::size_t(total); ++v) start[v + 1] += start[v];
  LargeVector<Index> perm(m);  // new position -> old
  for (std::size_t c = 0; c < m; ++c) perm[std::size_t(start[std::size_t(out.cells[c][0])]++)] = Index(c);
  for (std::size_t v = std::size_t(total); v > 0; --v) start[v] = start[v - 1];  // undo the fill
  start[0] = 0;
  for (std::size_t v = 0; v < std::size_t(total); ++v)
    if (start[v + 1] - start[v] > 1)
      std::sort(perm.begin() + start[v], perm.begin() + start[v + 1],
                [&](Index x, Index y) { return out.cells[std::size_t(x)] < out.cells[std::size_t(y)]; });
  LargeVector<Simplex<D>> sorted(m);
  auto permute = [&](LargeVector<Simplex<D>>& values) {  // through `sorted`, which takes the old values
    for (std::size_t k = 0; k < m; ++k) sorted[k] = values[std::size_t(perm[k])];
    values.swap(sorted);
  };
  permute(out.cells);
  if (!out.orientation.empty()) {
    LargeVector<signed char> o(m);
    for (std::size_t k = 0; k < m; ++k) o[k] = out.orientation[std::size_t(perm[k])];
    out.orientation.swap(o);
  }
  if (!out.adjacent.empty()) {
    permute(out.adjacent);
    LargeVector<Index>& position = start;  // old -> new
    position.resize(m);
    for (std::size_t k = 0; k < m; ++k) position[std::size_t(perm[k])] = Index(k);
    for (auto& adj : out.adjacent)
      for (auto& c : adj)
        if (c >= 0) c = position[std::size_t(c)];
  }
}
template <int D>
void finish_cells(TriangulationCells<D>& out, Index total) {
  for (auto& c : out.cells) std::sort(c.begin(), c.end());
  sort_cells(out, total);
}
/// Sorts the vertices of each positively oriented cell, recording the parity
/// of the sort (the adjacency follows its vertices), then sorts the cells.
template <int D>
void finish_oriented_cells(TriangulationCells<D>& out, Index total) {
  out.orientation.resize(out.cells.size());
  for (std::size_t k = 0; k < out.cells.size(); ++k) {
    auto& c = out.cells[k];
    auto& adj = out.adjacent[k];
    signed char sign = 1;
    for (int x = 1; x <= D; ++x)  // insertion sort, one sign flip per swap
      for (int y = x; y > 0 && c[y] < c[y - 1]; --y) {
        std::swap(c[y], c[y - 1]);
        std::swap(adj[y], adj[y - 1]);
        sign = static_cast<signed char>(-sign);
      }
    out.orientation[k] = sign;
  }
  sort_cells(out, total);
}
constexpr Index keep_all = std::numeric_limits<Index>::max();
template <std::size_t N>
bool has_vertex_below(const std::array<Index, N>& c, Index keep_below) {
  for (Index v : c)
    if (v < keep_below) return true;
  return false;
}
}  // namespace detail

/// The regular triangulation of weighted points in R^D, behind a pointer so
/// that CGAL is instantiated only where the members are (one translation unit
/// per D with PDM_EXTERN_TEMPLATES; see power/instantiations.hpp).
template <int D, class Traits = EpickTraits<D>>
class RegularTriangulation {
 public:
  RegularTriangulation();
  ~RegularTriangulation();
  RegularTriangulation(RegularTriangulation&&) noexcept;
  RegularTriangulation& operator=(RegularTriangulation&&) noexcept;

  void clear();
  /// Inserts points[k] with weight weights[k] and index first + k; `parallel`
  /// lets the 3D triangulation insert with TBB.
  void insert(std::span<const Vec<D>> points, std::span<const double> weights, Index first, bool parallel);
  /// Finite cells with at least one vertex index below keep_below; with
  /// `adjacency` false, only cells, present and on_hull (cells in CGAL's order).
  void extract(TriangulationCells<D>& out, Index total, Index keep_below = detail::keep_all,
               bool adjacency = true) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

namespace detail {
template <int D, class Traits>
class CgalTriangulation;

// ---------------------------------------------------------------- 2D
template <class Traits>
class CgalTriangulation<2, Traits> {
  using K = typename Traits::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<Index, K, CGAL::Regular_triangulation_vertex_base_2<K>>;
  // face info: the face's position in the extracted cells (adjacency)
  using Fb = CGAL::Triangulation_face_base_with_info_2<Index, K, CGAL::Regular_triangulation_face_base_2<K>>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using RT = CGAL::Regular_triangulation_2<K, Tds>;
  RT rt_;

 public:
  void insert(std::span<const Vec<2>> points, std::span<const double> weights, Index first, bool /*parallel*/) {
    std::vector<std::pair<typename RT::Weighted_point, Index>> wp;
    wp.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      wp.emplace_back(typename RT::Weighted_point(typename K::Point_2(points[k][0], points[k][1]), weights[k]),
                      first + Index(k));
    rt_.insert(wp.begin(), wp.end());
  }
  void extract(TriangulationCells<2>& out, Index total, Index keep_below, bool adjacency) const {
    out.dimension = rt_.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    out.adjacent.clear();
    for (auto v : rt_.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt_.dimension() < 2) {
      for (auto v : rt_.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt_.number_of_faces());
    Index next = 0;
    for (auto f : rt_.all_face_handles()) {
      f->info() = -1;
      if (rt_.is_infinite(f)) continue;
      const Simplex<2> s{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
      if (!detail::has_vertex_below(s, keep_below)) continue;
      f->info() = next++;
      out.cells.push_back(s);
    }
    auto c = rt_.incident_vertices(rt_.infinite_vertex()), done = c;
    do {
      if (!rt_.is_infinite(c)) out.on_hull[c->info()] = 1;
    } while (++c != done);
    if (!adjacency) return;
    out.adjacent.resize(out.cells.size());
    for (auto f : rt_.finite_face_handles())
      if (f->info() >= 0)
        for (int k = 0; k < 3; ++k) out.adjacent[std::size_t(f->info())][k] = f->neighbor(k)->info();
    detail::finish_oriented_cells(out, total);
  }
};

// ---------------------------------------------------------------- 3D
template <class Traits>
class CgalTriangulation<3, Traits> {
  using K = typename Traits::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<Index, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
  // cell info: the cell's position in the extracted cells (adjacency)
  using Cb = CGAL::Triangulation_cell_base_with_info_3<Index, K, CGAL::Regular_triangulation_cell_base_3<K>>;
  template <class Tag>
  using RTof = CGAL::Regular_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb, Cb, Tag>>;
  // The concurrent containers of the parallel data structure cost ~10-20% when
  // inserting on one thread: a sequential triangulation is used then.
  using RTs = RTof<CGAL::Sequential_tag>;
  using RTp = RTof<CGAL::Parallel_tag>;
  std::unique_ptr<typename RTp::Lock_data_structure> lock_;
  std::unique_ptr<RTs> seq_;
  std::unique_ptr<RTp> par_;

  template <class RT>
  static void insert_into(RT& rt, std::span<const Vec<3>> points, std::span<const double> weights, Index first) {
    std::vector<std::pair<typename RT::Weighted_point, Index>> wp;
    wp.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      wp.emplace_back(typename RT::Weighted_point(typename K::Point_3(points[k][0], points[k][1], points[k][2]), weights[k]),
                      first + Index(k));
    rt.insert(wp.begin(), wp.end());
  }
  template <class RT>
  static void extract_from(const RT& rt, TriangulationCells<3>& out, Index total, Index keep_below, bool adjacency) {
    out.dimension = rt.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    out.adjacent.clear();
    for (auto v : rt.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt.dimension() < 3) {
      for (auto v : rt.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt.number_of_cells());
    Index next = 0;
    for (auto c : rt.all_cell_handles()) {
      c->info() = -1;
      if (rt.is_infinite(c)) continue;
      const Simplex<3> s{c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()};
      if (!detail::has_vertex_below(s, keep_below)) continue;
      c->info() = next++;
      out.cells.push_back(s);
    }
    std::vector<typename RT::Vertex_handle> hull;
    rt.adjacent_vertices(rt.infinite_vertex(), std::back_inserter(hull));
    for (auto v : hull) out.on_hull[v->info()] = 1;
    if (!adjacency) return;
    out.adjacent.resize(out.cells.size());
    for (auto c : rt.finite_cell_handles())
      if (c->info() >= 0)
        for (int k = 0; k < 4; ++k) out.adjacent[std::size_t(c->info())][k] = c->neighbor(k)->info();
    detail::finish_oriented_cells(out, total);
  }

 public:
  /// The first insertion picks CGAL's parallel insertion (lock
  /// grid over the points' bounding box) when `parallel` and there are enough points.
  void insert(std::span<const Vec<3>> points, std::span<const double> weights, Index first, bool parallel) {
    if (!seq_ && !par_) {
      if (parallel && points.size() > 1000) {
        CGAL::Bbox_3 box;
        for (const auto& p : points) box += CGAL::Bbox_3(p[0], p[1], p[2], p[0], p[1], p[2]);
        lock_ = std::make_unique<typename RTp::Lock_data_structure>(box, 50);
        par_ = std::make_unique<RTp>(lock_.get());
      } else {
        seq_ = std::make_unique<RTs>();
      }
    }
    if (par_)
      insert_into(*par_, points, weights, first);
    else
      insert_into(*seq_, points, weights, first);
  }
  void extract(TriangulationCells<3>& out, Index total, Index keep_below, bool adjacency) const {
    if (par_)
      extract_from(*par_, out, total, keep_below, adjacency);
    else if (seq_)
      extract_from(*seq_, out, total, keep_below, adjacency);
    else
      extract_from(RTs(), out, total, keep_below, adjacency);
  }
};

// ---------------------------------------------------------------- dD (D >= 4)
template <int D, class Traits>
class CgalTriangulation {
  static_assert(D >= 4, "2D and 3D have their own specialisations");
  using K = typename Traits::Kernel;
  using RTT = CGAL::Regular_triangulation_traits_adapter<K>;
  using Tds = CGAL::Triangulation_data_structure<CGAL::Dimension_tag<D>, CGAL::Triangulation_vertex<RTT, Index>,
                                                 CGAL::Triangulation_full_cell<RTT>>;
  using RT = CGAL::Regular_triangulation<K, Tds>;
  RT rt_{D};

 public:
  void insert(std::span<const Vec<D>> points, std::span<const double> weights, Index first, bool) {
    using WP = typename RT::Weighted_point;
    using P = typename K::Point_d;
    std::vector<WP> wp;
    wp.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      wp.emplace_back(P(points[k].data(), points[k].data() + D), weights[k]);
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    // Lexicographic order gives the insertion hints some locality.
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return std::lexicographical_compare(points[a].data(), points[a].data() + D, points[b].data(),
                                          points[b].data() + D);
    });
    typename RT::Vertex_handle hint;
    for (std::size_t k : order) {
      auto v = hint == typename RT::Vertex_handle() ? rt_.insert(wp[k]) : rt_.insert(wp[k], hint);
      if (v != typename RT::Vertex_handle()) {
        v->data() = first + Index(k);
        hint = v;
      }
    }
  }
  void extract(TriangulationCells<D>& out, Index total, Index keep_below, bool adjacency) const {
    out.dimension = rt_.current_dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    out.adjacent.clear();
    for (auto v = rt_.finite_vertices_begin(); v != rt_.finite_vertices_end(); ++v) out.present[v->data()] = 1;
    if (out.dimension < D) {
      for (auto v = rt_.finite_vertices_begin(); v != rt_.finite_vertices_end(); ++v) out.on_hull[v->data()] = 1;
      return;
    }
    for (auto c = rt_.full_cells_begin(); c != rt_.full_cells_end(); ++c) {
      if (rt_.is_infinite(c)) {
        for (int k = 0; k <= D; ++k)
          if (!rt_.is_infinite(c->vertex(k))) out.on_hull[c->vertex(k)->data()] = 1;
        continue;
      }
      Simplex<D> s;
      for (int k = 0; k <= D; ++k) s[k] = c->vertex(k)->data();
      if (detail::has_vertex_below(s, keep_below)) out.cells.push_back(s);
    }
    if (adjacency) detail::finish_cells(out, total);  // dD: cells sorted, no adjacency
  }
};
}  // namespace detail

template <int D, class Traits>
struct RegularTriangulation<D, Traits>::Impl : detail::CgalTriangulation<D, Traits> {};

template <int D, class Traits>
RegularTriangulation<D, Traits>::RegularTriangulation() : impl_(std::make_unique<Impl>()) {}
template <int D, class Traits>
RegularTriangulation<D, Traits>::~RegularTriangulation() = default;
template <int D, class Traits>
RegularTriangulation<D, Traits>::RegularTriangulation(RegularTriangulation&&) noexcept = default;
template <int D, class Traits>
RegularTriangulation<D, Traits>& RegularTriangulation<D, Traits>::operator=(RegularTriangulation&&) noexcept = default;

template <int D, class Traits>
void RegularTriangulation<D, Traits>::clear() {
  impl_ = std::make_unique<Impl>();
}
template <int D, class Traits>
void RegularTriangulation<D, Traits>::insert(std::span<const Vec<D>> points, std::span<const double> weights,
                                             Index first, bool parallel) {
  impl_->insert(points, weights, first, parallel);
}
template <int D, class Traits>
void RegularTriangulation<D, Traits>::extract(TriangulationCells<D>& out, Index total, Index keep_below,
                                              bool adjacency) const {
  impl_->extract(out, total, keep_below, adjacency);
}

}  // namespace pdm
