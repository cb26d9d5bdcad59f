#ifndef PDM_TESTS_SUPPORT_PRODUCT_CONFIG_HPP
#define PDM_TESTS_SUPPORT_PRODUCT_CONFIG_HPP
// Product configurations with a closed-form power diagram, in any dimension.
//
// Sites on a tensor grid q = (a^0_{k_0}, ..., a^{D-1}_{k_{D-1}}) with separable
// weights w(q) = Σ_d f^d_{k_d}: the power distance |x - q|^2 - w splits into
// Σ_d ((x_d - a^d_{k_d})^2 - f^d_{k_d}), so every power cell is the product of
// 1D power cells [t_{k-1}, t_k], t_k = (a_k + a_{k+1})/2 + (f_k - f_{k+1}) / (2 (a_{k+1} - a_k))
// (2.6), in a box or on a torus. With f = 0 these are regular grids, whose
// 2^D cell corners are cospherical: the most degenerate Delaunay input.
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace pdm_test {

template <int D>
struct ProductCell {
  Eigen::Matrix<double, D, 1> site, centroid, lower, upper;
  double weight = 0, volume = 0, second_moment = 0;
  std::array<int, D> index;
};

template <int D>
struct ProductFacet {
  long i = 0, j = 0;
  std::array<int, D> z{};  ///< image offset of j seen from i, in periods
  double area = 0;
  Eigen::Matrix<double, D, 1> centroid;  ///< frame of site i
};

template <int D>
struct ProductConfig {
  std::vector<ProductCell<D>> cells;
  std::vector<ProductFacet<D>> facets;  ///< axis neighbours, each unordered (pair, image) once
  Eigen::Matrix<double, D, 1> lo, hi;
  bool periodic = false;
};

/// axes[d] = sorted coordinates inside (lo_d, hi_d); f[d] = their weights.
/// Throws if some 1D cell would be empty (the closed form then does not apply).
template <int D>
ProductConfig<D> product_config(const std::array<std::vector<double>, D>& axes,
                                const std::array<std::vector<double>, D>& f, const Eigen::Matrix<double, D, 1>& lo,
                                const Eigen::Matrix<double, D, 1>& hi, bool periodic) {
  ProductConfig<D> pc;
  pc.lo = lo;
  pc.hi = hi;
  pc.periodic = periodic;
  // 1D cells per axis: [s_k, t_k]
  std::array<std::vector<double>, D> s, t;
  for (int d = 0; d < D; ++d) {
    const auto& a = axes[d];
    const auto& w = f[d];
    const int m = int(a.size());
    const double L = hi[d] - lo[d];
    auto bis = [&](double x0, double w0, double x1, double w1) { return (x0 + x1) / 2 + (w0 - w1) / (2 * (x1 - x0)); };
    s[d].resize(m);
    t[d].resize(m);
    for (int k = 0; k < m; ++k) {
      if (periodic) {
        const int kp = (k + 1) % m, km = (k + m - 1) % m;
        t[d][k] = bis(a[k], w[k], a[kp] + (kp <= k ? L : 0), w[kp]);
        s[d][k] = bis(a[km] - (km >= k ? L : 0), w[km], a[k], w[k]);
      } else {
        t[d][k] = k + 1 < m ? bis(a[k], w[k], a[k + 1], w[k + 1]) : hi[d];
        s[d][k] = k > 0 ? bis(a[k - 1], w[k - 1], a[k], w[k]) : lo[d];
      }
      if (!(t[d][k] > s[d][k])) throw std::logic_error("product_config: empty 1D cell");
      if (!periodic && (s[d][k] < lo[d] || t[d][k] > hi[d])) throw std::logic_error("product_config: 1D cell leaves the box");
    }
  }
  std::array<int, D> size;
  long n = 1;
  for (int d = 0; d < D; ++d) size[d] = int(axes[d].size()), n *= size[d];
  auto flat = [&](const std::array<int, D>& k) {
    long id = 0;
    for (int d = D - 1; d >= 0; --d) id = id * size[d] + k[d];
    return id;
  };
  pc.cells.resize(n);
  for (long id = 0; id < n; ++id) {
    std::array<int, D> k;
    for (int d = 0, r = int(id); d < D; ++d) k[d] = r % size[d], r /= size[d];
    auto& c = pc.cells[id];
    c.index = k;
    c.volume = 1;
    for (int d = 0; d < D; ++d) {
      c.site[d] = axes[d][k[d]];
      c.weight += f[d][k[d]];
      c.lower[d] = s[d][k[d]];
      c.upper[d] = t[d][k[d]];
      c.centroid[d] = (c.lower[d] + c.upper[d]) / 2;
      c.volume *= c.upper[d] - c.lower[d];
    }
    // ∫ |x - q|^2 = Σ_d ∫_{s}^{t} (x_d - a_d)^2 dx_d · Π_{e≠d} (t_e - s_e)
    for (int d = 0; d < D; ++d) {
      const double len = c.upper[d] - c.lower[d];
      const double m2 = (std::pow(c.upper[d] - c.site[d], 3) - std::pow(c.lower[d] - c.site[d], 3)) / 3;
      c.second_moment += m2 * c.volume / len;
    }
  }
  for (long id = 0; id < n; ++id) {
    const auto& c = pc.cells[id];
    for (int d = 0; d < D; ++d) {
      // the neighbour at the upper end of axis d
      std::array<int, D> k = c.index;
      std::array<int, D> z{};
      if (k[d] + 1 < size[d]) {
        ++k[d];
      } else if (periodic) {
        k[d] = 0;
        z[d] = 1;
      } else {
        continue;
      }
      ProductFacet<D> fa;
      fa.i = id;
      fa.j = flat(k);
      fa.z = z;
      fa.area = c.volume / (c.upper[d] - c.lower[d]);
      fa.centroid = c.centroid;
      fa.centroid[d] = c.upper[d];
      pc.facets.push_back(fa);
    }
  }
  return pc;
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_PRODUCT_CONFIG_HPP
