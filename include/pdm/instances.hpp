#ifndef PDM_INSTANCES_HPP
#define PDM_INSTANCES_HPP
// Explicit instantiation declarations of pdm's CGAL- and solver-heavy
// templates for the default traits and D = 2..5. A translation unit that
// includes this header does not compile them again; one translation unit per D
// must define them:
//
//     #define PDM_INSTANTIATING          // instances.cpp, once per D:
//     #include "pdm/instances.hpp"
//     PDM_INSTANCES(, 2)                 // definitions for D = 2
//
// The library pdm::instances (examples/instances/instances.cpp, installed
// with pdm) holds these definitions; pdm's tests, tools and benchmarks link
// it. A translation unit that only needs PowerDiagram<D> includes the lighter
// pdm/instances/power_diagram.hpp (no CGAL) instead. Header-only use needs
// none of this.
#include <span>

#include "pdm/density/image.hpp"
#include "pdm/density/uniform.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/blue_noise.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/centroidal.hpp"

/// `KEYWORD template ...;` for every instance of dimension D (KEYWORD: extern or nothing).
#define PDM_INSTANCES(KEYWORD, D)                                                                             \
  namespace pdm {                                                                                             \
  KEYWORD template class RegularTriangulation<D>;                                                             \
  KEYWORD template class PowerDiagram<D>;                                                                     \
  KEYWORD template CapacityResult solve_capacities(PowerDiagram<D>&, std::span<const double>, const Uniform&, \
                                                   const CapacityOptions&);                                   \
  KEYWORD template CapacityResult solve_capacities(PowerDiagram<D>&, std::span<const double>, const Uniform&, \
                                                   const CapacityOptions&, CapacityState<D>&);                \
  KEYWORD template CentroidalResult centroidal(PowerDiagram<D>&, const Uniform&, const CentroidalOptions&);   \
  KEYWORD template CentroidalResult centroidal(PowerDiagram<D>&, const Uniform&, const CentroidalOptions&,    \
                                               CapacityState<D>&);                                            \
  KEYWORD template BlueNoiseResult<D> blue_noise(PowerDiagram<D>&, const Uniform&, const BlueNoiseOptions&);  \
  }

/// The image density exists in 2D only.
#define PDM_IMAGE_INSTANCES(KEYWORD)                                                                       \
  namespace pdm {                                                                                          \
  KEYWORD template CapacityResult solve_capacities(PowerDiagram<2>&, std::span<const double>,              \
                                                   const ImageDensity&, const CapacityOptions&);           \
  KEYWORD template CapacityResult solve_capacities(PowerDiagram<2>&, std::span<const double>,              \
                                                   const ImageDensity&, const CapacityOptions&,            \
                                                   CapacityState<2>&);                                     \
  KEYWORD template CentroidalResult centroidal(PowerDiagram<2>&, const ImageDensity&,                      \
                                               const CentroidalOptions&);                                  \
  KEYWORD template CentroidalResult centroidal(PowerDiagram<2>&, const ImageDensity&,                      \
                                               const CentroidalOptions&, CapacityState<2>&);               \
  KEYWORD template BlueNoiseResult<2> blue_noise(PowerDiagram<2>&, const ImageDensity&,                    \
                                                 const BlueNoiseOptions&);                                 \
  }

#ifndef PDM_INSTANTIATING
PDM_INSTANCES(extern, 2)
PDM_INSTANCES(extern, 3)
PDM_INSTANCES(extern, 4)
PDM_INSTANCES(extern, 5)
PDM_IMAGE_INSTANCES(extern)
#endif

#endif  // PDM_INSTANCES_HPP
