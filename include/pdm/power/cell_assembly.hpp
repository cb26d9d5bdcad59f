#ifndef PDM_POWER_CELL_ASSEMBLY_HPP
#define PDM_POWER_CELL_ASSEMBLY_HPP
// Measures of one power cell in 2D and 3D, assembled from the simplices around
// its site with one weighted circumcenter (2.3) per simplex, computed once.
//
// This is the flag decomposition of core/flag_measures.hpp with the two flags
// that end on the same (D-1)-face merged. A face f ∋ i lies in exactly two
// simplices σ, τ of a bounded cell, and the circumcenter p_f of f lies on the
// dual edge [c_τ, c_σ], so the orthoschemes (q_i, .., p_f, c_σ) and
// (q_i, .., p_f, c_τ) sum to the simplex (q_i, .., c_τ, c_σ) and p_f drops out:
//   2D, edge f = ij:      triangle (q_i, c_τ, c_σ); dual facet A_ij = [c_τ, c_σ];
//   3D, face f = ijk:     tetrahedra (q_i, p_ij, c_τ, c_σ) and (q_i, p_ik, c_σ, c_τ),
//                         p_ij the foot of the bisector of ij on the edge (5.2);
//                         dual facet pieces (p_ij, c_τ, c_σ) and (p_ik, c_σ, c_τ).
// σ is the simplex whose remaining vertex l has orient(i, j, [k,] l) > 0, τ its
// neighbour across f (the triangulation's adjacency: no search, no sort), so
// every piece is positively oriented for a regular triangulation; the signed
// sums are exact for any orientation (hidden-weight cells, sites outside their
// cell). The summation follows the order of the simplices given, which the
// caller keeps independent of the thread count (see TriangulationCells).
#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/flag_measures.hpp"
#include "pdm/core/types.hpp"
#include "pdm/power/planar_flip.hpp"

namespace pdm {

namespace detail {
/// Sign of the permutation taking positions (0, 1, ..., N-1) to `p`.
template <std::size_t N>
int permutation_sign(const std::array<int, N>& p) {
  int inversions = 0;
  for (std::size_t a = 0; a < N; ++a)
    for (std::size_t b = a + 1; b < N; ++b) inversions += p[a] > p[b];
  return inversions % 2 ? -1 : 1;
}
/// Position of vertex i in simplex s (id c, for the error message).
template <class S>
int vertex_position(Index i, const S& s, Index c) {
  for (int p = 0; p < int(s.size()); ++p)
    if (s[p] == i) return p;
  throw numerical_error("simplex " + std::to_string(c) + " does not contain site " + std::to_string(i));
}
/// 2D: positions {r, a, b} in triangle s (ascending vertices, sign
/// `orientation`) with s[r] = i and (s[r], s[a], s[b]) counter-clockwise.
template <class S>
inline std::array<int, 3> counter_clockwise_from(Index i, const S& s, int orientation, Index c) {
  const int r = s[0] == i ? 0 : s[1] == i ? 1 : s[2] == i ? 2 : vertex_position(i, s, c);  // (throws)
  return counter_clockwise_positions(r, orientation);
}
}  // namespace detail

/// Per-thread scratch for CellAssembler::assemble (reused across cells, no
/// allocation once warmed up).
template <int D, class Scalar = double>
class CellAssembler {
  static_assert(D == 2 || D == 3, "CellAssembler is the 2D/3D fast path; other D use the flags");
  using V = Vec<D, Scalar>;
  std::vector<std::array<int, D + 1>> slot_;  // 3D: facet slot of each vertex of each incident simplex
  std::vector<V, Eigen::aligned_allocator<V>> foot_, dir_;  // 3D: p_ij and (q_j - q_i)/l_ij per slot

