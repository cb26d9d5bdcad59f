// Compiles the instances declared in pdm/instances.hpp for one dimension,
// PDM_DIMENSION (2..5, set by CMake), so that the other translation units of
// pdm's tests, tools and benchmarks do not. CMake builds the four into the
// library pdm::instances, installed with pdm for users' projects.
#define PDM_INSTANTIATING
#include "pdm/instances.hpp"

#ifndef PDM_DIMENSION
#error "PDM_DIMENSION must be set (2..5)"
#endif

PDM_INSTANCES(, PDM_DIMENSION)
#if PDM_DIMENSION == 2
PDM_IMAGE_INSTANCES()
#endif
