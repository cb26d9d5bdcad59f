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
#include <memory>
#include <numeric>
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
};

namespace detail {
template <int D>
void finish_cells(TriangulationCells<D>& out) {
  for (auto& c : out.cells) std::sort(c.begin(), c.end());
}
}  // namespace detail

template <int D, class Traits = EpickTraits<D>>
class RegularTriangulation;

// ---------------------------------------------------------------- 2D
template <class Traits>
class RegularTriangulation<2, Traits> {
  using K = typename Traits::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<Index, K, CGAL::Regular_triangulation_vertex_base_2<K>>;
  using Fb = CGAL::Regular_triangulation_face_base_2<K>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using RT = CGAL::Regular_triangulation_2<K, Tds>;
  RT rt_;

 public:
  void clear() { rt_.clear(); }
  /// Inserts points[k] with weight weights[k] and index first + k.
  void insert(std::span<const Vec<2>> points, std::span<const double> weights, Index first, bool /*parallel*/) {
    std::vector<std::pair<typename RT::Weighted_point, Index>> wp;
    wp.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      wp.emplace_back(typename RT::Weighted_point(typename K::Point_2(points[k][0], points[k][1]), weights[k]),
                      first + Index(k));
    rt_.insert(wp.begin(), wp.end());
  }
  void extract(TriangulationCells<2>& out, Index total) const {
    out.dimension = rt_.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    for (auto v : rt_.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt_.dimension() < 2) {
      for (auto v : rt_.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt_.number_of_faces());
    for (auto f : rt_.finite_face_handles())
      out.cells.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    auto c = rt_.incident_vertices(rt_.infinite_vertex()), done = c;
    do {
      if (!rt_.is_infinite(c)) out.on_hull[c->info()] = 1;
    } while (++c != done);
    detail::finish_cells(out);
  }
};

// ---------------------------------------------------------------- 3D
template <class Traits>
class RegularTriangulation<3, Traits> {
  using K = typename Traits::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<Index, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
  using Cb = CGAL::Regular_triangulation_cell_base_3<K>;
  using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag>;
  using RT = CGAL::Regular_triangulation_3<K, Tds>;
  std::unique_ptr<typename RT::Lock_data_structure> lock_;
  std::unique_ptr<RT> rt_ = std::make_unique<RT>();

 public:
  void clear() { rt_ = std::make_unique<RT>(); lock_.reset(); }
  void insert(std::span<const Vec<3>> points, std::span<const double> weights, Index first, bool parallel) {
    if (parallel && rt_->number_of_vertices() == 0 && points.size() > 1000) {
      CGAL::Bbox_3 box;
      for (const auto& p : points) box += CGAL::Bbox_3(p[0], p[1], p[2], p[0], p[1], p[2]);
      lock_ = std::make_unique<typename RT::Lock_data_structure>(box, 50);
      rt_ = std::make_unique<RT>(lock_.get());
    }
    std::vector<std::pair<typename RT::Weighted_point, Index>> wp;
    wp.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      wp.emplace_back(typename RT::Weighted_point(typename K::Point_3(points[k][0], points[k][1], points[k][2]), weights[k]),
                      first + Index(k));
    rt_->insert(wp.begin(), wp.end());
  }
  void extract(TriangulationCells<3>& out, Index total) const {
    const RT& rt = *rt_;
    out.dimension = rt.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    for (auto v : rt.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt.dimension() < 3) {
      for (auto v : rt.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt.number_of_finite_cells());
    for (auto c : rt.finite_cell_handles())
      out.cells.push_back({c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()});
    std::vector<typename RT::Vertex_handle> hull;
    rt.adjacent_vertices(rt.infinite_vertex(), std::back_inserter(hull));
    for (auto v : hull) out.on_hull[v->info()] = 1;
    detail::finish_cells(out);
  }
};

// ---------------------------------------------------------------- dD (D >= 4)
template <int D, class Traits>
class RegularTriangulation {
  static_assert(D >= 4, "2D and 3D have their own specialisations");
  using K = typename Traits::Kernel;
  using RTT = CGAL::Regular_triangulation_traits_adapter<K>;
  using Tds = CGAL::Triangulation_data_structure<CGAL::Dimension_tag<D>, CGAL::Triangulation_vertex<RTT, Index>,
                                                 CGAL::Triangulation_full_cell<RTT>>;
  using RT = CGAL::Regular_triangulation<K, Tds>;
  RT rt_{D};

 public:
  void clear() { rt_.clear(); }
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
  void extract(TriangulationCells<D>& out, Index total) const {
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
      out.cells.push_back(s);
    }
    detail::finish_cells(out);
  }
};

}  // namespace pdm
