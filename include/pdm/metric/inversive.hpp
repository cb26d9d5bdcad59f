#ifndef PDM_METRIC_INVERSIVE_HPP
#define PDM_METRIC_INVERSIVE_HPP
// Inversive-distance circle packing (thesis 6.4.3): from vertex angle sums
// θ̄_i and inversive distances η_ij >= 0, the vertex scalings u_i = ½ log w_i
// (circles of radius r_i = e^{u_i} = sqrt(w_i)) whose lengths (6.16)
//   l_ij² = e^{2u_i} + e^{2u_j} + 2 e^{u_i + u_j} η_ij
// give the angle sums θ̄. The packing energy E has
//   ∇E = θ̄ - θ,   ∇²E = Δ,
// Δ the weighted Laplacian (5.9) of the metric (l, w = e^{2u}): per face,
// ∂α_i/∂u_j = h_ij / l_ij (the face's height of c_ijk over edge ij, 5.3),
// because ∂l_ij/∂u_i = d_ij (5.2) (Glickenstein's formula; Yang et al.).
// E is convex where Δ is positive semi-definite, which (6.2) guarantees
// (Glickenstein, Theorem 36). (The thesis writes the gradient as θ - θ̄:
// that is the gradient of -E, concave; we minimize E.)
//
// E has no elementary closed form (Guo and Luo define it as the integral of
// the closed 1-form Σ (θ̄_i - θ_i) du_i; its closed forms involve volumes of
// hyperideal polyhedra). We minimize it through its gradient system: Newton
// on Δ δu = θ - θ̄, whose line search measures E's change along a step as
// the integral of ∇E (5-point Gauss–Legendre), and offer E itself (for
// tests) as that integral along a segment (packing_energy, 20 points). Outside (6.1) the angles are
// extended by (π, 0, 0) (triangle.hpp) as for P.
#include <Eigen/Sparse>
#include <numbers>

#include "pdm/metric/measures.hpp"
#include "pdm/metric/newton.hpp"

namespace pdm::metric {

/// l_ij from (6.16) for vertex scalings u; NaN for an edge whose radii
/// differ from r_0 by more than e^100 (diverging scalings: an unreachable
/// target), so that the line search rejects such steps.
inline std::vector<double> packing_lengths(const SurfaceMesh<>& mesh, std::span<const double> eta,
                                           const Eigen::VectorXd& u) {
  std::vector<double> l(mesh.num_edges());
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    const double ui = u[mesh.edge(e)[0]], uj = u[mesh.edge(e)[1]];
    const bool sane = std::abs(ui - u[0]) <= 100 && std::abs(uj - u[0]) <= 100;
    l[e] = sane ? std::sqrt(std::exp(2 * ui) + std::exp(2 * uj) + 2 * std::exp(ui + uj) * eta[e])
                : std::numeric_limits<double>::quiet_NaN();
  }
  return l;
}

/// The packing problem for convex_newton (energy: none, see above).
class CirclePackingEnergy {
 public:
  CirclePackingEnergy(const SurfaceMesh<>& mesh, std::span<const double> target_angles, std::span<const double> eta)
      : mesh_(mesh), target_(target_angles.begin(), target_angles.end()), eta_(eta.begin(), eta.end()) {
    std::vector<std::array<Index, 3>> unknowns(mesh.faces().begin(), mesh.faces().end());
    hessian_ = FaceBlockPattern(mesh.num_vertices(), unknowns);
  }

  std::optional<double> energy(const Eigen::VectorXd&) const { return std::nullopt; }
  /// E(trial) - E(u) along the segment (5-point Gauss–Legendre), for the line search.
  double energy_change(const Eigen::VectorXd& u, const Eigen::VectorXd& trial) const;
  /// ∇E = θ̄ - θ.
  void gradient(const Eigen::VectorXd& u, Eigen::VectorXd& g) const {
    g = Eigen::Map<const Eigen::VectorXd>(target_.data(), Index(target_.size()));
    const std::vector<double> l = packing_lengths(mesh_, eta_, u);
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const TriangleAngles t = triangle_angles(face_lengths(mesh_, f, l.data()));
      for (int k = 0; k < 3; ++k) g[mesh_.opposite_vertex(3 * f + k)] -= t.opposite[k];
    }
  }
  /// ∇²E = Δ of (l(u), e^{2u}), assembled per face from the heights (5.3).
  FaceBlockPattern& hessian(const Eigen::VectorXd& u) {
    hessian_.clear();
    extended_ = 0;
    const std::vector<double> l = packing_lengths(mesh_, eta_, u);
    for (Index f = 0; f < mesh_.num_faces(); ++f) {
      const auto fl = face_lengths(mesh_, f, l.data());
      if (!triangle_angles(fl).valid) {  // angles constant outside (6.1)
        ++extended_;
        continue;
      }
      const auto& c = mesh_.face(f);
      const std::array<double, 3> w{std::exp(2 * u[c[0]]), std::exp(2 * u[c[1]]), std::exp(2 * u[c[2]])};
      if (!std::isfinite(w[0] + w[1] + w[2] + fl[0] + fl[1] + fl[2])) {  // diverging scalings
        ++extended_;
        continue;
      }
      const auto m = surface_detail::face_measures(surface_detail::layout_face(fl[0], fl[1], fl[2]), w);
      for (int k = 0; k < 3; ++k) {  // halfedge k joins corners k and k+1: ⋆ = h / l (5.9)
        const int k1 = (k + 1) % 3;
        const double s = m.height[k] / fl[k];
        hessian_.add(std::size_t(f), k, k, s);
        hessian_.add(std::size_t(f), k1, k1, s);
        hessian_.add(std::size_t(f), k, k1, -s);
        hessian_.add(std::size_t(f), k1, k, -s);
      }
    }
    return hessian_;
  }
  Index pinned() const { return 0; }
  Index extended_faces() const { return extended_; }

 private:
  const SurfaceMesh<>& mesh_;
  std::vector<double> target_, eta_;
  FaceBlockPattern hessian_;
  Index extended_ = 0;
};

