#ifndef PDM_TESTS_SURFACE_SURFACE_FIXTURES_HPP
#define PDM_TESTS_SURFACE_SURFACE_FIXTURES_HPP
// Meshes, weights and independent closed-form references for the surface tests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "pdm/surface/grid_faces.hpp"
#include "pdm/surface/surface_mesh.hpp"

namespace pdm_test {

using pdm::Index;
using V3 = pdm::Vec<3>;
using Faces = std::vector<std::array<Index, 3>>;

/// (nx+1) x (ny+1) grid of [0,1]^2 (z = 0), alternating diagonals, interior
/// vertices jittered by up to `jitter` cells.
inline pdm::SurfaceMesh<> grid_mesh(int nx, int ny, double jitter = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  pdm::PointList<3> p;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      V3 x(double(i) / nx, double(j) / ny, 0);
      if (i > 0 && i < nx && j > 0 && j < ny) x += V3(jitter * u(rng) / nx, jitter * u(rng) / ny, 0);
      p.push_back(x);
    }
  Faces f;
  auto id = [&](int i, int j) { return Index(j * (nx + 1) + i); };
  pdm::split_grid_quads(f, nx, ny, id);
  for (const auto& t : f) {  // a valid planar embedding: no folded triangle
    const V3 n = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
    if (!(n[2] > 0)) throw std::runtime_error("grid_mesh: jitter folds a triangle; use a smaller jitter");
  }
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

/// Icosahedron subdivided `levels` times, projected to the unit sphere
/// (optionally with radial noise).
inline pdm::SurfaceMesh<> icosphere(int levels, double noise = 0, unsigned seed = 1) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  pdm::PointList<3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  Faces f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
             {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<Index, Index>, Index> mid;
    auto midpoint = [&](Index a, Index b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back((p[a] + p[b]) / 2);
      return mid[key] = Index(p.size()) - 1;
    };
    Faces g;
    for (auto [a, b, c] : f) {
      const Index ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = std::move(g);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& x : p) x = x.normalized() * (1 + noise * u(rng));
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

/// Weights uniform in [-s, s].
inline std::vector<double> random_weights(Index n, double s, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-s, s);
  std::vector<double> w(n);
  for (auto& x : w) x = u(rng);
  return w;
}

/// Shortest edge length of a mesh.
inline double min_edge_length(const pdm::SurfaceMesh<>& m) {
  double l = 1e300;
  for (Index e = 0; e < m.num_edges(); ++e) l = std::min(l, m.length(e));
  return l;
}

/// Weights satisfying (6.2) with a margin: |w_i - w_j| <= frac * l_min^2.
inline std::vector<double> valid_weights(const pdm::SurfaceMesh<>& m, double frac, unsigned seed = 7) {
  const double l = min_edge_length(m);
  return random_weights(m.num_vertices(), frac * l * l / 2, seed);
}

// ---- CGAL's data meshes (libcgal-demo), extracted next to the test binary ----
inline std::filesystem::path cgal_data_dir() {
  namespace fs = std::filesystem;
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path dir = exe.parent_path() / "cgal-data";
  if (fs::exists(dir / "data" / "meshes")) return dir / "data" / "meshes";
  const char* tarballs[] = {"/usr/share/doc/libcgal-dev/data.tar.gz", "/usr/share/doc/libcgal-demo/data.tar.gz"};
  std::string tarball;
  for (const char* t : tarballs)
    if (fs::exists(t)) {
      tarball = t;
      break;
    }
  if (tarball.empty()) throw std::runtime_error("CGAL data set not found: install libcgal-demo (scripts/install-deps.sh)");
  // Extract to a private directory and rename it into place (atomic; tests may run in parallel).
  const fs::path tmp = exe.parent_path() / ("cgal-data.tmp." + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string cmd = "tar xzf '" + tarball + "' -C '" + tmp.string() + "' data/meshes";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot extract " + tarball);
  std::error_code ec;
  fs::rename(tmp, dir, ec);
  if (ec) fs::remove_all(tmp);
  return dir / "data" / "meshes";
}
inline std::string cgal_mesh(const std::string& name) { return (cgal_data_dir() / name).string(); }

// ---- independent closed forms (thesis 5.1-5.12), from positions -------------
/// cot of the angle at b in triangle (a, b, c).
inline double cot_at(const V3& a, const V3& b, const V3& c) {
  const V3 u = a - b, v = c - b;
  return u.dot(v) / u.cross(v).norm();
}

/// (5.3) h_jki for the edge ij of triangle (i, j, k), from the cotangents.
inline double closed_height(const V3& pi, const V3& pj, const V3& pk, double wi, double wj, double wk) {
  const double lij = (pj - pi).norm();
  const double cot_k = cot_at(pi, pk, pj);   // α_jki, at k
  const double cot_i = cot_at(pk, pi, pj);   // α_kij, at i
  const double cot_j = cot_at(pi, pj, pk);   // α_ijk, at j
  return lij * cot_k / 2 + cot_i / (2 * lij) * (wj - wk) + cot_j / (2 * lij) * (wi - wk);
}

/// (5.2) d_ij.
inline double closed_d(double lij, double wi, double wj) { return (lij * lij + wi - wj) / (2 * lij); }

/// (5.6) c_ijk with e^⊥ the in-plane counter-clockwise rotation by π/2.
/// As printed, (5.6) pairs (l_ij² + w_i - w_j) with e_ij^⊥; that is a typo:
/// its projection on e_ij would not depend on w_j, contradicting Prop. 5.2.3,
/// and for w = 0 and p = (0,0), (2,0), (0,1) it gives (0.25, 2) instead of the
/// circumcenter (1, 0.5). The coefficients belong to the other edge's ⊥.
inline V3 closed_dual_vertex(const V3& pi, const V3& pj, const V3& pk, double wi, double wj, double wk) {
  const V3 n = (pj - pi).cross(pk - pi);
  const double a = n.norm() / 2;
  const V3 nu = n.normalized();
  const V3 eij = pj - pi, eki = pi - pk;
  return pi + ((eki.squaredNorm() + wi - wk) * nu.cross(eij) + (eij.squaredNorm() + wi - wj) * nu.cross(eki)) / (4 * a);
}

/// (5.1) c_ijk = c°_ijk - ½ ∇w, with ∇ψ_i = e_jk^⊥ / (2a).
inline V3 closed_dual_vertex_gradient(const V3& pi, const V3& pj, const V3& pk, double wi, double wj, double wk) {
  const V3 n = (pj - pi).cross(pk - pi);
  const double a = n.norm() / 2;
  const V3 nu = n.normalized();
  // circumcenter
  const V3 ab = pj - pi, ac = pk - pi;
  const V3 cc = pi + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n.squaredNorm());
  const V3 grad = (wi * nu.cross(pk - pj) + wj * nu.cross(pi - pk) + wk * nu.cross(pj - pi)) / (2 * a);
  return cc - grad / 2;
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SURFACE_SURFACE_FIXTURES_HPP
