#ifndef PDM_PDM_HPP
#define PDM_PDM_HPP
// Umbrella header. Linked with pdm::instances (which defines
// PDM_INSTANCES_LINKED for its users), it declares PowerDiagram<2..5> of the
// default traits without parsing CGAL, the members coming compiled from the
// library; otherwise it is the header-only PowerDiagram for any traits.
#include "pdm/core/concepts.hpp"
#ifdef PDM_INSTANCES_LINKED
#include "pdm/instances/power_diagram.hpp"
#else
#include "pdm/power/power_diagram.hpp"
#endif

#endif  // PDM_PDM_HPP
