#ifndef PDM_MESHING_DUAL_MESH_HPP
#define PDM_MESHING_DUAL_MESH_HPP
// Well-centered meshes (thesis 6.5.1) and incircle / sphere packing (6.5.2):
// minimize S_b (6.18a) or S_i (6.20) over the vertex positions p, kept on the
// input surface, and the weights w.
//
// The thesis alternates L-BFGS steps on p with the Poisson solve (6.19) for
// w. We take that alternation to its limit: every evaluation of the energy at
// positions p first solves (6.19) for the optimal weights w*(p) (S is
// quadratic in w, so one sparse Cholesky solve is exact), and L-BFGS
// (Ceres' GradientProblemSolver, memory 5 as in the thesis) minimizes the
// reduced energy F(p) = S(p, w*(p)), whose gradient is ∂S/∂p at w*(p)
// (∂S/∂w = 0 there). Each L-BFGS iteration is thus one alternation in which
// the weight step is solved exactly; F decreases monotonically, and the
// stopping test sees both unknowns at once.
//
// Positions move on the input surface through a Ceres Manifold
// (SurfaceConstraint: tangent steps walked on the input surface). A trial point that folds a triangle over (its normal against the
// input surface's) or makes it degenerate is rejected (the line search
// shortens the step). The problem is solved on a copy of the input scaled to
// a unit bounding-box diagonal, so that the tolerances do not depend on the
// model's units; weights are scaled back (they are squared lengths).
#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "pdm/meshing/dual_energy.hpp"
#include "pdm/meshing/edge_flips.hpp"
#include "pdm/meshing/surface_constraint.hpp"

