#ifndef PDM_CORE_FLAG_MEASURES_HPP
#define PDM_CORE_FLAG_MEASURES_HPP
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
#include <CGAL/Exact_rational.h>

#include <array>
#include <limits>
#include <utility>
#include <vector>

#include "pdm/core/types.hpp"

namespace pdm {

namespace detail {
// Slivers (nearly flat, nearly cospherical full simplices: the mirror images
// of two sites across a slanted domain plane, rotated grids) make the
// circumcenter recursion ill-conditioned (error ~ eps / ratio). Below this
// relative height the last step uses an exactly solved weighted circumcenter
// and an exact orientation instead.
inline constexpr double sliver_ratio = 1e-4;

/// Gaussian elimination in exact rationals on the K x (K+1) system `a`.
/// Returns the sign of det(a[:, 0..K-1]); when non-zero, x solves the system.
template <int K>
int exact_solve(std::array<std::array<CGAL::Exact_rational, K + 1>, K>& a, std::array<CGAL::Exact_rational, K>& x) {
  int sign = 1;
  for (int c = 0; c < K; ++c) {
    int piv = c;
    while (piv < K && CGAL::is_zero(a[piv][c])) ++piv;
    if (piv == K) return 0;
    if (piv != c) std::swap(a[piv], a[c]), sign = -sign;
    if (CGAL::is_negative(a[c][c])) sign = -sign;
    for (int r = c + 1; r < K; ++r) {
      if (CGAL::is_zero(a[r][c])) continue;
      const CGAL::Exact_rational f = a[r][c] / a[c][c];
      for (int m = c; m <= K; ++m) a[r][m] -= f * a[c][m];
    }
  }
  for (int c = K - 1; c >= 0; --c) {
    CGAL::Exact_rational t = a[c][K];
    for (int m = c + 1; m < K; ++m) t -= a[c][m] * x[m];
    x[c] = t / a[c][c];
  }
  return sign;
}

/// (2.3) for a full-dimensional simplex (K = N), solved exactly, then rounded:
/// 2 (q_k - q_0)·y = |q_k - q_0|^2 - w_k + w_0, c = q_0 + y. NaN if flat.
template <int K, class Scalar, class Points, class Weights>
Vec<K, Scalar> exact_weighted_circumcenter(const std::array<Index, K + 1>& s, const Points& points,
                                           const Weights& weights) {
  using Q = CGAL::Exact_rational;
  std::array<std::array<Q, K + 1>, K> a;
  std::array<Q, K> y;
  const auto& q0 = points[s[0]];
  for (int k = 1; k <= K; ++k) {
    const auto& qk = points[s[k]];
    Q rhs = Q(double(weights[s[0]])) - Q(double(weights[s[k]]));
    for (int m = 0; m < K; ++m) {
      const Q d = Q(double(qk[m])) - Q(double(q0[m]));
      a[k - 1][m] = 2 * d;
      rhs += d * d;
    }
    a[k - 1][K] = rhs;
  }
  Vec<K, Scalar> c;
  if (exact_solve<K>(a, y) == 0) return Vec<K, Scalar>::Constant(std::numeric_limits<Scalar>::quiet_NaN());
  for (int m = 0; m < K; ++m) c[m] = Scalar(CGAL::to_double(Q(double(q0[m])) + y[m]));
  return c;
}

/// Exact sign of det[q_{s_1} - q_{s_0}, ..., q_{s_K} - q_{s_0}] (K = N).
template <int K, class Points>
int exact_orientation(const std::array<Index, K + 1>& s, const Points& points) {
  using Q = CGAL::Exact_rational;
  std::array<std::array<Q, K + 1>, K> a;
  std::array<Q, K> y;
  for (int m = 0; m < K; ++m) {
    for (int k = 1; k <= K; ++k) a[m][k - 1] = Q(double(points[s[k]][m])) - Q(double(points[s[0]][m]));
    a[m][K] = 0;
  }
  return exact_solve<K>(a, y);
}

/// Unit n ⟂ e_1..e_{K-1} in R^K with det[e_1, ..., e_{K-1}, n] = +1.
template <int K, class Scalar, class Frame>
Vec<K, Scalar> complement_normal(const Frame& e) {
  Vec<K, Scalar> best = Vec<K, Scalar>::Zero();
  for (int b = 0; b < K; ++b) {
    Vec<K, Scalar> r = Vec<K, Scalar>::Unit(b);
    for (int k = 1; k < K; ++k) r -= e[k][b] * e[k];
    if (r.squaredNorm() > best.squaredNorm()) best = r;
  }
  best.normalize();
  Mat<K, Scalar> m;
  for (int k = 1; k < K; ++k) m.col(k - 1) = e[k];
  m.col(K - 1) = best;
  return m.determinant() < 0 ? Vec<K, Scalar>(-best) : best;
}
}  // namespace detail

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
  std::array<Index, K + 1> chain;  // i, j_1, ..., j_depth
  chain[0] = i;
  V exact_c;                       // c_σ solved exactly, for slivers only
  bool have_exact_c = false;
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
      chain[depth] = v;
      const V& prev = flag.p[depth - 1];
      bool sliver = false;
      if constexpr (K == N) sliver = depth == K && !(len >= Scalar(detail::sliver_ratio) * u.norm());
      if (sliver) {
        // h_K = (c_σ - p_{K-1})·e_K with c_σ exact and e_K the face normal
        // pointing to q_v's side (exact orientation, as CGAL's predicates).
        if (!have_exact_c) exact_c = detail::exact_weighted_circumcenter<K, Scalar>(simplex, points, weights);
        have_exact_c = true;
        const int side = detail::exact_orientation<K>(chain, points);
        e[K] = Scalar(side) * detail::complement_normal<K, Scalar>(e);
        flag.h[K] = side == 0 ? Scalar(0) : (exact_c - prev).dot(e[K]);
        flag.p[K] = side == 0 ? prev : exact_c;
      } else {
        // f(x) = (|x-q_i|^2 - w_i) - (|x-q_v|^2 - w_v) vanishes on the bisector
        // and grows at rate 2|perp| along e_depth.
        const Scalar f = ((prev - qi).squaredNorm() - wi) - ((prev - qv).squaredNorm() - Scalar(weights[v]));
        flag.h[depth] = -f / (Scalar(2) * len);
        flag.p[depth] = prev + flag.h[depth] * e[depth];
      }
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
    if constexpr (K == N)
      if (!(len >= Scalar(detail::sliver_ratio) * u.norm()))  // ill-conditioned: solve exactly
        return detail::exact_weighted_circumcenter<K, Scalar>(simplex, points, weights);
    e[k] = perp / len;
    const Scalar f = ((p - q0).squaredNorm() - w0) - ((p - V(points[simplex[k]])).squaredNorm() - Scalar(weights[simplex[k]]));
    p += (-f / (Scalar(2) * len)) * e[k];
  }
  return p;
}

}  // namespace pdm

#endif  // PDM_CORE_FLAG_MEASURES_HPP
