// Writes the procedural masonry shapes of thesis 7.4 (Figs. 7.4, 7.9) as
// meshes, with their free boundary vertices (one index a line) for
// `pdm masonry MESH --free NAME_free.txt`:
//   example_masonry_shapes OUT_DIR [RINGS]
#include <filesystem>
#include <fstream>
#include <iostream>

#include "pdm/io/mesh_io.hpp"
#include "pdm/masonry/shapes.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " OUT_DIR [RINGS]\n";
    return 1;
  }
  const std::filesystem::path dir(argv[1]);
  const int rings = argc > 2 ? std::atoi(argv[2]) : 12;
  std::filesystem::create_directories(dir);
  using namespace pdm::masonry;
  for (const Shape& s : {paraboloid_dome(rings), hemisphere(rings), barrel_vault(2 * rings), barrel_vault(2 * rings, 2, 1, 0.4),
                         groin_vault(2 * rings), dome_with_oculus(rings), dome_with_doors(rings), free_form_with_holes(rings)}) {
    pdm::write_surface_mesh((dir / (s.name + ".off")).string(), s.positions, s.faces);
    std::ofstream free(dir / (s.name + "_free.txt"));
    for (std::size_t i = 0; i < s.roles.size(); ++i)
      if (s.roles[i] == Role::free) free << i << '\n';
    std::cout << s.name << ": " << s.positions.size() << " vertices\n";
  }
  return 0;
}
