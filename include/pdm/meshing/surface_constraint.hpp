#ifndef PDM_MESHING_SURFACE_CONSTRAINT_HPP
#define PDM_MESHING_SURFACE_CONSTRAINT_HPP
// Keeping the vertices of an optimized mesh on its input surface (thesis
// 6.5.1: "while retaining the original surface shape"). Each vertex v keeps
// the role it has in the input mesh:
//   surface   (interior vertex): closest point on the input triangles;
//   boundary  (boundary vertex): closest point on the input boundary edges,
//             so that the boundary curve is kept;
//   fixed     (a boundary corner, where the boundary turns by more than
//             `corner_angle_degrees`): does not move.
// Closest points come from CGAL's AABB trees. A step (2 tangent coordinates
// in the plane of the input triangle closest to the vertex, or 1 along the
// closest boundary edge) is walked on the input surface: a straight line in
// the triangle, continued across each edge it meets into the neighbouring
// triangle unfolded into the same plane (an isometry: lengths and angles are
// kept), or along the boundary polygon. Unlike a closest-point projection
// after a step, which sends whole regions of space onto the input's creases
// (and the optimizer's iterates with them, where its first-order model does
// not hold), the walk reaches a crease only on a set of measure zero, and its
// derivative at a zero step is the tangent frame itself.
#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "pdm/core/types.hpp"
#include "pdm/surface/surface_mesh.hpp"

namespace pdm::meshing {

class SurfaceConstraint {
 public:
  enum class Kind : char { surface, boundary, fixed };

