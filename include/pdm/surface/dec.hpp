#ifndef PDM_SURFACE_DEC_HPP
#define PDM_SURFACE_DEC_HPP
// Discrete exterior calculus on a weighted triangulation (thesis 5.4).
//
//   d0      |E| x |V|   (d0 u)_e = u_high - u_low        (edges oriented low -> high)
//   d1      |F| x |E|   (d1 a)_f = Σ_k sign(3f+k) a_e(3f+k), +1 where the face's
//                       counter-clockwise boundary runs low -> high; d1 d0 = 0
//   star0   diag(V_i)          (5.10)
//   star1   diag(A_ij / l_ij)  (5.9, 5.12)
//   star2   diag(1 / a_ijk)    (5.8)
//   laplacian         Δ = d0^T ⋆1 d0 (weak, symmetric): Δ_ij = -A_ij/l_ij,
//                     Δ_ii = Σ_j A_ij/l_ij (2.17, 5.9)
//   strong_laplacian  ⋆0^{-1} Δ (rows of hidden vertices, V_i = 0, are zero)
//
// Sign convention: Δ is positive semi-definite for weighted Delaunay meshes
// (A_ij >= 0) and whenever d_ij >= 0 (6.2): u^T Δ u = Σ_e ⋆1_e (u_j - u_i)^2,
// as in 2.17 and geometry-central's cotan Laplacian. libigl's
// igl::cotmatrix is negative semi-definite: L_igl = -Δ (constant weights).
// See docs/surface.md.
#include <Eigen/Sparse>
#include <algorithm>

#include "pdm/surface/weighted_triangulation.hpp"

namespace pdm::dec {

template <class Scalar>
using SparseMatrix = Eigen::SparseMatrix<Scalar>;

namespace detail {
template <class Scalar, class Values>
SparseMatrix<Scalar> diagonal(Index n, Values&& value) {
  SparseMatrix<Scalar> m(n, n);
  m.resizeNonZeros(n);
  for (Index i = 0; i <= n; ++i) m.outerIndexPtr()[i] = int(i);
  for (Index i = 0; i < n; ++i) {
    m.innerIndexPtr()[i] = int(i);
    m.valuePtr()[i] = value(i);
  }
  return m;
}
}  // namespace detail

/// d0: |E| x |V| vertex-edge incidence, -1 at the low and +1 at the high end.
template <class Traits>
SparseMatrix<typename Traits::Scalar> d0(const WeightedTriangulation<Traits>& wt) {
  using Scalar = typename Traits::Scalar;
  const auto& mesh = wt.mesh();
  const Index ne = mesh.num_edges();
  Eigen::SparseMatrix<Scalar, Eigen::RowMajor> r(ne, mesh.num_vertices());
  r.resizeNonZeros(2 * ne);
  for (Index e = 0; e <= ne; ++e) r.outerIndexPtr()[e] = int(2 * e);
  for (Index e = 0; e < ne; ++e) {
    const auto& ed = mesh.edge(e);
    r.innerIndexPtr()[2 * e] = int(ed[0]);
    r.innerIndexPtr()[2 * e + 1] = int(ed[1]);
    r.valuePtr()[2 * e] = Scalar(-1);
    r.valuePtr()[2 * e + 1] = Scalar(1);
  }
  return SparseMatrix<Scalar>(r);
}

/// d1: |F| x |E| edge-face incidence with the faces' orientation.
template <class Traits>
SparseMatrix<typename Traits::Scalar> d1(const WeightedTriangulation<Traits>& wt) {
  using Scalar = typename Traits::Scalar;
  const auto& mesh = wt.mesh();
  const Index nf = mesh.num_faces();
  Eigen::SparseMatrix<Scalar, Eigen::RowMajor> r(nf, mesh.num_edges());
  r.resizeNonZeros(3 * nf);
  for (Index f = 0; f <= nf; ++f) r.outerIndexPtr()[f] = int(3 * f);
  for (Index f = 0; f < nf; ++f) {
    std::array<std::pair<int, Scalar>, 3> row;
    for (int k = 0; k < 3; ++k) row[k] = {int(mesh.halfedge_edge(3 * f + k)), Scalar(mesh.halfedge_sign(3 * f + k))};
    std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (int k = 0; k < 3; ++k) {
      r.innerIndexPtr()[3 * f + k] = row[k].first;
      r.valuePtr()[3 * f + k] = row[k].second;
    }
  }
  return SparseMatrix<Scalar>(r);
}

/// ⋆0 = diag(V_i) (5.10).
template <class Traits>
SparseMatrix<typename Traits::Scalar> star0(const WeightedTriangulation<Traits>& wt) {
  return detail::diagonal<typename Traits::Scalar>(wt.size(), [&](Index i) { return wt.volume(i); });
}
/// ⋆1 = diag(A_ij / l_ij) (5.9).
template <class Traits>
SparseMatrix<typename Traits::Scalar> star1(const WeightedTriangulation<Traits>& wt) {
  return detail::diagonal<typename Traits::Scalar>(wt.mesh().num_edges(),
                                                   [&](Index e) { return wt.dual_length(e) / wt.edge_length(e); });
}
/// ⋆2 = diag(1 / a_ijk) (5.8).
template <class Traits>
SparseMatrix<typename Traits::Scalar> star2(const WeightedTriangulation<Traits>& wt) {
  return detail::diagonal<typename Traits::Scalar>(wt.mesh().num_faces(), [&](Index f) { return 1 / wt.face_area(f); });
}

/// Weak Laplacian Δ = d0^T ⋆1 d0, assembled directly into its cached pattern.
template <class Traits>
SparseMatrix<typename Traits::Scalar> laplacian(const WeightedTriangulation<Traits>& wt) {
  using Scalar = typename Traits::Scalar;
  const auto& p = wt.laplacian_pattern();
  const Index n = wt.size(), ne = wt.mesh().num_edges();
  SparseMatrix<Scalar> m(n, n);
  m.resizeNonZeros(Index(p.inner.size()));
  std::copy(p.outer.begin(), p.outer.end(), m.outerIndexPtr());
  std::copy(p.inner.begin(), p.inner.end(), m.innerIndexPtr());
  Scalar* v = m.valuePtr();
  std::fill(v, v + p.inner.size(), Scalar(0));
  const auto lengths = wt.mesh().lengths();
  const auto a = wt.dual_lengths();
  for (Index e = 0; e < ne; ++e) {
    const Scalar s = a[e] / lengths[e];  // ⋆1 (5.9)
    const auto& ed = wt.mesh().edge(e);
    v[p.edge_pos[e][0]] -= s;
    v[p.edge_pos[e][1]] -= s;
    v[p.diag_pos[ed[0]]] += s;
    v[p.diag_pos[ed[1]]] += s;
  }
  return m;
}

/// Strong (pointwise) Laplacian ⋆0^{-1} Δ; generally not symmetric.
template <class Traits>
SparseMatrix<typename Traits::Scalar> strong_laplacian(const WeightedTriangulation<Traits>& wt) {
  using Scalar = typename Traits::Scalar;
  SparseMatrix<Scalar> m = laplacian(wt);
  const Index nnz = m.nonZeros();
  const int* inner = m.innerIndexPtr();
  Scalar* v = m.valuePtr();
  for (Index k = 0; k < nnz; ++k) {
    const Scalar vol = wt.volume(inner[k]);
    v[k] = vol != 0 ? v[k] / vol : Scalar(0);
  }
  return m;
}

}  // namespace pdm::dec

#endif  // PDM_SURFACE_DEC_HPP
