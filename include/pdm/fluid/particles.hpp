#ifndef PDM_FLUID_PARTICLES_HPP
#define PDM_FLUID_PARTICLES_HPP
// Power particles (4.3.1): per particle a site q_i and weight w_i of the power
// diagram that partitions Ω, a target volume V̄_i, a mass m_i = ρ_i V̄_i, a
// velocity, a pressure, a temperature, a phase and whether it is compressible.
// And their initialization (4.4.1, 4.4.7):
//
//   centroidal_particles  a centroidal power diagram of uniform volume |Ω|/n,
//                         5-10 alternations of Lloyd and capacity steps
//                         (solvers/centroidal.hpp)
//   sampled_particles     importance sampling of a sampling density (blue
//                         noise, sampling/blue_noise.hpp): V̄_i = the cell
//                         volumes of the sampling, m_i = ρ_i V̄_i
//   particles_at          given positions (and volumes, or |Ω|/n each)
//
// Fields (velocity, density, temperature, phase, compressibility) are given as
// functions of the position; an empty function gives the default (0, 1, 0, 0,
// incompressible).
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pdm/core/types.hpp"
#include "pdm/domain/any_domain.hpp"

namespace pdm {

template <int D>
struct FluidParticles {
  PointList<D> position;               ///< q_i (sites)
  std::vector<double> weight;          ///< w_i (power weights; the capacity solve keeps them)
  PointList<D> velocity;               ///< v_i
  std::vector<double> target_volume;   ///< V̄_i (Σ V̄ = |Ω|, 2.12)
  std::vector<double> mass;            ///< m_i = ρ_i V̄_i (fixed)
  std::vector<double> density;         ///< ρ_i = m_i / V̄_i
  std::vector<double> rest_density;    ///< ρ̄_i, the initial density (state equation 4.2)
  std::vector<double> pressure;        ///< p_i of the last step (warm start of the next)
  std::vector<double> temperature;     ///< T_i (4.4.6)
  std::vector<int> phase;              ///< fluid index (multiphase, 4.4.3)
  std::vector<char> compressible;      ///< 1: pressure from the state equation (4.2), V̄ follows D v (4.3)
  std::vector<char> dirichlet;         ///< 1: pressure prescribed 0 in the projection (free surface); empty: none

  Index size() const { return Index(position.size()); }
};

/// Initial fields as functions of the position (empty: the default).
template <int D>
struct FluidFields {
  std::function<Vec<D>(const Vec<D>&)> velocity;     ///< default 0
  std::function<double(const Vec<D>&)> density;      ///< default 1
  std::function<double(const Vec<D>&)> temperature;  ///< default 0
  std::function<int(const Vec<D>&)> phase;           ///< default 0
  std::function<bool(const Vec<D>&)> compressible;   ///< default false
};

struct FluidInitOptions {
  std::uint64_t seed = 1;
  int alternations = 8;               ///< Lloyd + capacity alternations (thesis 4.4.1: 5-10)
  double capacity_tolerance = 1e-10;  ///< of the final capacity solve of the initial state
};

/// Particles at the given positions with target volumes `volumes` (empty:
/// |Ω|/n each), weights `weights` (empty: 0; the solver's constructor solves
/// for the capacities anyway) and the fields evaluated there. Throws
/// invalid_input naming the particle for a non-finite field value, a
/// non-positive density or volume, or sizes that do not match.
template <int D>
FluidParticles<D> particles_at(const AnyDomain<D>& domain, PointList<D> positions, const FluidFields<D>& fields,
                               std::vector<double> volumes = {}, std::vector<double> weights = {});

/// n particles forming a centroidal power diagram of uniform volume |Ω|/n
/// (random start, then `alternations` Lloyd steps each followed by a capacity
/// solve), with the fields evaluated at the sites.
template <int D>
FluidParticles<D> centroidal_particles(const AnyDomain<D>& domain, Index n, const FluidFields<D>& fields,
                                       const FluidInitOptions& options = {});

/// n particles importance-sampled from `sampling_density` (a function of the
/// position, positive on Ω) by blue noise (Algorithm 1): denser particles
/// where it is larger; V̄_i = the volume of cell i of the sampling, m_i = ρ_i V̄_i
/// (4.4.7).
template <int D>
FluidParticles<D> sampled_particles(const AnyDomain<D>& domain, Index n,
                                    const std::function<double(const Vec<D>&)>& sampling_density,
                                    const FluidFields<D>& fields, const FluidInitOptions& options = {});

}  // namespace pdm

#include "pdm/fluid/detail/initialization.hpp"

#endif  // PDM_FLUID_PARTICLES_HPP