namespace pdm::meshing {

struct DualMeshOptions {
  /// L-BFGS iterations at most (each one: a line search, each of its
  /// evaluations one Poisson solve).
  int max_iterations = 200;
  /// L-BFGS memory (thesis 6.5.1: 5).
  int lbfgs_memory = 5;
  /// Stop when an iteration lowers the energy by less than this fraction
  /// (thesis 6.5.1: 1e-10).
  double function_tolerance = 1e-10;
  /// Stop when the largest tangent gradient entry of the energy, relative to
  /// the energy at the start, falls below this.
  double gradient_tolerance = 1e-14;
  /// A boundary vertex whose two boundary edges turn by more than this stays
  /// fixed (a corner of the input boundary); others slide along the boundary.
  double corner_angle_degrees = 30;
  /// Keep the vertices on the input surface (default); false lets them move
  /// freely in space (the fold test still compares with the input's normals).
  bool stay_on_surface = true;
  /// well_centered_mesh only: flip the non-Delaunay edges between nearly
  /// coplanar faces (edge_flips.hpp), so that caps do not fold, before the
  /// optimization and again at its result, in rounds (see well_centered_mesh).
  bool flip_non_delaunay_edges = true;
  /// Faces bent by more than this are not flipped (CGAL's hand: 20° gives
  /// 80% of the dual vertices inside, 30° 93%; docs/meshing.md).
  double max_flip_dihedral_degrees = 30;
  /// At most this many rounds of flips then L-BFGS (the iterations of all
  /// rounds together are at most max_iterations).
  int flip_rounds = 8;
  /// Ceres' progress, one line per iteration, on stdout.
  bool progress = false;
};

struct DualMeshResult {
  PointList<3> positions;       ///< optimized vertex positions (on the input surface)
  std::vector<SurfaceMesh<>::Face> faces;  ///< their connectivity (the input's, unless flipped)
  std::vector<double> weights;  ///< (6.19) optimal weights at those positions, 0 at pinned vertices
  double initial_energy = 0;    ///< S at the start (with its optimal weights), input units
  double final_energy = 0;
  int iterations = 0;   ///< L-BFGS iterations
  int evaluations = 0;  ///< energy evaluations (Poisson solves)
  int restarts = 0;     ///< L-BFGS restarts (see detail::minimize)
  double seconds = 0;
  bool converged = false;  ///< a tolerance was met (not the iteration limit)
  std::string message;     ///< Ceres' termination message
};

namespace detail {

/// Ceres Manifold: vertex positions, each on its SurfaceConstraint set.
class ConstrainedPositions final : public ceres::Manifold {
 public:
  explicit ConstrainedPositions(const SurfaceConstraint& c) : c_(c), offset_(c.num_vertices() + 1, 0) {
    for (Index v = 0; v < c.num_vertices(); ++v) offset_[v + 1] = offset_[v] + c.tangent_size(v);
  }
  int AmbientSize() const override { return int(3 * c_.num_vertices()); }
  int TangentSize() const override { return int(offset_.back()); }
  bool Plus(const double* x, const double* delta, double* out) const override {
    for (Index v = 0; v < c_.num_vertices(); ++v) {
      const Vec<3> xv(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
      const Eigen::Map<const Eigen::VectorXd> d(delta + offset_[v], c_.tangent_size(v));
      Eigen::Map<Vec<3>>(out + 3 * v) = c_.walk(v, xv, d);
    }
    return true;
  }
  bool PlusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jacobian, AmbientSize(),
                                                                                         TangentSize());
    j.setZero();
    for (Index v = 0; v < c_.num_vertices(); ++v)
      j.block(3 * v, offset_[v], 3, c_.tangent_size(v)) = c_.frame(v, Vec<3>(x[3 * v], x[3 * v + 1], x[3 * v + 2]));
    return true;
  }
  /// tangent = ambient · J, block by block (never the dense 3n x m Jacobian).
  bool RightMultiplyByPlusJacobian(const double* x, const int rows, const double* ambient,
                                   double* tangent) const override {
    const Index na = AmbientSize(), nt = TangentSize();
    for (Index v = 0; v < c_.num_vertices(); ++v) {
      const auto t = c_.frame(v, Vec<3>(x[3 * v], x[3 * v + 1], x[3 * v + 2]));
      for (int r = 0; r < rows; ++r)
        for (int k = 0; k < t.cols(); ++k)
          tangent[r * nt + offset_[v] + k] = Eigen::Map<const Vec<3>>(ambient + r * na + 3 * v).dot(t.col(k));
    }
    return true;
  }
  bool Minus(const double* y, const double* x, double* out) const override {
    for (Index v = 0; v < c_.num_vertices(); ++v) {
      const Vec<3> xv(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
      const auto t = c_.frame(v, xv);
      Eigen::Map<Eigen::VectorXd>(out + offset_[v], t.cols()) = t.transpose() * (Eigen::Map<const Vec<3>>(y + 3 * v) - xv);
    }
    return true;
  }
  bool MinusJacobian(const double* x, double* jacobian) const override {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jacobian, TangentSize(),
                                                                                         AmbientSize());
    j.setZero();
    for (Index v = 0; v < c_.num_vertices(); ++v)
      j.block(offset_[v], 3 * v, c_.tangent_size(v), 3) =
          c_.frame(v, Vec<3>(x[3 * v], x[3 * v + 1], x[3 * v + 2])).transpose();
    return true;
  }

 private:
  const SurfaceConstraint& c_;
  std::vector<Index> offset_;
};

/// Whether triangle (a, b, d) is proper: not degenerate, and its normal not
/// against the input surface's at its centroid (not folded over).
inline bool proper_face(const SurfaceConstraint& c, const Vec<3>& a, const Vec<3>& b, const Vec<3>& d) {
  const Vec<3> n = (b - a).cross(d - a);
  return n.squaredNorm() > 1e-14 * (b - a).squaredNorm() * (d - a).squaredNorm() && n.dot(c.normal((a + b + d) / 3)) > 0;
}

/// The face of `energy`'s mesh that is not proper at positions x, or -1.
inline Index first_bad_face(const DualEnergy& energy, const SurfaceConstraint& c, std::span<const double> x) {
  const auto& mesh = energy.mesh();
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const auto& t = mesh.face(f);
    if (!proper_face(c, DualEnergy::point(x, t[0]), DualEnergy::point(x, t[1]), DualEnergy::point(x, t[2]))) return f;
  }
  return -1;
}

