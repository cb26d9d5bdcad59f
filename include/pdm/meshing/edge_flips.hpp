#ifndef PDM_MESHING_EDGE_FLIPS_HPP
#define PDM_MESHING_EDGE_FLIPS_HPP
// Extrinsic Delaunay edge flips on a surface mesh, before a well-centered
// optimization (6.5.1). S_b (6.18a) keeps the connectivity; on a mesh with
// "cap" triangles (an angle near 180°, as CGAL's hand has) the position
// steps that lower S_b fold the caps over, and L-BFGS stalls at the fold. A
// cap whose two neighbouring triangles are nearly coplanar is removed by
// flipping its longest edge: an interior edge ab (faces abc, bad) is flipped
// to cd when the angles at c and d sum to more than π (not Delaunay: cot α +
// cot β < 0, the circumcentric dual length (5.11) is negative), the two faces
// bend by at most `max_dihedral_degrees`, cd is not an edge yet, and the new
// faces keep the old ones' orientation (and pass the caller's test, if any:
// well_centered_mesh rejects new faces that fold over the input surface).
// The flips use SurfaceMesh::flip with the Euclidean length of cd, so the
// result stays an embedded mesh on the same vertices.
#include <cmath>
#include <functional>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include "pdm/surface/surface_mesh.hpp"

namespace pdm::meshing {

/// Whether a new face with corners (a, b, c), in this order, is acceptable.
using FaceTest = std::function<bool(const Vec<3>& a, const Vec<3>& b, const Vec<3>& c)>;

namespace detail {

inline double angle_at(const Vec<3>& apex, const Vec<3>& a, const Vec<3>& b) {
  const Vec<3> u = a - apex, v = b - apex;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

/// Whether interior edge e of m should and may be flipped (see the header).
inline bool flip_improves(const SurfaceMesh<>& m, Index e, double cos_max_dihedral,
                          const std::set<std::pair<Index, Index>>& edges, const FaceTest& acceptable) {
  const auto& he = m.edge_halfedges(e);
  if (he[1] < 0) return false;
  const Index a = m.tail(he[0]), b = m.head(he[0]), c = m.opposite_vertex(he[0]), d = m.opposite_vertex(he[1]);
  const Vec<3>&pa = m.position(a), &pb = m.position(b), &pc = m.position(c), &pd = m.position(d);
  if (!(angle_at(pc, pa, pb) + angle_at(pd, pa, pb) > std::numbers::pi + 1e-12)) return false;
  const Vec<3> n0 = (pb - pa).cross(pc - pa), n1 = (pa - pb).cross(pd - pb);
  if (n0.normalized().dot(n1.normalized()) < cos_max_dihedral) return false;
  if (edges.count(std::minmax(c, d))) return false;
  const Vec<3> m0 = (pa - pc).cross(pd - pc), m1 = (pb - pd).cross(pc - pd);  // new faces (c, a, d), (d, b, c)
  if (!(m0.dot(n0 + n1) > 0 && m1.dot(n0 + n1) > 0)) return false;
  return !acceptable || (acceptable(pc, pa, pd) && acceptable(pd, pb, pc));
}

}  // namespace detail

/// The mesh after the flips described above (at most 10 |E| of them).
inline SurfaceMesh<> flip_non_delaunay_edges(const SurfaceMesh<>& input, double max_dihedral_degrees = 20,
                                             const FaceTest& acceptable = {}) {
  SurfaceMesh<> m = input;
  const double cos_max = std::cos(max_dihedral_degrees * std::numbers::pi / 180);
  std::set<std::pair<Index, Index>> edges;
  for (const auto& ed : m.edges()) edges.insert({ed[0], ed[1]});
  std::vector<Index> queue;
  for (Index e = 0; e < m.num_edges(); ++e) queue.push_back(e);
  for (Index flips = 0; !queue.empty() && flips < 10 * m.num_edges();) {
    const Index e = queue.back();
    queue.pop_back();
    if (!detail::flip_improves(m, e, cos_max, edges, acceptable)) continue;
    const auto& he = m.edge_halfedges(e);
    const Index c = m.opposite_vertex(he[0]), d = m.opposite_vertex(he[1]);
    const std::array<Index, 4> around{m.halfedge_edge(SurfaceMesh<>::next(he[0])), m.halfedge_edge(SurfaceMesh<>::prev(he[0])),
                                      m.halfedge_edge(SurfaceMesh<>::next(he[1])), m.halfedge_edge(SurfaceMesh<>::prev(he[1]))};
    edges.erase({m.edge(e)[0], m.edge(e)[1]});
    m.flip(e, (m.position(c) - m.position(d)).norm());
    edges.insert(std::minmax(c, d));
    ++flips;
    queue.insert(queue.end(), around.begin(), around.end());
  }
  // rebuilt from positions and faces: an embedded mesh again, validated
  return SurfaceMesh<>(PointList<3>(m.positions().begin(), m.positions().end()),
                       std::vector<SurfaceMesh<>::Face>(m.faces().begin(), m.faces().end()));
}

}  // namespace pdm::meshing

#endif  // PDM_MESHING_EDGE_FLIPS_HPP
