#ifndef PDM_EXAMPLES_PDM_SAMPLING_COMMON_HPP
#define PDM_EXAMPLES_PDM_SAMPLING_COMMON_HPP
// Progress reporting and densities shared by `pdm bluenoise` and `pdm stipple`.
#include <chrono>
#include <iostream>

#include "common.hpp"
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

template <int D>
void print_summary(std::size_t n, const pdm::BlueNoiseResult<D>& r) {
  std::cerr << "pdm: n " << n << ", rounds " << r.rounds << ", position steps " << r.position_steps
            << ", capacity Newton steps " << r.capacity.iterations << ", max relative capacity error "
            << format_number_short(r.max_relative_error) << ", time " << format_number_short(r.seconds) << " s\n";
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_SAMPLING_COMMON_HPP
