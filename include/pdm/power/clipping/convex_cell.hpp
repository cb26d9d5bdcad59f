#ifndef PDM_POWER_CLIPPING_CONVEX_CELL_HPP
#define PDM_POWER_CLIPPING_CONVEX_CELL_HPP
// One power cell of R^3 built by clipping: a convex polytope {x : n_p·x <= c_p}
// stored by its dual (the representation of geogram's ConvexCell, Lévy &
// Ray / Basselin et al. 2021): every plane that bounds a face is a node, every
// corner of the polytope a triangle (a, b, c) of the three planes through it,
// counter-clockwise seen from outside, i.e. det[n_a, n_b, n_c] > 0. A corner
// where k > 3 planes meet is k - 2 triangles at one point. Clipping by a plane
// removes the triangles whose corner lies strictly outside it (the conflict
// zone, a topological disk because the polytope is convex and the side tests
// are exact) and closes the hole by one triangle (a, b, new) per boundary edge
// a -> b of the zone.
//
// Coordinates are relative to the cell's site q_i. A corner is kept in
// homogeneous form H = (X, Y, Z, W) with
//   W = n_a · (n_b × n_c),   (X, Y, Z) = c_a n_b × n_c + c_b n_c × n_a + c_c n_a × n_b
// (Cramer's rule), so the side of plane p is the sign of
//   n_p · (X, Y, Z) - c_p W   (W > 0),
// the 4x4 determinant of the four planes' coefficients. It is decided by a
// semi-static filter (the value in double against a bound on its rounding
// error, from magnitudes kept per plane) and otherwise exactly: the same
// formulas in CGAL::Mpzf (exact sums and products of doubles) on the planes'
// coefficients rebuilt exactly from the input (PlaneSource, through the
// caller's ExactPlanes). A corner exactly on the plane is kept (the tie rule):
// a plane that only touches the cell never enters it, so exact ties (lattices,
// cospherical sites) add no face of zero measure and both sides of a facet
// see the same faces.
#include <CGAL/Mpzf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/types.hpp"

namespace pdm::clipping {

using Vec3 = Vec<3, double>;

/// Where a plane of a cell comes from, so that its coefficients can be
/// rebuilt exactly: the power bisector with site `neighbour` (its periodic
/// image q_j + image ⊙ period), or bounding plane `-1 - neighbour` of the
/// domain (or of the auxiliary box around a convex polytope).
struct PlaneSource {
  Index neighbour = 0;
  std::array<std::int16_t, 3> image{0, 0, 0};
  bool is_domain() const { return neighbour < 0; }
  Index domain_plane() const { return -1 - neighbour; }
};

/// A plane n·x <= c relative to the site; `normal_magnitude` and
/// `offset_magnitude` bound the absolute values of the operands its rounded
/// coefficients came from (each coefficient is within a few ulps of them).
struct CellPlane {
  Vec3 normal;
  double offset = 0;
  double normal_magnitude = 0, offset_magnitude = 0;
  PlaneSource source;
};

/// The exact coefficients of a plane, in a ring number type NT.
template <class NT>
struct ExactPlane {
  std::array<NT, 3> normal;
  NT offset;
};

namespace detail {

template <class NT>
struct Homogeneous {
  NT x, y, z, w;
};

/// Cramer's rule for the corner of planes a, b, c (see the header comment).
template <class NT, class P>
Homogeneous<NT> corner_of(const P& a, const P& b, const P& c) {
  auto cross = [](const auto& u, const auto& v) {
    return std::array<NT, 3>{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  };
  const auto bc = cross(b.normal, c.normal), ca = cross(c.normal, a.normal), ab = cross(a.normal, b.normal);
  Homogeneous<NT> h;
  h.w = a.normal[0] * bc[0] + a.normal[1] * bc[1] + a.normal[2] * bc[2];
  h.x = a.offset * bc[0] + b.offset * ca[0] + c.offset * ab[0];
  h.y = a.offset * bc[1] + b.offset * ca[1] + c.offset * ab[1];
  h.z = a.offset * bc[2] + b.offset * ca[2] + c.offset * ab[2];
  return h;
}

/// n_p · (X, Y, Z) - c_p W: W times the signed distance-like value of the corner.
template <class NT, class P>
NT side_value(const Homogeneous<NT>& h, const P& p) {
  return p.normal[0] * h.x + p.normal[1] * h.y + p.normal[2] * h.z - p.offset * h.w;
}

template <class NT>
int sign_of(const NT& x) {
  return x > NT(0) ? 1 : (x < NT(0) ? -1 : 0);
}

/// Double planes seen through the same accessors as ExactPlane.
struct DoublePlaneView {
  std::array<double, 3> normal;
  double offset;
  explicit DoublePlaneView(const CellPlane& p) : normal{p.normal[0], p.normal[1], p.normal[2]}, offset(p.offset) {}
};

// The filters' error bounds. Every term of W is a product of three normal
// coefficients, every term of the side value a product of three normal
// coefficients and one offset: 6 terms for W, 24 for the value. Each rounded
// coefficient is within 8 ulps of its magnitude (at most three roundings of
// operands bounded by it), and the evaluation adds at most 12 roundings per
// term: a term's error is below 64 ε of the product of the magnitudes.
// The bounds take 2^-46 ≈ 127 ε of that for margin.
inline constexpr double filter_epsilon = 1.0 / 70368744177664.0;  // 2^-46

}  // namespace detail

/// A convex cell being clipped; one per thread, reused for every site (its
/// buffers keep their capacity: no allocation once warm).
class ConvexCell {
 public:
  struct Corner {
    std::array<int, 3> planes;
    detail::Homogeneous<double> h;  // normalised to W > 0 (exact sign)
    Vec3 point;                      // X/W, Y/W, Z/W
  };