/// Ceres' view of F(p) = S(p, w*(p)), divided by `scale`.
class ReducedEnergy final : public ceres::FirstOrderFunction {
 public:
  ReducedEnergy(DualEnergy& e, const SurfaceConstraint& c, double scale, int& evaluations)
      : e_(e), c_(c), scale_(scale), evaluations_(evaluations) {}
  int NumParameters() const override { return int(3 * e_.num_vertices()); }
  bool Evaluate(const double* p, double* cost, double* gradient) const override {
    const std::span<const double> x(p, std::size_t(NumParameters()));
    ++evaluations_;
    if (first_bad_face(e_, c_, x) >= 0) return false;
    std::span<double> g;
    if (gradient) g = std::span<double>(gradient, std::size_t(NumParameters()));
    try {
      *cost = e_.reduced(x, g) / scale_;
    } catch (const numerical_error&) {
      return false;
    }
    for (double& gi : g) gi /= scale_;
    return std::isfinite(*cost);
  }

 private:
  DualEnergy& e_;
  const SurfaceConstraint& c_;
  double scale_;
  int& evaluations_;
};

inline void check_options(const DualMeshOptions& o) {
  auto bad = [](const std::string& what) { throw invalid_input("DualMeshOptions: " + what); };
  if (o.max_iterations < 0) bad("max_iterations must be >= 0, got " + std::to_string(o.max_iterations));
  if (o.lbfgs_memory < 1) bad("lbfgs_memory must be >= 1, got " + std::to_string(o.lbfgs_memory));
  if (!(o.function_tolerance >= 0) || !(o.gradient_tolerance >= 0)) bad("tolerances must be >= 0");
  if (!(o.corner_angle_degrees >= 0 && o.corner_angle_degrees <= 180)) bad("corner_angle_degrees must be in [0, 180]");
  if (!(o.max_flip_dihedral_degrees >= 0 && o.max_flip_dihedral_degrees <= 180))
    bad("max_flip_dihedral_degrees must be in [0, 180]");
  if (o.flip_rounds < 1) bad("flip_rounds must be >= 1, got " + std::to_string(o.flip_rounds));
}

/// Positions as 3n numbers, moved to (x - center) / scale.
inline std::vector<double> normalized(std::span<const Vec<3>> p, const Vec<3>& center, double scale) {
  std::vector<double> x(3 * p.size());
  for (std::size_t v = 0; v < p.size(); ++v) DualEnergy::set_point(x, Index(v), (p[v] - center) / scale);
  return x;
}

inline ceres::GradientProblemSolver::Options solver_options(const DualMeshOptions& o) {
  ceres::GradientProblemSolver::Options s;
  s.line_search_direction_type = ceres::LBFGS;
  s.max_lbfgs_rank = o.lbfgs_memory;
  s.max_num_iterations = o.max_iterations;
  s.function_tolerance = o.function_tolerance;
  s.gradient_tolerance = o.gradient_tolerance;
  s.parameter_tolerance = 1e-15;
  s.min_line_search_step_size = 1e-30;
  s.max_num_line_search_step_size_iterations = 60;
  s.update_state_every_iteration = true;  // keeps the last accepted iterate when a line search fails
  s.minimizer_progress_to_stdout = o.progress;
  s.logging_type = s.minimizer_progress_to_stdout ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  return s;
}

struct Rounds {
  int iterations = 0, evaluations = 0, restarts = 0;
};

