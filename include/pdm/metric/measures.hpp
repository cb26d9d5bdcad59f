#ifndef PDM_METRIC_MEASURES_HPP
#define PDM_METRIC_MEASURES_HPP
// The measures of an augmented metric (l, w) (Def. 6.3.3) that the three
// characterizations of thesis 6.4 take as input, and the checks of targets
// that admit no metric.
//   edge_angle_sums     φ_ij: the (one or two) angles opposite edge ij (6.4.1)
//   vertex_angle_sums   θ_i: the tip angles at vertex i (6.4.2, 6.4.3)
//   dual areas V_i and stars ⋆_ij = A_ij / l_ij come from WeightedTriangulation
//   inversive_distances η_ij = (l² - w_i - w_j) / (2 sqrt(w_i w_j)) (6.15)
#include <cmath>
#include <numbers>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/metric/triangle.hpp"
#include "pdm/surface/weighted_triangulation.hpp"

namespace pdm::metric {

/// An augmented metric: one length per edge and one weight per vertex.
struct AugmentedMetric {
  std::vector<double> lengths;
  std::vector<double> weights;
};

/// φ_ij for the given lengths (default: the mesh's).
inline std::vector<double> edge_angle_sums(const SurfaceMesh<>& mesh, std::span<const double> lengths = {}) {
  const double* l = lengths.empty() ? mesh.lengths().data() : lengths.data();
  std::vector<double> phi(mesh.num_edges(), 0.0);
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const TriangleAngles t = triangle_angles(face_lengths(mesh, f, l));
    for (int k = 0; k < 3; ++k) phi[mesh.halfedge_edge(3 * f + k)] += t.opposite[k];
  }
  return phi;
}

/// θ_i for the given lengths (default: the mesh's).
inline std::vector<double> vertex_angle_sums(const SurfaceMesh<>& mesh, std::span<const double> lengths = {}) {
  const double* l = lengths.empty() ? mesh.lengths().data() : lengths.data();
  std::vector<double> theta(mesh.num_vertices(), 0.0);
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const TriangleAngles t = triangle_angles(face_lengths(mesh, f, l));
    for (int k = 0; k < 3; ++k) theta[mesh.opposite_vertex(3 * f + k)] += t.opposite[k];
  }
  return theta;
}

/// ⋆_ij = A_ij / l_ij (5.9) per edge.
template <class Traits>
std::vector<double> edge_stars(const WeightedTriangulation<Traits>& wt) {
  std::vector<double> s(wt.mesh().num_edges());
  for (Index e = 0; e < wt.mesh().num_edges(); ++e) s[e] = wt.dual_length(e) / wt.edge_length(e);
  return s;
}

/// η_ij (6.15) of lengths and positive weights.
inline std::vector<double> inversive_distances(const SurfaceMesh<>& mesh, std::span<const double> lengths,
                                               std::span<const double> weights) {
  std::vector<double> eta(mesh.num_edges());
  for (Index v = 0; v < mesh.num_vertices(); ++v)
    if (!(weights[v] > 0) || !std::isfinite(weights[v]))
      throw invalid_input("inversive distances: weight of vertex " + std::to_string(v) +
                          " is not positive (circle radii are sqrt(w))");
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    const double wi = weights[mesh.edge(e)[0]], wj = weights[mesh.edge(e)[1]], l = lengths[e];
    eta[e] = (l * l - wi - wj) / (2 * std::sqrt(wi * wj));
  }
  return eta;
}

/// Faces whose lengths violate (6.1) (the minimizer of the extended P there
/// is no metric).
inline std::vector<Index> faces_violating_triangle_inequality(const SurfaceMesh<>& mesh, std::span<const double> l) {
  std::vector<Index> bad;
  for (Index f = 0; f < mesh.num_faces(); ++f)
    if (!triangle_angles(face_lengths(mesh, f, l.data())).valid) bad.push_back(f);
  return bad;
}

/// A weighted triangulation of `mesh` with the metric (l, w).
inline WeightedTriangulation<> weighted_triangulation(const SurfaceMesh<>& mesh, const AugmentedMetric& m) {
  SurfaceMesh<> copy = mesh;
  copy.set_lengths(m.lengths);
  return WeightedTriangulation<>(std::move(copy), m.weights);
}

// ---- checks of targets ---------------------------------------------------------

