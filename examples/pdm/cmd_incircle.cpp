// pdm incircle MESH [--iterations K] -o OUT.off|.obj|.ply [--radii R]
//
// Incircle and sphere packing (thesis 6.5.2): minimizes S_i (6.20) over the
// vertex positions, kept on MESH's surface, and the weights (6.19), so that
// the dual vertices move to the incenters and the incircles of neighbouring
// triangles touch their common edge at the same point. Writes the mesh, the
// induced sphere packing with --radii (r_i with l_ij = r_i + r_j), and
// reports on stderr the tangency residual over the interior edges (distance
// between the two touch points over the edge length) before and after.
#include "meshing_tool.hpp"

namespace {

struct Residuals {
  double max = 0, mean = 0;
};
Residuals residuals(const pdm::SurfaceMesh<>& m) {
  Residuals r;
  const auto all = pdm::meshing::tangency_residuals(m);
  for (const auto& e : all) r.max = std::max(r.max, e.residual), r.mean += e.residual;
  if (!all.empty()) r.mean /= double(all.size());
  return r;
}

void run(const pdm_tool::MeshingArgs& a) {
  const auto r = pdm_tool::run_meshing(a, pdm::meshing::DualTarget::incenter);
  pdm_tool::write_per_vertex(a.per_vertex, pdm::meshing::sphere_radii(r.output), "sphere radii of " + a.out);
  const Residuals before = residuals(r.input), after = residuals(r.output);
  std::cerr << "pdm: tangency residual over the interior edges: max " << pdm_tool::format_number_short(before.max)
            << " -> " << pdm_tool::format_number_short(after.max) << ", mean "
            << pdm_tool::format_number_short(before.mean) << " -> " << pdm_tool::format_number_short(after.mean)
            << "\n";
  pdm_tool::report_run("S_i", r);
}

const pdm_tool::Command reg{"incircle", [](CLI::App& app) {
  auto* sub = app.add_subcommand("incircle", "incircle and sphere packing on the same surface (thesis 6.5.2, S_i 6.20)");
  auto a = pdm_tool::add_meshing_options(sub, "--radii", "write the sphere radii");
  sub->callback([a] { run(*a); });
}};

}  // namespace
