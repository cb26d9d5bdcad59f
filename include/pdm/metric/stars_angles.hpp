#ifndef PDM_METRIC_STARS_ANGLES_HPP
#define PDM_METRIC_STARS_ANGLES_HPP
// Edge star / vertex angle characterization (thesis 6.4.2): from the stars
// ⋆̄_ij = A_ij / l_ij and the vertex angle sums θ̄_i, a stationary point of the
// curvature constrained conformal energy L_c (6.11), i.e. a zero of
//   ∇_{l²} L_c = ½ (⋆̄ - ⋆)   (6.13),     ∇_w L_c = ½ (θ - θ̄)   (6.12).
// L_c is indefinite (its Hessian is a saddle-point matrix: ∂θ/∂w = 0), so we
// solve the gradient system as nonlinear least squares in Ceres:
// Levenberg–Marquardt on the residuals ⋆_ij - ⋆̄_ij (one per edge) and
// θ_i - θ̄_i (one per vertex) with analytic Jacobians, sparse normal
// equations through SuiteSparse (CHOLMOD). The unknowns are λ_e = log l_e
// and w_i; the gauges (global scale, and a constant added to w) are fixed by
// holding λ_0 and w_0 constant. Ceres rejects steps that leave (6.1) (the
// cost functions fail there). The weights are then recomputed from the
// lengths by the Poisson system (6.14), Δ° w = b.
//
// Per face, with x_m = l_m² of halfedge m, α_k the angle opposite halfedge k
// and A the area (∂A/∂x_m = cot α_m / 4):
//   ∂cot α_k/∂x_m = (σ_km - cot α_k cot α_m) / (4A),  σ_km = -1 if k = m else +1,
//   ∂α_k/∂x_m = -sin² α_k ∂cot α_k/∂x_m,
// and the face's part of ⋆ for halfedge k (corners i = k, j = k+1, c = k+2),
// from (5.3) divided by l_ij: ½ cot α_k + [cot α_i (w_j - w_c) + cot α_j (w_i - w_c)] / (2 x_k).
#include <ceres/ceres.h>

#include <Eigen/Sparse>
#include <numbers>
#include <thread>

#include "pdm/metric/measures.hpp"
#include "pdm/metric/newton.hpp"
#include "pdm/surface/dec.hpp"

namespace pdm::metric {

/// The per-face values and derivatives the residuals of one Levenberg–
/// Marquardt evaluation share (computed once per evaluation point).
struct StarFaceTerms {
  bool valid = false;
  std::array<double, 3> angle{};                        ///< opposite halfedge k
  std::array<double, 3> star{};                         ///< face's part of ⋆ of halfedge k
  std::array<std::array<double, 3>, 3> dstar_dlambda{};  ///< [k][m]: ∂star_k / ∂λ of halfedge m
  std::array<std::array<double, 3>, 3> dstar_dw{};       ///< [k][c]: ∂star_k / ∂w of corner c
  std::array<std::array<double, 3>, 3> dangle_dlambda{};  ///< [k][m]
};

/// Terms of one face from the lengths of its halfedges and its corners' weights.
inline StarFaceTerms star_face_terms(const std::array<double, 3>& l, const std::array<double, 3>& w) {
  StarFaceTerms t;
  const TriangleAngles a = triangle_angles(l);
  if (!a.valid) return t;
  t.valid = true;
  t.angle = a.opposite;
  const double area = SurfaceMesh<>::triangle_area(l[0], l[1], l[2]);
  std::array<double, 3> x;
  for (int m = 0; m < 3; ++m) x[m] = l[m] * l[m];
  std::array<std::array<double, 3>, 3> dcot;  // [k][m] ∂cot α_k / ∂x_m
  for (int k = 0; k < 3; ++k)
    for (int m = 0; m < 3; ++m) dcot[k][m] = ((k == m ? -1.0 : 1.0) - a.cot[k] * a.cot[m]) / (4 * area);
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;  // cot at corner k is a.cot[k1], at corner k+1 a.cot[k2]
    const double dwj = w[k1] - w[k2], dwi = w[k] - w[k2];
    const double b = a.cot[k1] * dwj + a.cot[k2] * dwi;
    t.star[k] = 0.5 * a.cot[k] + b / (2 * x[k]);
    for (int m = 0; m < 3; ++m) {
      double d = 0.5 * dcot[k][m] + (dcot[k1][m] * dwj + dcot[k2][m] * dwi) / (2 * x[k]);
      if (m == k) d -= b / (2 * x[k] * x[k]);
      t.dstar_dlambda[k][m] = 2 * x[m] * d;  // ∂/∂λ = 2 x ∂/∂x
      const double sin2 = 1 / (1 + a.cot[k] * a.cot[k]);
      t.dangle_dlambda[k][m] = -sin2 * dcot[k][m] * 2 * x[m];
    }
    t.dstar_dw[k][k] = a.cot[k2] / (2 * x[k]);
    t.dstar_dw[k][k1] = a.cot[k1] / (2 * x[k]);
    t.dstar_dw[k][k2] = -(a.cot[k1] + a.cot[k2]) / (2 * x[k]);
  }
  return t;
}

