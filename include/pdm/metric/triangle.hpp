#ifndef PDM_METRIC_TRIANGLE_HPP
#define PDM_METRIC_TRIANGLE_HPP
// One Euclidean triangle from its three edge lengths, as the metric solvers
// of thesis 6.4 need it: its angles, extended past the triangle inequalities
// (6.1) the way Bobenko, Pinkall and Springborn extend their energies (an edge
// at least as long as the other two together has the angle π opposite it,
// the other two are 0), and its cotangents.
//
// Indexing follows SurfaceMesh: halfedge k of a face runs from corner k to
// corner k+1, so the angle *opposite* halfedge k sits at corner k+2.
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "pdm/surface/surface_mesh.hpp"

namespace pdm::metric {

/// The angles of a triangle, opposite[k] opposite halfedge k, and their
/// cotangents (0 for an extended, degenerate triangle).
struct TriangleAngles {
  std::array<double, 3> opposite{};
  std::array<double, 3> cot{};
  bool valid = false;  ///< the lengths satisfy (6.1) strictly
};

/// The angle opposite side a of sides (a, b, c) by the half-angle formula
/// tan(α/2) = sqrt((a-b+c)(a+b-c) / ((a+b+c)(b+c-a))) (accurate for needles
/// and caps), clamped to [0, π] outside (6.1).
inline double angle_opposite(double a, double b, double c) {
  const double num = std::max(0.0, (a - b + c) * (a + b - c));
  const double den = std::max(0.0, (a + b + c) * (b + c - a));
  if (num == 0 && den == 0) return 0;
  return 2 * std::atan2(std::sqrt(num), std::sqrt(den));
}

/// Angles and cotangents of a triangle from the lengths of its halfedges 0, 1, 2.
inline TriangleAngles triangle_angles(const std::array<double, 3>& l) {
  TriangleAngles t;
  const double area = SurfaceMesh<>::triangle_area(l[0], l[1], l[2]);
  for (int k = 0; k < 3; ++k) t.opposite[k] = angle_opposite(l[k], l[(k + 1) % 3], l[(k + 2) % 3]);
  t.valid = area > 0 && t.opposite[0] > 0 && t.opposite[1] > 0 && t.opposite[2] > 0 &&
            t.opposite[0] < std::numbers::pi && t.opposite[1] < std::numbers::pi && t.opposite[2] < std::numbers::pi;
  if (t.valid)
    for (int k = 0; k < 3; ++k) {
      const double a = l[k], b = l[(k + 1) % 3], c = l[(k + 2) % 3];
      t.cot[k] = (b * b + c * c - a * a) / (4 * area);
    }
  return t;
}

/// The lengths of the three halfedges of face f, read from per-edge lengths.
inline std::array<double, 3> face_lengths(const SurfaceMesh<>& mesh, Index f, const double* edge_length) {
  return {edge_length[mesh.halfedge_edge(3 * f)], edge_length[mesh.halfedge_edge(3 * f + 1)],
          edge_length[mesh.halfedge_edge(3 * f + 2)]};
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_TRIANGLE_HPP
