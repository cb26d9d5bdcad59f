#pragma once
// Umbrella header.
#include "pdm/core/concepts.hpp"
#include "pdm/power/power_diagram.hpp"
