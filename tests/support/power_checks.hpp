#ifndef PDM_TESTS_SUPPORT_POWER_CHECKS_HPP
#define PDM_TESTS_SUPPORT_POWER_CHECKS_HPP
// Checks shared by the power-diagram tests: the identities every clipped power
// diagram satisfies, and the comparison with the brute-force reference.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include "pdm/power/power_diagram.hpp"
#include "support/brute_force.hpp"
#include "support/product_config.hpp"

namespace pdm_test {

template <int D>
Points<D> random_points(int n, const V<D>& lo, const V<D>& hi, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Points<D> p(n);
  for (auto& x : p)
    for (int k = 0; k < D; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * (0.02 + 0.96 * u(rng));
  return p;
}
inline std::vector<double> random_weights(int n, double scale, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> w(n);
  for (auto& x : w) x = scale * u(rng);
  return w;
}

/// Σ V_i = |Ω| and Σ V_i b_i = ∫_Ω x, both to `rel` relative.
template <int D, class PD>
void expect_partition(const PD& pd, double domain_volume, const V<D>& domain_moment, double rel = 1e-12,
                      bool check_moment = true) {
  double vol = 0;
  V<D> moment = V<D>::Zero();
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    vol += pd.volume(i);
    if (!pd.is_hidden(i) && pd.volume(i) != 0) moment += pd.volume(i) * pd.centroid(i);
  }
  EXPECT_NEAR(vol, domain_volume, rel * domain_volume) << "Σ V_i = |Ω|";
  if (check_moment) {
    const double s = domain_moment.norm() + domain_volume;
    EXPECT_LE((moment - domain_moment).norm(), rel * s)
        << "Σ V_i b_i = ∫_Ω x: got " << moment.transpose() << " want " << domain_moment.transpose();
  }
}

/// Per-cell divergence theorem: Σ_j A_ij (q_j + shift - q_i)/l_ij + ∫_{V_i ∩ ∂Ω} n = 0 (closed
/// boundary), and for cells away from ∂Ω also Σ_j A_ij b_ij n_ij^T = V_i I (∫_{∂V} x n^T = V I).
template <int D, class PD>
void expect_divergence_theorem(const PD& pd, double rel = 1e-11) {
  const pdm::Index n = pd.size();
  std::vector<V<D>> normal_sum(n, V<D>::Zero());
  std::vector<Eigen::Matrix<double, D, D>> xn(n, Eigen::Matrix<double, D, D>::Zero());
  std::vector<double> surface(n, 0);
  for (const auto& f : pd.facets()) {
    const V<D> d = pd.site(f.j) + f.shift - pd.site(f.i);
    EXPECT_NEAR(f.length, d.norm(), 1e-14 * d.norm()) << "l_ij of facet " << f.i << "-" << f.j;
    const V<D> nij = d / d.norm();
    normal_sum[f.i] += f.area * nij;
    normal_sum[f.j] -= f.area * nij;
    xn[f.i] += f.area * f.centroid * nij.transpose();
    xn[f.j] -= f.area * (f.centroid - f.shift) * nij.transpose();
    surface[f.i] += std::abs(f.area);
    surface[f.j] += std::abs(f.area);
  }
  for (pdm::Index i = 0; i < n; ++i) {
    if (pd.is_hidden(i)) continue;
    const double s = surface[i] + pd.boundary_area(i);
    const V<D> r = normal_sum[i] + pd.boundary_normal_integral(i);
    EXPECT_LE(r.norm(), rel * s) << "Σ_j A_ij n_ij + ∫∂ n for cell " << i << ": " << r.transpose();
    if (pd.boundary_area(i) == 0) {
      const Eigen::Matrix<double, D, D> m = xn[i] - pd.volume(i) * Eigen::Matrix<double, D, D>::Identity();
      const double size = std::pow(pd.volume(i), 1.0 / D);
      EXPECT_LE(m.norm(), rel * s * (size + pd.site(i).norm())) << "Σ_j A_ij b_ij n_ij^T = V_i I for cell " << i;
    }
  }
}

/// Facet key (other site, image offset in periods).
template <int D>
using FacetKey = std::pair<long, std::array<int, D>>;

template <int D>
struct SidedFacet {
  double area = 0;
  V<D> centroid = V<D>::Zero();
  int count = 0;
};

/// pdm's facets seen from both sides: per site, (other, z) -> area, centroid.
template <int D, class PD>
std::vector<std::map<FacetKey<D>, SidedFacet<D>>> facets_by_site(const PD& pd, const V<D>& period) {
  std::vector<std::map<FacetKey<D>, SidedFacet<D>>> out(pd.size());
  for (const auto& f : pd.facets()) {
    std::array<int, D> z, mz;
    for (int k = 0; k < D; ++k) {
      z[k] = period[k] > 0 ? int(std::lround(f.shift[k] / period[k])) : 0;
      mz[k] = -z[k];
      if (period[k] == 0) {
        EXPECT_EQ(f.shift[k], 0.0) << "non-periodic facet with a shift";
      }
    }
    auto& a = out[f.i][{long(f.j), z}];
    a.area += f.area;
    a.centroid = f.centroid;
    ++a.count;
    auto& b = out[f.j][{long(f.i), mz}];
    b.area += f.area;
    b.centroid = f.centroid - f.shift;
    ++b.count;
  }
  return out;
}

template <int D>
std::array<int, D> to_array(const Eigen::Matrix<int, D, 1>& z) {
  std::array<int, D> a;
  for (int k = 0; k < D; ++k) a[k] = z[k];
  return a;
}

/// Every measure of pdm against the brute-force cells. `period` is zero for
/// non-periodic domains. Tolerances are absolute for a unit-sized domain
/// (scaled by `scale`).
template <int D, class PD>
void expect_matches_brute_force(const PD& pd, const std::vector<BruteCell<D>>& ref, const V<D>& period,
                                double tol = 1e-9, double scale = 1) {
  const double vol_scale = std::pow(scale, D), area_scale = std::pow(scale, D - 1);
  ASSERT_EQ(pd.size(), pdm::Index(ref.size()));
  const auto sided = facets_by_site<D>(pd, period);
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto& r = ref[i];
    SCOPED_TRACE("site " + std::to_string(i));
    const bool ref_empty = r.empty || r.volume <= tol * vol_scale;
    if (ref_empty) {
      EXPECT_NEAR(pd.volume(i), 0, tol * vol_scale);
      continue;
    }
    EXPECT_FALSE(pd.is_hidden(i));
    EXPECT_NEAR(pd.volume(i), r.volume, tol * vol_scale);
    EXPECT_LE((pd.centroid(i) - r.centroid).norm(), tol * scale * (1 + vol_scale / r.volume))
        << pd.centroid(i).transpose() << " vs " << r.centroid.transpose();
    EXPECT_NEAR(pd.second_moment(i), r.second_moment, tol * vol_scale * scale * scale);
    EXPECT_NEAR(pd.boundary_area(i), r.boundary_area, tol * area_scale);
    EXPECT_LE((pd.boundary_normal_integral(i) - r.boundary_normal).norm(), tol * area_scale);
    if (r.boundary_area > tol * area_scale) {
      EXPECT_LE((pd.boundary_centroid(i) - r.boundary_centroid).norm(), tol * scale * (1 + area_scale / r.boundary_area));
    }
    // facets, both ways
    for (const auto& f : r.facets) {
      const auto it = sided[i].find({f.j, to_array<D>(f.z)});
      const double a = it == sided[i].end() ? 0.0 : it->second.area;
      EXPECT_NEAR(a, f.area, tol * area_scale) << "A_" << i << "," << f.j << " z " << f.z.transpose();
      if (f.area > tol * area_scale && it != sided[i].end()) {
        EXPECT_LE((it->second.centroid - f.centroid).norm(), tol * scale * (1 + area_scale / f.area))
            << "b_" << i << "," << f.j << ": " << it->second.centroid.transpose() << " vs " << f.centroid.transpose();
      }
    }
    for (const auto& [key, f] : sided[i]) {
      EXPECT_EQ(f.count, 1) << "facet " << i << "-" << key.first << " reported " << f.count << " times from this side";
      Eigen::Matrix<int, D, 1> z;
      for (int k = 0; k < D; ++k) z[k] = key.second[k];
      EXPECT_NEAR(f.area, r.facet_area(key.first, z), tol * area_scale)
          << "pdm facet " << i << "-" << key.first << " missing from the brute force";
    }
  }
}