/// The unknowns (λ, w) and the per-face cache, refreshed by Ceres before
/// each evaluation (EvaluationCallback: shared work of the residual blocks).
class StarsAnglesState : public ceres::EvaluationCallback {
 public:
  StarsAnglesState(const SurfaceMesh<>& mesh, std::vector<double> log_lengths, std::vector<double> weights)
      : mesh(mesh), lambda(std::move(log_lengths)), w(std::move(weights)), faces(mesh.num_faces()) {}
  void PrepareForEvaluation(bool, bool new_point) override {
    if (new_point || !fresh_) refresh();
  }
  void refresh() {
    const Index nf = mesh.num_faces();
    tbb::parallel_for(tbb::blocked_range<Index>(0, nf, 1024), [&](const tbb::blocked_range<Index>& r) {
      for (Index f = r.begin(); f < r.end(); ++f) {
        std::array<double, 3> l, wc;
        for (int k = 0; k < 3; ++k) {
          l[k] = std::exp(lambda[mesh.halfedge_edge(3 * f + k)]);
          wc[k] = w[mesh.face(f)[k]];
        }
        faces[f] = star_face_terms(l, wc);
      }
    });
    fresh_ = true;
  }

  const SurfaceMesh<>& mesh;
  std::vector<double> lambda, w;
  std::vector<StarFaceTerms> faces;

 private:
  bool fresh_ = false;
};

namespace detail {

/// A residual that is a sum of per-face terms, over size-1 parameter blocks
/// (edges' λ and vertices' w), each face's terms mapped to block slots.
class FaceSumCost : public ceres::CostFunction {
 public:
  struct Part {
    Index face;
    int k;                         ///< the face's halfedge (star) or the angle index (vertex angle)
    std::array<int, 3> lambda_slot;  ///< block of the λ of halfedge m
    std::array<int, 3> w_slot;       ///< block of the w of corner c (-1: none)
  };
  FaceSumCost(const StarsAnglesState& s, double target, bool star) : s_(s), target_(target), star_(star) {
    set_num_residuals(1);
  }
  /// Adds face f's term k; returns the parameter blocks to register (new ones appended).
  void add_part(Index f, int k, std::vector<double*>& blocks, StarsAnglesState& state) {
    Part p{f, k, {}, {-1, -1, -1}};
    for (int m = 0; m < 3; ++m) p.lambda_slot[m] = slot(&state.lambda[state.mesh.halfedge_edge(3 * f + m)], blocks);
    if (star_)
      for (int c = 0; c < 3; ++c) p.w_slot[c] = slot(&state.w[state.mesh.face(f)[c]], blocks);
    parts_.push_back(p);
  }
  bool Evaluate(double const* const*, double* residual, double** jacobians) const override {
    double r = -target_;
    for (const Part& p : parts_) {
      const StarFaceTerms& t = s_.faces[p.face];
      if (!t.valid) return false;  // outside (6.1): Ceres rejects the step
      r += star_ ? t.star[p.k] : t.angle[p.k];
    }
    residual[0] = r;
    if (!jacobians) return true;
    for (int b = 0; b < int(parameter_block_sizes().size()); ++b)
      if (jacobians[b]) jacobians[b][0] = 0;
    for (const Part& p : parts_) {
      const StarFaceTerms& t = s_.faces[p.face];
      for (int m = 0; m < 3; ++m)
        if (double* j = jacobians[p.lambda_slot[m]]) j[0] += star_ ? t.dstar_dlambda[p.k][m] : t.dangle_dlambda[p.k][m];
      if (star_)
        for (int c = 0; c < 3; ++c)
          if (double* j = jacobians[p.w_slot[c]]) j[0] += t.dstar_dw[p.k][c];
    }
    return true;
  }

 private:
  int slot(double* block, std::vector<double*>& blocks) {
    for (std::size_t b = 0; b < blocks.size(); ++b)
      if (blocks[b] == block) return int(b);
    blocks.push_back(block);
    mutable_parameter_block_sizes()->push_back(1);
    return int(blocks.size()) - 1;
  }
  const StarsAnglesState& s_;
  double target_;
  bool star_;
  std::vector<Part> parts_;
};

/// Stops Levenberg–Marquardt once ‖r‖ <= tolerance · scale.
class ResidualTolerance : public ceres::IterationCallback {
 public:
  explicit ResidualTolerance(double bound) : bound_(bound) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    return std::sqrt(2 * s.cost) <= bound_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  double bound_;
};

}  // namespace detail

