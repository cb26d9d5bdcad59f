#ifndef PDM_TESTS_MESHING_MESHING_FIXTURES_HPP
#define PDM_TESTS_MESHING_MESHING_FIXTURES_HPP
// Meshes and start positions for the meshing tests (thesis 6.5).
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "surface/surface_fixtures.hpp"

namespace pdm_test {

/// Positions as 3n numbers.
inline std::vector<double> flatten(std::span<const V3> p) {
  std::vector<double> x;
  for (const auto& q : p) x.insert(x.end(), {q[0], q[1], q[2]});
  return x;
}

/// A disk of `rings` rings (ring k: 6k vertices at radius k / rings, the
/// center alone), rings joined by zipping them in angle, lifted onto the
/// sphere of radius R above the plane: a curved mesh whose boundary is a
/// circle polygon turning by 360/(6 rings) degrees per vertex.
inline pdm::SurfaceMesh<> spherical_cap(int rings, double R = 1.5) {
  pdm::PointList<3> p{V3(0, 0, R)};
  std::vector<std::vector<Index>> ring{{0}};
  std::vector<std::vector<double>> angle{{0}};
  for (int k = 1; k <= rings; ++k) {
    ring.emplace_back();
    angle.emplace_back();
    const double rho = double(k) / rings, offset = k % 2 ? 0.5 : 0.0;
    for (int j = 0; j < 6 * k; ++j) {
      const double a = 2 * std::numbers::pi * (j + offset) / (6 * k);
      ring.back().push_back(Index(p.size()));
      angle.back().push_back(a);
      p.emplace_back(rho * std::cos(a), rho * std::sin(a), std::sqrt(R * R - rho * rho));
    }
  }
  Faces f;
  for (Index v = 1; v <= 6; ++v) f.push_back({0, v, v % 6 + 1});
  for (int k = 2; k <= rings; ++k) {  // zip ring k-1 (inner) and ring k (outer)
    const auto &in = ring[k - 1], &out = ring[k];
    const std::size_t ni = in.size(), no = out.size();
    std::size_t i = 0, o = 0;
    auto ang = [&](int r, std::size_t idx, std::size_t n) {
      return angle[r][idx % n] + (idx >= n ? 2 * std::numbers::pi : 0.0);
    };
    while (i < ni || o < no) {
      const bool advance_outer = i == ni || (o < no && ang(k, o + 1, no) < ang(k - 1, i + 1, ni));
      if (advance_outer) {
        f.push_back({in[i % ni], out[o % no], out[(o + 1) % no]});
        ++o;
      } else {
        f.push_back({in[i % ni], out[o % no], in[(i + 1) % ni]});
        ++i;
      }
    }
  }
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

/// Every vertex moved by `fraction` of its shortest edge in a random direction.
inline pdm::PointList<3> jittered(const pdm::SurfaceMesh<>& m, double fraction, unsigned seed = 3) {
  std::vector<double> shortest(m.num_vertices(), 1e300);
  for (Index e = 0; e < m.num_edges(); ++e)
    for (Index v : m.edge(e)) shortest[v] = std::min(shortest[v], m.length(e));
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  pdm::PointList<3> p(m.positions().begin(), m.positions().end());
  for (Index v = 0; v < m.num_vertices(); ++v) p[v] += fraction * shortest[v] * V3(g(rng), g(rng), g(rng)).normalized();
  return p;
}

/// The mesh with the same faces at other positions.
inline pdm::SurfaceMesh<> moved(const pdm::SurfaceMesh<>& m, std::span<const V3> p) {
  return pdm::SurfaceMesh<>(pdm::PointList<3>(p.begin(), p.end()), Faces(m.faces().begin(), m.faces().end()));
}

/// The mesh a meshing optimization returned (its connectivity may be flipped).
template <class Result>
pdm::SurfaceMesh<> result_mesh(const Result& r) {
  return pdm::SurfaceMesh<>(r.positions, r.faces);
}

}  // namespace pdm_test

#endif  // PDM_TESTS_MESHING_MESHING_FIXTURES_HPP
