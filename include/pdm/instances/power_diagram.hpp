#ifndef PDM_INSTANCES_POWER_DIAGRAM_HPP
#define PDM_INSTANCES_POWER_DIAGRAM_HPP
// PowerDiagram<D> for D = 2..5 with the default traits, compiled in the
// library pdm::instances: the declaration only (no CGAL, no Boost.Geometry),
// with explicit instantiation declarations so that this translation unit
// compiles none of its members. Link pdm::instances; pdm/pdm.hpp includes
// this header when PDM_INSTANCES_LINKED is defined (the installed
// pdm::instances target defines it). Other traits, and member templates such
// as for_each_cell_simplex, need pdm/power/power_diagram.hpp.
#include "pdm/domain/box.hpp"
#include "pdm/domain/convex_polytope.hpp"
#include "pdm/domain/periodic_box.hpp"
#include "pdm/power/power_diagram_decl.hpp"

namespace pdm {
extern template class PowerDiagram<2>;
extern template class PowerDiagram<3>;
extern template class PowerDiagram<4>;
extern template class PowerDiagram<5>;
}  // namespace pdm

#endif  // PDM_INSTANCES_POWER_DIAGRAM_HPP
