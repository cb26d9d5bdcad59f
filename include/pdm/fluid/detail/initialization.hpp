#ifndef PDM_FLUID_DETAIL_INITIALIZATION_HPP
#define PDM_FLUID_DETAIL_INITIALIZATION_HPP
// Initial power particles (4.4.1, 4.4.7); see fluid/particles.hpp.
#include "pdm/density/function.hpp"
#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/blue_noise.hpp"
#include "pdm/sampling/initial_points.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/centroidal.hpp"

namespace pdm {

namespace detail {
inline void check_field(double value, Index i, const char* name, bool positive) {
  if (!std::isfinite(value) || (positive && !(value > 0)))
    throw invalid_input("fluid particles: the " + std::string(name) + " of particle " + std::to_string(i) + " is " +
                        std::to_string(value) + (positive ? " (must be positive and finite)" : " (must be finite)"));
}
template <int D>
double domain_volume(const AnyDomain<D>& domain) {
  return std::visit([](const auto& d) { return double(d.volume()); }, domain);
}
/// The sites and weights of pd (and its cell volumes, when asked) numbered
/// along pd.spatial_order(), a Morton curve: particles close in space are then
/// close in memory, which the sparse operators and the pressure solve of every
/// step need for cache locality.
template <int D>
struct SpatiallyOrdered {
  PointList<D> sites;
  std::vector<double> weights, volumes;
};
template <int D>
SpatiallyOrdered<D> spatially_ordered(const PowerDiagram<D>& pd, bool with_volumes) {
  SpatiallyOrdered<D> out;
  for (const Index i : pd.spatial_order()) {
    out.sites.push_back(pd.site(i)), out.weights.push_back(pd.weight(i));
    if (with_volumes) out.volumes.push_back(pd.volume(i));
  }
  return out;
}
}  // namespace detail

template <int D>
FluidParticles<D> particles_at(const AnyDomain<D>& domain, PointList<D> positions, const FluidFields<D>& fields,
                               std::vector<double> volumes, std::vector<double> weights) {
  const Index n = Index(positions.size());
  if (n < 1) throw invalid_input("fluid particles: no particles");
  if (volumes.empty()) volumes.assign(n, detail::domain_volume<D>(domain) / double(n));
  if (weights.empty()) weights.assign(n, 0.0);
  if (Index(volumes.size()) != n || Index(weights.size()) != n)
    throw invalid_input("fluid particles: " + std::to_string(volumes.size()) + " volumes and " +
                        std::to_string(weights.size()) + " weights for " + std::to_string(n) + " particles");
  FluidParticles<D> p;
  p.velocity.resize(n);
  p.mass.resize(n), p.density.resize(n), p.temperature.resize(n), p.phase.resize(n), p.compressible.resize(n);
  for (Index i = 0; i < n; ++i) {
    const Vec<D>& x = positions[i];
    if (!is_finite(x)) throw invalid_input("fluid particles: particle " + std::to_string(i) + " has a non-finite position");
    p.velocity[i] = fields.velocity ? fields.velocity(x) : Vec<D>::Zero();
    for (int k = 0; k < D; ++k) detail::check_field(p.velocity[i][k], i, "velocity", false);
    p.density[i] = fields.density ? fields.density(x) : 1.0;
    detail::check_field(p.density[i], i, "density", true);
    detail::check_field(volumes[i], i, "volume", true);
    detail::check_field(weights[i], i, "weight", false);
    p.temperature[i] = fields.temperature ? fields.temperature(x) : 0.0;
    detail::check_field(p.temperature[i], i, "temperature", false);
    p.phase[i] = fields.phase ? fields.phase(x) : 0;
    p.compressible[i] = fields.compressible ? char(fields.compressible(x)) : char(0);
    p.mass[i] = p.density[i] * volumes[i];  // m_i = ρ_i V̄_i
  }
  p.position = std::move(positions);
  p.target_volume = std::move(volumes);
  p.weight = std::move(weights);
  p.rest_density = p.density;
  p.pressure.assign(n, 0.0);
  return p;
}

/// Random sites, then `alternations` Lloyd steps each followed by a capacity
/// solve to |Ω|/n (Algorithm 1's loop without regularity breaking; thesis
/// 4.4.1: 5-10 alternations), and a final tight capacity solve. The particles
/// come in the diagram's spatial order (detail::spatially_ordered).
template <int D>
FluidParticles<D> centroidal_particles(const AnyDomain<D>& domain, Index n, const FluidFields<D>& fields,
                                       const FluidInitOptions& options) {
  if (n < 1) throw invalid_input("centroidal_particles: the number of particles must be positive, got " + std::to_string(n));
  PowerDiagram<D> pd(domain, initial_points<D>(domain, Uniform{}, n, options.seed));
  CentroidalOptions co;
  co.method = CentroidalMethod::lloyd;
  co.enforce_capacities = true;
  co.max_iterations = options.alternations;
  co.gradient_tolerance = 0;  // all the alternations
  co.capacity.tolerance = 1e-3;
  CapacityState<D> state;
  centroidal(pd, Uniform{}, co, state);
  CapacityOptions tight;
  tight.tolerance = options.capacity_tolerance;
  solve_equal_capacities(pd, Uniform{}, tight);
  auto ordered = detail::spatially_ordered<D>(pd, false);
  return particles_at<D>(domain, std::move(ordered.sites), fields, {}, std::move(ordered.weights));
}

/// Blue noise of the sampling density (Algorithm 1); V̄_i the cell volumes of
/// the sampling, so that m_i = ρ_i V̄_i follows it (4.4.7); in spatial order.
template <int D>
FluidParticles<D> sampled_particles(const AnyDomain<D>& domain, Index n,
                                    const std::function<double(const Vec<D>&)>& sampling_density,
                                    const FluidFields<D>& fields, const FluidInitOptions& options) {
  if (n < 1) throw invalid_input("sampled_particles: the number of particles must be positive, got " + std::to_string(n));
  if (!sampling_density) throw invalid_input("sampled_particles: no sampling density");
  const auto rho = function_density<D>(sampling_density);
  PowerDiagram<D> pd(domain, initial_points<D>(domain, rho, n, options.seed));
  BlueNoiseOptions bo;
  bo.seed = options.seed;
  bo.max_iterations = std::max(options.alternations, 1);
  bo.max_restarts = 0;
  // V̄_i are the sampled cells' own volumes (below), so the masses follow the
  // sampling whatever its capacity error; a quadrature density (steep ones in
  // 3D) does not let that error fall much below 1e-9.
  bo.final_tolerance = 1e-6;
  blue_noise(pd, rho, bo);
  auto ordered = detail::spatially_ordered<D>(pd, true);
  return particles_at<D>(domain, std::move(ordered.sites), fields, std::move(ordered.volumes),
                         std::move(ordered.weights));
}

}  // namespace pdm

#endif  // PDM_FLUID_DETAIL_INITIALIZATION_HPP