/// The least-squares problem of (6.12)-(6.13) on a state: one residual per
/// edge (⋆ - ⋆̄) and per vertex (θ - θ̄). Owns its cost functions.
class StarsAnglesProblem {
 public:
  StarsAnglesProblem(StarsAnglesState& state, std::span<const double> stars, std::span<const double> angles) {
    ceres::Problem::Options po;
    po.evaluation_callback = &state;
    problem_ = std::make_unique<ceres::Problem>(po);
    const SurfaceMesh<>& mesh = state.mesh;
    for (Index e = 0; e < mesh.num_edges(); ++e) {  // ⋆_e: the faces on both sides of e
      auto* cost = new detail::FaceSumCost(state, stars[e], true);
      std::vector<double*> blocks;
      for (Index h : mesh.edge_halfedges(e))
        if (h >= 0) cost->add_part(SurfaceMesh<>::face_of(h), SurfaceMesh<>::corner_of(h), blocks, state);
      problem_->AddResidualBlock(cost, nullptr, blocks);
    }
    std::vector<std::vector<std::pair<Index, int>>> corners(mesh.num_vertices());
    for (Index f = 0; f < mesh.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) corners[mesh.face(f)[c]].push_back({f, (c + 1) % 3});  // angle at c: opposite halfedge c+1
    for (Index v = 0; v < mesh.num_vertices(); ++v) {  // θ_v: its corners
      auto* cost = new detail::FaceSumCost(state, angles[v], false);
      std::vector<double*> blocks;
      for (const auto& [f, k] : corners[v]) cost->add_part(f, k, blocks, state);
      problem_->AddResidualBlock(cost, nullptr, blocks);
    }
    problem_->SetParameterBlockConstant(&state.lambda[0]);  // the gauges: global scale
    problem_->SetParameterBlockConstant(&state.w[0]);       // and a constant weight
  }
  ceres::Problem& problem() { return *problem_; }

 private:
  std::unique_ptr<ceres::Problem> problem_;
};

/// L_c (6.11) = E_c (6.9) - ½ Σ w_i (θ̄_i - θ_i), with
/// E_c = ½ Σ_ij (⋆̄_ij - ⋆°_ij) l_ij² and ⋆° the cotan star (5.11).
inline double curvature_constrained_energy(const SurfaceMesh<>& mesh, std::span<const double> lengths,
                                           std::span<const double> weights, std::span<const double> stars,
                                           std::span<const double> vertex_angles) {
  double e = 0;
  for (Index e_ = 0; e_ < mesh.num_edges(); ++e_) e += 0.5 * stars[e_] * lengths[e_] * lengths[e_];
  for (Index f = 0; f < mesh.num_faces(); ++f) {
    const auto l = face_lengths(mesh, f, lengths.data());
    const TriangleAngles t = triangle_angles(l);
    for (int k = 0; k < 3; ++k) {
      e -= 0.5 * (0.5 * t.cot[k]) * l[k] * l[k];                       // ⋆° of halfedge k's edge, this face's half
      e += 0.5 * weights[mesh.opposite_vertex(3 * f + k)] * t.opposite[k];  // ½ w θ
    }
  }
  for (Index v = 0; v < mesh.num_vertices(); ++v) e -= 0.5 * weights[v] * vertex_angles[v];
  return e;
}

struct StarsAnglesOptions {
  double tolerance = 1e-12;  ///< on ‖(⋆ - ⋆̄, θ - θ̄)‖₂ / ‖(⋆̄, θ̄)‖₂
  int max_iterations = 200;
  int threads = 0;           ///< Ceres's evaluation threads (0: all cores)
};

struct StarsAnglesResult {
  AugmentedMetric metric;
  MetricResult solve;            ///< gradient_norm: the residual norm = 2 ‖∇L_c‖
  double poisson_residual = 0;   ///< ‖Δ° w - b‖ of (6.14)
  std::string ceres_report;      ///< ceres::Solver::Summary::FullReport()
  bool converged() const { return solve.converged; }
};

