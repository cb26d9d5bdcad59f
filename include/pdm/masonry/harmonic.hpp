#ifndef PDM_MASONRY_HARMONIC_HPP
#define PDM_MASONRY_HARMONIC_HPP
// A basis γ^1..γ^β1 of harmonic one-forms of a plan with holes (7.11, 7.12):
// γ^q is closed (d1 γ = 0), co-closed for the cotangent star (d0^T ⋆1 γ = 0)
// and has unit counter-clockwise circulation around hole q and none around
// the other holes. Built as in [TACSD06]: a closed cochain ξ^q that is ∓1 on
// the edges cut by a dual path from hole q to the outer boundary, made
// co-closed by removing its exact part, γ = ξ - d0 f with Δ f = d0^T ⋆1 ξ.
// One-forms live on edges oriented low -> high (surface/dec.hpp).
#include <Eigen/SparseCholesky>
#include <deque>
#include <string>
#include <vector>

#include "pdm/masonry/plan.hpp"
#include "pdm/surface/dec.hpp"

namespace pdm::masonry {

namespace harmonic_detail {

/// ξ^q: the halfedges crossed by a shortest dual path from a face on hole q's
/// loop to a face on the outer loop get -1 where the path enters their face
/// (+1 where it leaves), so every face sums to zero and hole q's loop to -1.
inline Eigen::VectorXd cut_cochain(const Plan& plan, Index hole) {
  const auto& mesh = plan.mesh();
  const Index nf = mesh.num_faces();
  std::vector<Index> entered_by(nf, -2);  // halfedge through which the path entered, -1: start face
  std::vector<char> on_outer(nf, 0);
  std::vector<Index> outer_halfedge(nf, -1);
  for (Index h : plan.boundary_loops()[0]) on_outer[Plan::Mesh::face_of(h)] = 1, outer_halfedge[Plan::Mesh::face_of(h)] = h;
  const Index start_h = plan.boundary_loops()[hole].front();
  std::deque<Index> queue{Plan::Mesh::face_of(start_h)};
  entered_by[queue.front()] = -1;
  Index end = -1;
  while (!queue.empty() && end < 0) {
    const Index f = queue.front();
    queue.pop_front();
    if (on_outer[f]) {
      end = f;
      break;
    }
    for (int k = 0; k < 3; ++k) {
      const Index t = mesh.twin(3 * f + k);
      if (t < 0 || entered_by[Plan::Mesh::face_of(t)] != -2) continue;
      entered_by[Plan::Mesh::face_of(t)] = t;
      queue.push_back(Plan::Mesh::face_of(t));
    }
  }
  if (end < 0) throw invalid_input("masonry: hole " + std::to_string(hole) + " is not connected to the outer boundary");
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(mesh.num_edges());
  auto add = [&](Index h, double v) { xi[mesh.halfedge_edge(h)] += v * mesh.halfedge_sign(h); };
  add(outer_halfedge[end], +1);  // leaves the last face through the outer boundary
  for (Index f = end; entered_by[f] >= 0;) {
    const Index h = entered_by[f];
    add(h, -1);  // enters f (which is on the left of h)
    f = Plan::Mesh::face_of(mesh.twin(h));
  }
  add(start_h, -1);  // enters the first face from the hole
  return xi;
}

}  // namespace harmonic_detail

/// Γ: |E| x β1, column q = γ^(q+1) (hole q+1 = boundary loop q+1).
inline Eigen::MatrixXd harmonic_basis(const Plan& plan) {
  const Index beta = plan.num_holes(), n = plan.size();
  Eigen::MatrixXd basis(plan.mesh().num_edges(), beta);
  if (beta == 0) return basis;
  const WeightedTriangulation<> wt(plan.mesh());
  const Eigen::SparseMatrix<double> d0 = dec::d0(wt), star1 = dec::star1(wt);
  // the cotangent Laplacian is the P1 stiffness matrix: SPD once vertex 0 is pinned
  const Eigen::SparseMatrix<double> lap = dec::laplacian(wt);
  const Eigen::SparseMatrix<double> pinned = lap.bottomRightCorner(n - 1, n - 1);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(pinned);
  if (solver.info() != Eigen::Success) throw numerical_error("masonry: the plan's Laplacian cannot be factored");
  for (Index q = 0; q < beta; ++q) {
    const Eigen::VectorXd xi = harmonic_detail::cut_cochain(plan, q + 1);
    const Eigen::VectorXd rhs = d0.transpose() * (star1 * xi);
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    f.tail(n - 1) = solver.solve(rhs.tail(n - 1));
    basis.col(q) = xi - d0 * f;
  }
  return basis;
}

/// Counter-clockwise circulation of a one-form around hole `hole` (>= 1).
inline double circulation_around_hole(const Plan& plan, const Eigen::VectorXd& form, Index hole) {
  double s = 0;
  for (Index h : plan.boundary_loops()[hole])  // the loop runs clockwise around the hole
    s -= form[plan.mesh().halfedge_edge(h)] * plan.mesh().halfedge_sign(h);
  return s;
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_HARMONIC_HPP