 public:
  /// Adds to `acc` (reset by the caller) the cell of point i. `incident`: ids of
  /// the simplices containing i; `tc`: the triangulation's cells (vertex
  /// indices ascending), their orientations and adjacency;
  /// `circumcenters[c]`: weighted circumcenter of tc.cells[c].
  template <class Cells, class Centers, class Points, class Weights>
  void assemble(Index i, std::span<const Index> incident, const Cells& tc, const Centers& circumcenters,
                const Points& points, const Weights& weights, CellAccumulator<D, Scalar>& acc) {
    const V qi = points[i];
    if constexpr (D == 2) {
      for (Index c : incident) {
        const auto& s = tc.cells[std::size_t(c)];
        // (i, j, l) counter-clockwise: this simplex is σ of edge (i, j)
        const auto ccw = detail::counter_clockwise_from(i, s, tc.orientation[std::size_t(c)], c);
        const int pj = ccw[1], pl = ccw[2];
        const Index tau = tc.adjacent[std::size_t(c)][pl];
        if (tau < 0) fail(i);
        const V ct = circumcenters[std::size_t(tau)], cs = circumcenters[std::size_t(c)];
        add_simplex(qi, ct, cs, acc);
        const V qj = points[s[pj]];
        const V e = (qj - qi) / (qj - qi).norm();
        const V d = cs - ct;
        const Scalar a = e[0] * d[1] - e[1] * d[0];  // A_ij = det(e_ij, c_σ - c_τ)
        acc.facets.push_back({s[pj], a, V(a * (cs + ct) / Scalar(2))});
      }
    } else {
      // one facet slot per neighbour j, in order of first appearance
      slot_.resize(incident.size());
      for (std::size_t t = 0; t < incident.size(); ++t) {
        const auto& s = tc.cells[std::size_t(incident[t])];
        for (int p = 0; p <= D; ++p) {
          const Index j = s[p];
          if (j == i) continue;
          std::size_t m = 0;
          while (m < acc.facets.size() && acc.facets[m].j != j) ++m;
          if (m == acc.facets.size()) {
            acc.facets.push_back({j, Scalar(0), V::Zero()});
            // canonical foot (computed from the smaller index, identical for ij and ji)
            const Index a = std::min(i, j), b = std::max(i, j);
            const V qa = points[a], d = V(points[b]) - qa;
            const Scalar h = Scalar(0.5) + (Scalar(weights[a]) - Scalar(weights[b])) / (Scalar(2) * d.squaredNorm());
            const V u = V(points[j]) - qi;
            if (foot_.size() <= m) foot_.resize(m + 1), dir_.resize(m + 1);
            foot_[m] = qa + h * d;
            dir_[m] = u / u.norm();
          }
          slot_[t][p] = int(m);
        }
      }
      for (std::size_t t = 0; t < incident.size(); ++t) {
        const Index c = incident[t];
        const auto& s = tc.cells[std::size_t(c)];
        const int r = detail::vertex_position(i, s, c);
        std::array<int, D> others;  // positions of the other vertices, ascending
        for (int p = 0, m = 0; p <= D; ++p)
          if (p != r) others[m++] = p;
        const int o = tc.orientation[std::size_t(c)];
        for (int drop = 0; drop < 3; ++drop) {  // face (i, j, k), l = the dropped vertex
          const int pj = others[drop == 0 ? 1 : 0], pk = others[drop == 2 ? 1 : 2], pl = others[drop];
          if (o * detail::permutation_sign<4>({r, pj, pk, pl}) < 0) continue;  // τ: done from σ
          const Index tau = tc.adjacent[std::size_t(c)][pl];
          if (tau < 0) fail(i);
          const V ct = circumcenters[std::size_t(tau)], cs = circumcenters[std::size_t(c)];
          const int mj = slot_[t][pj], mk = slot_[t][pk];
          add_piece(qi, foot_[mj], dir_[mj], ct, cs, acc.facets[mj], acc);  // facet ij: (p_ij, c_τ, c_σ)
          add_piece(qi, foot_[mk], dir_[mk], cs, ct, acc.facets[mk], acc);  // facet ik: (p_ik, c_σ, c_τ)
        }
      }
    }
    // The moments were summed about q_i: the pieces' signed volumes cancel
    // when the cell is small or far from its site, and relative coordinates
    // keep |q_i| out of that cancellation.
    acc.moment += acc.volume * qi;
  }

 private:
  // 2D: triangle (q_i, c_τ, c_σ).
  static void add_simplex(const V& qi, const V& ct, const V& cs, CellAccumulator<D, Scalar>& acc) {
    const V y1 = ct - qi, y2 = cs - qi;
    const Scalar vol = (y1[0] * y2[1] - y1[1] * y2[0]) / Scalar(2);
    const V sum = y1 + y2;
    acc.volume += vol;
    acc.moment += vol * sum / Scalar(3);  // about q_i (assemble adds |V_i| q_i)
    // ∫_S |y|^2 = |S| (Σ|y_k|^2 + |Σ y_k|^2) / ((K+1)(K+2)), y_0 = 0
    acc.second_moment += vol * (y1.squaredNorm() + y2.squaredNorm() + sum.squaredNorm()) / Scalar(12);
  }

  // 3D: tetrahedron (q_i, p, c_a, c_b) and facet piece (p, c_a, c_b).
  static void add_piece(const V& qi, const V& p, const V& e, const V& ca, const V& cb, FacetAccumulator<D, Scalar>& fa,
                        CellAccumulator<D, Scalar>& acc) {
    const V y1 = p - qi, y2 = ca - qi, y3 = cb - qi;
    const Scalar vol = y1.dot(y2.cross(y3)) / Scalar(6);
    const V sum = y1 + y2 + y3;
    acc.volume += vol;
    acc.moment += vol * sum / Scalar(4);  // about q_i (assemble adds |V_i| q_i)
    acc.second_moment += vol * (y1.squaredNorm() + y2.squaredNorm() + y3.squaredNorm() + sum.squaredNorm()) / Scalar(20);
    const Scalar area = e.dot((ca - p).cross(cb - p)) / Scalar(2);
    fa.area += area;
    fa.moment += area * (p + ca + cb) / Scalar(3);
  }

  [[noreturn]] static void fail(Index i) {
    throw numerical_error("PowerDiagram: the simplices around site " + std::to_string(i) +
                          " do not close up (internal error)");
  }
};

}  // namespace pdm

#endif  // PDM_POWER_CELL_ASSEMBLY_HPP