/// L-BFGS on F(p) from x (updated), in rounds: Ceres sees F divided by its
/// value at the start of the round, and a round that ends early on a line
/// search failure or a vanishing step while it still lowered F by half is
/// followed by a fresh one (L-BFGS memory cleared, F rescaled), until the
/// iterations are used up. Energies that go to 0 (incircle packings) fall
/// by many orders of magnitude, and the line search's absolute thresholds
/// stop the first round long before the residual does.
inline std::pair<Rounds, ceres::GradientProblemSolver::Summary> minimize(DualEnergy& energy, const SurfaceConstraint& c,
                                                                          const DualMeshOptions& options,
                                                                          std::vector<double>& x) {
  Rounds rounds;
  ceres::GradientProblemSolver::Summary summary;
  for (double f = energy.reduced(x);;) {
    auto o = solver_options(options);
    o.max_num_iterations = options.max_iterations - rounds.iterations;
    auto* function = new ReducedEnergy(energy, c, f > 0 ? f : 1.0, rounds.evaluations);
    ceres::GradientProblem problem = options.stay_on_surface
                                         ? ceres::GradientProblem(function, new ConstrainedPositions(c))
                                         : ceres::GradientProblem(function);
    ceres::Solve(o, problem, x.data(), &summary);
    rounds.iterations += summary.iterations.empty() ? 0 : int(summary.iterations.size()) - 1;
    const double f_next = energy.reduced(x);
    const bool early = summary.message.rfind("Function tolerance", 0) != 0 &&
                       summary.message.rfind("Gradient tolerance", 0) != 0 &&
                       summary.termination_type != ceres::NO_CONVERGENCE;
    if (!early || !(f_next < 0.5 * f) || rounds.iterations >= options.max_iterations) break;
    f = f_next;
    ++rounds.restarts;
  }
  return {rounds, summary};
}

}  // namespace detail

