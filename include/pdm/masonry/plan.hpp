#ifndef PDM_MASONRY_PLAN_HPP
#define PDM_MASONRY_PLAN_HPP
// The plan of a simplicial masonry structure (thesis 7.2.1): a planar
// triangulation T (the xy projection of the input mesh, which must not fold),
// its heights z_i, its boundary loops and the per-corner cotangents that the
// closed forms (7.13), (7.14) use.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/surface/surface_mesh.hpp"

namespace pdm::masonry {

/// Boundary condition of a vertex (7.2.6): interior vertices and free
/// boundary vertices carry a balance equation, anchored ones do not.
enum class Role : unsigned char { interior, anchored, free };

class Plan {
 public:
  using Mesh = SurfaceMesh<double>;

  /// positions: 3D points (x, y) = plan, z = height; every face must keep its
  /// orientation in the xy projection (counter-clockwise after an optional
  /// global flip), else pdm::invalid_input naming the folded face.
  Plan(const PointList<3, double>& positions, std::vector<std::array<Index, 3>> faces) {
    PointList<3, double> flat(positions.size());
    z_.resize(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (!positions[i].allFinite())
        throw invalid_input("masonry: vertex " + std::to_string(i) + " has a non-finite coordinate");
      flat[i] = Vec<3, double>(positions[i][0], positions[i][1], 0);
      z_[i] = positions[i][2];
    }
    orient_counterclockwise(flat, faces);
    mesh_ = Mesh(std::move(flat), std::move(faces));
    compute_corners();
    find_boundary_loops();
  }

  const Mesh& mesh() const { return mesh_; }
  Index size() const { return mesh_.num_vertices(); }
  const std::vector<double>& heights() const { return z_; }
  double u(Index i, int axis) const { return mesh_.position(i)[axis]; }
  /// cot of the plan angle at corner h = 3f + k (at vertex face(f)[k]).
  double cot(Index h) const { return cot_[h]; }
  /// a_ijk in the plan.
  double area(Index f) const { return area_[f]; }
  /// Boundary loops as halfedge lists (faces on the left); loops_[0] is the
  /// outer boundary, the others are the holes (β1 = loops - 1).
  const std::vector<std::vector<Index>>& boundary_loops() const { return loops_; }
  Index num_holes() const { return Index(loops_.size()) - 1; }
  bool is_boundary_vertex(Index v) const { return on_boundary_[v] != 0; }

 private:
  static double signed_area(const PointList<3, double>& p, const std::array<Index, 3>& f) {
    const Vec<3, double> a = p[f[1]] - p[f[0]], b = p[f[2]] - p[f[0]];
    return 0.5 * (a[0] * b[1] - a[1] * b[0]);
  }
  /// The plan does not fold: every face has the orientation of the majority.
  static void orient_counterclockwise(const PointList<3, double>& p, std::vector<std::array<Index, 3>>& faces) {
    Index positive = 0;
    for (const auto& f : faces) {
      for (Index v : f)
        if (v < 0 || v >= Index(p.size()))
          throw invalid_input("masonry: a face names vertex " + std::to_string(v) + ", which does not exist");
      positive += signed_area(p, f) > 0;
    }
    const bool flip = 2 * positive < Index(faces.size());
    for (std::size_t k = 0; k < faces.size(); ++k) {
      if (flip) std::swap(faces[k][1], faces[k][2]);
      if (!(signed_area(p, faces[k]) > 0))
        throw invalid_input("masonry: the plan folds at face " + std::to_string(k) +
                            " (its xy projection is reversed or degenerate)");
    }
  }
  void compute_corners() {
    const Index nf = mesh_.num_faces();
    cot_.resize(3 * nf);
    area_.resize(nf);
    for (Index f = 0; f < nf; ++f) {
      const auto& t = mesh_.face(f);
      area_[f] = signed_area(PointList<3, double>{mesh_.position(t[0]), mesh_.position(t[1]), mesh_.position(t[2])},
                             {0, 1, 2});
      for (int k = 0; k < 3; ++k) {
        const Vec<3, double> a = mesh_.position(t[(k + 1) % 3]) - mesh_.position(t[k]);
        const Vec<3, double> b = mesh_.position(t[(k + 2) % 3]) - mesh_.position(t[k]);
        cot_[3 * f + k] = a.dot(b) / (2 * area_[f]);
      }
    }
  }
  /// Boundary halfedges chained head to tail; the loop of largest signed area
  /// is the outer one. A plan with several components is rejected.
  void find_boundary_loops() {
    const Index nh = mesh_.num_halfedges(), n = size();
    std::vector<Index> next_of_vertex(n, -1);
    on_boundary_.assign(n, 0);
    for (Index h = 0; h < nh; ++h)
      if (mesh_.twin(h) < 0) next_of_vertex[mesh_.tail(h)] = h, on_boundary_[mesh_.tail(h)] = 1;
    std::vector<char> seen(nh, 0);
    std::vector<double> loop_area;
    for (Index h0 = 0; h0 < nh; ++h0) {
      if (mesh_.twin(h0) >= 0 || seen[h0]) continue;
      std::vector<Index> loop;
      double a = 0;
      for (Index h = h0; !seen[h]; h = next_of_vertex[mesh_.head(h)]) {
        seen[h] = 1;
        loop.push_back(h);
        const auto& p = mesh_.position(mesh_.tail(h));
        const auto& q = mesh_.position(mesh_.head(h));
        a += 0.5 * (p[0] * q[1] - p[1] * q[0]);
      }
      loops_.push_back(std::move(loop));
      loop_area.push_back(a);
    }
    if (loops_.empty()) throw invalid_input("masonry: the plan has no boundary");
    const auto outer = std::max_element(loop_area.begin(), loop_area.end()) - loop_area.begin();
    std::swap(loops_[0], loops_[outer]);
    std::swap(loop_area[0], loop_area[outer]);
    for (std::size_t q = 1; q < loops_.size(); ++q)
      if (loop_area[q] > 0)
        throw invalid_input("masonry: the plan has several connected components (boundary loop " +
                            std::to_string(q) + " is a second outer boundary)");
  }

  Mesh mesh_;
  std::vector<double> z_, cot_, area_;
  std::vector<std::vector<Index>> loops_;
  std::vector<char> on_boundary_;
};

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_PLAN_HPP
