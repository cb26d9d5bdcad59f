#ifndef PDM_EXAMPLES_PDM_SAMPLING_COMMON_HPP
#define PDM_EXAMPLES_PDM_SAMPLING_COMMON_HPP
// Progress reporting and densities shared by `pdm bluenoise`, `pdm stipple`
// and `pdm analyze`.
#include <chrono>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>

#include "common.hpp"
#include "density_option.hpp"
#include "pdm/sampling/blue_noise.hpp"

namespace pdm_tool {

/// Progress on stderr: one line per optimisation round.
inline std::function<void(const pdm::BlueNoiseProgress&)> progress_printer(bool quiet) {
  if (quiet) return {};
  return [](const pdm::BlueNoiseProgress& p) {
    std::cerr << "pdm: round " << p.round << ": " << p.position_steps << " position steps, gradient "
              << format_number_short(p.gradient) << ", capacity error " << format_number_short(p.capacity_error)
              << ", " << p.aliased << " aliased points, "
              << format_number_short(p.seconds) << " s elapsed\n";
  };
}

/// ramp[:P]: ρ = t^P with t the position along the first axis in [0, 1];
/// gaussian[:S]: ρ = exp(-|x - centre|² / (2 S²)), S relative to the domain size.
template <int D>
std::optional<std::function<double(const pdm::Vec<D>&)>> named_function(const std::string& spec,
                                                                        const pdm::Vec<D>& lo, const pdm::Vec<D>& hi) {
  auto parameter = [&](const std::string& name, double fallback) {
    if (spec.size() == name.size()) return fallback;
    try {
      std::size_t used = 0;
      const double v = std::stod(spec.substr(name.size() + 1), &used);
      if (used + name.size() + 1 != spec.size() || !std::isfinite(v)) throw std::invalid_argument("");
      return v;
    } catch (const std::exception&) {
      throw user_error("--density " + spec + ": expected " + name + " or " + name + ":NUMBER");
    }
  };
  if (spec == "ramp" || spec.rfind("ramp:", 0) == 0) {
    const double p = parameter("ramp", 2);
    if (!(p >= 0)) throw user_error("--density " + spec + ": the ramp exponent must be non-negative");
    return [=](const pdm::Vec<D>& x) { return std::pow((x[0] - lo[0]) / (hi[0] - lo[0]), p); };
  }
  if (spec == "gaussian" || spec.rfind("gaussian:", 0) == 0) {
    const double s = parameter("gaussian", 0.2);
    if (!(s > 0)) throw user_error("--density " + spec + ": the width must be positive");
    const pdm::Vec<D> c = (lo + hi) / 2;
    const double size = (hi - lo).maxCoeff();
    return [=](const pdm::Vec<D>& x) { return std::exp(-(x - c).squaredNorm() / (2 * s * s * size * size)); };
  }
  return std::nullopt;
}

/// `--density` names its own function (uniform, ramp, gaussian) rather than an image file.
inline bool is_named_density(const std::string& spec) {
  return spec == "uniform" || spec.rfind("ramp", 0) == 0 || spec.rfind("gaussian", 0) == 0;
}

/// Point values of the density `pdm bluenoise --density SPEC` samples on the
/// unit square (an image, dark is dense, stretched onto it).
inline std::function<double(const pdm::Vec<2>&)> unit_square_density(const std::string& spec) {
  const pdm::Vec<2> lo(0, 0), hi(1, 1);
  if (spec == "uniform") return [](const pdm::Vec<2>&) { return 1.0; };
  if (auto f = named_function<2>(spec, lo, hi)) return *f;
  auto image = std::make_shared<pdm::ImageDensity>(load_density_image(DensityArgs{spec, true, false}).placed(lo, hi));
  return [image](const pdm::Vec<2>& x) { return double(image->value(x)); };
}

template <int D>
void print_summary(std::size_t n, const pdm::BlueNoiseResult<D>& r) {
  std::cerr << "pdm: n " << n << ", rounds " << r.rounds << ", position steps " << r.position_steps
            << ", capacity Newton steps " << r.capacity.iterations << ", max relative capacity error "
            << format_number_short(r.max_relative_error) << ", time " << format_number_short(r.seconds) << " s\n";
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_SAMPLING_COMMON_HPP
