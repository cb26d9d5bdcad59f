#ifndef PDM_EXAMPLES_PDM_FLUID_FRAMES_HPP
#define PDM_EXAMPLES_PDM_FLUID_FRAMES_HPP
// The frames of `pdm fluid`: a ParaView PolyData file per frame (pdm/io/vtk.hpp)
// and, in 2D, a PNG drawn with Cairo, cells coloured by a field.
//
// Frame layout (.vtp): points 0..n-1 are the particles (one vertex cell
// each); in 2D each cell's polygon follows with its own copies of its corners
// (cells of a polygon domain are cut to Ω, one polygon per piece; cells of a
// torus are drawn where their site is and may stick out of the box). Every
// point carries the data of its particle: velocity (3 components), pressure,
// density, temperature, phase, volume (V_i) and particle (its index), so
// ParaView colours each polygon flat by its particle's value.
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "cell_drawing.hpp"
#include "common.hpp"
#include "pdm/fluid/fluid_solver.hpp"
#include "pdm/io/vtk.hpp"
#include "pdm/operators/operators.hpp"

namespace pdm_tool {

// -------------------------------------------------------------- 2D cells
/// The pieces of cell i inside Ω: the cell polygon, cut to a polygon domain
/// (outer rings of the pieces; a hole inside a cell is not drawn).
inline std::vector<std::vector<Point2>> cell_pieces(const pdm::PowerDiagram<2>& pd, pdm::Index i) {
  auto [poly, labels] = pd.cell_polygon(i);
  if (poly.size() < 3) return {};
#if PDM_TOOL_HAS_POLYGON2
  if (const auto* domain = std::get_if<pdm::Polygon2>(&pd.domain())) {
    namespace bg = boost::geometry;
    using BPoint = bg::model::point<double, 2, bg::cs::cartesian>;
    using BPolygon = bg::model::polygon<BPoint, false, true>;  // counter-clockwise outer ring, closed
    auto ring_of = [](const std::vector<Point2>& r, auto& out) {
      for (const auto& v : r) out.push_back(BPoint(v[0], v[1]));
      out.push_back(BPoint(r.front()[0], r.front()[1]));
    };
    BPolygon omega, cell;
    const auto& rings = domain->rings();  // outer counter-clockwise, holes clockwise
    ring_of(rings[0], omega.outer());
    for (std::size_t r = 1; r < rings.size(); ++r) {
      omega.inners().emplace_back();
      ring_of(rings[r], omega.inners().back());
    }
    ring_of(poly, cell.outer());
    bg::model::multi_polygon<BPolygon> out;
    // The false -Wmaybe-uninitialized of GCC 12 in Boost.Geometry (see polygon2.hpp).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
    if (!bg::is_empty(cell) && !bg::is_empty(omega)) pdm::detail::exact_intersection(cell, omega, out);
#pragma GCC diagnostic pop
    std::vector<std::vector<Point2>> pieces;
    for (const auto& piece : out) {
      std::vector<Point2> ring;
      for (std::size_t k = 0; k + 1 < piece.outer().size(); ++k)
        ring.push_back(Point2(bg::get<0>(piece.outer()[k]), bg::get<1>(piece.outer()[k])));
      if (ring.size() >= 3) pieces.push_back(std::move(ring));
    }
    return pieces;
  }
#endif
  return {std::move(poly)};
}

/// Scalar vorticity per cell: ∫_{V_i} curl v / V_i = ∮_{∂V_i} n × v / V_i, the
/// facets' part by the curl C of (2.13) and the part on ∂Ω with v_i there,
/// N_i × v_i, N_i = ∫_{V_i ∩ ∂Ω} n (then a uniform field has none).
inline std::vector<double> cell_vorticity(const pdm::FluidSolver<2>& solver) {
  const auto& pd = solver.diagram();
  const auto& p = solver.particles();
  Eigen::VectorXd v(2 * solver.size());
  for (pdm::Index i = 0; i < solver.size(); ++i) v.segment<2>(2 * i) = p.velocity[i];
  const Eigen::VectorXd c = pdm::curl(pd) * v;
  std::vector<double> w(std::size_t(solver.size()));
  for (pdm::Index i = 0; i < solver.size(); ++i) {
    const auto& normal = pd.boundary_normal_integral(i);
    const double boundary = normal[0] * p.velocity[i][1] - normal[1] * p.velocity[i][0];
    w[i] = pd.volume(i) > 0 ? (c[i] + boundary) / pd.volume(i) : 0.0;
  }
  return w;
}

// -------------------------------------------------------------- VTK frames
/// The per-particle arrays of a frame, in particle order.
template <int D>
std::vector<pdm::io::VtkArray> particle_arrays(const pdm::FluidSolver<D>& solver) {
  const auto& p = solver.particles();
  const auto n = std::size_t(solver.size());
  std::vector<pdm::io::VtkArray> a{{"velocity", 3, {}}, {"pressure", 1, {}},    {"density", 1, {}}, {"temperature", 1, {}},
                                   {"phase", 1, {}},    {"volume", 1, {}},      {"particle", 1, {}}};
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) a[0].values.push_back(k < D ? p.velocity[i][k] : 0.0);
    a[1].values.push_back(p.pressure[i]);
    a[2].values.push_back(p.density[i]);
    a[3].values.push_back(p.temperature[i]);
    a[4].values.push_back(p.phase[i]);
    a[5].values.push_back(solver.diagram().volume(pdm::Index(i)));
    a[6].values.push_back(double(i));
  }
  return a;
}

