#ifndef PDM_SURFACE_DELAUNAY_HPP
#define PDM_SURFACE_DELAUNAY_HPP
// Weighted Delaunay triangulations by edge flips (thesis 5.3, [Gli07]): flip
// every interior edge whose dual length is negative (A_ij < 0) until none is.
//
// Planar meshes (all z equal): the planar flip kernel of power/planar_flip.hpp
// (the one the 2D power diagram's repair uses: filtered, exact), so the result
// is the regular triangulation of the weighted vertices constrained by the
// mesh boundary; for a convex boundary it is CGAL's Regular_triangulation_2.
// An edge ij that is not locally regular and whose quadrilateral is not
// convex has a reflex endpoint r lying in the triangle of the other three;
// then the lifted r is above that triangle's plane, so r is hidden: it is
// removed and its star re-triangulated (ear clipping), and is_hidden(r)
// becomes true. (Each flip or removal strictly lowers the lifted surface: the
// algorithm terminates.)
//
// Surfaces: intrinsic flips. The two faces of the edge are unfolded into the
// plane and the edge replaced by the other diagonal, with the length of that
// diagonal in the unfolding: positions stay, the connectivity becomes
// intrinsic (mesh().is_embedded() turns false) and the edge lengths remain
// the metric. Vertices are never removed; an edge whose unfolded
// quadrilateral is not convex cannot be flipped and is reported.
//
// After a call, faces and edges keep their indices, except that removals
// drop the removed stars' slots (faces and edges after them move down, in
// order). Call it before set_weights/update loops: MutableComplex keeps the
// connectivity fixed.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <deque>
#include <string>
#include <type_traits>
#include <vector>

#include "pdm/power/planar_flip.hpp"
#include "pdm/surface/weighted_triangulation.hpp"

