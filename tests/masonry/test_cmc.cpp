// Isotropic CMC surfaces (7.5): the stress-induced cells are V^σ_i = m_i / H
// and the heights balance the loads (7.9).
#include <gtest/gtest.h>

#include "pdm/masonry/cmc.hpp"
#include "pdm/masonry/loads.hpp"
#include "pdm/masonry/shapes.hpp"

using namespace pdm;
using namespace pdm::masonry;

namespace {
/// V^σ_i = ½ Σ_j d^σ_ij A^σ_ij (5.5 with 7.13, 7.14), from the model's closed forms.
VectorXd stress_cell_areas(const StressModel& m, const StressState& s) {
  const auto& mesh = m.plan().mesh();
  const VectorXd om = m.omega(s);
  VectorXd v = VectorXd::Zero(m.num_vertices());
  for (Index h = 0; h < mesh.num_halfedges(); ++h) {
    const double d = m.halfedge_distance(h, om), hh = m.halfedge_height(h, om);
    v[mesh.tail(h)] += 0.5 * d * hh;
    v[mesh.head(h)] += 0.5 * (mesh.length(mesh.halfedge_edge(h)) - d) * hh;
  }
  return v;
}
}  // namespace

TEST(Cmc, StressCellsAreProportionalToTheLoads) {
  Shape shape = paraboloid_dome(7);
  for (auto& p : shape.positions) p[2] = 0;
  const Plan plan(shape.positions, shape.faces);
  std::vector<double> density(plan.size());
  for (Index i = 0; i < plan.size(); ++i) density[i] = 1 + 2 * std::exp(-8 * plan.mesh().position(i).head<2>().squaredNorm());
  const VectorXd loads = plan_density_loads(plan, density);
  const double H = 5;
  CapacityOptions opt;
  opt.tolerance = 1e-13;
  const CmcResult r = cmc_surface(plan, loads, H, opt);
  ASSERT_TRUE(r.capacity.converged) << r.capacity.message;
  StressModel m(plan, shape.roles);
  StressState s = m.zero_state();
  s.w = r.stress_weights;
  const VectorXd v = stress_cell_areas(m, s);
  for (Index i = 0; i < plan.size(); ++i) {
    if (plan.is_boundary_vertex(i)) continue;
    EXPECT_NEAR(H * v[i] / loads[i], 1.0, 1e-10) << "vertex " << i;
  }
  m.set_heights(r.heights);
  const VectorXd res = m.balance_residual(s, loads);
  EXPECT_LT(res.cwiseAbs().maxCoeff(), 1e-10 * loads.maxCoeff());
  for (Index i = 0; i < plan.size(); ++i) {
    if (plan.is_boundary_vertex(i)) continue;
    EXPECT_GT(r.heights[i], 0) << "vertex " << i;
  }
}

TEST(Cmc, BadInputIsRejected) {
  const Shape shape = paraboloid_dome(3);
  const Plan plan(shape.positions, shape.faces);
  const VectorXd ones = VectorXd::Ones(plan.size());
  EXPECT_THROW(cmc_surface(plan, ones, 0), invalid_input);
  EXPECT_THROW(cmc_surface(plan, ones, std::nan("")), invalid_input);
  EXPECT_THROW(cmc_surface(plan, VectorXd::Ones(3), 1), invalid_input);
  VectorXd neg = ones;
  neg[1] = -1;
  EXPECT_THROW(cmc_surface(plan, neg, 1), invalid_input);
}
