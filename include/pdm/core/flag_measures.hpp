#pragma once
// Dual-cell measures of a weighted simplicial complex by flag decomposition.
//
// For a primal vertex i and a K-simplex σ ∋ i, every flag
//   {i} = τ_0 ⊂ τ_1 ⊂ ... ⊂ τ_K = σ      (τ_k a k-face, adding vertex j_k)
// contributes the orthoscheme S = (p_0, ..., p_K), where p_k is the weighted
// circumcenter of τ_k (p_0 = q_i, p_K = c_σ of (2.3)/(5.6)). Consecutive points
// differ by p_k - p_{k-1} = h_k e_k along the Gram-Schmidt frame e_k of the
// edge vectors q_{j_k} - q_i, so S has signed volume Π h_k / K! and the part
// of the dual facet A_{i j_1} inside σ has signed measure Π_{k>=2} h_k/(K-1)!.
// In 2D, h_1 = d_ij (5.2) and h_2 = h_jki (5.3), so summing over flags gives
// exactly A_ij = h_jki + h_imj (5.4) and V_i = ½ Σ d_ij A_ij (5.5); in R^D with
// K = D it is the power cell of site i (its exact, signed decomposition into
// orthoschemes: no clipping, no sampling). Works for K-simplices embedded in
// R^N, N >= K (surfaces: K = 2, N = 3).
#include <array>
#include <utility>
#include <vector>

#include "pdm/core/types.hpp"

namespace pdm {

template <int N, class Scalar = double>
struct FacetAccumulator {
  Index j = 0;                     ///< the other primal vertex of the edge
  Scalar area = 0;                 ///< Σ signed facet measures
  Vec<N, Scalar> moment;           ///< Σ measure · centroid (so b_ij = moment / area)
};

/// Per-vertex output of the flag decomposition. `facets` is reused across
/// vertices by the caller so the inner loop does not allocate.
template <int N, class Scalar = double>
struct CellAccumulator {
  Scalar volume = 0;               ///< signed V_i
  Vec<N, Scalar> moment;           ///< ∫_{V_i} x
  Scalar second_moment = 0;        ///< ∫_{V_i} |x - q_i|^2
  std::vector<FacetAccumulator<N, Scalar>> facets;

