// pdm cmc PLAN_MESH --load FILE|uniform --curvature H -o OUT.off|.obj|.ply
//
// An isotropic constant-mean-curvature self-supporting surface (thesis 7.5):
// stress-induced cells V^σ_i = m_i / H by the capacity solver, then heights
// from the balance equations (7.9) with the boundary anchored at z = 0.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "masonry_common.hpp"
#include "pdm/masonry/cmc.hpp"
#include "pdm/masonry/loads.hpp"

namespace pdm_tool {
namespace {

struct CmcArgs {
  std::string mesh, load, output;
  double curvature = 0;
};

void run(const CmcArgs& a) {
  require_mesh_extension(a.output, "-o");
  const pdm::TriangleSoup soup = read_mesh_for_masonry(a.mesh);
  const pdm::masonry::Plan plan = make_plan(a.mesh, soup);
  const std::vector<double> density =
      a.load == "uniform" ? std::vector<double>(plan.size(), 1.0) : pdm::read_weights(a.load, plan.size());
  const auto loads = pdm::masonry::plan_density_loads(plan, density);
  for (pdm::Index i = 0; i < plan.size(); ++i)
    if (!(loads[i] > 0))
      throw user_error("--load: vertex " + std::to_string(i) + " has no positive load (its load density is " +
                       format_number_short(density[i]) + " and its circumcentric cell has area " +
                       format_number_short(loads[i] / std::max(density[i], 1e-300)) + ")");
  const auto r = pdm::masonry::cmc_surface(plan, loads, a.curvature);
  pdm::PointList<3> out = soup.positions;
  for (pdm::Index i = 0; i < plan.size(); ++i) out[i] = plan.mesh().position(i), out[i][2] = r.heights[i];
  pdm::write_surface_mesh(a.output, out, plan.mesh().faces());
  std::cerr << "cmc: " << r.capacity.iterations << " Newton iterations, max relative cell error "
            << format_number_short(r.capacity.max_relative_error) << ", dual scale " << format_number_short(r.scale)
            << ", min star " << format_number_short(r.min_star) << "\n";
}

void setup(CLI::App& app) {
  auto a = std::make_shared<CmcArgs>();
  auto* sub = app.add_subcommand("cmc", "self-supporting surface of constant relative mean curvature (thesis 7.5)");
  sub->footer(
      "PLAN_MESH: a triangle mesh whose xy projection is the plan (z is ignored).\n"
      "--load: `uniform` or a file with one plan load density per vertex (all positive).\n"
      "Output: the plan lifted to the self-supporting heights, boundary at z = 0.");
  sub->add_option("PLAN_MESH", a->mesh, "plan mesh")->required();
  sub->add_option("--load", a->load, "uniform, or a file of vertex load densities")->required();
  sub->add_option("--curvature", a->curvature, "relative mean curvature H > 0")->required();
  sub->add_option("-o,--output", a->output, "output mesh (.off, .obj, .ply)")->required();
  sub->callback([a] { run(*a); });
}

const Command reg{"cmc", setup};

}  // namespace
}  // namespace pdm_tool
