#ifndef PDM_MASONRY_SHAPES_HPP
#define PDM_MASONRY_SHAPES_HPP
// Procedural test shapes of thesis 7.4 (Figs. 7.4, 7.9): height fields over
// Delaunay meshes of disks, annuli and rectangles, with their boundary tags.
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "pdm/masonry/plan.hpp"

namespace pdm::masonry {

struct Shape {
  std::string name;
  PointList<3, double> positions;
  std::vector<std::array<Index, 3>> faces;
  std::vector<Role> roles;  ///< boundary: anchored or free; inside: interior
};

namespace shape_detail {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<Index, Kernel>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, CGAL::Triangulation_data_structure_2<Vb>>;

/// Delaunay triangulation of 2D points, keeping faces whose centroid passes `keep`.
inline Shape triangulate(const std::vector<Vec<2, double>>& pts, const std::function<bool(double, double)>& keep) {
  std::vector<std::pair<Kernel::Point_2, Index>> in;
  for (std::size_t i = 0; i < pts.size(); ++i) in.emplace_back(Kernel::Point_2(pts[i][0], pts[i][1]), Index(i));
  Delaunay dt(in.begin(), in.end());
  Shape s;
  std::vector<Index> used(pts.size(), -1);
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    std::array<Index, 3> t{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
    const double cx = (pts[t[0]][0] + pts[t[1]][0] + pts[t[2]][0]) / 3, cy = (pts[t[0]][1] + pts[t[1]][1] + pts[t[2]][1]) / 3;
    if (!keep(cx, cy)) continue;
    for (Index& v : t) {
      if (used[v] < 0) used[v] = Index(s.positions.size()), s.positions.emplace_back(pts[v][0], pts[v][1], 0);
      v = used[v];
    }
    s.faces.push_back(t);
  }
  return s;
}

/// Concentric rings from r0 to r1 (r0 = 0: a centre point), ring k with 6k
/// points; returns the radius of the innermost ring.
inline double add_rings(std::vector<Vec<2, double>>& pts, double r0, double r1, int rings, double cx = 0, double cy = 0) {
  const int k0 = r0 > 0 ? int(std::lround(rings * r0 / (r1 - r0))) : 0;
  if (k0 == 0) pts.emplace_back(cx, cy);
  for (int k = std::max(k0, 1); k <= k0 + rings; ++k) {
    const double r = r1 * double(k) / double(k0 + rings);
    const int m = 6 * k;
    for (int j = 0; j < m; ++j) {
      const double a = 2 * std::numbers::pi * (j + 0.5 * (k % 2)) / m;
      pts.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
    }
  }
  return r1 * double(k0) / double(k0 + rings);
}

/// Heights from f(x, y); boundary vertices anchored unless `free_if`.
inline Shape finish(Shape s, std::string name, const std::function<double(double, double)>& height,
                    const std::function<bool(double, double)>& free_if) {
  s.name = std::move(name);
  for (auto& p : s.positions) p[2] = height(p[0], p[1]);
  const Plan plan(s.positions, s.faces);
  s.faces.assign(plan.mesh().faces().begin(), plan.mesh().faces().end());
  s.roles.assign(s.positions.size(), Role::interior);
  for (Index i = 0; i < plan.size(); ++i)
    if (plan.is_boundary_vertex(i)) s.roles[i] = free_if(s.positions[i][0], s.positions[i][1]) ? Role::free : Role::anchored;
  return s;
}

inline bool never(double, double) { return false; }
inline bool everywhere(double, double) { return true; }

}  // namespace shape_detail

/// z = h (1 - r²/R²) over a Delaunay disk of radius R, anchored boundary.
inline Shape paraboloid_dome(int rings, double radius = 1, double height = 0.5) {
  std::vector<Vec<2, double>> pts;
  shape_detail::add_rings(pts, 0, radius, rings);
  return shape_detail::finish(shape_detail::triangulate(pts, shape_detail::everywhere), "paraboloid_dome",
                              [=](double x, double y) { return height * (1 - (x * x + y * y) / (radius * radius)); },
                              shape_detail::never);
}

/// z = sqrt(R² - r²), anchored boundary.
inline Shape hemisphere(int rings, double radius = 1) {
  std::vector<Vec<2, double>> pts;
  shape_detail::add_rings(pts, 0, radius, rings);
  return shape_detail::finish(shape_detail::triangulate(pts, shape_detail::everywhere), "hemisphere",
                              [=](double x, double y) { return std::sqrt(std::max(0.0, radius * radius - x * x - y * y)); },
                              shape_detail::never);
}

/// A spherical dome over an annulus: the oculus (inner boundary) is free.
/// `twist` adds a spiral bump t·(r - r0)(R - r) sin(θ - 6r), which breaks
/// every mirror symmetry (a mirror-symmetric plan has c = 0 at the optimum).
inline Shape dome_with_oculus(int rings, double inner = 0.3, double radius = 1, double twist = 0) {
  std::vector<Vec<2, double>> pts;
  const double hole = shape_detail::add_rings(pts, inner, radius, rings);
  return shape_detail::finish(
      shape_detail::triangulate(pts, [=](double x, double y) { return x * x + y * y > hole * hole; }),
      "dome_with_oculus",
      [=](double x, double y) {
        const double r = std::hypot(x, y);
        return std::sqrt(std::max(0.0, radius * radius - r * r)) +
               twist * (r - hole) * (radius - r) * std::sin(std::atan2(y, x) - 6 * r);
      },
      [=](double x, double y) { return x * x + y * y < 0.25 * (inner + radius) * (inner + radius); });
}

/// A paraboloid dome whose boundary is free on four door arcs of `door` radians.
inline Shape dome_with_doors(int rings, double door = 0.5, double radius = 1, double height = 0.6) {
  std::vector<Vec<2, double>> pts;
  shape_detail::add_rings(pts, 0, radius, rings);
  return shape_detail::finish(shape_detail::triangulate(pts, shape_detail::everywhere), "dome_with_doors",
                              [=](double x, double y) { return height * (1 - (x * x + y * y) / (radius * radius)); },
                              [=](double x, double y) {
                                const double a = std::atan2(y, x) + std::numbers::pi;  // [0, 2π]
                                const double q = std::fmod(a, std::numbers::pi / 2);
                                return std::abs(q - std::numbers::pi / 4) < door / 2;
                              });
}

namespace shape_detail {
/// Points of a triangular lattice over [x0,x1]x[y0,y1] with the border sampled at spacing h.
inline std::vector<Vec<2, double>> rectangle_points(double x0, double x1, double y0, double y1, int nx) {
  const double h = (x1 - x0) / nx;
  const int ny = std::max(2, int(std::lround((y1 - y0) / (h * std::sqrt(3.0) / 2))));
  std::vector<Vec<2, double>> pts;
  for (int j = 0; j <= ny; ++j) {
    const double y = y0 + (y1 - y0) * j / ny;
    const bool border = j == 0 || j == ny;
    const double shift = border || j % 2 == 0 ? 0 : 0.5;
    for (int i = 0; i <= nx; ++i) {
      const double x = x0 + (i + shift) * h;
      if (x < x1 - 1e-9 * h) pts.emplace_back(x, y);
    }
    if (shift != 0) pts.emplace_back(x0, y), pts.emplace_back(x1, y);
    else if (!border) pts.emplace_back(x1, y);
  }
  return pts;
}
}  // namespace shape_detail

/// Semicircular barrel vault along x over [-L/2, L/2] x [-W/2, W/2]:
/// anchored along the long sides, free at the arched ends. `shear` shifts
/// the cross-sections along y (the shifted barrel vault of Fig. 7.9).
inline Shape barrel_vault(int nx, double length = 2, double width = 1, double shear = 0) {
  auto pts = shape_detail::rectangle_points(-length / 2, length / 2, -width / 2, width / 2, nx);
  for (auto& p : pts) p[1] += shear * p[0];
  const double r = width / 2;
  return shape_detail::finish(
      shape_detail::triangulate(pts, shape_detail::everywhere), shear == 0 ? "barrel_vault" : "shifted_barrel_vault",
      [=](double x, double y) { const double t = y - shear * x; return std::sqrt(std::max(0.0, r * r - t * t)); },
      [=](double x, double y) { return std::abs(std::abs(y - shear * x) - r) > 1e-9 && std::abs(x) > length / 2 - 1e-9; });
}

/// Groin vault over [-1, 1]²: the union of two crossing barrels, z =
/// max(sqrt(1 - x²), sqrt(1 - y²)) scaled; anchored at the four corners,
/// free along the arches.
inline Shape groin_vault(int nx) {
  auto pts = shape_detail::rectangle_points(-1, 1, -1, 1, nx);
  return shape_detail::finish(
      shape_detail::triangulate(pts, shape_detail::everywhere), "groin_vault",
      [](double x, double y) { return std::sqrt(std::max(0.0, 1 - std::min(x * x, y * y))); },
      [](double x, double y) { return std::min(1 - std::abs(x), 1 - std::abs(y)) < 1e-9 && std::max(1 - std::abs(x), 1 - std::abs(y)) > 0.15; });
}

/// A free-form height field over a disk with three circular holes (free).
inline Shape free_form_with_holes(int rings) {
  std::vector<Vec<2, double>> pts;
  const std::array<std::array<double, 3>, 3> holes{{{0.4, 0.1, 0.15}, {-0.3, 0.35, 0.12}, {-0.2, -0.4, 0.13}}};
  std::vector<Vec<2, double>> disk;
  shape_detail::add_rings(disk, 0, 1, rings);
  const double h = 1.0 / rings;
  auto in_hole = [&](double x, double y, double pad) {
    for (const auto& c : holes)
      if (std::hypot(x - c[0], y - c[1]) < c[2] + pad) return true;
    return false;
  };
  for (const auto& p : disk)
    if (!in_hole(p[0], p[1], 0.5 * h)) pts.push_back(p);
  for (const auto& c : holes) {
    const int m = std::max(8, int(std::lround(2 * std::numbers::pi * c[2] / h)));
    for (int j = 0; j < m; ++j)
      pts.emplace_back(c[0] + c[2] * std::cos(2 * std::numbers::pi * j / m), c[1] + c[2] * std::sin(2 * std::numbers::pi * j / m));
  }
  return shape_detail::finish(
      shape_detail::triangulate(pts, [&](double x, double y) { return !in_hole(x, y, 0); }), "free_form_with_holes",
      [](double x, double y) { return 0.6 * (1 - x * x - y * y) + 0.08 * std::sin(3 * x) * std::cos(2 * y) * (1 - x * x - y * y); },
      [](double x, double y) { return x * x + y * y < 0.81; });
}

}  // namespace pdm::masonry

#endif  // PDM_MASONRY_SHAPES_HPP
