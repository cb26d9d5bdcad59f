#ifndef PDM_MASONRY_STRESS_MODEL_HPP
#define PDM_MASONRY_STRESS_MODEL_HPP
// Stress-induced orthogonal duals of a planar triangulation (thesis 7.2.5-7.3).
//
// Unknowns y = [w (|V|), c (β1), A∞ (one per boundary edge), τ (one per free
// boundary edge: an edge of the boundary with a free endpoint)]:
//   ω = d0 w + Σ_q c_q γ^q                                    (7.11, 7.12)
//   d^σ_ij = (l_ij² + ω_ji) / 2 l_ij                          (7.13)
//   h^σ_jki = l_ij cot α_k / 2 + cot α_i ω_kj / 2l + cot α_j ω_ki / 2l   (7.14)
//   ⋆^σ_ij = A^σ_ij / l_ij,  A^σ = h_jki + h_ilj (+ A∞ on the boundary)  (7.15)
// Everything is affine in y, so the model stores the sparse maps once:
//   ⋆^σ(y) = S y + s0,
//   F_f(y) = d0^T diag(d0 f) ⋆^σ(y) - ½ B_f τ  for f = u, v, z,
// where (B_f τ)_i = Σ_{free boundary edges e ∋ i} τ_e (cot α_j (f_i - f_k) +
// cot α_i (f_j - f_k)) = Σ τ_e l_e ∂f/∂n_e (the normal-stress term of 7.2.6).
// F_u = F_v = 0 is the divergence-free condition (7.8, 7.16; automatic at
// interior vertices), F_z = ⋆0 ρ g the balance (7.9).
//
// Sign of the normal-stress term: with σ = -s·Id (isotropic compression) the
// divergence (7.16) holds for τ = s >= 0, and the balance then needs
// -½ τ l ∂z/∂n, the same sign as in the divergence; this is the sign used here.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <string>
#include <vector>

#include "pdm/masonry/harmonic.hpp"
#include "pdm/masonry/plan.hpp"
#include "pdm/surface/dec.hpp"

namespace pdm::masonry {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Eigen::VectorXd;

/// The reduced coordinates and boundary values of one stress-induced dual.
struct StressState {
  VectorXd w, c, a_inf, tau;
};

class StressModel {
 public:
  /// roles: one per vertex; boundary vertices must be anchored or free,
  /// interior ones interior (pdm::invalid_input otherwise).
  StressModel(Plan plan, std::vector<Role> roles) : plan_(std::move(plan)), roles_(std::move(roles)) {
    check_roles();
    index_boundary_edges();
    gamma_ = harmonic_basis(plan_);
    const WeightedTriangulation<> wt(plan_.mesh());
    d0_ = dec::d0(wt);
    assemble_star_map();
    set_heights(plan_.heights());
  }

  const Plan& plan() const { return plan_; }
  const std::vector<Role>& roles() const { return roles_; }
  Index num_vertices() const { return plan_.size(); }
  Index num_edges() const { return plan_.mesh().num_edges(); }
  Index num_holes() const { return Index(gamma_.cols()); }
  Index num_boundary_edges() const { return Index(boundary_edges_.size()); }
  Index num_tau() const { return Index(tau_edges_.size()); }
  Index num_unknowns() const { return num_vertices() + num_holes() + num_boundary_edges() + num_tau(); }
  /// Offsets of the blocks of y.
  Index offset_c() const { return num_vertices(); }
  Index offset_a_inf() const { return offset_c() + num_holes(); }
  Index offset_tau() const { return offset_a_inf() + num_boundary_edges(); }
  const std::vector<Index>& boundary_edges() const { return boundary_edges_; }
  const std::vector<Index>& tau_edges() const { return tau_edges_; }
  const Eigen::MatrixXd& harmonic() const { return gamma_; }
  const SparseMatrix& d0() const { return d0_; }
  const std::vector<double>& heights() const { return z_; }
  bool has_balance(Index i) const { return roles_[i] != Role::anchored; }

