// pdm diagram: the power diagram of a 2D point set, drawn with Cairo (SVG,
// PNG, PDF), plus a short statistics summary on stdout.
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>

#include "cell_drawing.hpp"
#include "common.hpp"
#include "pdm/power/power_diagram.hpp"

namespace pdm_tool {
namespace {

struct DiagramOptions {
  int threads = 0;
  int size = 800;
  std::string domain, input;
  std::vector<std::string> outputs;
};

using Diagram = pdm::PowerDiagram<2>;
using Point = Point2;

/// Pastel colour ramp for t in [0, 1] (low weights blue, high weights orange).
std::array<double, 3> ramp(double t) {
  static constexpr std::array<std::array<double, 3>, 4> stops{
      {{0.60, 0.75, 0.93}, {0.70, 0.90, 0.80}, {0.98, 0.92, 0.65}, {0.98, 0.70, 0.52}}};
  t = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
  const std::size_t k = std::min<std::size_t>(std::size_t(t), stops.size() - 2);
  const double u = t - double(k);
  std::array<double, 3> c;
  for (int m = 0; m < 3; ++m) c[m] = (1 - u) * stops[k][m] + u * stops[k + 1][m];
  return c;
}

/// Draws the diagram: cells filled by weight, edges, the domain boundary,
/// sites, circles of radius sqrt(w) for positive weights, hidden sites as red crosses.
void draw(cairo_t* cr, const Diagram& pd, const View& v) {
  const double px = v.width / 800.0;  // line widths scale with the picture
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  const bool periodic = std::holds_alternative<pdm::PeriodicBox<2>>(pd.domain());
  // A periodic cell may stick out of the box: draw its translates, clipped.
  const std::vector<Point> shifts = periodic_shifts(pd.domain());
  const auto* rings = domain_rings(pd.domain());
  cairo_save(cr);
  clip_to_domain(cr, v, pd.domain());

  const auto w = pd.weights();
  const double w_min = *std::min_element(w.begin(), w.end()), w_max = *std::max_element(w.begin(), w.end());
  std::vector<std::vector<Point>> cells(pd.size());
  std::vector<std::vector<pdm::Index>> labels(pd.size());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    auto [poly, lab] = pd.cell_polygon(i);
    cells[i] = std::move(poly);
    labels[i] = std::move(lab);
  }
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    if (cells[i].empty()) continue;
    const auto c = ramp(w_max > w_min ? (w[i] - w_min) / (w_max - w_min) : 0.5);
    for (const auto& s : shifts) {
      polygon_path(cr, v, cells[i], s);
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      cairo_fill_preserve(cr);
      cairo_set_source_rgb(cr, 0.25, 0.25, 0.3);
      cairo_set_line_width(cr, 0.8 * px);
      cairo_stroke(cr);
    }
  }
  // Power circles |x - q_i|^2 = w_i.
  cairo_set_line_width(cr, 0.6 * px);
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    if (!(w[i] > 0)) continue;
    for (const auto& s : shifts) {
      const auto p = v(pd.site(i) + s);
      cairo_new_sub_path(cr);
      cairo_arc(cr, p[0], p[1], std::sqrt(w[i]) * v.scale, 0, 2 * M_PI);
    }
  }
  cairo_set_source_rgba(cr, 0.1, 0.2, 0.5, 0.45);
  cairo_stroke(cr);
  cairo_restore(cr);

  // Domain boundary: the edges cut by mirror ghosts (convex domains), or the
  // box of a torus (dashed: opposite sides are identified).
  cairo_set_source_rgb(cr, 0.05, 0.05, 0.1);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  if (periodic) {
    const double dash = 6 * px;
    cairo_set_dash(cr, &dash, 1, 0);
    cairo_set_line_width(cr, 1.5 * px);
    domain_box_path(cr, v, pd.domain());
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  } else if (rings) {
    cairo_set_line_width(cr, 2.5 * px);
    rings_path(cr, v, *rings);
    cairo_stroke(cr);
  } else {
    cairo_set_line_width(cr, 2.5 * px);
    for (pdm::Index i = 0; i < pd.size(); ++i)
      for (std::size_t k = 0; k < cells[i].size(); ++k) {
        const pdm::Index g = labels[i][k];
        if (g < pd.size() || pd.ghost_origin(g) >= 0) continue;
        const auto a = v(cells[i][k]), b = v(cells[i][(k + 1) % cells[i].size()]);
        cairo_move_to(cr, a[0], a[1]);
        cairo_line_to(cr, b[0], b[1]);
      }
    cairo_stroke(cr);
  }

  // Sites; hidden ones (empty cells) as red crosses.
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto p = v(pd.site(i));
    if (pd.is_hidden(i)) {
      const double r = 3 * px;
      cairo_move_to(cr, p[0] - r, p[1] - r);
      cairo_line_to(cr, p[0] + r, p[1] + r);
      cairo_move_to(cr, p[0] - r, p[1] + r);
      cairo_line_to(cr, p[0] + r, p[1] - r);
      cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
      cairo_set_line_width(cr, 1.2 * px);
      cairo_stroke(cr);
    } else {
      cairo_new_sub_path(cr);
      cairo_arc(cr, p[0], p[1], 1.6 * px, 0, 2 * M_PI);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.15);
      cairo_fill(cr);
    }
  }
}