/// Appends to every array the tuple of particle i (for a polygon corner).
inline void repeat_tuple(std::vector<pdm::io::VtkArray>& arrays, const std::vector<pdm::io::VtkArray>& source,
                         std::size_t i) {
  for (std::size_t a = 0; a < arrays.size(); ++a) {
    const auto c = std::size_t(source[a].components);
    arrays[a].values.insert(arrays[a].values.end(), source[a].values.begin() + i * c,
                            source[a].values.begin() + (i + 1) * c);
  }
}

template <int D>
pdm::io::VtkPolyData frame_poly_data(const pdm::FluidSolver<D>& solver) {
  pdm::io::VtkPolyData d;
  const auto& p = solver.particles();
  const auto arrays = particle_arrays(solver);
  d.point_data = arrays;
  for (pdm::Index i = 0; i < solver.size(); ++i)
    d.verts.push_back(d.add_point(p.position[i][0], p.position[i][1], D == 3 ? p.position[i][D - 1] : 0.0));
  if constexpr (D == 2) {
    std::vector<std::int64_t> ids;
    for (pdm::Index i = 0; i < solver.size(); ++i)
      for (const auto& piece : cell_pieces(solver.diagram(), i)) {
        ids.clear();
        for (const auto& v : piece) {
          ids.push_back(d.add_point(v[0], v[1], 0.0));
          repeat_tuple(d.point_data, arrays, std::size_t(i));
        }
        d.add_polygon(ids);
      }
  }
  return d;
}

