// pdm wellcentered MESH [--iterations K] -o OUT.off|.obj|.ply [--weights W]
//
// Well-centered mesh (thesis 6.5.1): minimizes S_b (6.18a) over the vertex
// positions, kept on MESH's surface, and the weights (Poisson solve 6.19),
// so that the dual vertices c_ijk move to the barycenters, in rounds of edge
// flips and L-BFGS (well_centered_mesh). Writes the mesh (on MESH's vertices,
// its connectivity after the flips), the weights with --weights, and reports on stderr the
// share of dual vertices inside their triangles (circumcentric, optimal
// weights alone, positions and weights), the smallest angle, the distance to
// the input surface and the solver's summary.
#include "meshing_tool.hpp"

namespace {

double inside_share(const pdm::SurfaceMesh<>& m, const std::vector<double>& w) {
  return pdm::meshing::share_of_dual_vertices_inside(pdm::WeightedTriangulation<>(m, w));
}

void run(const pdm_tool::MeshingArgs& a) {
  const auto r = pdm_tool::run_meshing(a, pdm::meshing::DualTarget::barycenter);
  pdm_tool::write_per_vertex(a.per_vertex, r.result.weights, "weights (6.19) of " + a.out);
  pdm::meshing::DualEnergy input_energy(r.input, pdm::meshing::DualTarget::barycenter);
  std::vector<double> input_x;
  for (const auto& p : r.input.positions()) input_x.insert(input_x.end(), {p[0], p[1], p[2]});
  const auto weights_only = input_energy.optimal_weights(input_x);
  auto percent = [](double s) { return pdm_tool::format_number_short(100 * s) + "%"; };
  std::cerr << "pdm: dual vertices inside their triangle: circumcentric "
            << percent(inside_share(r.input, std::vector<double>(r.input.num_vertices(), 0.0)))
            << ", optimal weights at the input positions " << percent(inside_share(r.input, weights_only))
            << ", after " << percent(inside_share(r.output, r.result.weights)) << "\n";
  pdm_tool::report_run("S_b", r);
}

const pdm_tool::Command reg{"wellcentered", [](CLI::App& app) {
  auto* sub = app.add_subcommand("wellcentered", "well-centered mesh on the same surface (thesis 6.5.1, S_b 6.18a)");
  auto a = pdm_tool::add_meshing_options(sub, "--weights", "write the weights");
  sub->callback([a] { run(*a); });
}};

}  // namespace
