#ifndef PDM_EXAMPLES_PDM_MESHING_TOOL_HPP
#define PDM_EXAMPLES_PDM_MESHING_TOOL_HPP
// Shared by `pdm wellcentered` and `pdm incircle` (thesis 6.5): options,
// the optimization run, the output files and the report lines on stderr.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "pdm/io/mesh_io.hpp"
#include "pdm/meshing/dual_mesh.hpp"
#include "pdm/meshing/quality.hpp"

namespace pdm_tool {

struct MeshingArgs {
  std::string mesh, out, per_vertex;  ///< per_vertex: --weights or --radii
  int iterations = 200;
};

/// MESH, --iterations K, -o OUT and the per-vertex output option `name`.
inline std::shared_ptr<MeshingArgs> add_meshing_options(CLI::App* sub, const std::string& name, const std::string& what) {
  auto a = std::make_shared<MeshingArgs>();
  sub->add_option("MESH", a->mesh, "triangle mesh (.off, .obj, .ply, .stl): the surface to stay on")->required();
  sub->add_option("--iterations", a->iterations, "L-BFGS iterations at most (default 200)");
  sub->add_option("-o,--out", a->out, "optimized mesh (.off, .obj or .ply)")->required();
  sub->add_option(name, a->per_vertex, what + ": one number per vertex, in MESH's vertex order");
  return a;
}

inline void check_mesh_output(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (e != ".off" && e != ".obj" && e != ".ply")
    throw user_error("-o " + path + ": unsupported mesh format '" + e + "' (use .off, .obj or .ply)");
}

struct MeshingRun {
  pdm::SurfaceMesh<> input, output;
  pdm::meshing::DualMeshResult result;
};

/// Reads MESH (its errors name the element), optimizes, writes OUT.
inline MeshingRun run_meshing(const MeshingArgs& a, pdm::meshing::DualTarget target) {
  if (a.iterations < 0) throw user_error("--iterations " + std::to_string(a.iterations) + ": must be >= 0");
  check_mesh_output(a.out);
  MeshingRun r{pdm::read_surface_mesh(a.mesh), {}, {}};
  pdm::meshing::DualMeshOptions o;
  o.max_iterations = a.iterations;
  r.result = target == pdm::meshing::DualTarget::barycenter ? pdm::meshing::well_centered_mesh(r.input, o)
                                                             : pdm::meshing::optimize_dual_mesh(r.input, target, o);
  r.output = pdm::SurfaceMesh<>(r.result.positions, r.result.faces);
  pdm::write_surface_mesh(a.out, r.output);
  return r;
}

inline void write_per_vertex(const std::string& path, const std::vector<double>& values, const std::string& header) {
  if (path.empty()) return;
  std::ofstream out(path);
  if (!out) throw pdm::io_error("cannot write '" + path + "'");
  out << "# " << header << '\n';
  for (double v : values) out << format_number(v) << '\n';
  if (!out) throw pdm::io_error("cannot write '" + path + "'");
}

inline void report_run(const std::string& energy_name, const MeshingRun& r) {
  const auto& s = r.result;
  const pdm::meshing::SurfaceConstraint surface(r.input);
  const auto d = pdm::meshing::surface_distance(r.output, surface);
  std::cerr << "pdm: " << r.input.num_vertices() << " vertices, " << r.input.num_faces() << " faces\n"
            << "pdm: smallest angle " << format_number_short(pdm::meshing::smallest_angle_degrees(r.input)) << " -> "
            << format_number_short(pdm::meshing::smallest_angle_degrees(r.output)) << " degrees\n"
            << "pdm: distance to the input surface over its bbox diagonal: vertices max "
            << format_number_short(d.max_vertex) << ", mean " << format_number_short(d.mean_vertex)
            << "; face centroids max " << format_number_short(d.max_centroid) << ", mean "
            << format_number_short(d.mean_centroid) << "\n"
            << "pdm: L-BFGS " << s.iterations << " iterations, " << s.evaluations << " Poisson solves (6.19), "
            << energy_name << " " << format_number_short(s.initial_energy) << " -> "
            << format_number_short(s.final_energy) << ", " << format_number_short(s.seconds) << " s"
            << (s.converged ? "" : " (not converged)") << ": " << s.message << "\n";
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_MESHING_TOOL_HPP
