#ifndef PDM_EXAMPLES_PDM_RENDER_HPP
#define PDM_EXAMPLES_PDM_RENDER_HPP
// Drawing shared by the sampling subcommands: dots (stipples, point sets) as
// SVG <circle> elements written as text (one element per dot, for editors and
// pen-plotter drivers) or to PNG with Cairo, and simple line plots for
// `pdm analyze`.
#include <cairo-svg.h>
#include <cairo.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "commands.hpp"

namespace pdm_tool {

/// Draws with `paint(cr)` on a width x height canvas (user units) into an
/// SVG (vector) or PNG (antialiased raster, `scale` pixels per unit) file.
inline void render_to_file(const std::string& path, bool svg, double width, double height, double scale,
                           const std::function<void(cairo_t*)>& paint) {
  cairo_surface_t* surface = svg ? cairo_svg_surface_create(path.c_str(), width, height)
                                 : cairo_image_surface_create(CAIRO_FORMAT_RGB24, int(std::ceil(width * scale)),
                                                              int(std::ceil(height * scale)));
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw user_error("cannot create picture " + path);
  }
  cairo_t* cr = cairo_create(surface);
  if (!svg) cairo_scale(cr, scale, scale);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  paint(cr);
  cairo_destroy(cr);
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  if (!svg) status = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_finish(surface);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) throw user_error("cannot write picture " + path + ": " + cairo_status_to_string(status));
}

/// Black discs at (x, y) (user units, y down) with radii r.
inline void paint_dots(cairo_t* cr, const std::vector<double>& x, const std::vector<double>& y,
                       const std::vector<double>& r) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, x[k], y[k], r[k], 0, 2 * M_PI);
  }
  cairo_fill(cr);
}

/// An SVG of black discs at (x, y) (user units, y down) with radii r, one
/// `<circle cx cy r>` element each, in the given order (a plotter draws them
/// in document order), on a white width x height page.
inline void write_dots_svg(const std::string& path, double width, double height, const std::vector<double>& x,
                           const std::vector<double>& y, const std::vector<double>& r) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw user_error("cannot create picture " + path);
  char buf[160];
  auto number = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.4f", v);  // to 1e-4 user units, trailing zeros dropped
    std::string s = buf;
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
    return s == "-0" ? std::string("0") : s;
  };
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << number(width) << "\" height=\""
      << number(height) << "\" viewBox=\"0 0 " << number(width) << ' ' << number(height) << "\">\n"
      << "<rect width=\"" << number(width) << "\" height=\"" << number(height) << "\" fill=\"white\"/>\n"
      << "<g fill=\"black\" stroke=\"none\">\n";
  for (std::size_t k = 0; k < x.size(); ++k)
    out << "<circle cx=\"" << number(x[k]) << "\" cy=\"" << number(y[k]) << "\" r=\"" << number(r[k]) << "\"/>\n";
  out << "</g>\n</svg>\n";
  out.close();
  if (!out) throw user_error("cannot write picture " + path);
}

/// A line plot of y(x) with axes, ticks and a title, on a 640 x 400 canvas.
inline void paint_plot(cairo_t* cr, const std::vector<double>& x, const std::vector<double>& y,
                       const std::string& title, const std::string& xlabel, double ymin, double ymax) {
  const double W = 640, H = 400, left = 60, right = 20, top = 30, bottom = 50;
  if (x.empty()) return;
  const double xmin = x.front(), xmax = x.back() > x.front() ? x.back() : x.front() + 1;
  auto px = [&](double v) { return left + (v - xmin) / (xmax - xmin) * (W - left - right); };
  auto py = [&](double v) { return H - bottom - (v - ymin) / (ymax - ymin) * (H - top - bottom); };
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, left, top, W - left - right, H - top - bottom);
  cairo_stroke(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  char buf[64];
  for (int t = 0; t <= 4; ++t) {
    const double vx = xmin + (xmax - xmin) * t / 4, vy = ymin + (ymax - ymin) * t / 4;
    std::snprintf(buf, sizeof buf, "%.3g", vx);
    cairo_move_to(cr, px(vx) - 10, H - bottom + 16);
    cairo_show_text(cr, buf);
    std::snprintf(buf, sizeof buf, "%.3g", vy);
    cairo_move_to(cr, 8, py(vy) + 4);
    cairo_show_text(cr, buf);
  }
  cairo_move_to(cr, left, 20);
  cairo_show_text(cr, title.c_str());
  cairo_move_to(cr, W / 2 - 40, H - 12);
  cairo_show_text(cr, xlabel.c_str());
  cairo_set_source_rgb(cr, 0.1, 0.3, 0.8);
  cairo_set_line_width(cr, 1.5);
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double yy = std::clamp(y[k], ymin, ymax);
    (k == 0 ? cairo_move_to : cairo_line_to)(cr, px(x[k]), py(yy));
  }
  cairo_stroke(cr);
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_RENDER_HPP
