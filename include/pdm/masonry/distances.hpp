#ifndef PDM_MASONRY_DISTANCES_HPP
#define PDM_MASONRY_DISTANCES_HPP
// How far form finding moved a shape (Fig. 7.5): the symmetric Hausdorff
// distance and the L2 (root mean square) distance between two triangle
// meshes, sampled at their vertices (point-to-surface distances through a
// CGAL AABB tree), relative to the bounding-box diagonal of the first.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <array>
#include <cmath>
#include <vector>

#include "pdm/core/types.hpp"

namespace pdm::masonry {

struct ShapeDistances {
  double hausdorff = 0, l2 = 0;  ///< relative to the bounding-box diagonal
};

namespace distance_detail {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangles = std::vector<K::Triangle_3>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>>>;

inline K::Point_3 point(const Vec<3, double>& p) { return {p[0], p[1], p[2]}; }

/// Squared distances from the vertices of `from` to the surface `to`.
inline std::vector<double> squared_distances(const PointList<3, double>& from, const PointList<3, double>& to,
                                             const std::vector<std::array<Index, 3>>& faces) {
  Triangles tris;
  tris.reserve(faces.size());
  for (const auto& f : faces) tris.emplace_back(point(to[f[0]]), point(to[f[1]]), point(to[f[2]]));
  Tree tree(tris.begin(), tris.end());
  tree.accelerate_distance_queries();
  std::vector<double> d(from.size());
  for (std::size_t i = 0; i < from.size(); ++i) d[i] = CGAL::to_double(tree.squared_distance(point(from[i])));
  return d;
}
}  // namespace distance_detail

/// Distances between two meshes with the same faces (input and result).
inline ShapeDistances shape_distances(const PointList<3, double>& a, const PointList<3, double>& b,
                                      const std::vector<std::array<Index, 3>>& faces) {
  Vec<3, double> lo = a[0], hi = a[0];
  for (const auto& p : a) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double diagonal = (hi - lo).norm();
  const auto ab = distance_detail::squared_distances(a, b, faces), ba = distance_detail::squared_distances(b, a, faces);
  double worst = 0, sum = 0;
  for (std::size_t i = 0; i < ab.size(); ++i) worst = std::max({worst, ab[i], ba[i]}), sum += ab[i] + ba[i];
  ShapeDistances out;
  out.hausdorff = std::sqrt(worst) / diagonal;
  out.l2 = std::sqrt(sum / double(2 * ab.size())) / diagonal;
  return out;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_DISTANCES_HPP