namespace detail {

inline std::string number(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

inline std::string edge_name(const SurfaceMesh<>& mesh, Index e) {
  return "edge " + std::to_string(e) + " (" + std::to_string(mesh.edge(e)[0]) + ", " +
         std::to_string(mesh.edge(e)[1]) + ")";
}

inline void require_size(const char* who, const char* what, std::size_t got, Index want, const char* per) {
  if (Index(got) != want)
    throw invalid_input(std::string(who) + ": " + std::to_string(got) + " " + what + " for " + std::to_string(want) +
                        " " + per);
}

inline void require_finite(const char* who, const char* what, std::span<const double> x, const char* item) {
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw invalid_input(std::string(who) + ": " + what + " of " + item + " " + std::to_string(i) + " is not finite");
}

/// Σ values = π|F| (angles of Euclidean triangles), relative tolerance 1e-9.
inline void require_angle_total(const char* who, const char* what, std::span<const double> x, Index faces) {
  double sum = 0;
  for (double v : x) sum += v;
  const double want = std::numbers::pi * double(faces);
  if (!(std::abs(sum - want) <= 1e-9 * want))
    throw invalid_input(std::string(who) + ": the " + what + " sum to " + number(sum) + ", not pi |F| = " +
                        number(want) + " (the angles of Euclidean triangles sum to pi)");
}

}  // namespace detail

/// 0 < φ̄ < 2π (< π on the boundary, one angle), Σ φ̄ = π|F| (6.4.1).
inline void check_edge_angles(const SurfaceMesh<>& mesh, std::span<const double> phi) {
  const char* who = "edge angle targets";
  detail::require_size(who, "angles", phi.size(), mesh.num_edges(), "edges");
  detail::require_finite(who, "the angle", phi, "edge");
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    const double top = mesh.is_boundary_edge(e) ? std::numbers::pi : 2 * std::numbers::pi;
    if (!(phi[e] > 0 && phi[e] < top))
      throw invalid_input(std::string(who) + ": " + detail::edge_name(mesh, e) + " has angle sum " +
                          detail::number(phi[e]) + ", outside (0, " + (mesh.is_boundary_edge(e) ? "pi" : "2 pi") +
                          ")" + (mesh.is_boundary_edge(e) ? " (a boundary edge has one opposite angle)" : ""));
  }
  detail::require_angle_total(who, "edge angles", phi, mesh.num_faces());
}

/// V̄_i > 0 (6.4.1).
inline void check_vertex_areas(const SurfaceMesh<>& mesh, std::span<const double> area) {
  const char* who = "vertex area targets";
  detail::require_size(who, "areas", area.size(), mesh.num_vertices(), "vertices");
  detail::require_finite(who, "the area", area, "vertex");
  for (Index v = 0; v < mesh.num_vertices(); ++v)
    if (!(area[v] > 0))
      throw invalid_input(std::string(who) + ": vertex " + std::to_string(v) + " has dual area " +
                          detail::number(area[v]) + "; dual areas must be positive");
}

/// θ̄_i > 0, Σ θ̄ = π|F| (6.4.2, 6.4.3).
inline void check_vertex_angles(const SurfaceMesh<>& mesh, std::span<const double> theta) {
  const char* who = "vertex angle targets";
  detail::require_size(who, "angles", theta.size(), mesh.num_vertices(), "vertices");
  detail::require_finite(who, "the angle", theta, "vertex");
  for (Index v = 0; v < mesh.num_vertices(); ++v)
    if (!(theta[v] > 0))
      throw invalid_input(std::string(who) + ": vertex " + std::to_string(v) + " has angle sum " +
                          detail::number(theta[v]) + "; angle sums must be positive");
  detail::require_angle_total(who, "vertex angles", theta, mesh.num_faces());
}

/// η_ij >= 0 (6.4.3).
inline void check_inversive_distances(const SurfaceMesh<>& mesh, std::span<const double> eta) {
  const char* who = "inversive distance targets";
  detail::require_size(who, "inversive distances", eta.size(), mesh.num_edges(), "edges");
  detail::require_finite(who, "the inversive distance", eta, "edge");
  for (Index e = 0; e < mesh.num_edges(); ++e)
    if (!(eta[e] >= 0))
      throw invalid_input(std::string(who) + ": " + detail::edge_name(mesh, e) + " has inversive distance " +
                          detail::number(eta[e]) + "; it must be >= 0 (Guo's convexity, 6.4.3)");
}

/// Finite stars (6.4.2; any sign).
inline void check_edge_stars(const SurfaceMesh<>& mesh, std::span<const double> star) {
  detail::require_size("edge star targets", "stars", star.size(), mesh.num_edges(), "edges");
  detail::require_finite("edge star targets", "the star", star, "edge");
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_MEASURES_HPP
