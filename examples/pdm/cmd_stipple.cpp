// pdm stipple: image stippling by blue-noise sampling of the image's
// darkness (Ch. 3): capacity-constrained cells each hold the same ink. The
// SVG holds one <circle> per dot, optionally in a short pen-travel order
// (pdm/sampling/pen_path.hpp) for plotters.
#include <chrono>

#include "density_option.hpp"
#include "render.hpp"
#include "sampling_common.hpp"
#include "pdm/density/image.hpp"
#include "pdm/io/text.hpp"
#include "pdm/sampling/pen_path.hpp"

namespace pdm_tool {
namespace {

struct Args {
  std::string image;
  long n = 0;
  std::uint64_t seed = 1;
  std::string dot_size = "tone";
  std::string order = "input";
  std::string svg, png, points;
  double floor = 1e-4;
  int threads = 0;
  bool quiet = false;
};

/// --dot-size: `fixed`, `tone`, or MIN:MAX radii (image pixels) for the
/// lightest and the darkest pixel.
struct DotSize {
  std::string mode;  ///< fixed, tone or range
  double min = 0, max = 0;
};

DotSize parse_dot_size(const std::string& spec) {
  if (spec == "fixed" || spec == "tone") return {spec};
  const auto colon = spec.find(':');
  DotSize d{"range"};
  if (colon == std::string::npos || !pdm::io::parse_double(std::string_view(spec).substr(0, colon), d.min) ||
      !pdm::io::parse_double(std::string_view(spec).substr(colon + 1), d.max) || !std::isfinite(d.min) ||
      !std::isfinite(d.max) || !(d.min > 0) || !(d.min <= d.max))
    throw user_error("--dot-size " + spec + ": expected fixed, tone or MIN:MAX (radii in image pixels, 0 < MIN <= MAX)");
  return d;
}

void run(const Args& a, const DotSize& dot_size) {
  pdm::ImageDensity dark = load_density_image(DensityArgs{a.image, true, false});
  if (double(a.n) > double(dark.width()) * dark.height())
    throw user_error("-n " + std::to_string(a.n) + ": more points than the image has pixels (" +
                     std::to_string(dark.width()) + " x " + std::to_string(dark.height()) + ")");
  // Pure white pixels carry no ink; a floor relative to the darkest pixel
  // keeps every cell's mass positive (0 disables it: the solver then handles
  // empty regions by continuation).
  std::vector<double> v = dark.values();
  const double vmax = *std::max_element(v.begin(), v.end());
  if (!(vmax > 0)) throw user_error(a.image + ": the image is white everywhere: there is nothing to stipple");
  for (double& x : v) x = std::max(x, a.floor * vmax);
  const pdm::ImageDensity rho(dark.width(), dark.height(), std::move(v));
  const pdm::AnyDomain<2> domain = rho.rectangle();

  pdm::BlueNoiseOptions o;
  o.seed = a.seed;
  o.progress = progress_printer(a.quiet);
  const auto r = pdm::blue_noise<2>(domain, rho, a.n, o);

  // Dots: in the darkest regions they nearly touch (radius ~ 0.4 spacing);
  // `tone` scales the disc area with the cell's mean darkness; MIN:MAX makes
  // the radius affine in the darkness t ∈ [0, 1] of the pixel under the dot
  // (relative to the darkest pixel): r = MIN + (MAX - MIN) t.
  const double W = rho.width(), H = rho.height();
  const double m = rho.total_mass() / double(a.n);
  const double r_dark = 0.4 * std::sqrt(m / vmax);
  pdm::PowerDiagram<2> pd(domain, r.points, r.weights);
  std::vector<pdm::Index> order(std::size_t(pd.size()));
  for (pdm::Index i = 0; i < pd.size(); ++i) order[std::size_t(i)] = i;
  if (a.order == "path") {
    const auto t0 = std::chrono::steady_clock::now();
    const auto path = pdm::pen_path<2>(r.points);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    order = path.order;
    std::cout << "pen travel (image pixels, from dot to dot): input order " << format_number_short(path.input_length)
              << ", nearest-neighbour path " << format_number_short(path.nearest_neighbour_length) << ", 2-opt path "
              << format_number_short(path.length) << " (" << format_number_short(path.length / path.input_length)
              << " of the input order, " << format_number_short(path.length / path.nearest_neighbour_length)
              << " of the nearest-neighbour path; " << path.two_opt_moves << " 2-opt and " << path.or_opt_moves
              << " Or-opt moves, " << format_number_short(seconds) << " s)\n";
  }
  std::vector<double> x, y, rad;
  for (pdm::Index i : order) {
    const auto& p = r.points[i];
    x.push_back(p[0]);
    y.push_back(H - p[1]);  // image rows go down, the domain's y goes up
    if (dot_size.mode == "fixed") {
      rad.push_back(r_dark);
    } else if (dot_size.mode == "tone") {
      const double tone = pd.volume(i) > 0 ? std::min(1.0, m / pd.volume(i) / vmax) : 1.0;
      rad.push_back(r_dark * std::sqrt(std::max(tone, 0.05)));
    } else {
      const double t = std::clamp(dark.value(p) / vmax, 0.0, 1.0);
      rad.push_back(dot_size.min + (dot_size.max - dot_size.min) * t);
    }
  }
  write_dots_svg(a.svg, W, H, x, y, rad);
  if (!a.png.empty())
    render_to_file(a.png, false, W, H, std::max(1.0, 1024 / std::max(W, H)),
                   [&](cairo_t* cr) { paint_dots(cr, x, y, rad); });
  if (!a.points.empty()) {
    OutputFile out(a.points);
    RowWriter row(out.stream());
    for (pdm::Index i : order) {
      row << r.points[i];
      row.end_row();
    }
    out.close();
  }
  print_summary<2>(std::size_t(a.n), r);
}

const Command reg{"stipple", [](CLI::App& app) {
  auto* sub = app.add_subcommand("stipple", "stipple an image: blue noise of its darkness, drawn as dots");
  auto a = std::make_shared<Args>();
  sub->add_option("IMAGE", a->image, "PNG, JPEG or PGM image (grey or colour: luminance; dark is dense)")->required();
  sub->add_option("-n", a->n, "number of dots")->required();
  sub->add_option("--seed", a->seed, "random seed")->capture_default_str();
  sub->add_option("--dot-size", a->dot_size,
                  "fixed; tone (disc area follows the cell's mean darkness); or MIN:MAX, radii in image pixels "
                  "for white and for the darkest pixel, affine in the darkness under the dot")
      ->capture_default_str();
  sub->add_option("--order", a->order,
                  "input (the sampler's order) or path (a short pen-travel order: nearest-neighbour path improved by "
                  "2-opt and Or-opt; travel lengths on stdout)")
      ->capture_default_str();
  sub->add_option("-o", a->svg, "output SVG, one <circle> per dot in drawing order (units: image pixels)")->required();
  sub->add_option("--png", a->png, "also an antialiased PNG (about 1024 pixels wide)");
  sub->add_option("--points", a->points,
                  "also the dot centres in drawing order, `x y` per line (y up, image height at the top)");
  sub->add_option("--floor", a->floor, "minimum density relative to the darkest pixel (white areas)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  add_threads_option(*sub, a->threads);
  sub->add_flag("--quiet", a->quiet, "no progress on stderr");
  sub->callback([a] {
    if (a->n <= 0) throw user_error("-n " + std::to_string(a->n) + ": the number of dots must be positive");
    const DotSize dot_size = parse_dot_size(a->dot_size);
    if (a->order != "input" && a->order != "path")
      throw user_error("--order " + a->order + ": expected input or path");
    const auto limit = limit_threads(a->threads);
    run(*a, dot_size);
  });
}};

}  // namespace
}  // namespace pdm_tool
