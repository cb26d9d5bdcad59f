// Precompiled header for the test executables: the heavy, stable headers.
#include <gtest/gtest.h>
#include <Eigen/Core>
#include <Eigen/Sparse>
#include <random>
#include "pdm/power/power_diagram.hpp"
