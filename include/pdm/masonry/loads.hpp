#ifndef PDM_MASONRY_LOADS_HPP
#define PDM_MASONRY_LOADS_HPP
// Vertex loads ⋆0 ρ g of the balance (7.9): the plan density ρ integrated
// over the circumcentric dual cells of T clamped at the boundary (7.2.7,
// "lumped mass matrix"; the zero-weight cells of surface/weighted_triangulation.hpp).
// Self weight: ρ = ρ̄ sqrt(det M) (7.2), constant on each face for a
// piecewise-linear height field: the ratio of the face's surface area to its
// plan area.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "pdm/masonry/plan.hpp"
#include "pdm/surface/weighted_triangulation.hpp"

namespace pdm::masonry {

/// The circumcentric corner areas |V_i ∩ t| of the plan (per halfedge 3f + k).
inline std::vector<double> circumcentric_corner_areas(const Plan& plan) {
  const WeightedTriangulation<> wt(plan.mesh());
  std::vector<double> out(plan.mesh().num_halfedges());
  for (Index h = 0; h < Index(out.size()); ++h) out[h] = wt.corner_area(h);
  return out;
}

/// Surface area of face f over its plan area (sqrt(det M), 7.2) for heights z.
template <class T>
T area_ratio(const Plan& plan, Index f, const T& z0, const T& z1, const T& z2) {
  const auto& t = plan.mesh().face(f);
  const double ax = plan.u(t[1], 0) - plan.u(t[0], 0), ay = plan.u(t[1], 1) - plan.u(t[0], 1);
  const double bx = plan.u(t[2], 0) - plan.u(t[0], 0), by = plan.u(t[2], 1) - plan.u(t[0], 1);
  const T az = z1 - z0, bz = z2 - z0;
  const T cx = ay * bz - az * by, cy = az * bx - ax * bz;
  const double cz = ax * by - ay * bx;
  using std::sqrt;
  return sqrt(cx * cx + cy * cy + T(cz * cz)) / (2 * plan.area(f));
}

/// m_i = Σ_t ρ_t |V_i ∩ t| for the self weight of heights z (ρ̄ g = 1).
inline Eigen::VectorXd self_weight_loads(const Plan& plan, const std::vector<double>& corner_areas,
                                         const std::vector<double>& z) {
  const auto& mesh = plan.mesh();
  Eigen::VectorXd m = Eigen::VectorXd::Zero(plan.size());
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const auto& t = mesh.face(f);
    const double rho = area_ratio(plan, f, z[t[0]], z[t[1]], z[t[2]]);
    for (int k = 0; k < 3; ++k) m[t[k]] += rho * corner_areas[3 * f + k];
  }
  return m;
}

/// m_i = ρ_i V_i for a plan density given per vertex (user load maps, 7.4.4).
inline Eigen::VectorXd plan_density_loads(const Plan& plan, const std::vector<double>& density) {
  if (Index(density.size()) != plan.size())
    throw invalid_input("masonry: " + std::to_string(density.size()) + " loads for " + std::to_string(plan.size()) +
                        " vertices");
  const WeightedTriangulation<> wt(plan.mesh());
  Eigen::VectorXd m(plan.size());
  for (Index i = 0; i < plan.size(); ++i) {
    if (!std::isfinite(density[i]) || density[i] < 0)
      throw invalid_input("masonry: the load of vertex " + std::to_string(i) + " is negative or not finite");
    m[i] = density[i] * wt.volume(i);
  }
  return m;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_LOADS_HPP
