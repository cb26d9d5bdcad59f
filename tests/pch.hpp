// Precompiled header for the test executables: the heavy, stable headers, and
// pdm/instances.hpp so that no test recompiles PowerDiagram<2..5> or the
// solvers (they are compiled once, in pdm_instances).
#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Sparse>
#include <random>
#include "pdm/instances.hpp"
