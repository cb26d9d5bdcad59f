#ifndef PDM_FLUID_FLUID_HPP
#define PDM_FLUID_FLUID_HPP
// Power-particle fluids (Chapter 4): particles, their initialization, and
// FluidSolver<D> whose step(dt) is Algorithm 2.
#include "pdm/fluid/fluid_solver.hpp"
#include "pdm/fluid/particles.hpp"
#endif  // PDM_FLUID_FLUID_HPP