  void reset() {
    volume = 0;
    moment.setZero();
    second_moment = 0;
    facets.clear();
  }
  FacetAccumulator<N, Scalar>& facet(Index j) {
    for (auto& f : facets)
      if (f.j == j) return f;
    facets.push_back({j, Scalar(0), Vec<N, Scalar>::Zero()});
    return facets.back();
  }
};

/// The orthoscheme of one flag: points p_0 = q_i, ..., p_K = c_σ, signed
/// heights h_1..h_K, and `neighbour`, the vertex j_1 whose dual facet A_{i j_1}
/// contains the face (p_1, ..., p_K).
template <int K, int N, class Scalar = double>
struct Flag {
  std::array<Vec<N, Scalar>, K + 1> p;
  std::array<Scalar, K + 1> h;   ///< h[1..K]; h[0] unused
  Index neighbour = 0;
  /// Signed K-volume of (p_0..p_K): Π h_k / K!.
  Scalar volume() const {
    Scalar v = 1, f = 1;
    for (int k = 1; k <= K; ++k) v *= h[k], f *= k;
    return v / f;
  }
  /// Signed (K-1)-measure of (p_1..p_K): Π_{k>=2} h_k / (K-1)!.
  Scalar facet_measure() const {
    Scalar v = 1, f = 1;
    for (int k = 2; k <= K; ++k) v *= h[k], f *= (k - 1);
    return v / f;
  }
};

/// Calls visit(const Flag<K, N>&) for each of the K! flags of simplex
/// `simplex` (K + 1 indices into points/weights, one of which is i).
template <int K, int N, class Scalar, class Points, class Weights, class Visit>
void visit_flags(Index i, const std::array<Index, K + 1>& simplex, const Points& points, const Weights& weights,
                 Visit&& visit) {
  using V = Vec<N, Scalar>;
  static_assert(K >= 2 && K <= N);
  const V qi = points[i];
  const Scalar wi = weights[i];
  std::array<Index, K> others;
  {
    int m = 0;
    for (Index v : simplex)
      if (v != i) others[m++] = v;
  }
  Flag<K, N, Scalar> flag;
  std::array<V, K + 1> e;        // Gram-Schmidt frame e_1..e_K (index 0 unused)
  std::array<bool, K> used{};
  flag.p[0] = qi;
  // Depth-first enumeration of the K! flags; prefixes are shared.
  auto recurse = [&](auto&& self, int depth) -> void {
    for (int m = 0; m < K; ++m) {
      if (used[m]) continue;
      const Index v = others[m];
      const V qv = points[v];
      const V u = qv - qi;
      V perp = u;
      for (int k = 1; k < depth; ++k) perp -= e[k].dot(u) * e[k];
      const Scalar len = perp.norm();
      e[depth] = perp / len;
      // f(x) = (|x-q_i|^2 - w_i) - (|x-q_v|^2 - w_v) vanishes on the bisector
      // and grows at rate 2|perp| along e_depth.
      const V& prev = flag.p[depth - 1];
      const Scalar f = ((prev - qi).squaredNorm() - wi) - ((prev - qv).squaredNorm() - Scalar(weights[v]));
      flag.h[depth] = -f / (Scalar(2) * len);
      flag.p[depth] = prev + flag.h[depth] * e[depth];
      used[m] = true;
      if (depth == 1) flag.neighbour = v;
      if (depth == K)
        visit(std::as_const(flag));
      else
        self(self, depth + 1);
      used[m] = false;
    }
  };
  recurse(recurse, 1);
}

/// Adds to `acc` the contributions of `simplex` to the dual cell of vertex i.
template <int K, int N, class Scalar, class Points, class Weights>
void accumulate_flags(Index i, const std::array<Index, K + 1>& simplex, const Points& points,
                      const Weights& weights, CellAccumulator<N, Scalar>& acc) {
  using V = Vec<N, Scalar>;
  const V qi = points[i];
  visit_flags<K, N, Scalar>(i, simplex, points, weights, [&](const Flag<K, N, Scalar>& flag) {
    const Scalar vol = flag.volume(), facet = flag.facet_measure();
    V sum_all = V::Zero(), sum_facet = V::Zero();
    Scalar sq = 0;
    for (int k = 0; k <= K; ++k) {
      const V y = flag.p[k] - qi;
      sum_all += y;
      sq += y.squaredNorm();
      if (k >= 1) sum_facet += flag.p[k];
    }
    acc.volume += vol;
    acc.moment += vol * (qi + sum_all / Scalar(K + 1));
    // ∫_S |y|^2 = |S| (Σ|y_k|^2 + |Σ y_k|^2) / ((K+1)(K+2))
    acc.second_moment += vol * (sq + sum_all.squaredNorm()) / Scalar((K + 1) * (K + 2));
    auto& fa = acc.facet(flag.neighbour);
    fa.area += facet;
    fa.moment += facet * sum_facet / Scalar(K);
  });
}

/// Weighted circumcenter of a full simplex (2.3), by the same recursion.
template <int K, int N, class Scalar, class Points, class Weights>
Vec<N, Scalar> weighted_circumcenter(const std::array<Index, K + 1>& simplex, const Points& points,
                                     const Weights& weights) {
  using V = Vec<N, Scalar>;
  const V q0 = points[simplex[0]];
  const Scalar w0 = weights[simplex[0]];
  std::array<V, K + 1> e;
  V p = q0;
  for (int k = 1; k <= K; ++k) {
    const V u = V(points[simplex[k]]) - q0;
    V perp = u;
    for (int m = 1; m < k; ++m) perp -= e[m].dot(u) * e[m];
    const Scalar len = perp.norm();
    e[k] = perp / len;
    const Scalar f = ((p - q0).squaredNorm() - w0) - ((p - V(points[simplex[k]])).squaredNorm() - Scalar(weights[simplex[k]]));
    p += (-f / (Scalar(2) * len)) * e[k];
  }
  return p;
}

}  // namespace pdm
