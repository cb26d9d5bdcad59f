// Part of app_instances: linked with pdm::instances, pdm/pdm.hpp declares
// PowerDiagram<D> without parsing CGAL or Boost.Geometry (the compile-time
// firewall of power/power_diagram_decl.hpp).
#include <pdm/pdm.hpp>

#if defined(CGAL_VERSION_NR) || defined(BOOST_GEOMETRY_HPP)
#error "pdm/pdm.hpp parsed CGAL or Boost.Geometry although pdm::instances is linked"
#endif
#ifndef PDM_INSTANCES_LINKED
#error "pdm::instances does not define PDM_INSTANCES_LINKED"
#endif