  /// New heights: rebuilds the maps that depend on z (F_z).
  void set_heights(std::vector<double> z) {
    if (Index(z.size()) != num_vertices()) throw invalid_input("masonry: wrong number of heights");
    for (std::size_t i = 0; i < z.size(); ++i)
      if (!std::isfinite(z[i])) throw invalid_input("masonry: the height of vertex " + std::to_string(i) + " is NaN");
    z_ = std::move(z);
    balance_ = flux_map(z_);
  }

  // ---- y <-> state -------------------------------------------------------------
  VectorXd pack(const StressState& s) const {
    VectorXd y(num_unknowns());
    y << s.w, s.c, s.a_inf, s.tau;
    return y;
  }
  StressState unpack(const VectorXd& y) const {
    return {y.head(num_vertices()), y.segment(offset_c(), num_holes()),
            y.segment(offset_a_inf(), num_boundary_edges()), y.tail(num_tau())};
  }
  StressState zero_state() const { return unpack(VectorXd::Zero(num_unknowns())); }

  // ---- the dual (7.11-7.15) ------------------------------------------------------
  /// ω = d0 w + Γ c (7.11, 7.12), edges low -> high.
  VectorXd omega(const StressState& s) const { return d0_ * s.w + gamma_ * s.c; }
  /// ⋆^σ = A^σ / l (7.15).
  VectorXd star(const StressState& s) const { return star_map_ * pack(s) + star_offset_; }
  VectorXd dual_lengths(const StressState& s) const { return star(s).cwiseProduct(lengths()); }
  VectorXd lengths() const { return Eigen::Map<const VectorXd>(plan_.mesh().lengths().data(), num_edges()); }
  /// h^σ of halfedge h (7.14) from a closed ω.
  double halfedge_height(Index h, const VectorXd& omega) const;
  /// d^σ from the tail of halfedge h (7.13).
  double halfedge_distance(Index h, const VectorXd& omega) const {
    const Index e = plan_.mesh().halfedge_edge(h);
    const double l = plan_.mesh().length(e);
    return (l * l - plan_.mesh().halfedge_sign(h) * omega[e]) / (2 * l);
  }

  /// c^σ_ijk: the power centre of face f for ω's local weights (w = 0 at
  /// corner 0, ω along the face's edges at corners 1 and 2).
  Vec<2, double> dual_vertex(Index f, const VectorXd& omega) const {
    const auto& m = plan_.mesh();
    const auto& t = m.face(f);
    const double wb = m.halfedge_sign(3 * f) * omega[m.halfedge_edge(3 * f)];
    const double wc = -m.halfedge_sign(3 * f + 2) * omega[m.halfedge_edge(3 * f + 2)];
    const Vec<2, double> a = m.position(t[0]).head<2>(), b = m.position(t[1]).head<2>(), c = m.position(t[2]).head<2>();
    Eigen::Matrix2d lhs;
    lhs << 2 * (b - a).transpose(), 2 * (c - a).transpose();
    const Vec<2, double> rhs(b.squaredNorm() - a.squaredNorm() - wb, c.squaredNorm() - a.squaredNorm() - wc);
    return lhs.partialPivLu().solve(rhs);
  }

  // ---- linear maps of y ------------------------------------------------------------
  const SparseMatrix& star_map() const { return star_map_; }
  const VectorXd& star_offset() const { return star_offset_; }
  /// F_z = K y + k (7.9 left-hand side, with the normal-stress term).
  const std::pair<SparseMatrix, VectorXd>& balance_map() const { return balance_; }
  /// F_u and F_v (7.8, 7.16).
  std::pair<SparseMatrix, VectorXd> divergence_map(int axis) const {
    std::vector<double> f(num_vertices());
    for (Index i = 0; i < num_vertices(); ++i) f[i] = plan_.u(i, axis);
    return flux_map(f);
  }

  // ---- residuals -----------------------------------------------------------------
  /// r_i = Σ_j ⋆_ij (z_i - z_j) - ½ (B_z τ)_i - m_i, zero at anchored vertices.
  VectorXd balance_residual(const StressState& s, const VectorXd& loads) const {
    VectorXd r = balance_.first * pack(s) + balance_.second - loads;
    for (Index i = 0; i < num_vertices(); ++i)
      if (!has_balance(i)) r[i] = 0;
    return r;
  }
  /// |F_u|, |F_v| per vertex (7.16); zero by construction at interior vertices.
  Eigen::MatrixX2d divergence(const StressState& s) const {
    Eigen::MatrixX2d out(num_vertices(), 2);
    const VectorXd y = pack(s);
    for (int a = 0; a < 2; ++a) {
      const auto [m, k] = divergence_map(a);
      out.col(a) = m * y + k;
    }
    return out;
  }