  explicit SurfaceConstraint(const SurfaceMesh<>& input, double corner_angle_degrees = 30) : input_(input) {
    build_triangles(input);
    build_boundary(input, corner_angle_degrees);
    Vec<3> lo = input.position(0), hi = lo;
    for (const auto& p : input.positions()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    bbox_diagonal_ = (hi - lo).norm();
  }
  SurfaceConstraint(const SurfaceConstraint&) = delete;
  SurfaceConstraint& operator=(const SurfaceConstraint&) = delete;

  Index num_vertices() const { return Index(kind_.size()); }
  Kind kind(Index v) const { return kind_[v]; }
  /// 2 (surface), 1 (boundary) or 0 (fixed).
  int tangent_size(Index v) const { return kind_[v] == Kind::surface ? 2 : kind_[v] == Kind::boundary ? 1 : 0; }
  double bbox_diagonal() const { return bbox_diagonal_; }

  /// x moved onto vertex v's constraint set (fixed vertices: their input position).
  Vec<3> project(Index v, const Vec<3>& x) const {
    switch (kind_[v]) {
      case Kind::surface: return to_vec(triangles_tree_.closest_point(to_point(x)));
      case Kind::boundary: return to_vec(segments_tree_.closest_point(to_point(x)));
      case Kind::fixed: break;
    }
    return fixed_position_[v];
  }
  /// The derivative at delta = 0 of walk(v, x, delta) (3 x tangent_size(v)).
  /// Its columns are a frame that varies continuously with x, from the
  /// input's vertex normals (or boundary tangents) interpolated at the
  /// closest point, then projected onto the closest triangle (or edge): so the
  /// tangent coordinates of nearby points, which the optimizer's line search
  /// compares, mean nearly the same directions even across the input's edges.
  Eigen::Matrix<double, 3, Eigen::Dynamic> frame(Index v, const Vec<3>& x) const {
    Eigen::Matrix<double, 3, Eigen::Dynamic> t(3, tangent_size(v));
    if (kind_[v] == Kind::surface) {
      const auto [p, id] = triangles_tree_.closest_point_and_primitive(to_point(x));
      const Index f = Index(id - triangles_.begin());
      const Vec<3> n = smooth_normal(f, to_vec(p)), nf = triangle_normal_[f];
      const Vec<3> t1 = n.cross(Vec<3>::Unit(axis_[v])).normalized();
      const Mat<3> project = Mat<3>::Identity() - nf * nf.transpose();
      t.col(0) = project * t1;
      t.col(1) = project * n.cross(t1);
    } else if (kind_[v] == Kind::boundary) {
      const Index s = Index(segments_tree_.closest_point_and_primitive(to_point(x)).second - segments_.begin());
      const double lambda = std::clamp((x - segment_start_[s]).dot(segment_direction_[s]) / segment_length_[s], 0.0, 1.0);
      const Vec<3> smooth =
          ((1 - lambda) * vertex_tangent_[segment_vertex_[s][0]] + lambda * vertex_tangent_[segment_vertex_[s][1]])
              .normalized();
      t.col(0) = smooth.dot(segment_direction_[s]) * segment_direction_[s];
    }
    return t;
  }
  /// The point reached from x (on vertex v's constraint set) by walking the
  /// tangent step frame(v, x) · delta on the input surface.
  Vec<3> walk(Index v, const Vec<3>& x, const Eigen::VectorXd& delta) const {
    if (kind_[v] == Kind::surface) {
      const auto [start, id] = triangles_tree_.closest_point_and_primitive(to_point(x));
      return walk_on_faces(Index(id - triangles_.begin()), to_vec(start), frame(v, x) * delta);
    }
    if (kind_[v] == Kind::boundary) {
      const Index s = Index(segments_tree_.closest_point_and_primitive(to_point(x)).second - segments_.begin());
      return walk_on_boundary(s, x, (frame(v, x) * delta).dot(segment_direction_[s]));
    }
    return fixed_position_[v];
  }
  /// Unit normal of the input triangle closest to x (its orientation).
  Vec<3> normal(const Vec<3>& x) const {
    const auto id = triangles_tree_.closest_point_and_primitive(to_point(x)).second;
    return triangle_normal_[std::size_t(id - triangles_.begin())];
  }
  /// Distance from x to the input surface.
  double distance(const Vec<3>& x) const { return std::sqrt(triangles_tree_.squared_distance(to_point(x))); }

 private:
  using K = CGAL::Epick;
  using Triangles = std::vector<K::Triangle_3>;
  using Segments = std::vector<K::Segment_3>;
  using TriangleTree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>>>;
  using SegmentTree = CGAL::AABB_tree<CGAL::AABB_traits<K, CGAL::AABB_segment_primitive<K, Segments::const_iterator>>>;

  static K::Point_3 to_point(const Vec<3>& x) { return {x[0], x[1], x[2]}; }

  /// The input's vertex normals interpolated linearly at p in face f.
  Vec<3> smooth_normal(Index f, const Vec<3>& p) const {
    const auto& t = input_.face(f);
    const Vec<3> a = input_.position(t[0]), e1 = input_.position(t[1]) - a, e2 = input_.position(t[2]) - a;
    const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), q1 = (p - a).dot(e1), q2 = (p - a).dot(e2);
    const double det = d11 * d22 - d12 * d12, b1 = (d22 * q1 - d12 * q2) / det, b2 = (d11 * q2 - d12 * q1) / det;
    return ((1 - b1 - b2) * vertex_normal_[t[0]] + b1 * vertex_normal_[t[1]] + b2 * vertex_normal_[t[2]]).normalized();
  }
  /// In-plane unit normal of halfedge h, pointing out of its face.
  Vec<3> outward(Index h) const {
    const Vec<3> e = input_.position(input_.head(h)) - input_.position(input_.tail(h));
    return e.cross(triangle_normal_[SurfaceMesh<>::face_of(h)]).normalized();
  }
  /// Straight from p in face f along d, unfolding across edges; stops at the
  /// boundary.
  Vec<3> walk_on_faces(Index f, Vec<3> p, const Vec<3>& d) const {
    double remaining = d.norm();
    if (!(remaining > 0)) return p;
    Vec<3> u = d / remaining;
    Index entered = -1;  // the halfedge of f the walk came in through
    for (Index crossings = 0; crossings < 4 * input_.num_faces(); ++crossings) {
      Index exit = -1;
      double t_exit = remaining;
      for (int k = 0; k < 3; ++k) {
        const Index h = 3 * f + k;
        const Vec<3> m = outward(h);
        if (h == entered || !(m.dot(u) > 0)) continue;
        const double t = std::max(0.0, m.dot(input_.position(input_.tail(h)) - p) / m.dot(u));
        if (t < t_exit) t_exit = t, exit = h;
      }
      if (exit < 0) return p + remaining * u;
      p += t_exit * u;
      remaining -= t_exit;
      const Index twin = input_.twin(exit);
      if (twin < 0) return p;
      // unfold: the component along the edge stays, the one across it turns into the next face
      const Vec<3> e = (input_.position(input_.head(exit)) - input_.position(input_.tail(exit))).normalized();
      u = ((u.dot(e)) * e + u.dot(outward(exit)) * -outward(twin)).normalized();
      f = SurfaceMesh<>::face_of(twin);
      entered = twin;
    }
    return p;
  }
  /// Along the boundary polygon from x on segment s by the signed arc length t.
  Vec<3> walk_on_boundary(Index s, const Vec<3>& x, double t) const {
    double along = std::clamp((x - segment_start_[s]).dot(segment_direction_[s]), 0.0, segment_length_[s]) + t;
    for (Index steps = 0; steps < Index(segments_.size()) && along > segment_length_[s]; ++steps) {
      along -= segment_length_[s];
      s = segment_next_[s];
    }
    for (Index steps = 0; steps < Index(segments_.size()) && along < 0; ++steps) {
      s = segment_prev_[s];
      along += segment_length_[s];
    }
    return segment_start_[s] + std::clamp(along, 0.0, segment_length_[s]) * segment_direction_[s];
  }
  static Vec<3> to_vec(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }

