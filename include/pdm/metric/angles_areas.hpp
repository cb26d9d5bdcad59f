#ifndef PDM_METRIC_ANGLES_AREAS_HPP
#define PDM_METRIC_ANGLES_AREAS_HPP
// Edge angle / vertex area characterization (thesis 6.4.1): from edge angle
// sums φ̄_ij and dual areas V̄_i, the lengths l by minimizing the circle
// pattern energy P (6.3) in u = log l, scaled by (6.5), then the weights by
// the capacity energy C (6.6), i.e. the generic solve_capacities.
//
// P(u) = Σ_ijk Σ_corners [u_opp α + Л(α)] - Σ_ij u_ij φ̄_ij: the thesis's
// (6.3) with Σ_ij u_ij φ_ij written per face. Per face, with λ_k = log of
// halfedge k's length and α_k the angle opposite it,
//   ∂/∂λ_k Σ_m [λ_m α_m + Л(α_m)] = α_k  (sine law: λ_m - log 2 sin α_m = log 2R)
// so ∇P = φ - φ̄ (6.4), and the Hessian is the face's non-conforming cotan
// Laplacian: ∂α_k/∂λ_m = -cot(angle between halfedges k and m),
// ∂α_k/∂λ_k = cot of the two angles at halfedge k's ends. Outside (6.1) the
// angles are (π, 0, 0) (triangle.hpp), the face term is π λ_longest, linear:
// the extension is convex and C¹ (Bobenko, Pinkall, Springborn), so Newton
// steps may cross the triangle inequalities and come back.
#include <Eigen/Sparse>
#include <numbers>

#include "pdm/metric/lobachevsky.hpp"
#include "pdm/metric/measures.hpp"
#include "pdm/metric/newton.hpp"
#include "pdm/solvers/capacity.hpp"

namespace pdm::metric {

/// P (6.3) on one mesh with targets φ̄: the Problem of convex_newton.
class CirclePatternEnergy {
 public:
  CirclePatternEnergy(const SurfaceMesh<>& mesh, std::span<const double> target_angles)
      : mesh_(mesh), target_(target_angles.begin(), target_angles.end()) {
    std::vector<std::array<Index, 3>> unknowns(mesh.num_faces());
    for (Index f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) unknowns[f][k] = mesh.halfedge_edge(3 * f + k);
    hessian_ = FaceBlockPattern(mesh.num_edges(), unknowns);
  }

  /// P(u) (6.3).
  std::optional<double> energy(const Eigen::VectorXd& u) const {
    double p = 0;
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const TriangleAngles t = angles(u, f);
      for (int k = 0; k < 3; ++k) p += u[mesh_.halfedge_edge(3 * f + k)] * t.opposite[k] + lobachevsky(t.opposite[k]);
    }
    for (Index e = 0; e < mesh_.num_edges(); ++e) p -= u[e] * target_[e];
    return p;
  }
  /// ∇P = φ - φ̄ (6.4).
  void gradient(const Eigen::VectorXd& u, Eigen::VectorXd& g) const {
    g = -Eigen::Map<const Eigen::VectorXd>(target_.data(), Index(target_.size()));
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const TriangleAngles t = angles(u, f);
      for (int k = 0; k < 3; ++k) g[mesh_.halfedge_edge(3 * f + k)] += t.opposite[k];
    }
  }
  /// The non-conforming cotan Laplacian (proof of Theorem 6.4.2).
  FaceBlockPattern& hessian(const Eigen::VectorXd& u) {
    hessian_.clear();
    extended_ = 0;
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const TriangleAngles t = angles(u, f);
      if (!t.valid) {  // linear outside (6.1)
        ++extended_;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        hessian_.add(std::size_t(f), k, k, t.cot[k1] + t.cot[k2]);
        hessian_.add(std::size_t(f), k, k1, -t.cot[k2]);  // halfedges k, k+1 meet at corner k+1
        hessian_.add(std::size_t(f), k1, k, -t.cot[k2]);
      }
    }
    return hessian_;
  }
  Index pinned() const { return 0; }
  Index extended_faces() const { return extended_; }

 private:
  TriangleAngles angles(const Eigen::VectorXd& u, Index f) const {
    std::array<double, 3> l;
    for (int k = 0; k < 3; ++k) l[k] = std::exp(u[mesh_.halfedge_edge(3 * f + k)]);
    return triangle_angles(l);
  }
  const SurfaceMesh<>& mesh_;
  std::vector<double> target_;
  FaceBlockPattern hessian_;
  Index extended_ = 0;
};

struct AnglesAreasOptions {
  NewtonOptions newton;            ///< the circle pattern solve
  double capacity_tolerance = 1e-12;  ///< max relative error of the dual areas
};

struct AnglesAreasResult {
  AugmentedMetric metric;
  MetricResult lengths;   ///< the circle pattern solve (6.3)
  MetricResult weights;   ///< the capacity solve (6.6)
  bool converged() const { return lengths.converged && weights.converged; }
};