  // ---- the energy H (7.17) and its derivatives (7.19, 7.20) ---------------------------
  /// H = Σ_h h^σ_h (d^σ_ij z_i + d^σ_ji z_j) + 2 Σ_∂ A∞_e (d_ij z_i + d_ji z_j)
  ///     - Σ_i w_i m_i - ½ Σ_τ τ_e (w_i + w_j) B_e(z):
  /// 2 Σ_i z_i V^σ_i with the free-boundary terms of 7.3, scaled so that
  /// ∇_w H is exactly the balance residual (7.19).
  double energy(const StressState& s, const VectorXd& loads) const;
  /// ∇_y H: w-block = the balance residual at every vertex (7.19),
  /// c-block = ⟨d0 z, γ^q⟩_σ (7.19), A∞- and τ-blocks.
  VectorXd energy_gradient(const StressState& s, const VectorXd& loads) const;
  /// ∇²_y H (constant: H is quadratic; 7.20).
  SparseMatrix energy_hessian() const;

 private:
  void check_roles() const;
  void index_boundary_edges();
  void assemble_star_map();
  std::pair<SparseMatrix, VectorXd> flux_map(const std::vector<double>& f) const;
  /// B_e(f) = cot α_j (f_i - f_k) + cot α_i (f_j - f_k) for the boundary halfedge h = ij.
  double normal_derivative(Index h, const std::vector<double>& f) const {
    const auto& m = plan_.mesh();
    const Index fi = m.tail(h), fj = m.head(h), fk = m.opposite_vertex(h);
    return plan_.cot(Plan::Mesh::next(h)) * (f[fi] - f[fk]) + plan_.cot(h) * (f[fj] - f[fk]);
  }
  VectorXd edge_differences(const std::vector<double>& f) const {
    return d0_ * Eigen::Map<const VectorXd>(f.data(), num_vertices());
  }