  void build_triangles(const SurfaceMesh<>& input) {
    for (const auto& t : input.faces()) {
      const Vec<3>&a = input.position(t[0]), &b = input.position(t[1]), &c = input.position(t[2]);
      triangles_.emplace_back(to_point(a), to_point(b), to_point(c));
      triangle_normal_.push_back((b - a).cross(c - a).normalized());
    }
    vertex_normal_.assign(input.num_vertices(), Vec<3>::Zero());
    for (Index f = 0; f < input.num_faces(); ++f) {
      const auto& t = input.face(f);
      const Vec<3> area_normal = (input.position(t[1]) - input.position(t[0])).cross(input.position(t[2]) - input.position(t[0]));
      for (Index v : t) vertex_normal_[v] += area_normal;
    }
    axis_.assign(input.num_vertices(), 0);
    for (Index v = 0; v < input.num_vertices(); ++v) {
      vertex_normal_[v].normalize();
      for (int c = 1; c < 3; ++c)  // the coordinate axis least aligned with the normal
        if (std::abs(vertex_normal_[v][c]) < std::abs(vertex_normal_[v][axis_[v]])) axis_[v] = c;
    }
    triangles_tree_.insert(triangles_.begin(), triangles_.end());
    triangles_tree_.build();
    triangles_tree_.accelerate_distance_queries();
  }
  /// Boundary edges become segments; a boundary vertex whose two boundary
  /// edges turn by more than the corner angle is fixed.
  void build_boundary(const SurfaceMesh<>& input, double corner_angle_degrees) {
    const Index n = input.num_vertices();
    kind_.assign(n, Kind::surface);
    fixed_position_.assign(input.positions().begin(), input.positions().end());
    std::vector<Vec<3>> in_dir(n, Vec<3>::Zero()), out_dir(n, Vec<3>::Zero());
    std::vector<Index> segment_end(n, -1);
    segment_from_.assign(n, -1);
    for (Index e = 0; e < input.num_edges(); ++e) {
      if (!input.is_boundary_edge(e)) continue;
      const Index h = input.edge_halfedges(e)[0], a = input.tail(h), b = input.head(h);
      const Vec<3> d = (input.position(b) - input.position(a)).normalized();
      segments_.emplace_back(to_point(input.position(a)), to_point(input.position(b)));
      segment_direction_.push_back(d);
      segment_start_.push_back(input.position(a));
      segment_length_.push_back((input.position(b) - input.position(a)).norm());
      segment_from_[a] = Index(segments_.size()) - 1;
      segment_vertex_.push_back({a, b});
      out_dir[a] = d;
      in_dir[b] = d;
      segment_end[b] = Index(segments_.size()) - 1;
      kind_[a] = kind_[b] = Kind::boundary;
    }
    vertex_tangent_.assign(n, Vec<3>::Zero());
    for (Index v = 0; v < n; ++v)
      if (kind_[v] == Kind::boundary) vertex_tangent_[v] = (in_dir[v] + out_dir[v]).normalized();
    const double cos_corner = std::cos(corner_angle_degrees * std::numbers::pi / 180);
    for (Index v = 0; v < n; ++v)
      if (kind_[v] == Kind::boundary && in_dir[v].dot(out_dir[v]) < cos_corner) kind_[v] = Kind::fixed;
    if (segments_.empty()) return;
    // the boundary loops: the segment after s starts where s ends
    segment_next_.resize(segments_.size());
    segment_prev_.resize(segments_.size());
    for (Index v = 0; v < n; ++v)
      if (segment_end[v] >= 0) {
        segment_next_[segment_end[v]] = segment_from_[v];
        segment_prev_[segment_from_[v]] = segment_end[v];
      }
    segments_tree_.insert(segments_.begin(), segments_.end());
    segments_tree_.build();
    segments_tree_.accelerate_distance_queries();
  }

  Triangles triangles_;
  std::vector<Vec<3>> triangle_normal_;
  TriangleTree triangles_tree_;
  SurfaceMesh<> input_;
  Segments segments_;
  std::vector<Vec<3>> segment_direction_, segment_start_;
  std::vector<double> segment_length_;
  std::vector<Index> segment_from_, segment_next_, segment_prev_;
  std::vector<std::array<Index, 2>> segment_vertex_;
  std::vector<Vec<3>> vertex_normal_, vertex_tangent_;
  std::vector<int> axis_;
  SegmentTree segments_tree_;
  std::vector<Kind> kind_;
  PointList<3> fixed_position_;
  double bbox_diagonal_ = 0;
};

}  // namespace pdm::meshing

#endif  // PDM_MESHING_SURFACE_CONSTRAINT_HPP