namespace pdm {

struct DelaunayOptions {
  /// Intrinsic flips: an edge is flipped when A_ij < -tolerance * l_ij.
  double tolerance = 1e-12;
  /// Give up (numerical_error) after this many flips; <= 0: 100 |E| + 1000.
  Index max_flips = 0;
};

struct DelaunayReport {
  Index flips = 0;
  /// Vertices removed as hidden (planar meshes only), in removal order.
  std::vector<Index> hidden_vertices;
  /// Edges that still have A_ij < 0 and cannot be flipped: their
  /// quadrilateral is not convex and the reflex vertex is on the boundary
  /// (planar), or the unfolded quadrilateral is not convex (intrinsic).
  std::vector<Index> unflippable_edges;
  bool is_weighted_delaunay() const { return unflippable_edges.empty(); }
};

namespace delaunay_detail {

using K = CGAL::Epick;

template <class Mesh>
std::vector<K::Weighted_point_2> weighted_points(const Mesh& m, std::span<const double> w) {
  std::vector<K::Weighted_point_2> p;
  p.reserve(m.num_vertices());
  for (Index v = 0; v < m.num_vertices(); ++v)
    p.emplace_back(K::Point_2(m.position(v)[0], m.position(v)[1]), w[v]);
  return p;
}

/// Counter-clockwise triangulation of a simple counter-clockwise polygon
/// (ear clipping with exact orientation tests).
inline std::vector<std::array<Index, 3>> ear_clip(std::vector<Index> poly, const std::vector<K::Weighted_point_2>& p) {
  const auto orient = K().orientation_2_object();
  auto pt = [&](Index v) { return p[v].point(); };
  std::vector<std::array<Index, 3>> out;
  while (poly.size() > 3) {
    const std::size_t m = poly.size();
    bool cut = false;
    for (std::size_t i = 0; i < m && !cut; ++i) {
      const Index a = poly[(i + m - 1) % m], x = poly[i], b = poly[(i + 1) % m];
      if (orient(pt(a), pt(x), pt(b)) != CGAL::LEFT_TURN) continue;
      bool empty = true;
      for (std::size_t j = 0; j < m && empty; ++j) {
        const Index y = poly[j];
        if (y == a || y == x || y == b) continue;
        if (orient(pt(a), pt(x), pt(y)) != CGAL::RIGHT_TURN && orient(pt(x), pt(b), pt(y)) != CGAL::RIGHT_TURN &&
            orient(pt(b), pt(a), pt(y)) != CGAL::RIGHT_TURN)
          empty = false;
      }
      if (!empty) continue;
      out.push_back({a, x, b});
      poly.erase(poly.begin() + std::ptrdiff_t(i));
      cut = true;
    }
    if (!cut) throw numerical_error("make_weighted_delaunay: cannot triangulate the star of a hidden vertex");
  }
  if (orient(pt(poly[0]), pt(poly[1]), pt(poly[2])) != CGAL::LEFT_TURN)
    throw numerical_error("make_weighted_delaunay: degenerate star of a hidden vertex");
  out.push_back({poly[0], poly[1], poly[2]});
  return out;
}

inline Index flip_budget(const DelaunayOptions& opt, Index num_edges) {
  return opt.max_flips > 0 ? opt.max_flips : 100 * num_edges + 1000;
}

}  // namespace delaunay_detail

/// Planar weighted Delaunay (regular) triangulation by exact flips and
/// removal of hidden vertices. Requires mesh().is_planar().
template <class Traits>
DelaunayReport make_weighted_delaunay_planar(WeightedTriangulation<Traits>& wt, const DelaunayOptions& opt = {}) {
  using namespace delaunay_detail;
  using Mesh = SurfaceMesh<typename Traits::Scalar>;
  static_assert(std::is_same_v<typename Traits::Scalar, double>, "planar predicates use CGAL::Epick (double)");
  auto& mesh = wt.mutable_mesh();
  if (!mesh.is_planar())
    throw invalid_input("make_weighted_delaunay_planar: the mesh is not planar (z is not constant)");
  const std::vector<double> w(wt.weights().begin(), wt.weights().end());
  const auto P = weighted_points(mesh, w);
  DelaunayReport report;
  std::deque<Index> queue;
  std::vector<char> queued(mesh.num_edges(), 0);
  auto push = [&](Index e) {
    if (!queued[e]) queued[e] = 1, queue.push_back(e);
  };
  for (Index e = 0; e < mesh.num_edges(); ++e)
    if (!mesh.is_boundary_edge(e)) push(e);
  const Index budget = flip_budget(opt, mesh.num_edges());
  while (!queue.empty()) {
    const Index e = queue.front();
    queue.pop_front();
    queued[e] = 0;
    const auto he = mesh.edge_halfedges(e);
    if (he[0] < 0 || he[1] < 0) continue;  // boundary, or removed with a hidden vertex
    const Index h0 = he[0], h1 = he[1];
    const Index a = mesh.tail(h0), b = mesh.head(h0), c = mesh.opposite_vertex(h0), d = mesh.opposite_vertex(h1);
    // the counter-clockwise triangles (c, a, b) and (d, b, a)
    const detail::PlanarEdgeTest test = detail::test_planar_edge(P[c], P[a], P[b], P[d]);
    if (test.regular) continue;
    if (test.convex()) {
      const Index outer[4] = {mesh.halfedge_edge(Mesh::next(h0)), mesh.halfedge_edge(Mesh::prev(h0)),
                              mesh.halfedge_edge(Mesh::next(h1)), mesh.halfedge_edge(Mesh::prev(h1))};
      mesh.flip(e, (mesh.position(c) - mesh.position(d)).norm());
      if (++report.flips > budget) throw numerical_error("make_weighted_delaunay_planar: flip budget exhausted");
      for (Index o : outer) push(o);
      continue;
    }
    // The reflex endpoint is hidden (see the header comment).
    const Index rh = test.turn_a == CGAL::LEFT_TURN ? h1 : h0;
    if (mesh.is_boundary_vertex_of(rh)) continue;  // constrained by the boundary: reported below
    const auto star = mesh.halfedges_around(rh);
    std::vector<Index> link;
    for (Index g : star) link.push_back(mesh.head(g));
    const auto fill = ear_clip(link, P);
    std::vector<Index> faces;
    for (std::size_t k = 0; k < fill.size(); ++k) faces.push_back(Mesh::face_of(star[k]));
    report.hidden_vertices.push_back(mesh.tail(rh));
    mesh.remove_vertex(rh, fill);
    for (Index f : faces)
      for (int k = 0; k < 3; ++k) push(mesh.halfedge_edge(3 * f + k));
  }
  mesh.compact();
  wt.update();
  const auto P2 = weighted_points(mesh, w);
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    const auto he = mesh.edge_halfedges(e);
    if (he[1] < 0) continue;
    if (!detail::outside_power_circle(P2[mesh.opposite_vertex(he[0])], P2[mesh.tail(he[0])], P2[mesh.head(he[0])],
                                      P2[mesh.opposite_vertex(he[1])]))
      report.unflippable_edges.push_back(e);
  }
  return report;
}

