// pdm stipple: image stippling by blue-noise sampling of the image's
// darkness (Ch. 3): capacity-constrained cells each hold the same ink.
#include "density_option.hpp"
#include "render.hpp"
#include "sampling_common.hpp"
#include "pdm/density/image.hpp"

namespace pdm_tool {
namespace {

struct Args {
  std::string image;
  long n = 0;
  std::uint64_t seed = 1;
  std::string dot_size = "tone";
  std::string svg, png, points;
  double floor = 1e-4;
  int threads = 0;
  bool quiet = false;
};

void run(const Args& a) {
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
  // `tone` scales the disc area with the cell's mean darkness.
  const double W = rho.width(), H = rho.height();
  const double m = rho.total_mass() / double(a.n);
  const double r_dark = 0.4 * std::sqrt(m / vmax);
  pdm::PowerDiagram<2> pd(domain, r.points, r.weights);
  std::vector<double> x, y, rad;
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    const auto& p = r.points[i];
    x.push_back(p[0]);
    y.push_back(H - p[1]);  // image rows go down, the domain's y goes up
    const double tone = pd.volume(i) > 0 ? std::min(1.0, m / pd.volume(i) / vmax) : 1.0;
    rad.push_back(a.dot_size == "fixed" ? r_dark : r_dark * std::sqrt(std::max(tone, 0.05)));
  }
  auto paint = [&](cairo_t* cr) { paint_dots(cr, x, y, rad); };
  render_to_file(a.svg, true, W, H, 1, paint);
  if (!a.png.empty()) render_to_file(a.png, false, W, H, std::max(1.0, 1024 / std::max(W, H)), paint);
  if (!a.points.empty()) {
    OutputFile out(a.points);
    RowWriter row(out.stream());
    for (const auto& p : r.points) {
      row << p;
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
  sub->add_option("--dot-size", a->dot_size, "fixed, or tone (disc area follows the local darkness)")
      ->check(CLI::IsMember({"fixed", "tone"}))
      ->capture_default_str();
  sub->add_option("-o", a->svg, "output SVG (units: image pixels)")->required();
  sub->add_option("--png", a->png, "also an antialiased PNG (about 1024 pixels wide)");
  sub->add_option("--points", a->points, "also the dot centres, `x y` per line (y up, image height at the top)");
  sub->add_option("--floor", a->floor, "minimum density relative to the darkest pixel (white areas)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  add_threads_option(*sub, a->threads);
  sub->add_flag("--quiet", a->quiet, "no progress on stderr");
  sub->callback([a] {
    if (a->n <= 0) throw user_error("-n " + std::to_string(a->n) + ": the number of dots must be positive");
    const auto limit = limit_threads(a->threads);
    run(*a);
  });
}};

}  // namespace
}  // namespace pdm_tool