/// The i < j rule and uniqueness of unordered pairs (non-periodic domains).
template <class PD>
void expect_facets_once(const PD& pd) {
  std::map<std::pair<long, long>, int> count;
  for (const auto& f : pd.facets()) {
    EXPECT_LT(f.i, f.j) << "facet reported as " << f.i << "-" << f.j;
    ++count[{std::min(f.i, f.j), std::max(f.i, f.j)}];
  }
  for (const auto& [k, c] : count) EXPECT_EQ(c, 1) << "pair " << k.first << "-" << k.second << " reported " << c << " times";
}

template <int D>
pdm::PointList<D> sites_of(const ProductConfig<D>& pc) {
  pdm::PointList<D> q;
  for (const auto& c : pc.cells) q.push_back(c.site);
  return q;
}
template <int D>
std::vector<double> weights_of(const ProductConfig<D>& pc) {
  std::vector<double> w;
  for (const auto& c : pc.cells) w.push_back(c.weight);
  return w;
}

/// Every measure of pdm against the closed form of a product configuration;
/// facets that are not axis neighbours (between diagonal, cospherical
/// neighbours) must have zero measure. `tol` is relative to the box size.
template <int D, class PD>
void expect_matches_product(const PD& pd, const ProductConfig<D>& pc, double tol = 1e-12) {
  const V<D> ext = pc.hi - pc.lo;
  const double scale = ext.maxCoeff(), vol_scale = ext.prod(), area_scale = vol_scale / ext.minCoeff();
  const V<D> period = pc.periodic ? ext : V<D>::Zero();
  ASSERT_EQ(pd.size(), pdm::Index(pc.cells.size()));
  std::vector<std::map<FacetKey<D>, SidedFacet<D>>> want(pc.cells.size());
  for (const auto& f : pc.facets) {
    std::array<int, D> mz;
    for (int k = 0; k < D; ++k) mz[k] = -f.z[k];
    V<D> shift = V<D>::Zero();
    for (int k = 0; k < D; ++k) shift[k] = f.z[k] * period[k];
    auto& a = want[f.i][{f.j, f.z}];
    a.area += f.area, a.centroid = f.centroid, ++a.count;
    auto& b = want[f.j][{f.i, mz}];
    b.area += f.area, b.centroid = f.centroid - shift, ++b.count;
  }
  const auto got = facets_by_site<D>(pd, period);
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    SCOPED_TRACE("site " + std::to_string(i));
    const auto& c = pc.cells[i];
    EXPECT_FALSE(pd.is_hidden(i));
    EXPECT_NEAR(pd.volume(i), c.volume, tol * vol_scale);
    EXPECT_LE((pd.centroid(i) - c.centroid).norm(), tol * scale * vol_scale / c.volume)
        << pd.centroid(i).transpose() << " vs " << c.centroid.transpose();
    EXPECT_NEAR(pd.second_moment(i), c.second_moment, tol * vol_scale * scale * scale);
    // boundary: the faces of the cell on the faces of the box
    double b_area = 0;
    V<D> b_normal = V<D>::Zero();
    if (!pc.periodic)
      for (int d = 0; d < D; ++d) {
        const double face = c.volume / (c.upper[d] - c.lower[d]);
        if (c.lower[d] == pc.lo[d]) b_area += face, b_normal[d] -= face;
        if (c.upper[d] == pc.hi[d]) b_area += face, b_normal[d] += face;
      }
    EXPECT_NEAR(pd.boundary_area(i), b_area, tol * area_scale);
    EXPECT_LE((pd.boundary_normal_integral(i) - b_normal).norm(), tol * area_scale);
    for (const auto& [key, f] : want[i]) {
      const auto it = got[i].find(key);
      ASSERT_TRUE(it != got[i].end()) << "missing facet " << i << "-" << key.first;
      EXPECT_NEAR(it->second.area, f.area, tol * area_scale) << "A_" << i << "," << key.first;
      EXPECT_LE((it->second.centroid - f.centroid).norm(), tol * scale * area_scale / f.area)
          << "b_" << i << "," << key.first << ": " << it->second.centroid.transpose() << " vs " << f.centroid.transpose();
    }
    for (const auto& [key, f] : got[i]) {
      EXPECT_EQ(f.count, 1);
      if (!want[i].count(key)) {
        EXPECT_NEAR(f.area, 0, tol * area_scale) << "facet " << i << "-" << key.first << " should have zero measure";
      }
    }
  }
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_POWER_CHECKS_HPP
