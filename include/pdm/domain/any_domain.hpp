#ifndef PDM_DOMAIN_ANY_DOMAIN_HPP
#define PDM_DOMAIN_ANY_DOMAIN_HPP
// The domains a PowerDiagram<D> can be clipped to, chosen at run time.
#include "pdm/domain/any_domain_fwd.hpp"
#include "pdm/domain/polygon2.hpp"

#endif  // PDM_DOMAIN_ANY_DOMAIN_HPP
