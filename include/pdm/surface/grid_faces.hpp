#ifndef PDM_SURFACE_GRID_FACES_HPP
#define PDM_SURFACE_GRID_FACES_HPP
// The triangles of a structured grid of quads, for generated test and
// benchmark meshes (planar grids, tori).
#include <array>
#include <vector>

#include "pdm/core/types.hpp"

namespace pdm {

/// Appends the quads (i, j)-(i+1, j+1), 0 <= i < nx, 0 <= j < ny, of vertices
/// id(i, j), each split into two counter-clockwise triangles along
/// alternating diagonals.
template <class Id>
void split_grid_quads(std::vector<std::array<Index, 3>>& faces, int nx, int ny, Id&& id) {
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Index a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2 == 0) {
        faces.push_back({a, b, c});
        faces.push_back({a, c, d});
      } else {
        faces.push_back({a, b, d});
        faces.push_back({b, c, d});
      }
    }
}

}  // namespace pdm

#endif  // PDM_SURFACE_GRID_FACES_HPP