  Plan plan_;
  std::vector<Role> roles_;
  std::vector<Index> boundary_edges_, tau_edges_, boundary_slot_;
  std::vector<Index> tau_halfedge_;
  Eigen::MatrixXd gamma_;
  SparseMatrix d0_, star_map_;
  VectorXd star_offset_;
  std::vector<double> z_;
  std::pair<SparseMatrix, VectorXd> balance_;
};

inline void StressModel::check_roles() const {
  if (Index(roles_.size()) != num_vertices())
    throw invalid_input("masonry: " + std::to_string(roles_.size()) + " vertex roles for " +
                        std::to_string(num_vertices()) + " vertices");
  for (Index i = 0; i < num_vertices(); ++i) {
    const bool boundary = plan_.is_boundary_vertex(i);
    if (boundary && roles_[i] == Role::interior)
      throw invalid_input("masonry: boundary vertex " + std::to_string(i) + " is neither anchored nor free");
    if (!boundary && roles_[i] != Role::interior)
      throw invalid_input("masonry: vertex " + std::to_string(i) + " is tagged anchored or free but is not on the boundary");
  }
}

inline void StressModel::index_boundary_edges() {
  const auto& m = plan_.mesh();
  boundary_slot_.assign(m.num_edges(), -1);
  for (Index e = 0; e < m.num_edges(); ++e) {
    if (!m.is_boundary_edge(e)) continue;
    boundary_slot_[e] = Index(boundary_edges_.size());
    boundary_edges_.push_back(e);
    const auto& ed = m.edge(e);
    if (roles_[ed[0]] == Role::free || roles_[ed[1]] == Role::free) {
      tau_edges_.push_back(e);
      tau_halfedge_.push_back(m.edge_halfedges(e)[0]);
    }
  }
}

inline double StressModel::halfedge_height(Index h, const VectorXd& omega) const {
  const auto& m = plan_.mesh();
  const Index n = Plan::Mesh::next(h), p = Plan::Mesh::prev(h);  // n: head -> opp, p: opp -> tail
  const double l = m.length(m.halfedge_edge(h));
  const double omega_opp_head = -m.halfedge_sign(n) * omega[m.halfedge_edge(n)];
  const double omega_opp_tail = m.halfedge_sign(p) * omega[m.halfedge_edge(p)];
  return l * plan_.cot(p) / 2 + plan_.cot(h) * omega_opp_head / (2 * l) + plan_.cot(n) * omega_opp_tail / (2 * l);
}

/// S and s0 of ⋆^σ = S y + s0: the triangle parts of (7.14) through
/// ω = d0 w + Γ c, plus A∞ on boundary edges, all divided by l (7.15).
inline void StressModel::assemble_star_map() {
  const auto& m = plan_.mesh();
  const Index ne = num_edges(), nh = m.num_halfedges();
  std::vector<Eigen::Triplet<double>> t;  // ⋆ as a map of ω (|E| x |E|)
  star_offset_ = VectorXd::Zero(ne);
  for (Index h = 0; h < nh; ++h) {
    const Index e = m.halfedge_edge(h), n = Plan::Mesh::next(h), p = Plan::Mesh::prev(h);
    const double l = m.length(e);
    star_offset_[e] += plan_.cot(p) / 2;
    t.emplace_back(e, m.halfedge_edge(n), -m.halfedge_sign(n) * plan_.cot(h) / (2 * l * l));
    t.emplace_back(e, m.halfedge_edge(p), m.halfedge_sign(p) * plan_.cot(n) / (2 * l * l));
  }
  SparseMatrix of_omega(ne, ne);
  of_omega.setFromTriplets(t.begin(), t.end());
  const SparseMatrix sw = of_omega * d0_;
  const Eigen::MatrixXd sc = of_omega * gamma_;
  std::vector<Eigen::Triplet<double>> s;
  for (Index k = 0; k < sw.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(sw, k); it; ++it) s.emplace_back(it.row(), it.col(), it.value());
  for (Index q = 0; q < sc.cols(); ++q)
    for (Index e = 0; e < ne; ++e)
      if (sc(e, q) != 0) s.emplace_back(e, offset_c() + q, sc(e, q));
  for (Index b = 0; b < num_boundary_edges(); ++b)
    s.emplace_back(boundary_edges_[b], offset_a_inf() + b, 1 / m.length(boundary_edges_[b]));
  star_map_.resize(ne, num_unknowns());
  star_map_.setFromTriplets(s.begin(), s.end());
}

/// F_f = d0^T diag(d0 f) (S y + s0) - ½ B_f τ as (matrix, offset).
inline std::pair<SparseMatrix, VectorXd> StressModel::flux_map(const std::vector<double>& f) const {
  const VectorXd df = edge_differences(f);
  const SparseMatrix weighted = d0_.transpose() * df.asDiagonal();
  SparseMatrix k = weighted * star_map_;
  const VectorXd offset = weighted * star_offset_;
  std::vector<Eigen::Triplet<double>> t;
  const auto& m = plan_.mesh();
  for (Index q = 0; q < num_tau(); ++q) {
    const Index h = tau_halfedge_[q];
    const double b = -0.5 * normal_derivative(h, f);
    t.emplace_back(m.tail(h), offset_tau() + q, b);
    t.emplace_back(m.head(h), offset_tau() + q, b);
  }
  SparseMatrix tau_part(num_vertices(), num_unknowns());
  tau_part.setFromTriplets(t.begin(), t.end());
  k += tau_part;
  return {k, offset};
}

inline double StressModel::energy(const StressState& s, const VectorXd& loads) const {
  const auto& m = plan_.mesh();
  const VectorXd om = omega(s);
  double e = 0;
  for (Index h = 0; h < m.num_halfedges(); ++h) {
    const double d_tail = halfedge_distance(h, om);
    const double d_head = m.length(m.halfedge_edge(h)) - d_tail;
    e += halfedge_height(h, om) * (d_tail * z_[m.tail(h)] + d_head * z_[m.head(h)]);
  }
  for (Index b = 0; b < num_boundary_edges(); ++b) {
    const Index h = m.edge_halfedges(boundary_edges_[b])[0];
    const double d_tail = halfedge_distance(h, om), d_head = m.length(boundary_edges_[b]) - d_tail;
    e += 2 * s.a_inf[b] * (d_tail * z_[m.tail(h)] + d_head * z_[m.head(h)]);
  }
  e -= s.w.dot(loads);
  for (Index q = 0; q < num_tau(); ++q) {
    const Index h = tau_halfedge_[q];
    e -= 0.5 * s.tau[q] * (s.w[m.tail(h)] + s.w[m.head(h)]) * normal_derivative(h, z_);
  }
  return e;
}

inline VectorXd StressModel::energy_gradient(const StressState& s, const VectorXd& loads) const {
  const auto& m = plan_.mesh();
  VectorXd g(num_unknowns());
  const VectorXd st = star(s), dz = edge_differences(z_);
  g.head(num_vertices()) = balance_.first * pack(s) + balance_.second - loads;  // (7.19)
  g.segment(offset_c(), num_holes()) = gamma_.transpose() * st.cwiseProduct(dz);  // ⟨d0 z, γ⟩_σ (7.19)
  const VectorXd om = omega(s);
  for (Index b = 0; b < num_boundary_edges(); ++b) {
    const Index h = m.edge_halfedges(boundary_edges_[b])[0];
    const double d_tail = halfedge_distance(h, om), d_head = m.length(boundary_edges_[b]) - d_tail;
    g[offset_a_inf() + b] = 2 * (d_tail * z_[m.tail(h)] + d_head * z_[m.head(h)]);
  }
  for (Index q = 0; q < num_tau(); ++q) {
    const Index h = tau_halfedge_[q];
    g[offset_tau() + q] = -0.5 * (s.w[m.tail(h)] + s.w[m.head(h)]) * normal_derivative(h, z_);
  }
  return g;
}

/// Rows: w -> ∂F_z/∂y (7.20); c -> Γ^T diag(d0 z) S; A∞_e -> (d0 z)_e / l_e ∂ω_e/∂y;
/// τ_e -> -½ B_e(z) (e_i + e_j) on w. Symmetric (tested).
inline SparseMatrix StressModel::energy_hessian() const {
  const auto& m = plan_.mesh();
  const Index nu = num_unknowns();
  const VectorXd dz = edge_differences(z_);
  std::vector<Eigen::Triplet<double>> t;
  auto append = [&](const SparseMatrix& block, Index row0) {
    for (Index k = 0; k < block.outerSize(); ++k)
      for (SparseMatrix::InnerIterator it(block, k); it; ++it) t.emplace_back(row0 + it.row(), it.col(), it.value());
  };
  append(balance_.first, 0);
  const SparseMatrix weighted_star = dz.asDiagonal() * star_map_;
  const Eigen::MatrixXd c_rows = gamma_.transpose() * weighted_star;
  for (Index q = 0; q < num_holes(); ++q)
    for (Index j = 0; j < nu; ++j)
      if (c_rows(q, j) != 0) t.emplace_back(offset_c() + q, j, c_rows(q, j));
  for (Index b = 0; b < num_boundary_edges(); ++b) {
    const Index e = boundary_edges_[b];
    const double f = dz[e] / m.length(e);
    t.emplace_back(offset_a_inf() + b, m.edge(e)[0], -f);  // row e of d0
    t.emplace_back(offset_a_inf() + b, m.edge(e)[1], f);
    for (Index q = 0; q < num_holes(); ++q) t.emplace_back(offset_a_inf() + b, offset_c() + q, f * gamma_(e, q));
  }
  for (Index q = 0; q < num_tau(); ++q) {
    const Index h = tau_halfedge_[q];
    const double b = -0.5 * normal_derivative(h, z_);
    t.emplace_back(offset_tau() + q, m.tail(h), b);
    t.emplace_back(offset_tau() + q, m.head(h), b);
  }
  SparseMatrix hess(nu, nu);
  hess.setFromTriplets(t.begin(), t.end());
  return hess;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_STRESS_MODEL_HPP