namespace detail {

/// Gauss–Legendre nodes and weights on [0, 1] (Newton on the roots of P_n).
inline std::vector<std::pair<double, double>> gauss_legendre_unit(int n) {
  std::vector<std::pair<double, double>> r(n);
  for (int i = 0; i < n; ++i) {
    long double x = std::cos(std::numbers::pi_v<long double> * (i + 0.75L) / (n + 0.5L)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      long double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1, p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1);
      const long double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-19L) break;
    }
    r[i] = {double((1 + x) / 2), double(1 / ((1 - x * x) * dp * dp))};  // weight 2/((1-x²)P'²), halved
  }
  return r;
}

/// ∫_0^1 ∇E(a + s (b - a)) · (b - a) ds by an n-point rule: E(b) - E(a).
inline double integrate_gradient(const CirclePackingEnergy& p, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                 const std::vector<std::pair<double, double>>& rule) {
  const Eigen::VectorXd d = b - a;
  Eigen::VectorXd g;
  double sum = 0;
  for (const auto& [s, w] : rule) {
    p.gradient(a + s * d, g);
    sum += w * g.dot(d);
  }
  return sum;
}

}  // namespace detail

inline double CirclePackingEnergy::energy_change(const Eigen::VectorXd& u, const Eigen::VectorXd& trial) const {
  static const auto rule = detail::gauss_legendre_unit(5);
  return detail::integrate_gradient(*this, u, trial, rule);
}

/// E(u) - E(u_ref) = ∫_0^1 ∇E(u_ref + s (u - u_ref)) · (u - u_ref) ds, by
/// 20-point Gauss–Legendre quadrature (exact to rounding where the segment
/// stays inside (6.1), the integrand being analytic there).
inline double packing_energy(const CirclePackingEnergy& p, const Eigen::VectorXd& u, const Eigen::VectorXd& u_ref) {
  static const auto rule = detail::gauss_legendre_unit(20);
  return detail::integrate_gradient(p, u_ref, u, rule);
}

struct InversiveOptions {
  NewtonOptions newton;
};

struct InversiveResult {
  AugmentedMetric metric;  ///< l from (6.16), w = e^{2u}
  Eigen::VectorXd scalings;  ///< u
  MetricResult solve;
  bool converged() const { return solve.converged; }
};

/// The default start: r_i = half the shortest edge at vertex i.
inline Eigen::VectorXd default_scalings(const SurfaceMesh<>& mesh) {
  Eigen::VectorXd u = Eigen::VectorXd::Constant(mesh.num_vertices(), std::numeric_limits<double>::infinity());
  for (Index e = 0; e < mesh.num_edges(); ++e)
    for (Index v : mesh.edge(e)) u[v] = std::min(u[v], std::log(mesh.length(e) / 2));
  return u;
}

/// (l, w) from θ̄ (per vertex) and η (per edge), Newton from the scalings
/// `start` (default: default_scalings; u_0 keeps its start value, the scale
/// gauge). Throws invalid_input for targets that admit no metric; a
/// minimizer outside (6.1) or a failed solve is returned as not converged.
inline InversiveResult solve_inversive(const SurfaceMesh<>& mesh, std::span<const double> vertex_angles,
                                       std::span<const double> eta, const Eigen::VectorXd& start = {},
                                       const InversiveOptions& opt = {}) {
  check_vertex_angles(mesh, vertex_angles);
  check_inversive_distances(mesh, eta);
  InversiveResult out;
  out.scalings = start.size() ? start : default_scalings(mesh);
  detail::require_size("solve_inversive", "start scalings", std::size_t(out.scalings.size()), mesh.num_vertices(),
                       "vertices");
  if (!out.scalings.allFinite()) throw invalid_input("solve_inversive: the start scalings are not finite");
  CirclePackingEnergy energy(mesh, vertex_angles, eta);
  const double scale = Eigen::Map<const Eigen::VectorXd>(vertex_angles.data(), Index(vertex_angles.size())).norm();
  out.solve = convex_newton(energy, out.scalings, scale, opt.newton);
  out.metric.lengths = packing_lengths(mesh, eta, out.scalings);
  out.metric.weights.resize(mesh.num_vertices());
  for (Index v = 0; v < mesh.num_vertices(); ++v) out.metric.weights[v] = std::exp(2 * out.scalings[v]);
  Index bad = -1;
  for (Index f = 0; f < mesh.num_faces() && bad < 0 && out.solve.converged; ++f)
    if (!triangle_angles(face_lengths(mesh, f, out.metric.lengths.data())).valid) bad = f;
  if (bad >= 0) {
    out.solve.converged = false;
    out.solve.message = "no packing has these angles: face " + std::to_string(bad) +
                        " is degenerate at the minimum of the extended energy";
  }
  return out;
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_INVERSIVE_HPP