void write_picture(const Diagram& pd, const View& v, const std::string& path) {
  const auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  cairo_surface_t* surface = nullptr;
  if (ext == "svg")
    surface = cairo_svg_surface_create(path.c_str(), v.width, v.height);
  else if (ext == "pdf")
    surface = cairo_pdf_surface_create(path.c_str(), v.width, v.height);
  else if (ext == "png")
    surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, int(std::lround(v.width)), int(std::lround(v.height)));
  else
    throw user_error("-o " + path + ": unknown picture format (use .svg, .png or .pdf)");
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> guard(surface, cairo_surface_destroy);
  check_cairo(cairo_surface_status(surface), path);
  cairo_t* cr = cairo_create(surface);
  draw(cr, pd, v);
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  check_cairo(drawn, path);
  if (ext == "png") check_cairo(cairo_surface_write_to_png(surface, path.c_str()), path);
  cairo_surface_finish(surface);
  check_cairo(cairo_surface_status(surface), path);
}

void run_diagram(const DiagramOptions& opt) {
  using clock = std::chrono::steady_clock;
  const auto spec = parse_domain_spec(opt.domain);
  const auto domain = make_domain<2>(spec);
  const auto table = read_sites(opt.input, 2);
  const auto sites = table.points<2>();
  const auto t0 = clock::now();
  const auto pd = with_site_lines(table, [&] { return Diagram(domain, sites, table.weights); });
  const auto t1 = clock::now();

  const View v = fit_view(domain, opt.size);
  for (const auto& path : opt.outputs) write_picture(pd, v, path);
  const auto t2 = clock::now();

  // Statistics over the non-hidden cells.
  const pdm::Index n = pd.size();
  pdm::Index hidden = 0, visible = 0;
  double sum = 0, min_area = INFINITY, max_area = -INFINITY, neighbours = 0;
  for (pdm::Index i = 0; i < n; ++i) {
    sum += pd.volume(i);
    if (pd.is_hidden(i)) {
      ++hidden;
      continue;
    }
    ++visible;
    min_area = std::min(min_area, pd.volume(i));
    max_area = std::max(max_area, pd.volume(i));
    neighbours += double(pd.neighbour_count(i));
  }
  const double omega = pd.domain_volume();
  auto ms = [](auto d) { return format_number_short(std::chrono::duration<double, std::milli>(d).count()) + " ms"; };
  auto& out = std::cout;
  out << "pdm diagram: " << table.source << " in " << spec.text << "\n"
      << "  sites            " << n << " (" << hidden << " hidden, " << (table.weighted ? "weighted" : "unweighted")
      << ")\n"
      << "  cell area        min " << format_number_short(min_area) << "  mean "
      << format_number_short(sum / double(visible)) << "  max " << format_number_short(max_area) << "\n"
      << "  sum of areas     " << format_number(sum) << "  vs |domain| " << format_number(omega)
      << "  (relative difference " << format_number_short(std::abs(sum - omega) / omega) << ")\n"
      << "  mean neighbours  " << format_number_short(neighbours / double(visible)) << "\n"
      << "  time             " << ms(t1 - t0) << " diagram, " << ms(t2 - t1) << " pictures\n";
  for (const auto& path : opt.outputs) out << "  wrote            " << path << "\n";
}

void setup(CLI::App& app) {
  auto opt = std::make_shared<DiagramOptions>();
  auto* sub = app.add_subcommand("diagram", "draw the power diagram of 2D weighted sites (SVG/PNG/PDF) and summarise it");
  sub->footer(
      "INPUT: one site per line, `x y [w]` (w = weight, default 0); blank and # lines skipped; - reads stdin.\n"
      "The picture fills each cell by its weight (blue low, orange high), draws the power circle\n"
      "|x - q_i| = sqrt(w_i) of every positive weight, the domain boundary (dashed for a torus, whose\n"
      "cells are drawn with their periodic images) and hidden sites (empty cells) as red crosses.\n"
      "The summary (stdout) gives n, hidden sites, min/mean/max area of the non-empty cells, the sum of\n"
      "areas against the domain's area, the mean neighbour count and the timings.\n"
      "Example: pdm diagram --domain box:0,1,0,1 data/sites-2d.txt -o diagram.svg -o diagram.png");
  add_domain_option(*sub, opt->domain, "box:0,1,0,1")->type_name("SPEC");
  add_threads_option(*sub, opt->threads)->type_name("N");
  sub->add_option("INPUT", opt->input, "sites file, or - for stdin")->required();
  opt->outputs = {"diagram.svg", "diagram.png"};
  sub->add_option("-o,--output", opt->outputs, "picture file(s), .svg, .png or .pdf; repeat for several")
      ->type_name("FILE")
      ->capture_default_str();
  sub->add_option("--size", opt->size, "width of the larger side in pixels (points for SVG/PDF)")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  sub->callback([opt] {
    const auto limit = limit_threads(opt->threads);
    run_diagram(*opt);
  });
}

const Command reg{"diagram", setup};

}  // namespace
}  // namespace pdm_tool
