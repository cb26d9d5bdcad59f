#ifndef PDM_PDM_HPP
#define PDM_PDM_HPP
// Umbrella header.
#include "pdm/core/concepts.hpp"
#include "pdm/power/power_diagram.hpp"

#endif  // PDM_PDM_HPP