// -------------------------------------------------------------- PNG frames
/// A perceptually ordered colour map (viridis, 5 stops) for t in [0, 1].
inline std::array<double, 3> sequential_color(double t) {
  static constexpr std::array<std::array<double, 3>, 5> stops{{{0.267, 0.005, 0.329},
                                                               {0.230, 0.322, 0.546},
                                                               {0.128, 0.567, 0.551},
                                                               {0.369, 0.789, 0.383},
                                                               {0.993, 0.906, 0.144}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (stops.size() - 1);
  const std::size_t k = std::min<std::size_t>(std::size_t(t), stops.size() - 2);
  const double u = t - double(k);
  std::array<double, 3> c;
  for (int m = 0; m < 3; ++m) c[m] = (1 - u) * stops[k][m] + u * stops[k + 1][m];
  return c;
}

/// Blue - white - red for t in [-1, 1] (vorticity).
inline std::array<double, 3> diverging_color(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, -1.0, 1.0);
  const std::array<double, 3> blue{0.23, 0.30, 0.75}, red{0.71, 0.02, 0.15};
  const auto& end = t < 0 ? blue : red;
  std::array<double, 3> c;
  for (int m = 0; m < 3; ++m) c[m] = (1 - std::abs(t)) * 0.97 + std::abs(t) * end[m];
  return c;
}

/// Distinct colours for phases 0, 1, 2, ...
inline std::array<double, 3> phase_color(double phase) {
  static constexpr std::array<std::array<double, 3>, 6> palette{
      {{0.27, 0.51, 0.71}, {0.89, 0.47, 0.20}, {0.35, 0.63, 0.31}, {0.84, 0.15, 0.16}, {0.58, 0.40, 0.74}, {0.55, 0.34, 0.29}}};
  const long k = std::lround(std::isfinite(phase) ? phase : 0.0);
  return palette[std::size_t(((k % 6) + 6) % 6)];
}

/// The values colouring the cells for `--color`.
inline std::vector<double> coloring_values(const pdm::FluidSolver<2>& solver, const std::string& field) {
  const auto& p = solver.particles();
  if (field == "vorticity") return cell_vorticity(solver);
  std::vector<double> v(std::size_t(solver.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (field == "speed") v[i] = p.velocity[i].norm();
    else if (field == "density") v[i] = p.density[i];
    else if (field == "pressure") v[i] = p.pressure[i];
    else if (field == "temperature") v[i] = p.temperature[i];
    else v[i] = p.phase[i];
  }
  return v;
}

/// Colours of the cells: phase categorical, vorticity diverging around 0,
/// the others sequential from their minimum to their maximum in this frame.
inline std::vector<std::array<double, 3>> cell_colors(const std::vector<double>& v, const std::string& field,
                                                      double& lo, double& hi) {
  lo = INFINITY, hi = -INFINITY;
  for (double x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  if (!(lo <= hi)) lo = hi = 0;
  if (field == "vorticity") hi = std::max(std::abs(lo), std::abs(hi)), lo = -hi;
  std::vector<std::array<double, 3>> c(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (field == "phase")
      c[i] = phase_color(v[i]);
    else if (field == "vorticity")
      c[i] = diverging_color(hi > 0 ? v[i] / hi : 0.0);
    else
      c[i] = sequential_color(hi > lo ? (v[i] - lo) / (hi - lo) : 0.5);
  }
  return c;
}

inline void draw_legend(cairo_t* cr, const View& v, const std::string& text) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, std::max(10.0, 0.6 * v.margin));
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_move_to(cr, v.margin, 0.75 * v.margin);
  cairo_show_text(cr, text.c_str());
}

/// The 2D frame as a PNG: cells filled by `field`, thin edges, the domain's
/// boundary, and a legend with the time and the colour range.
inline void write_png_frame(const std::string& path, const pdm::FluidSolver<2>& solver, const std::string& field,
                            int size = 800) {
  const auto& pd = solver.diagram();
  const View v = fit_view(pd.domain(), size);
  double lo = 0, hi = 0;
  const auto colors = cell_colors(coloring_values(solver, field), field, lo, hi);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, int(v.width), int(v.height));
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> guard(surface, cairo_surface_destroy);
  check_cairo(cairo_surface_status(surface), path);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_save(cr);
  clip_to_domain(cr, v, pd.domain());
  const auto shifts = periodic_shifts(pd.domain());
  cairo_set_line_width(cr, 0.4 * v.width / 800);
  std::vector<Point2> poly;
  std::vector<pdm::Index> labels;
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    pd.cell_polygon(i, poly, labels);
    if (poly.empty()) continue;
    for (const auto& s : shifts) {
      polygon_path(cr, v, poly, s);
      cairo_set_source_rgb(cr, colors[i][0], colors[i][1], colors[i][2]);
      cairo_fill_preserve(cr);
      cairo_set_source_rgba(cr, 0, 0, 0, 0.25);
      cairo_stroke(cr);
    }
  }
  cairo_restore(cr);
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.1);
  cairo_set_line_width(cr, 1.5 * v.width / 800);
  if (const auto* rings = domain_rings(pd.domain()))
    rings_path(cr, v, *rings);
  else
    domain_box_path(cr, v, pd.domain());
  cairo_stroke(cr);
  draw_legend(cr, v,
              "t = " + format_number_short(solver.time()) + "   " + field +
                  (field == "phase" ? std::string() : " " + format_number_short(lo) + " .. " + format_number_short(hi)));
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  check_cairo(drawn, path);
  check_cairo(cairo_surface_write_to_png(surface, path.c_str()), path);
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_FLUID_FRAMES_HPP
