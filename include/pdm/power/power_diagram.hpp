#ifndef PDM_POWER_POWER_DIAGRAM_HPP
#define PDM_POWER_POWER_DIAGRAM_HPP
// PowerDiagram<D, Traits>, header-only: the declaration
// (power_diagram_decl.hpp, which describes the construction) and the
// members that build and measure the diagram (power_diagram_impl.hpp), in
// components of power/detail/: the ghost set (ghost_set.hpp), the extended
// triangulation, the ghosts that clip to a convex domain or cover a periodic
// box (ghost_clipping.hpp), the 2D repair (planar_repair.hpp) and the
// measure pass (measure_pass.hpp).
// A translation unit that links pdm::instances may include
// pdm/instances/power_diagram.hpp instead, which parses no CGAL.
#include "pdm/power/power_diagram_decl.hpp"
#include "pdm/power/power_diagram_impl.hpp"

#endif  // PDM_POWER_POWER_DIAGRAM_HPP
