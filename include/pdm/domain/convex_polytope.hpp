#ifndef PDM_DOMAIN_CONVEX_POLYTOPE_HPP
#define PDM_DOMAIN_CONVEX_POLYTOPE_HPP
// Convex polytope {x : n_k·x <= c_k for all k} in R^2 or R^3.
#include <algorithm>
#include <array>
#include <vector>

#include <Eigen/Dense>

#include "pdm/domain/halfspace.hpp"

namespace pdm {

template <int D, class Scalar_ = double>
class ConvexPolytope {
  static_assert(D == 2 || D == 3, "ConvexPolytope is provided in 2D and 3D");

 public:
  static constexpr int dimension = D;
  static constexpr bool is_periodic = false;
  static constexpr bool is_convex = true;  ///< cells are clipped by halfspaces() (or wrapped) alone
  using Scalar = Scalar_;
  using Point = Vec<D, Scalar>;

  /// Half-spaces n·x <= c; normals need not be unit (they are normalised).
  explicit ConvexPolytope(std::vector<HalfSpace<D, Scalar>> h) : halfspaces_(std::move(h)) {
    if (halfspaces_.size() < std::size_t(D + 1))
      throw invalid_input("ConvexPolytope: need at least " + std::to_string(D + 1) + " half-spaces");
    for (std::size_t k = 0; k < halfspaces_.size(); ++k) {
      auto& s = halfspaces_[k];
      const Scalar len = s.normal.norm();
      if (!(len > 0) || !std::isfinite(len) || !std::isfinite(s.offset))
        throw invalid_input("ConvexPolytope: half-space " + std::to_string(k) + " has a zero or non-finite normal");
      s.normal /= len;
      s.offset /= len;
    }
    compute_vertices();
  }

  const std::vector<HalfSpace<D, Scalar>>& halfspaces() const { return halfspaces_; }
  bool contains(const Point& x) const {
    for (const auto& h : halfspaces_)
      if (h.signed_distance(x) > 0) return false;
    return true;
  }
  Scalar volume() const { return volume_; }
  const Point& lower() const { return lower_; }
  const Point& upper() const { return upper_; }
  const std::vector<Point, Eigen::aligned_allocator<Point>>& vertices() const { return vertices_; }

 private:
  // Vertex enumeration (every D-subset of planes): fine for the few planes of a
  // domain. Volume by the divergence theorem over the faces.
  void compute_vertices() {
    const std::size_t m = halfspaces_.size();
    const Scalar scale = 1 + std::max_element(halfspaces_.begin(), halfspaces_.end(), [](auto& a, auto& b) {
                               return std::abs(a.offset) < std::abs(b.offset);
                             })->offset * 0;
    const Scalar tol = Scalar(1e-10) * scale;
    std::array<std::size_t, D> idx;
    auto try_vertex = [&]() {
      Mat<D, Scalar> A;
      Vec<D, Scalar> b;
      for (int r = 0; r < D; ++r) {
        A.row(r) = halfspaces_[idx[r]].normal.transpose();
        b[r] = halfspaces_[idx[r]].offset;
      }
      Eigen::FullPivLU<Mat<D, Scalar>> lu(A);
      if (!lu.isInvertible()) return;
      const Point x = lu.solve(b);
      for (const auto& h : halfspaces_)
        if (h.signed_distance(x) > tol * (1 + x.norm())) return;
      for (const auto& v : vertices_)
        if ((v - x).norm() <= tol * (1 + x.norm())) return;
      vertices_.push_back(x);
    };
    if constexpr (D == 2) {
      for (idx[0] = 0; idx[0] < m; ++idx[0])
        for (idx[1] = idx[0] + 1; idx[1] < m; ++idx[1]) try_vertex();
    } else {
      for (idx[0] = 0; idx[0] < m; ++idx[0])
        for (idx[1] = idx[0] + 1; idx[1] < m; ++idx[1])
          for (idx[2] = idx[1] + 1; idx[2] < m; ++idx[2]) try_vertex();
    }
    if (vertices_.size() < std::size_t(D + 1))
      throw invalid_input("ConvexPolytope: the half-spaces do not bound a full-dimensional polytope");
    lower_ = upper_ = vertices_.front();
    for (const auto& v : vertices_) {
      lower_ = lower_.cwiseMin(v);
      upper_ = upper_.cwiseMax(v);
    }
    Point center = Point::Zero();
    for (const auto& v : vertices_) center += v;
    center /= Scalar(vertices_.size());
    // V = Σ_faces (1/D) * dist(center, face) * |face|
    volume_ = 0;
    Point closure = Point::Zero();  // Σ |F| n over the faces: 0 iff the faces close up
    Scalar total_face = 0;
    for (const auto& h : halfspaces_) {
      std::vector<Point, Eigen::aligned_allocator<Point>> on;
      for (const auto& v : vertices_)
        if (std::abs(h.signed_distance(v)) <= tol * (1 + v.norm())) on.push_back(v);
      if (on.size() < std::size_t(D)) continue;
      Scalar face = 0;
      if constexpr (D == 2) {
        face = (on.front() - on.back()).norm();
        for (const auto& a : on)
          for (const auto& b : on) face = std::max(face, (a - b).norm());
      } else {
        Point c = Point::Zero();
        for (const auto& v : on) c += v;
        c /= Scalar(on.size());
        const Point u = (on.front() - c).normalized(), w = h.normal.cross(u);
        std::sort(on.begin(), on.end(), [&](const Point& a, const Point& b) {
          return std::atan2((a - c).dot(w), (a - c).dot(u)) < std::atan2((b - c).dot(w), (b - c).dot(u));
        });
        for (std::size_t k = 0; k < on.size(); ++k)
          face += (on[k] - c).cross(on[(k + 1) % on.size()] - c).dot(h.normal) / 2;
      }
      volume_ += -h.signed_distance(center) * face / D;
      closure += face * h.normal;
      total_face += face;
    }
    // Vertices of an unbounded intersection bound faces that do not close.
    if (!(closure.norm() <= Scalar(1e-9) * total_face))
      throw invalid_input("ConvexPolytope: the half-spaces do not bound a finite region (unbounded)");
    if (!(volume_ > 0)) throw invalid_input("ConvexPolytope: the half-spaces bound no volume");
  }

  std::vector<HalfSpace<D, Scalar>> halfspaces_;
  std::vector<Point, Eigen::aligned_allocator<Point>> vertices_;
  Point lower_, upper_;
  Scalar volume_ = 0;
};

}  // namespace pdm

#endif  // PDM_DOMAIN_CONVEX_POLYTOPE_HPP