  /// The box cut out by six axis-aligned planes (relative to the site) as the
  /// starting cell, in the order -x, +x, -y, +y, -z, +z: plane 2a + s has the
  /// normal ±|n| e_a (- for s = 0).
  void reset_to_box(const std::array<CellPlane, 6>& box) {
    planes_.clear();
    corners_.clear();
    empty_ = false;
    max_normal_ = max_offset_ = 0;
    for (const auto& p : box) add_plane(p);
    for (int corner = 0; corner < 8; ++corner) {
      std::array<int, 3> t{(corner & 1) ? 1 : 0, (corner & 2) ? 3 : 2, (corner & 4) ? 5 : 4};
      const int plus = (corner & 1) + ((corner >> 1) & 1) + ((corner >> 2) & 1);
      // det(±e_x, ±e_y, ±e_z) is the product of the signs: positive for an odd count of +
      if (plus % 2 == 0) std::swap(t[1], t[2]);
      corners_.push_back(make_corner_double_only(t));
    }
    rebuild_adjacency();
  }

  /// Clips by plane p (n·x <= c kept). Exact side tests: `exact(source)`
  /// returns the ExactPlane<CGAL::Mpzf> of a source. Returns false when no
  /// corner lies strictly outside (the plane does not enter the cell).
  template <class Exact>
  bool clip(const CellPlane& p, const Exact& exact) {
    if (empty_) return false;
    max_normal_ = std::max(max_normal_, p.normal_magnitude);
    max_offset_ = std::max(max_offset_, p.offset_magnitude);
    const int count = int(corners_.size());
    conflict_.resize(std::size_t(count));
    int outside = 0;
    const double bound = 24 * detail::filter_epsilon * max_normal_ * max_normal_ * max_normal_ * max_offset_;
    const detail::DoublePlaneView pv(p);
    bool uncertain = false;  // some corner within the filter's bound: decided exactly below
    for (int t = 0; t < count; ++t) {
      const double v = detail::side_value(corners_[std::size_t(t)].h, pv);
      const bool out = v > bound;
      conflict_[std::size_t(t)] = out;
      outside += out;
      uncertain |= !out && !(v < -bound);
    }
    if (uncertain)
      for (int t = 0; t < count; ++t) {
        const double v = detail::side_value(corners_[std::size_t(t)].h, pv);
        if (v > bound || v < -bound) continue;
        const bool out = exact_side(corners_[std::size_t(t)], p, exact) > 0;
        conflict_[std::size_t(t)] = out;
        outside += out;
      }
    if (outside == 0) return false;
    if (outside == count) {
      empty_ = true;
      corners_.clear();
      return true;
    }
    const int np = int(planes_.size());
    add_plane(p);
    // the new corners (a, b, new) on the boundary edges a -> b of the zone,
    // into the slots of the removed ones, then appended; leftover removed
    // slots filled from the back (only those corners get new adjacency)
    next_.clear();
    dead_.clear();
    for (int t = 0; t < count; ++t) {
      if (!conflict_[std::size_t(t)]) continue;
      dead_.push_back(t);
      const auto& tri = corners_[std::size_t(t)].planes;
      for (int e = 0; e < 3; ++e) {
        const int a = tri[std::size_t(e)], b = tri[std::size_t((e + 1) % 3)];
        const int across = edge_to_corner_[std::size_t(b * capacity_ + a)];
        if (conflict_[std::size_t(across)]) continue;
        next_.push_back(make_corner({a, b, np}, exact));
      }
    }
    const std::size_t reuse = std::min(dead_.size(), next_.size());
    for (std::size_t k = 0; k < reuse; ++k) {
      corners_[std::size_t(dead_[k])] = next_[k];
      link(dead_[k]);
    }
    for (std::size_t k = reuse; k < next_.size(); ++k) {
      corners_.push_back(next_[k]);
      link(int(corners_.size()) - 1);
    }
    for (std::size_t k = dead_.size(); k-- > reuse;) {
      const int slot = dead_[k], last = int(corners_.size()) - 1;
      if (slot != last) {
        corners_[std::size_t(slot)] = corners_[std::size_t(last)];
        link(slot);
      }
      corners_.pop_back();
    }
    return true;
  }

