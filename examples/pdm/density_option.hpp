#ifndef PDM_EXAMPLES_PDM_DENSITY_OPTION_HPP
#define PDM_EXAMPLES_PDM_DENSITY_OPTION_HPP
// `--density uniform|IMAGE`, `--invert`, `--fit-image` and the domain they
// imply, shared by `pdm capacity` and `pdm cpd`.
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "pdm/density/image_io.hpp"
#include "pdm/io/text.hpp"

namespace pdm_tool {

struct DensityArgs {
  std::string density = "uniform";
  bool invert = false;
  bool fit = false;
};

inline void add_density_options(CLI::App& sub, DensityArgs& d) {
  sub.add_option("--density", d.density,
                 "uniform, or an image file (PNG, JPEG, PGM/PPM...; 2D only): its luminance, pixel (0,0) top-left, "
                 "on [0,width]x[0,height] with y up")
      ->capture_default_str();
  sub.add_flag("--invert", d.invert, "image density 1 - luminance (dark is dense)");
  sub.add_flag("--fit-image", d.fit, "stretch the image onto the bounding box of --domain");
}

inline bool is_image(const DensityArgs& d) { return d.density != "uniform"; }

/// The image density, placed by --fit-image on the domain's bounding box.
inline pdm::ImageDensity load_density_image(const DensityArgs& d) {
  pdm::ImageLoadOptions o;
  o.invert = d.invert;
  return pdm::load_image_density(d.density, o);
}

/// The domain: --domain if given; else the image rectangle; else an error.
template <int D>
pdm::AnyDomain<D> domain_for(const std::string& spec, const std::optional<pdm::ImageDensity>& image) {
  if (!spec.empty()) return make_domain<D>(parse_domain_spec(spec));
  if constexpr (D == 2)
    if (image) return image->rectangle();
  throw user_error("--domain is required (it defaults to the image rectangle only with an image --density)");
}

/// Calls f(domain, density) for the --density choice: pdm::Uniform in any D, or
/// in 2D an ImageDensity (on --domain, by default the image rectangle; with
/// --fit-image stretched onto the domain's bounding box).
template <int D, class F>
void with_domain_and_density(const DensityArgs& d, const std::string& domain_spec, F&& f) {
  if (!is_image(d)) {
    f(domain_for<D>(domain_spec, std::nullopt), pdm::Uniform{});
    return;
  }
  if constexpr (D == 2) {
    std::optional<pdm::ImageDensity> image = load_density_image(d);
    const auto domain = domain_for<2>(domain_spec, image);
    if (d.fit) {
      const auto box = std::visit([](const auto& b) { return std::pair(pdm::Vec<2>(b.lower()), pdm::Vec<2>(b.upper())); }, domain);
      image = image->placed(box.first, box.second);
    }
    f(domain, *image);
  } else {
    throw user_error("--density IMAGE needs --dim 2");
  }
}

/// Positive numbers, one per line (blank lines and # comments skipped).
inline std::vector<double> read_targets(const std::string& path, std::size_t n) {
  std::ifstream in(path);
  if (!in) throw user_error("cannot read targets " + path);
  std::vector<double> t;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (pdm::io::is_blank_or_comment(line)) continue;
    const auto fields = pdm::io::split_whitespace(line);
    double x = 0;
    if (fields.size() != 1 || !pdm::io::parse_double(fields[0], x))
      throw user_error(path + " line " + std::to_string(number) + ": expected one number, got '" + line + "'");
    if (!std::isfinite(x) || !(x > 0))
      throw user_error(path + " line " + std::to_string(number) + ": target " + line + " is not positive");
    t.push_back(x);
  }
  if (t.size() != n)
    throw user_error(path + ": " + std::to_string(t.size()) + " targets for " + std::to_string(n) + " sites");
  return t;
}

/// Rows `x_1 .. x_D w volume` in input order.
template <class Complex, class Measures>
void write_sites_weights_volumes(const std::string& output, const Complex& c, const Measures& m) {
  OutputFile out(output);
  RowWriter row(out.stream());
  for (pdm::Index i = 0; i < c.size(); ++i) {
    row << c.site(i) << c.weight(i) << m.mass[i];
    row.end_row();
  }
  out.close();
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_DENSITY_OPTION_HPP