namespace detail {

/// Newton on P from log(start lengths), then the scale of (6.5).
inline MetricResult solve_circle_pattern(const SurfaceMesh<>& mesh, std::span<const double> phi,
                                         std::span<const double> area, std::span<const double> start,
                                         const NewtonOptions& opt, std::vector<double>& lengths) {
  CirclePatternEnergy energy(mesh, phi);
  Eigen::VectorXd u(mesh.num_edges());
  for (Index e = 0; e < mesh.num_edges(); ++e) u[e] = std::log(start[e]);
  const double scale = Eigen::Map<const Eigen::VectorXd>(phi.data(), Index(phi.size())).norm();
  MetricResult r = convex_newton(energy, u, scale, opt);
  lengths.resize(mesh.num_edges());
  for (Index e = 0; e < mesh.num_edges(); ++e) lengths[e] = std::exp(u[e]);
  if (!r.converged) return r;
  const auto bad = faces_violating_triangle_inequality(mesh, lengths);
  if (!bad.empty()) {
    r.converged = false;
    r.message = "no metric has these edge angles: " + std::to_string(bad.size()) + " faces (first: face " +
                std::to_string(bad[0]) + ") degenerate at the minimum of the extended energy P";
    return r;
  }
  double faces = 0, cells = 0;  // (6.5) Σ a_ijk = Σ V̄_i
  for (Index f = 0; f < mesh.num_faces(); ++f)
    faces += SurfaceMesh<>::triangle_area(lengths[mesh.halfedge_edge(3 * f)], lengths[mesh.halfedge_edge(3 * f + 1)],
                                          lengths[mesh.halfedge_edge(3 * f + 2)]);
  for (double v : area) cells += v;
  const double s = std::sqrt(cells / faces);
  for (double& l : lengths) l *= s;
  return r;
}

/// The weights from V̄ at fixed lengths: solve_capacities on the weighted
/// triangulation (its Hessian ½Δ is that of C, Theorem 6.4.4).
inline MetricResult solve_weights_from_areas(const SurfaceMesh<>& mesh, const std::vector<double>& lengths,
                                             std::span<const double> area, double tolerance,
                                             std::vector<double>& weights) {
  SurfaceMesh<> m = mesh;
  m.set_lengths(lengths);
  WeightedTriangulation<> wt(std::move(m));
  CapacityOptions copt;
  copt.tolerance = tolerance;
  copt.throw_on_failure = false;
  copt.start_from_zero = true;
  const CapacityResult c = solve_capacities(wt, area, Uniform{}, copt);
  weights.assign(wt.weights().begin(), wt.weights().end());
  MetricResult r;
  r.converged = c.converged;
  r.iterations = c.iterations;
  double g2 = 0, t2 = 0;  // ∇C = V - V̄ (6.7)
  for (Index i = 0; i < wt.size(); ++i) g2 += (wt.volume(i) - area[i]) * (wt.volume(i) - area[i]), t2 += area[i] * area[i];
  r.gradient_norm = std::sqrt(g2);
  r.relative_gradient = r.gradient_norm / std::sqrt(t2);
  r.seconds = c.seconds_total;
  r.message = c.converged ? "dual areas matched" : "the capacity solve did not converge (max relative error " +
                                                        detail::number(c.max_relative_error) + ")";
  return r;
}

}  // namespace detail

/// (l, w) from φ̄ (per edge) and V̄ (per vertex), Newton on P from
/// `start_lengths` (default: the mesh's). Throws invalid_input for targets
/// that admit no metric (see check_edge_angles, check_vertex_areas); a
/// minimizer outside (6.1) or a failed solve is returned as not converged.
inline AnglesAreasResult solve_angles_areas(const SurfaceMesh<>& mesh, std::span<const double> edge_angles,
                                            std::span<const double> vertex_areas,
                                            std::span<const double> start_lengths = {},
                                            const AnglesAreasOptions& opt = {}) {
  check_edge_angles(mesh, edge_angles);
  check_vertex_areas(mesh, vertex_areas);
  if (start_lengths.empty()) start_lengths = mesh.lengths();
  detail::require_size("solve_angles_areas", "start lengths", start_lengths.size(), mesh.num_edges(), "edges");
  AnglesAreasResult out;
  out.lengths = detail::solve_circle_pattern(mesh, edge_angles, vertex_areas, start_lengths, opt.newton,
                                             out.metric.lengths);
  if (!out.lengths.converged) {
    out.metric.weights.assign(mesh.num_vertices(), 0.0);
    out.weights.message = "not attempted: the lengths did not converge";
    return out;
  }
  out.weights = detail::solve_weights_from_areas(mesh, out.metric.lengths, vertex_areas, opt.capacity_tolerance,
                                                 out.metric.weights);
  return out;
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_ANGLES_AREAS_HPP