/// Intrinsic weighted Delaunay flips on edge lengths (any mesh).
template <class Traits>
DelaunayReport make_weighted_delaunay_intrinsic(WeightedTriangulation<Traits>& wt, const DelaunayOptions& opt = {}) {
  using Scalar = typename Traits::Scalar;
  using Mesh = SurfaceMesh<Scalar>;
  auto& mesh = wt.mutable_mesh();
  const auto w = wt.weights();
  auto height = [&](Index h) {  // (5.3) for halfedge h with the current lengths
    const Index f = Mesh::face_of(h);
    const auto& t = mesh.face(f);
    const auto L = surface_detail::layout_face(mesh.length(mesh.halfedge_edge(3 * f)), mesh.length(mesh.halfedge_edge(3 * f + 1)),
                                               mesh.length(mesh.halfedge_edge(3 * f + 2)));
    return surface_detail::face_measures<Scalar>(L, {w[t[0]], w[t[1]], w[t[2]]}).height[Mesh::corner_of(h)];
  };
  auto negative = [&](Index e) {
    const auto& he = mesh.edge_halfedges(e);
    return he[1] >= 0 && height(he[0]) + height(he[1]) < -Scalar(opt.tolerance) * mesh.length(e);
  };
  DelaunayReport report;
  std::deque<Index> queue;
  std::vector<char> queued(mesh.num_edges(), 0);
  auto push = [&](Index e) {
    if (!queued[e]) queued[e] = 1, queue.push_back(e);
  };
  for (Index e = 0; e < mesh.num_edges(); ++e)
    if (!mesh.is_boundary_edge(e)) push(e);
  const Index budget = delaunay_detail::flip_budget(opt, mesh.num_edges());
  std::vector<char> stuck(mesh.num_edges(), 0);
  while (!queue.empty()) {
    const Index e = queue.front();
    queue.pop_front();
    queued[e] = 0;
    if (!negative(e)) continue;
    const auto he = mesh.edge_halfedges(e);
    const Index c = mesh.opposite_vertex(he[0]), d = mesh.opposite_vertex(he[1]);
    const auto u = mesh.unfold(e);
    // the new diagonal crosses the old edge strictly inside: convex quadrilateral
    const Scalar x = u.c[0] + u.c[1] / (u.c[1] - u.d[1]) * (u.d[0] - u.c[0]);
    const Scalar margin = Scalar(1e-12) * u.l;
    if (c == d || !(x > margin && x < u.l - margin)) continue;
    const Index outer[4] = {mesh.halfedge_edge(Mesh::next(he[0])), mesh.halfedge_edge(Mesh::prev(he[0])),
                            mesh.halfedge_edge(Mesh::next(he[1])), mesh.halfedge_edge(Mesh::prev(he[1]))};
    mesh.flip(e, (u.c - u.d).norm());
    if (++report.flips > budget) throw numerical_error("make_weighted_delaunay_intrinsic: flip budget exhausted");
    for (Index o : outer) push(o);
  }
  wt.update();
  for (Index e = 0; e < mesh.num_edges(); ++e)
    if (negative(e)) report.unflippable_edges.push_back(e);
  return report;
}

/// Planar meshes: exact flips with hidden-vertex removal; otherwise intrinsic flips.
template <class Traits>
DelaunayReport make_weighted_delaunay(WeightedTriangulation<Traits>& wt, const DelaunayOptions& opt = {}) {
  return wt.mesh().is_planar() ? make_weighted_delaunay_planar(wt, opt) : make_weighted_delaunay_intrinsic(wt, opt);
}

}  // namespace pdm

#endif  // PDM_SURFACE_DELAUNAY_HPP
