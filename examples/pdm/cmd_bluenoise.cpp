// pdm bluenoise: blue-noise point sets through optimal transport (Ch. 3,
// Algorithm 1) for uniform, analytic and image densities, in 2D or 3D.
#include <fstream>
#include <optional>

#include "density_option.hpp"
#include "render.hpp"
#include "sampling_common.hpp"
#include "pdm/density/function.hpp"
#include "pdm/density/image.hpp"

namespace pdm_tool {
namespace {

struct Args {
  long n = 0;
  std::string domain = "torus";
  std::string density = "uniform";
  int dim = 2;
  std::uint64_t seed = 1;
  int threads = 0;
  std::string output, svg, png;
  bool quiet = false;
};

template <int D>
void write_points(const std::string& path, const pdm::PointList<D>& q) {
  OutputFile out(path);
  RowWriter row(out.stream());
  for (const auto& x : q) {
    row << x;
    row.end_row();
  }
  out.close();
}

template <int D>
void run(const Args& a) {
  const std::string dspec = a.domain == "torus" ? "torus:1" : a.domain;
  std::optional<pdm::ImageDensity> image;
  if (!is_named_density(a.density)) {
    if constexpr (D != 2) throw user_error("--density " + a.density + ": image densities exist only with --dim 2");
    image = load_density_image(DensityArgs{a.density, true, false});
  }
  const pdm::AnyDomain<D> domain = make_domain<D>(parse_domain_spec(dspec));
  const auto [lo, hi] = pdm::detail::bounds<D>(domain);
  if (image) {
    if constexpr (D == 2) image = image->placed(lo, hi);  // the image is stretched onto the domain's bounding box
    if (double(a.n) > double(image->width()) * image->height())
      throw user_error("-n " + std::to_string(a.n) + ": more points than the image has pixels");
  }
  pdm::BlueNoiseOptions o;
  o.seed = a.seed;
  o.progress = progress_printer(a.quiet);
  pdm::BlueNoiseResult<D> r;
  if (a.density == "uniform") {
    r = pdm::blue_noise<D>(domain, pdm::Uniform{}, a.n, o);
  } else if (auto f = named_function<D>(a.density, lo, hi)) {
    r = pdm::blue_noise<D>(domain, pdm::function_density<D>(*f), a.n, o);
  } else if constexpr (D == 2) {
    r = pdm::blue_noise<D>(domain, *image, a.n, o);
  }
  write_points<D>(a.output, r.points);
  if constexpr (D == 2) {
    const double w = hi[0] - lo[0], h = hi[1] - lo[1];
    const double unit = 512 / std::max(w, h);  // picture units per domain unit
    std::vector<double> x, y, rad;
    const double radius = 0.25 * std::sqrt(w * h / double(a.n)) * unit;
    for (const auto& p : r.points) {
      x.push_back((p[0] - lo[0]) * unit);
      y.push_back((hi[1] - p[1]) * unit);
      rad.push_back(radius);
    }
    auto paint = [&](cairo_t* cr) { paint_dots(cr, x, y, rad); };
    if (!a.svg.empty()) write_dots_svg(a.svg, w * unit, h * unit, x, y, rad);
    if (!a.png.empty()) render_to_file(a.png, false, w * unit, h * unit, 2, paint);
  } else if (!a.svg.empty() || !a.png.empty()) {
    throw user_error("--svg/--png draw 2D point sets only");
  }
  print_summary<D>(std::size_t(a.n), r);
}

const Command reg{"bluenoise", [](CLI::App& app) {
  auto* sub = app.add_subcommand("bluenoise", "blue-noise sampling by optimal transport (thesis Algorithm 1)");
  auto a = std::make_shared<Args>();
  sub->add_option("-n", a->n, "number of points")->required();
  sub->add_option("--domain", a->domain, "torus (unit torus), torus:L, box:x0,x1,y0,y1[,z0,z1] or polygon:FILE")
      ->capture_default_str();
  sub->add_option("--density", a->density,
                  "uniform; ramp[:P] (t^P along x, t in [0,1]); gaussian[:S] (centred, width S of the domain "
                  "size); or an image file (2D; dark is dense, stretched onto the domain)")
      ->capture_default_str();
  sub->add_option("--dim", a->dim, "dimension, 2 or 3")->check(CLI::IsMember({2, 3}))->capture_default_str();
  sub->add_option("--seed", a->seed, "random seed (same seed and thread count: same output)")->capture_default_str();
  add_threads_option(*sub, a->threads);
  sub->add_option("-o", a->output, "output points, one `x y [z]` per line")->required();
  sub->add_option("--svg", a->svg, "draw the points (2D) as SVG");
  sub->add_option("--png", a->png, "draw the points (2D) as PNG");
  sub->add_flag("--quiet", a->quiet, "no progress on stderr");
  sub->callback([a] {
    if (a->n <= 0) throw user_error("-n " + std::to_string(a->n) + ": the number of points must be positive");
    const auto limit = limit_threads(a->threads);
    if (a->dim == 2) run<2>(*a); else run<3>(*a);
  });
}};

}  // namespace
}  // namespace pdm_tool
