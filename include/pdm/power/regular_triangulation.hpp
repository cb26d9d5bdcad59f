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
  std::vector<Simplex<D>> cells;      ///< finite full cells, vertex indices ascending
  std::vector<char> present;          ///< present[k]: point k is a vertex
  std::vector<char> on_hull;          ///< on_hull[k]: vertex k touches an infinite cell
  /// 2D/3D: orientation[c] = ±1, the sign of the orientation of cells[c] in
  /// ascending vertex order (CGAL's finite cells are positively oriented).
  std::vector<signed char> orientation;
};

namespace detail {
template <int D>
void finish_cells(TriangulationCells<D>& out) {
  for (auto& c : out.cells) std::sort(c.begin(), c.end());
}
/// Sorts positively oriented cells and records the parity of each sort.
template <int D>
void finish_oriented_cells(TriangulationCells<D>& out) {
  out.orientation.resize(out.cells.size());
  for (std::size_t k = 0; k < out.cells.size(); ++k) {
    auto& c = out.cells[k];
    signed char sign = 1;
    for (int a = 1; a <= D; ++a)  // insertion sort, one sign flip per swap
      for (int b = a; b > 0 && c[b] < c[b - 1]; --b) std::swap(c[b], c[b - 1]), sign = static_cast<signed char>(-sign);
    out.orientation[k] = sign;
  }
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
  /// Finite cells with at least one vertex index below keep_below.
  void extract(TriangulationCells<D>& out, Index total, Index keep_below = detail::keep_all) const;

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
  using Fb = CGAL::Regular_triangulation_face_base_2<K>;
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
  void extract(TriangulationCells<2>& out, Index total, Index keep_below) const {
    out.dimension = rt_.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    for (auto v : rt_.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt_.dimension() < 2) {
      for (auto v : rt_.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt_.number_of_faces());
    for (auto f : rt_.finite_face_handles()) {
      const Simplex<2> s{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
      if (detail::has_vertex_below(s, keep_below)) out.cells.push_back(s);
    }
    auto c = rt_.incident_vertices(rt_.infinite_vertex()), done = c;
    do {
      if (!rt_.is_infinite(c)) out.on_hull[c->info()] = 1;
    } while (++c != done);
    detail::finish_oriented_cells(out);
  }
};

// ---------------------------------------------------------------- 3D
template <class Traits>
class CgalTriangulation<3, Traits> {
  using K = typename Traits::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<Index, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
  using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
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
  static void extract_from(const RT& rt, TriangulationCells<3>& out, Index total, Index keep_below) {
    out.dimension = rt.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    for (auto v : rt.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt.dimension() < 3) {
      for (auto v : rt.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt.number_of_cells());
    for (auto c : rt.finite_cell_handles()) {
      const Simplex<3> s{c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()};
      if (detail::has_vertex_below(s, keep_below)) out.cells.push_back(s);
    }
    std::vector<typename RT::Vertex_handle> hull;
    rt.adjacent_vertices(rt.infinite_vertex(), std::back_inserter(hull));
    for (auto v : hull) out.on_hull[v->info()] = 1;
    detail::finish_oriented_cells(out);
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
  void extract(TriangulationCells<3>& out, Index total, Index keep_below) const {
    if (par_)
      extract_from(*par_, out, total, keep_below);
    else if (seq_)
      extract_from(*seq_, out, total, keep_below);
    else
      extract_from(RTs(), out, total, keep_below);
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
  void extract(TriangulationCells<D>& out, Index total, Index keep_below) const {
    out.dimension = rt_.current_dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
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
    detail::finish_cells(out);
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
void RegularTriangulation<D, Traits>::extract(TriangulationCells<D>& out, Index total, Index keep_below) const {
  impl_->extract(out, total, keep_below);
}

}  // namespace pdm