namespace detail {

/// (6.14): Δ° w = b, b_i = Σ_j l_ij² (⋆̄_ij - ⋆°_ij), with w_0 = 0.
inline std::vector<double> poisson_weights(const SurfaceMesh<>& mesh, const std::vector<double>& lengths,
                                           std::span<const double> stars, double& residual) {
  SurfaceMesh<> m = mesh;
  m.set_lengths(lengths);
  const WeightedTriangulation<> wt(std::move(m));
  const Index n = wt.size();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  for (Index e = 0; e < mesh.num_edges(); ++e) {
    const double t = lengths[e] * lengths[e] * (stars[e] - wt.dual_length(e) / lengths[e]);
    b[mesh.edge(e)[0]] += t, b[mesh.edge(e)[1]] += t;
  }
  const Eigen::SparseMatrix<double> L = dec::laplacian(wt);
  const Eigen::SparseMatrix<double> reduced = L.bottomRightCorner(n - 1, n - 1);
  SpdSolver<double> solver;
  std::vector<double> w(n, 0.0);
  if (!solver.factorize(reduced)) throw numerical_error("stars-angles: the cotan Laplacian (6.14) is singular");
  const Eigen::VectorXd x = solver.solve(b.tail(n - 1));
  for (Index i = 1; i < n; ++i) w[i] = x[i - 1];
  residual = (L * Eigen::Map<const Eigen::VectorXd>(w.data(), n) - b).norm();
  return w;
}

}  // namespace detail

/// (l, w) from ⋆̄ (per edge) and θ̄ (per vertex), Levenberg–Marquardt from
/// `start_lengths` (default: the mesh's) and zero weights. The result has
/// the start's mean log length (the scale gauge) and w_0 = 0. Throws
/// invalid_input for targets that admit no metric; a failed solve is
/// returned as not converged with its residual.
inline StarsAnglesResult solve_stars_angles(const SurfaceMesh<>& mesh, std::span<const double> stars,
                                            std::span<const double> vertex_angles,
                                            std::span<const double> start_lengths = {},
                                            const StarsAnglesOptions& opt = {}) {
  check_edge_stars(mesh, stars);
  check_vertex_angles(mesh, vertex_angles);
  if (start_lengths.empty()) start_lengths = mesh.lengths();
  detail::require_size("solve_stars_angles", "start lengths", start_lengths.size(), mesh.num_edges(), "edges");
  if (!faces_violating_triangle_inequality(mesh, start_lengths).empty())
    throw invalid_input("solve_stars_angles: the start lengths violate the triangle inequality (6.1)");
  // unknowns at unit mean length (weights ~ l², well scaled), scaled back at the end
  double mean_log = 0;
  for (double l : start_lengths) mean_log += std::log(l);
  mean_log /= double(start_lengths.size());
  std::vector<double> lambda(start_lengths.size());
  for (std::size_t e = 0; e < lambda.size(); ++e) lambda[e] = std::log(start_lengths[e]) - mean_log;
  StarsAnglesState state(mesh, std::move(lambda), std::vector<double>(mesh.num_vertices(), 0.0));
  StarsAnglesProblem problem(state, stars, vertex_angles);

  double target2 = 0;
  for (double s : stars) target2 += s * s;
  for (double t : vertex_angles) target2 += t * t;
  detail::ResidualTolerance stop(opt.tolerance * std::sqrt(target2));
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  so.max_num_iterations = opt.max_iterations;
  so.function_tolerance = 1e-30;  // our own criterion decides (ResidualTolerance)
  so.gradient_tolerance = 1e-30;
  so.parameter_tolerance = 1e-30;
  so.num_threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  so.update_state_every_iteration = true;
  so.callbacks.push_back(&stop);
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem.problem(), &summary);
  state.refresh();  // the cache at the final parameters

  StarsAnglesResult out;
  out.ceres_report = summary.FullReport();
  out.solve.iterations = int(summary.iterations.size()) - 1;
  out.solve.seconds = summary.total_time_in_seconds;
  out.solve.gradient_norm = std::sqrt(2 * summary.final_cost);
  out.solve.relative_gradient = out.solve.gradient_norm / std::sqrt(target2);
  out.solve.converged = summary.IsSolutionUsable() && out.solve.relative_gradient <= opt.tolerance;
  out.solve.message = out.solve.converged ? "residual below tolerance" : "not converged: " + summary.BriefReport();
  out.metric.lengths.resize(mesh.num_edges());
  for (Index e = 0; e < mesh.num_edges(); ++e) out.metric.lengths[e] = std::exp(state.lambda[e] + mean_log);
  out.metric.weights = state.w;
  for (double& w : out.metric.weights) w *= std::exp(2 * mean_log);
  if (out.solve.converged)
    out.metric.weights = detail::poisson_weights(mesh, out.metric.lengths, stars, out.poisson_residual);
  return out;
}

}  // namespace pdm::metric

#endif  // PDM_METRIC_STARS_ANGLES_HPP
