#ifndef PDM_EXAMPLES_PDM_VERTEX_WEIGHTS_HPP
#define PDM_EXAMPLES_PDM_VERTEX_WEIGHTS_HPP
// --weights of the mesh subcommands (dec, metric): a text file with one
// weight per vertex or a PLY file with a vertex property 'weight'; without
// it, the mesh's own 'weight' property if it is a PLY file, else zeros.
#include <cctype>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pdm/io/mesh_io.hpp"

namespace pdm_tool {

inline std::vector<double> load_vertex_weights(const std::string& mesh_path, const std::string& weights_path,
                                               pdm::Index n) {
  auto is_ply = [](const std::string& p) {
    std::string e = std::filesystem::path(p).extension().string();
    for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e == ".ply";
  };
  if (!weights_path.empty()) {
    if (is_ply(weights_path)) {
      auto w = pdm::read_ply_vertex_property(weights_path, "weight");
      if (!w) throw user_error("--weights " + weights_path + ": the PLY file has no vertex property 'weight'");
      if (pdm::Index(w->size()) != n)
        throw user_error("--weights " + weights_path + ": " + std::to_string(w->size()) + " weights for " +
                         std::to_string(n) + " vertices");
      return *w;
    }
    return pdm::read_weights(weights_path, n);
  }
  if (is_ply(mesh_path))
    if (auto w = pdm::read_ply_vertex_property(mesh_path, "weight")) return *w;
  return std::vector<double>(n, 0.0);
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_VERTEX_WEIGHTS_HPP
