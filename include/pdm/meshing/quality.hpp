#ifndef PDM_MESHING_QUALITY_HPP
#define PDM_MESHING_QUALITY_HPP
// Measures of the meshes of thesis 6.5, computed independently of the
// energies in dual_energy.hpp (from the weighted triangulation's own dual
// vertices and from edge lengths):
//   share_of_dual_vertices_inside  well-centeredness (6.5.1): c_ijk (5.1)
//                                  strictly inside triangle ijk
//   smallest_angle_degrees         the smallest tip angle α_ijk
//   tangency_residuals             incircle packing (6.5.2): per interior edge,
//                                  the distance between the touch points of the
//                                  incircles of its two triangles, over l_ij
//   sphere_radii                   the induced sphere packing: r_i = the tangent
//                                  length (l_ij + l_ik − l_jk)/2 at vertex i,
//                                  averaged over its triangles (l_ij = r_i + r_j
//                                  exactly when every residual is 0)
//   surface_distance               distances of the vertices and of the face
//                                  centroids to the input surface
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "pdm/meshing/surface_constraint.hpp"
#include "pdm/surface/weighted_triangulation.hpp"

namespace pdm::meshing {

/// Fraction of faces whose dual vertex c_ijk has all barycentric coordinates > 0.
template <class Traits>
double share_of_dual_vertices_inside(const WeightedTriangulation<Traits>& wt) {
  const Index nf = wt.mesh().num_faces();
  Index inside = 0;
  for (Index f = 0; f < nf; ++f) inside += wt.dual_vertex_barycentric(f).minCoeff() > 0;
  return nf ? double(inside) / double(nf) : 0.0;
}

/// Smallest angle of any face, in degrees (from the edge lengths).
inline double smallest_angle_degrees(const SurfaceMesh<>& mesh) {
  double smallest = 180;
  for (Index f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      // angle at corner k, between the edges of halfedges 3f+k and 3f+(k+2)%3
      const double a = mesh.length(mesh.halfedge_edge(3 * f + k)), b = mesh.length(mesh.halfedge_edge(3 * f + (k + 2) % 3));
      const double c = mesh.length(mesh.halfedge_edge(3 * f + (k + 1) % 3));
      const double cosine = std::clamp((a * a + b * b - c * c) / (2 * a * b), -1.0, 1.0);
      smallest = std::min(smallest, std::acos(cosine) * 180 / std::numbers::pi);
    }
  return smallest;
}

/// Tangent length at the tail of halfedge h in its face: (l_h + l_prev − l_next)/2.
inline double tangent_length(const SurfaceMesh<>& mesh, Index h) {
  return 0.5 * (mesh.length(mesh.halfedge_edge(h)) + mesh.length(mesh.halfedge_edge(SurfaceMesh<>::prev(h))) -
                mesh.length(mesh.halfedge_edge(SurfaceMesh<>::next(h))));
}

struct EdgeResidual {
  Index edge;
  double residual;  ///< |touch point in one face − touch point in the other| / l_ij
};
/// One entry per interior edge, in edge order.
inline std::vector<EdgeResidual> tangency_residuals(const SurfaceMesh<>& mesh) {
  std::vector<EdgeResidual> out;
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    if (mesh.is_boundary_edge(e)) continue;
    const auto& he = mesh.edge_halfedges(e);
    // he[0] runs a -> b, he[1] runs b -> a: touch points measured from a
    const double l = mesh.length(e), from_a0 = tangent_length(mesh, he[0]), from_a1 = l - tangent_length(mesh, he[1]);
    out.push_back({e, std::abs(from_a0 - from_a1) / l});
  }
  return out;
}
inline double max_tangency_residual(const SurfaceMesh<>& mesh) {
  double m = 0;
  for (const auto& r : tangency_residuals(mesh)) m = std::max(m, r.residual);
  return m;
}

/// r_i: the mean tangent length at vertex i over its faces.
inline std::vector<double> sphere_radii(const SurfaceMesh<>& mesh) {
  std::vector<double> sum(mesh.num_vertices(), 0.0), count(mesh.num_vertices(), 0.0);
  for (Index h = 0; h < mesh.num_halfedges(); ++h) {
    sum[mesh.tail(h)] += tangent_length(mesh, h);
    count[mesh.tail(h)] += 1;
  }
  for (Index v = 0; v < mesh.num_vertices(); ++v) sum[v] /= count[v];
  return sum;
}

struct SurfaceDistance {
  /// Relative to the bounding-box diagonal of the input surface: the
  /// vertices (0 up to rounding when they were kept on the surface) and the
  /// face centroids (how far the triangles leave a curved input).
  double max_vertex = 0, mean_vertex = 0, max_centroid = 0, mean_centroid = 0;
};
/// Distances of the vertices and face centroids of `mesh` to the input surface.
inline SurfaceDistance surface_distance(const SurfaceMesh<>& mesh, const SurfaceConstraint& input) {
  SurfaceDistance d;
  auto add = [&](const Vec<3>& x, double& max, double& sum) {
    const double r = input.distance(x) / input.bbox_diagonal();
    max = std::max(max, r);
    sum += r;
  };
  for (const auto& p : mesh.positions()) add(p, d.max_vertex, d.mean_vertex);
  for (const auto& t : mesh.faces())
    add((mesh.position(t[0]) + mesh.position(t[1]) + mesh.position(t[2])) / 3, d.max_centroid, d.mean_centroid);
  d.mean_vertex /= double(mesh.num_vertices());
  d.mean_centroid /= double(mesh.num_faces());
  return d;
}

}  // namespace pdm::meshing

#endif  // PDM_MESHING_QUALITY_HPP