/// Minimizes S (target: barycenter = S_b, incenter = S_i) over positions on
/// the surface `input` and weights (6.19), from `start` positions (default:
/// the input's; others are first projected onto the input surface). The
/// connectivity is `faces` (default: the input's) on the input's vertices. Throws invalid_input for bad options, a
/// start of the wrong size or non-finite, or a start that folds or
/// degenerates a triangle.
inline DualMeshResult optimize_dual_mesh(const SurfaceMesh<>& input, DualTarget target, const DualMeshOptions& options = {},
                                         std::span<const Vec<3>> start = {},
                                         std::span<const SurfaceMesh<>::Face> faces = {}) {
  detail::check_options(options);
  const auto t0 = std::chrono::steady_clock::now();
  const Index n = input.num_vertices();
  if (!start.empty() && Index(start.size()) != n)
    throw invalid_input("optimize_dual_mesh: " + std::to_string(start.size()) + " start positions for " +
                        std::to_string(n) + " vertices");
  for (std::size_t v = 0; v < start.size(); ++v)
    if (!is_finite(start[v]))
      throw invalid_input("optimize_dual_mesh: start position of vertex " + std::to_string(v) + " is not finite");
  // the unit-diagonal copy of the input
  Vec<3> lo = input.position(0), hi = lo;
  for (const auto& p : input.positions()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec<3> center = (lo + hi) / 2;
  const double scale = (hi - lo).norm();
  const std::vector<double> unit_input = detail::normalized(input.positions(), center, scale);
  PointList<3> unit_points(n);
  for (Index v = 0; v < n; ++v) unit_points[v] = DualEnergy::point(unit_input, v);
  const SurfaceMesh<> unit_mesh(unit_points, std::vector<SurfaceMesh<>::Face>(input.faces().begin(), input.faces().end()));
  const SurfaceConstraint constraint(unit_mesh, options.corner_angle_degrees);
  if (faces.empty()) faces = input.faces();
  DualEnergy energy(SurfaceMesh<>(unit_points, std::vector<SurfaceMesh<>::Face>(faces.begin(), faces.end())), target);

  std::vector<double> x = start.empty() ? unit_input : detail::normalized(start, center, scale);
  if (options.stay_on_surface)
    for (Index v = 0; v < n; ++v) DualEnergy::set_point(x, v, constraint.project(v, DualEnergy::point(x, v)));
  if (const Index f = detail::first_bad_face(energy, constraint, x); f >= 0)
    throw invalid_input("optimize_dual_mesh: the start positions make face " + std::to_string(f) +
                        " degenerate or fold it over the input surface");
  const double f0 = energy.reduced(x);
  const auto [rounds, summary] = detail::minimize(energy, constraint, options, x);

  DualMeshResult r;
  std::vector<double> w;
  const double f1 = energy.reduced(x, {}, &w);
  const double s4 = scale * scale * scale * scale;  // S scales as area x length²
  r.initial_energy = f0 * s4;
  r.final_energy = f1 * s4;
  r.faces.assign(faces.begin(), faces.end());
  r.positions.resize(n);
  for (Index v = 0; v < n; ++v) r.positions[v] = center + scale * DualEnergy::point(x, v);
  r.weights.resize(n);
  for (Index v = 0; v < n; ++v) r.weights[v] = w[v] * scale * scale;
  r.iterations = rounds.iterations;
  r.evaluations = rounds.evaluations;
  r.restarts = rounds.restarts;
  r.converged = summary.termination_type == ceres::CONVERGENCE;
  r.message = summary.message;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace detail {

/// `next` with the counts and times of the rounds before it added, and the
/// energy at the start of the first round.
inline DualMeshResult accumulated(DualMeshResult next, const DualMeshResult& before, int round) {
  if (round == 0) return next;
  next.initial_energy = before.initial_energy;
  next.iterations += before.iterations;
  next.evaluations += before.evaluations;
  next.restarts += before.restarts;
  next.seconds += before.seconds;
  return next;
}

}  // namespace detail

/// Well-centered mesh (6.5.1): S_b (6.18a) over positions and weights.
/// With flips (the default), in rounds: flip the non-Delaunay edges between
/// nearly coplanar faces at the current positions (new faces that would fold
/// over the input are not made), then L-BFGS from there; a round that flips
/// nothing ends the rounds. L-BFGS stalls where a cap (an angle near 180°)
/// is about to fold; the next round's flips remove such caps when their two
/// faces bend by at most max_flip_dihedral_degrees.
inline DualMeshResult well_centered_mesh(const SurfaceMesh<>& input, const DualMeshOptions& options = {}) {
  if (!options.flip_non_delaunay_edges) return optimize_dual_mesh(input, DualTarget::barycenter, options);
  detail::check_options(options);
  const SurfaceConstraint surface(input, options.corner_angle_degrees);
  const FaceTest proper = [&](const Vec<3>& a, const Vec<3>& b, const Vec<3>& c) {
    return detail::proper_face(surface, a, b, c);
  };
  DualMeshResult r;
  r.positions.assign(input.positions().begin(), input.positions().end());
  r.faces.assign(input.faces().begin(), input.faces().end());
  DualMeshOptions o = options;
  for (int round = 0; round < options.flip_rounds; ++round) {
    const SurfaceMesh<> flipped =
        flip_non_delaunay_edges(SurfaceMesh<>(r.positions, r.faces), options.max_flip_dihedral_degrees, proper);
    const bool changed = !std::equal(r.faces.begin(), r.faces.end(), flipped.faces().begin());
    if (round > 0 && (!changed || r.iterations >= options.max_iterations)) break;
    o.max_iterations = options.max_iterations - r.iterations;
    r = detail::accumulated(optimize_dual_mesh(input, DualTarget::barycenter, o, r.positions, flipped.faces()), r, round);
  }
  return r;
}
/// Incircle packing (6.5.2): S_i (6.20) over positions and weights.
inline DualMeshResult incircle_packing(const SurfaceMesh<>& input, const DualMeshOptions& options = {},
                                       std::span<const Vec<3>> start = {}) {
  return optimize_dual_mesh(input, DualTarget::incenter, options, start);
}

}  // namespace pdm::meshing

#endif  // PDM_MESHING_DUAL_MESH_HPP