  bool empty() const { return empty_; }
  const std::vector<Corner>& corners() const { return corners_; }
  const std::vector<CellPlane>& planes() const { return planes_; }
  /// The corner with oriented edge a -> b (a, b planes of the cell).
  int corner_with_edge(int a, int b) const { return edge_to_corner_[std::size_t(a * capacity_ + b)]; }

  /// max |x|² over the corners (relative to the site).
  double squared_radius() const {
    double r = 0;
    for (const auto& c : corners_) r = std::max(r, c.point.squaredNorm());
    return r;
  }
  /// max |x|² and the bounding box of the corners.
  void bounds(double& squared_radius, Vec3& lower, Vec3& upper) const {
    squared_radius = 0;
    lower = upper = corners_.empty() ? Vec3::Zero() : corners_[0].point;
    for (const auto& c : corners_) {
      squared_radius = std::max(squared_radius, c.point.squaredNorm());
      lower = lower.cwiseMin(c.point);
      upper = upper.cwiseMax(c.point);
    }
  }

 private:
  void add_plane(const CellPlane& p) {
    planes_.push_back(p);
    max_normal_ = std::max(max_normal_, p.normal_magnitude);
    max_offset_ = std::max(max_offset_, p.offset_magnitude);
    if (int(planes_.size()) > capacity_) {
      capacity_ = std::max(64, 2 * capacity_);
      edge_to_corner_.assign(std::size_t(capacity_) * std::size_t(capacity_), -1);
      rebuild_adjacency();  // of the corners so far (clip() still walks them)
    }
  }

  void rebuild_adjacency() {
    for (int t = 0; t < int(corners_.size()); ++t) link(t);
  }
  /// The three oriented edges of corner t lead to it.
  void link(int t) {
    const auto& v = corners_[std::size_t(t)].planes;
    edge_to_corner_[std::size_t(v[0] * capacity_ + v[1])] = t;
    edge_to_corner_[std::size_t(v[1] * capacity_ + v[2])] = t;
    edge_to_corner_[std::size_t(v[2] * capacity_ + v[0])] = t;
  }

  static Corner finish(const std::array<int, 3>& planes, detail::Homogeneous<double> h, int sign_w) {
    if (sign_w < 0) h.x = -h.x, h.y = -h.y, h.z = -h.z, h.w = -h.w;
    Corner c{planes, h, Vec3(h.x / h.w, h.y / h.w, h.z / h.w)};
    return c;
  }

  Corner make_corner_double_only(const std::array<int, 3>& t) const {
    const auto h = detail::corner_of<double>(detail::DoublePlaneView(planes_[std::size_t(t[0])]),
                                             detail::DoublePlaneView(planes_[std::size_t(t[1])]),
                                             detail::DoublePlaneView(planes_[std::size_t(t[2])]));
    return finish(t, h, detail::sign_of(h.w));  // axis-aligned planes: sign(W) is exact
  }

  template <class Exact>
  Corner make_corner(const std::array<int, 3>& t, const Exact& exact) const {
    const auto h = detail::corner_of<double>(detail::DoublePlaneView(planes_[std::size_t(t[0])]),
                                             detail::DoublePlaneView(planes_[std::size_t(t[1])]),
                                             detail::DoublePlaneView(planes_[std::size_t(t[2])]));
    const double bound = 6 * detail::filter_epsilon * max_normal_ * max_normal_ * max_normal_;
    int sign_w = h.w > bound ? 1 : (h.w < -bound ? -1 : 0);
    if (sign_w == 0) {
      const auto a = exact(planes_[std::size_t(t[0])].source), b = exact(planes_[std::size_t(t[1])].source),
                 c = exact(planes_[std::size_t(t[2])].source);
      sign_w = detail::sign_of(detail::corner_of<CGAL::Mpzf>(a, b, c).w);
      if (sign_w == 0)
        throw numerical_error("clipping: a corner of a power cell lies on three planes through one line "
                              "(internal error)");
    }
    return finish(t, h, sign_w);
  }

  template <class Exact>
  int exact_side(const Corner& corner, const CellPlane& p, const Exact& exact) const {
    const auto a = exact(planes_[std::size_t(corner.planes[0])].source),
               b = exact(planes_[std::size_t(corner.planes[1])].source),
               c = exact(planes_[std::size_t(corner.planes[2])].source);
    const auto h = detail::corner_of<CGAL::Mpzf>(a, b, c);
    const auto e = exact(p.source);
    return detail::sign_of(detail::side_value(h, e)) * detail::sign_of(h.w);
  }

  std::vector<CellPlane> planes_;
  std::vector<Corner> corners_, next_;
  std::vector<char> conflict_;
  std::vector<int> dead_;
  std::vector<int> edge_to_corner_;  // capacity_² entries: (a, b) -> corner with oriented edge a -> b
  int capacity_ = 0;
  double max_normal_ = 0, max_offset_ = 0;  // magnitudes over the planes met: the filters' scale
  bool empty_ = false;
};

}  // namespace pdm::clipping

#endif  // PDM_POWER_CLIPPING_CONVEX_CELL_HPP
