#ifndef PDM_MASONRY_ODT_HPP
#define PDM_MASONRY_ODT_HPP
// Optimal Delaunay Triangulation smoothing of the plan (7.4.3, the optional
// step of shape optimization; Chen & Xu, "Optimal Delaunay triangulations",
// 2004): every interior vertex moves to the area-weighted average of the
// circumcentres of its incident triangles,
//   u_i <- Σ_{t∋i} |t| c_t / Σ_{t∋i} |t|,
// the vertex update that minimizes the ODT energy ∫|u|² - interpolant over
// its star. Boundary vertices (anchored or free) stay; heights travel with
// their vertices. Jacobi sweeps; a sweep that would fold a triangle of the
// plan is not applied (and ends the smoothing).
#include <cmath>
#include <vector>

#include "pdm/core/flag_measures.hpp"
#include "pdm/masonry/plan.hpp"

namespace pdm::masonry {

/// Mean and minimum over the plan's triangles of the quality
/// 4√3 |t| / (a² + b² + c²) (1 for an equilateral triangle, 0 when degenerate).
struct TriangleQuality {
  double mean = 0, min = 0;
};

inline TriangleQuality triangle_quality(const Plan& plan) {
  const auto& mesh = plan.mesh();
  TriangleQuality q{0, 1};
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const auto& t = mesh.face(f);
    double squares = 0;
    for (int k = 0; k < 3; ++k) squares += (mesh.position(t[(k + 1) % 3]) - mesh.position(t[k])).squaredNorm();
    const double quality = 4 * std::sqrt(3.0) * plan.area(f) / squares;
    q.mean += quality;
    q.min = std::min(q.min, quality);
  }
  if (mesh.num_faces() > 0) q.mean /= double(mesh.num_faces());
  return q;
}

/// Positions (x, y plan, z height) after up to `sweeps` ODT sweeps of the
/// interior vertices of `plan`.
inline PointList<3, double> odt_smoothed_positions(const Plan& plan, int sweeps) {
  const auto& mesh = plan.mesh();
  const Index n = plan.size();
  std::vector<Vec<2, double>> u(n);
  for (Index i = 0; i < n; ++i) u[i] = Vec<2, double>(plan.u(i, 0), plan.u(i, 1));
  auto signed_area = [&](const std::vector<Vec<2, double>>& p, const std::array<Index, 3>& t) {
    const Vec<2, double> a = p[t[1]] - p[t[0]], b = p[t[2]] - p[t[0]];
    return 0.5 * (a[0] * b[1] - a[1] * b[0]);
  };
  const std::vector<double> no_weights(std::size_t(n), 0.0);
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    std::vector<Vec<2, double>> sum(n, Vec<2, double>::Zero());
    std::vector<double> weight(n, 0);
    for (Index f = 0; f < mesh.num_faces(); ++f) {
      const auto& t = mesh.face(f);
      const double area = signed_area(u, t);
      const Vec<2, double> centre = weighted_circumcenter<2, 2, double>(t, u, no_weights);  // (2.3), w = 0
      for (Index v : t) sum[v] += area * centre, weight[v] += area;
    }
    std::vector<Vec<2, double>> next = u;
    for (Index i = 0; i < n; ++i)
      if (!plan.is_boundary_vertex(i) && weight[i] > 0) next[i] = sum[i] / weight[i];
    bool folds = false;
    for (Index f = 0; f < mesh.num_faces() && !folds; ++f) folds = signed_area(next, mesh.face(f)) <= 0;
    if (folds) break;
    u = std::move(next);
  }
  PointList<3, double> out(n);
  for (Index i = 0; i < n; ++i) out[i] = Vec<3, double>(u[i][0], u[i][1], plan.heights()[i]);
  return out;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_ODT_HPP
