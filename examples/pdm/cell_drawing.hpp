#ifndef PDM_EXAMPLES_PDM_CELL_DRAWING_HPP
#define PDM_EXAMPLES_PDM_CELL_DRAWING_HPP
// Cairo drawing of the cells of a 2D power diagram, shared by `pdm diagram`
// and `pdm fluid`: the world-to-picture view, polygon paths, the periodic
// translates of a torus's cells and the clip to a non-convex domain.
#include <cairo.h>

#include <array>
#include <variant>
#include <vector>

#include "common.hpp"

namespace pdm_tool {

using Point2 = pdm::Vec<2>;

/// World (y up) to picture coordinates (y down), with a margin.
struct View {
  Point2 lower;
  double scale = 1, margin = 0, width = 0, height = 0;
  std::array<double, 2> operator()(const Point2& p) const {
    return {margin + (p[0] - lower[0]) * scale, height - margin - (p[1] - lower[1]) * scale};
  }
};

/// The domain's bounding box, its larger side `size` pixels, a 3% margin.
inline View fit_view(const pdm::AnyDomain<2>& domain, double size) {
  const Point2 lower = std::visit([](const auto& d) { return Point2(d.lower()); }, domain);
  const Point2 upper = std::visit([](const auto& d) { return Point2(d.upper()); }, domain);
  const Point2 extent = upper - lower;
  View v;
  v.lower = lower;
  v.margin = 0.03 * size;
  v.scale = (size - 2 * v.margin) / extent.maxCoeff();
  v.width = std::round(extent[0] * v.scale + 2 * v.margin);
  v.height = std::round(extent[1] * v.scale + 2 * v.margin);
  return v;
}

inline void polygon_path(cairo_t* cr, const View& v, const std::vector<Point2>& poly, const Point2& shift) {
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const auto p = v(poly[k] + shift);
    (k == 0 ? cairo_move_to : cairo_line_to)(cr, p[0], p[1]);
  }
  cairo_close_path(cr);
}

using Ring = std::vector<Point2>;
/// The rings of a non-convex polygon domain, or null.
inline const std::vector<Ring>* domain_rings([[maybe_unused]] const pdm::AnyDomain<2>& d) {
#if PDM_TOOL_HAS_POLYGON2
  if (const auto* p = std::get_if<pdm::Polygon2>(&d)) return &p->rings();
#endif
  return nullptr;
}

/// The translations a cell is drawn at: 0, and on a torus the 8 neighbouring
/// periods (a periodic cell may stick out of the box).
inline std::vector<Point2> periodic_shifts(const pdm::AnyDomain<2>& d) {
  std::vector<Point2> shifts{Point2::Zero()};
  if (const auto* t = std::get_if<pdm::PeriodicBox<2>>(&d)) {
    const Point2 period = Point2(t->upper()) - Point2(t->lower());
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        if (a || b) shifts.push_back(Point2(a * period[0], b * period[1]));
  }
  return shifts;
}

/// The path of the domain's bounding box.
inline void domain_box_path(cairo_t* cr, const View& v, const pdm::AnyDomain<2>& d) {
  const Point2 lower = std::visit([](const auto& x) { return Point2(x.lower()); }, d);
  const Point2 upper = std::visit([](const auto& x) { return Point2(x.upper()); }, d);
  const auto a = v(lower), b = v(upper);
  cairo_rectangle(cr, a[0], b[1], b[0] - a[0], a[1] - b[1]);
}

/// The path of a polygon domain's rings (outer and holes).
inline void rings_path(cairo_t* cr, const View& v, const std::vector<Ring>& rings) {
  for (const auto& r : rings) polygon_path(cr, v, r, Point2::Zero());
}

/// Clips to the domain's box and, for a polygon domain, to its rings (the
/// cells of cell_polygon are those before the non-convex clip). Pair with
/// cairo_save before and cairo_restore after.
inline void clip_to_domain(cairo_t* cr, const View& v, const pdm::AnyDomain<2>& d) {
  domain_box_path(cr, v, d);
  cairo_clip(cr);
  if (const auto* rings = domain_rings(d)) {
    rings_path(cr, v, *rings);
    cairo_set_fill_rule(cr, CAIRO_FILL_RULE_EVEN_ODD);
    cairo_clip(cr);
  }
}

/// Throws user_error naming `path` unless `status` is success.
inline void check_cairo(cairo_status_t status, const std::string& path) {
  if (status != CAIRO_STATUS_SUCCESS) throw user_error("cannot write " + path + ": " + cairo_status_to_string(status));
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_CELL_DRAWING_HPP
