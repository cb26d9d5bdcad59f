#pragma once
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
// σ is the simplex whose fourth vertex l has orient(i, j, [k,] l) > 0, so every
// piece is positively oriented for a regular triangulation; the signed sums are
// exact for any orientation (hidden-weight cells, sites outside their cell).
// The summation order is fixed by sorting the faces by vertex index, so the
// result is independent of the order in which the simplices are given.
#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/flag_measures.hpp"
#include "pdm/core/types.hpp"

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
}  // namespace detail

/// Per-thread scratch for assemble_cell (reused across cells, no allocation
/// once warmed up).
template <int D, class Scalar = double>
class CellAssembler {
  static_assert(D == 2 || D == 3, "CellAssembler is the 2D/3D fast path; other D use the flags");
  using V = Vec<D, Scalar>;

  struct Face {      // (D-1)-face {i, j[, k]} of one simplex around i
    Index j, k;      // other vertices, j < k (k = -1 in 2D)
    int sign;        // orient(i, j, [k,] l), l the simplex's remaining vertex
    Index cell;      // simplex id (circumcenter index)
    bool operator<(const Face& o) const {
      if (j != o.j) return j < o.j;
      if (k != o.k) return k < o.k;
      return sign < o.sign;
    }
  };
  std::vector<Face> faces_;
  std::vector<Index> neighbours_;
  std::vector<V, Eigen::aligned_allocator<V>> foot_, dir_;  // p_ij and (q_j - q_i)/l_ij per neighbour

 public:
  /// Adds to `acc` (reset by the caller) the cell of point i. `incident`: ids of
  /// the simplices containing i; `cells[c]`: vertex indices ascending;
  /// `orientation[c]`: sign of the orientation of cells[c] in that order;
  /// `circumcenters[c]`: weighted circumcenter of cells[c].
  template <class Cells, class Orientation, class Centers, class Points, class Weights>
  void assemble(Index i, std::span<const Index> incident, const Cells& cells, const Orientation& orientation,
                const Centers& circumcenters, const Points& points, const Weights& weights,
                CellAccumulator<D, Scalar>& acc) {
    collect_faces(i, incident, cells, orientation);
    std::sort(faces_.begin(), faces_.end());
    if (faces_.size() % 2) fail(i);
    const V qi = points[i];
    if constexpr (D == 2) {
      acc.facets.reserve(faces_.size() / 2);
      for (std::size_t f = 0; f < faces_.size(); f += 2) {
        const Face& t = faces_[f];      // τ: sign -1
        const Face& s = faces_[f + 1];  // σ: sign +1
        if (t.j != s.j || t.sign != -1 || s.sign != 1) fail(i);
        const V ct = circumcenters[t.cell], cs = circumcenters[s.cell];
        add_simplex(qi, ct, cs, acc);
        const V qj = points[t.j];
        const V e = (qj - qi) / (qj - qi).norm();
        const V d = cs - ct;
        const Scalar a = e[0] * d[1] - e[1] * d[0];  // A_ij = det(e_ij, c_σ - c_τ)
        acc.facets.push_back({t.j, a, V(a * (cs + ct) / Scalar(2))});
      }
    } else {
      // neighbours j of i, ascending, with their bisector feet and directions
      neighbours_.clear();
      for (const Face& f : faces_) neighbours_.push_back(f.j), neighbours_.push_back(f.k);
      std::sort(neighbours_.begin(), neighbours_.end());
      neighbours_.erase(std::unique(neighbours_.begin(), neighbours_.end()), neighbours_.end());
      foot_.resize(neighbours_.size());
      dir_.resize(neighbours_.size());
      acc.facets.resize(neighbours_.size());
      for (std::size_t m = 0; m < neighbours_.size(); ++m) {
        const Index j = neighbours_[m];
        // canonical foot (computed from the smaller index, identical for ij and ji)
        const Index a = std::min(i, j), b = std::max(i, j);
        const V qa = points[a], d = V(points[b]) - qa;
        const Scalar t = Scalar(0.5) + (Scalar(weights[a]) - Scalar(weights[b])) / (Scalar(2) * d.squaredNorm());
        foot_[m] = qa + t * d;
        const V u = V(points[j]) - qi;
        dir_[m] = u / u.norm();
        acc.facets[m] = {j, Scalar(0), V::Zero()};
      }
      auto slot = [&](Index j) {
        return std::size_t(std::lower_bound(neighbours_.begin(), neighbours_.end(), j) - neighbours_.begin());
      };
      for (std::size_t f = 0; f < faces_.size(); f += 2) {
        const Face& t = faces_[f];
        const Face& s = faces_[f + 1];
        if (t.j != s.j || t.k != s.k || t.sign != -1 || s.sign != 1) fail(i);
        const V ct = circumcenters[t.cell], cs = circumcenters[s.cell];
        const std::size_t mj = slot(t.j), mk = slot(t.k);
        add_piece(qi, foot_[mj], dir_[mj], ct, cs, acc.facets[mj], acc);  // facet ij: (p_ij, c_τ, c_σ)
        add_piece(qi, foot_[mk], dir_[mk], cs, ct, acc.facets[mk], acc);  // facet ik: (p_ik, c_σ, c_τ)
      }
    }
  }

 private:
  template <class Cells, class Orientation>
  void collect_faces(Index i, std::span<const Index> incident, const Cells& cells, const Orientation& orientation) {
    faces_.clear();
    for (Index c : incident) {
      const auto& s = cells[c];
      int r = 0;
      while (s[r] != i) ++r;
      std::array<int, D> others;  // positions of the other vertices, ascending
      for (int p = 0, m = 0; p <= D; ++p)
        if (p != r) others[m++] = p;
      const int o = orientation[c];
      if constexpr (D == 2) {
        // edges (i, a) with l = b and (i, b) with l = a
        const int sab = o * detail::permutation_sign<3>({r, others[0], others[1]});
        faces_.push_back({s[others[0]], -1, sab, c});
        faces_.push_back({s[others[1]], -1, -sab, c});
      } else {
        for (int drop = 0; drop < 3; ++drop) {  // face (i, j, k), l = the dropped vertex
          const int pj = others[drop == 0 ? 1 : 0], pk = others[drop == 2 ? 1 : 2], pl = others[drop];
          faces_.push_back({s[pj], s[pk], o * detail::permutation_sign<4>({r, pj, pk, pl}), c});
        }
      }
    }
  }

  // 2D: triangle (q_i, c_τ, c_σ).
  static void add_simplex(const V& qi, const V& ct, const V& cs, CellAccumulator<D, Scalar>& acc) {
    const V y1 = ct - qi, y2 = cs - qi;
    const Scalar vol = (y1[0] * y2[1] - y1[1] * y2[0]) / Scalar(2);
    const V sum = y1 + y2;
    acc.volume += vol;
    acc.moment += vol * (qi + sum / Scalar(3));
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
    acc.moment += vol * (qi + sum / Scalar(4));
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
