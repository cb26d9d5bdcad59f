#ifndef PDM_TESTS_POWER_DIAGRAM_IDENTITIES_HPP
#define PDM_TESTS_POWER_DIAGRAM_IDENTITIES_HPP
// Identities every clipped power diagram satisfies, checked against values
// computed without the diagram (|Ω|, ∫_Ω x given by the caller).
#include <gtest/gtest.h>

#include <map>
#include <utility>
#include <vector>

#include "pdm/power/power_diagram.hpp"

namespace pdm_test {

/// Σ V_i = |Ω|, Σ V_i b_i = ∫_Ω x (relative to 1e-12), and per cell the
/// divergence theorem Σ_j A_ij (q_j - q_i)/l_ij + ∫_{V_i ∩ ∂Ω} n = 0.
template <int D>
void expect_identities(const pdm::PowerDiagram<D>& pd, double domain_volume, const pdm::Vec<D>& domain_moment,
                       double scale) {
  const pdm::Index n = pd.size();
  double sum_v = 0;
  pdm::Vec<D> sum_m = pdm::Vec<D>::Zero();
  for (pdm::Index i = 0; i < n; ++i) {
    EXPECT_GE(pd.volume(i), 0) << "site " << i;
    if (pd.is_hidden(i)) {
      EXPECT_EQ(pd.volume(i), 0) << "site " << i;
      continue;
    }
    sum_v += pd.volume(i);
    sum_m += pd.volume(i) * pd.centroid(i);
  }
  EXPECT_NEAR(sum_v, domain_volume, 1e-12 * domain_volume);
  EXPECT_LE((sum_m - domain_moment).norm(), 1e-12 * domain_volume * scale) << sum_m.transpose();

  std::vector<pdm::Vec<D>, Eigen::aligned_allocator<pdm::Vec<D>>> flux(n, pdm::Vec<D>::Zero());
  std::map<std::pair<pdm::Index, pdm::Index>, int> seen;
  for (const auto& f : pd.facets()) {
    ASSERT_LT(f.i, f.j);
    EXPECT_EQ(seen[std::make_pair(f.i, f.j)]++, 0) << "facet " << f.i << " " << f.j << " listed twice";
    EXPECT_GE(f.area, -1e-14 * std::pow(scale, D - 1));
    EXPECT_NEAR(f.length, (pd.site(f.j) - pd.site(f.i)).norm(), 1e-14 * scale);
    const pdm::Vec<D> u = (pd.site(f.j) - pd.site(f.i)) / f.length;
    flux[f.i] += f.area * u;
    flux[f.j] -= f.area * u;
  }
  for (pdm::Index i = 0; i < n; ++i) {
    if (pd.is_hidden(i)) continue;
    const double size = std::pow(pd.volume(i), double(D - 1) / D) + 1e-300;
    EXPECT_LE((flux[i] + pd.boundary_normal_integral(i)).norm(), 1e-9 * size)
        << "divergence theorem, site " << i << ": facets " << flux[i].transpose() << " boundary "
        << pd.boundary_normal_integral(i).transpose();
  }
}

/// Facets against finite differences of the volumes: ∂V_i/∂w_j = -A_ij/(2 l_ij)
/// for i != j (2.21), including 0 for non-neighbours.
template <int D>
void expect_facets_match_weight_derivatives(pdm::PowerDiagram<D> pd, double h) {
  const pdm::Index n = pd.size();
  std::vector<double> w(pd.weights().begin(), pd.weights().end());
  std::map<std::pair<pdm::Index, pdm::Index>, double> expected;
  double largest = 0;
  for (const auto& f : pd.facets()) {
    expected[{f.i, f.j}] = -f.area / (2 * f.length);
    largest = std::max(largest, f.area / (2 * f.length));
  }
  for (pdm::Index j = 0; j < n; ++j) {
    std::vector<double> wp = w, wm = w;
    wp[j] += h;
    wm[j] -= h;
    pd.set_weights(wp);
    pd.update();
    std::vector<double> vp(pd.volumes().begin(), pd.volumes().end());
    pd.set_weights(wm);
    pd.update();
    for (pdm::Index i = 0; i < n; ++i) {
      if (i == j) continue;
      const double fd = (vp[i] - pd.volume(i)) / (2 * h);
      const auto it = expected.find(std::make_pair(std::min(i, j), std::max(i, j)));
      const double want = it == expected.end() ? 0.0 : it->second;
      EXPECT_NEAR(fd, want, 1e-6 * largest) << "dV_" << i << "/dw_" << j;
    }
  }
}

}  // namespace pdm_test

#endif  // PDM_TESTS_POWER_DIAGRAM_IDENTITIES_HPP
