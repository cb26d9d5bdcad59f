// Stress optimization (7.21), hole-induced stress optimization (7.22), shape
// optimization (7.4.3) and Algorithm 3 on the procedural shapes.
#include <gtest/gtest.h>

#include "pdm/masonry/form_finding.hpp"
#include "pdm/masonry/shapes.hpp"

using namespace pdm;
using namespace pdm::masonry;

namespace {

StressModel model_of(const Shape& s) { return StressModel(Plan(s.positions, s.faces), s.roles); }

LoadModel self_weight(const StressModel& m) {
  LoadModel l;
  l.corner_areas = circumcentric_corner_areas(m.plan());
  return l;
}

double max_load(const StressModel& m, const VectorXd& loads) {
  double s = 0;
  for (Index i = 0; i < m.num_vertices(); ++i)
    if (m.has_balance(i)) s = std::max(s, std::abs(loads[i]));
  return s;
}

/// ⋆^σ >= margin on every edge and τ >= 0 (with a round-off allowance).
void expect_compression(const StressModel& m, const StressState& s, double margin, const std::string& what) {
  const VectorXd star = m.star(s);
  EXPECT_GE(star.minCoeff(), margin - 1e-9) << what;
  if (s.tau.size()) {
    EXPECT_GE(s.tau.minCoeff(), -1e-12) << what;
  }
}

}  // namespace

// The paraboloid under a uniform plan load: the isotropic dual ⋆ = s ⋆cot,
// s = ρ g R² / 4h, balances it exactly (test_stress_model.cpp checks the
// derived weights (1 - s)|u|²). It is one of a family: with an anchored
// boundary there are |V| - 3 gauge-free weights for only the interior
// balance equations, so the QP may return another exact compressive dual.
TEST(StressOptimization, ParaboloidIsExactlySelfSupporting) {
  const double R = 1, h = 0.4, rho = 1;
  const Shape shape = paraboloid_dome(8, R, h);
  StressModel m = model_of(shape);
  const VectorXd loads = plan_density_loads(m.plan(), std::vector<double>(m.num_vertices(), rho));
  const StressResult r = optimize_stress(m, loads, m.zero_state(), StressUnknowns::weights);
  EXPECT_LE(r.residual.cwiseAbs().maxCoeff(), 1e-10 * max_load(m, loads)) << r.status;
  const Index n = m.num_vertices();
  expect_compression(m, r.state, 0, "paraboloid");
  // Algorithm 3 stops at once, without touching the shape
  LoadModel uniform;
  uniform.self_weight = false;
  uniform.fixed = loads;
  const FormFindingResult f = find_form(m, uniform);
  EXPECT_TRUE(f.converged);
  EXPECT_EQ(f.iterations, 1);
  for (Index i = 0; i < n; ++i) EXPECT_EQ(f.heights[i], shape.positions[i][2]);
}

// A hemisphere needs hoop tension near its base: its best compressive dual
// leaves a residual; form finding makes it self-supporting in pure compression.
TEST(FormFinding, HemisphereBecomesPureCompression) {
  const Shape shape = hemisphere(6);
  StressModel m = model_of(shape);
  const LoadModel loads = self_weight(m);
  const VectorXd m0 = loads.evaluate(m.plan(), m.heights());
  const StressResult best = optimize_stress(m, m0, m.zero_state(), StressUnknowns::weights);
  EXPECT_GT(best.residual.cwiseAbs().maxCoeff(), 1e-3 * max_load(m, m0)) << "the hemisphere is not self-supporting";
  const FormFindingResult f = find_form(m, loads);
  EXPECT_TRUE(f.converged) << f.message << " residual " << f.final_linf;
  EXPECT_LE(f.final_linf, 1e-6);
  expect_compression(m, f.state, 0, "hemisphere");
  double moved = 0;
  for (Index i = 0; i < m.num_vertices(); ++i) moved = std::max(moved, std::abs(f.heights[i] - shape.positions[i][2]));
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(moved, 0.5);
}

// At 1261 vertices the optimized stress has an active set (zero ⋆^σ) that
// makes the fixed-stress height system singular; the damped linear shape
// step still reaches the criterion, checked here on a residual recomputed
// from the returned heights and stress.
TEST(FormFinding, LargerHemisphereConvergesWithTheDampedLinearStep) {
  const Shape shape = hemisphere(20);
  StressModel m = model_of(shape);
  ASSERT_EQ(m.num_vertices(), 1261);
  const LoadModel loads = self_weight(m);
  FormFindingOptions opt;
  opt.shape.step = ShapeStep::damped_linear;
  opt.max_iterations = 60;
  const FormFindingResult f = find_form(m, loads, opt);
  EXPECT_TRUE(f.converged) << f.message << " residual " << f.final_linf;
  const VectorXd final_loads = loads.evaluate(m.plan(), f.heights);
  const VectorXd r = m.balance_residual(f.state, final_loads);
  EXPECT_LE(r.cwiseAbs().maxCoeff(), 1e-6 * max_load(m, final_loads));
  expect_compression(m, f.state, 0, "hemisphere 1261");
  double moved = 0;
  for (Index i = 0; i < m.num_vertices(); ++i) moved = std::max(moved, std::abs(f.heights[i] - shape.positions[i][2]));
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(moved, 0.5);
}

TEST(FormFinding, CompressionMarginIsMet) {
  const Shape shape = hemisphere(5);
  StressModel m = model_of(shape);
  FormFindingOptions opt;
  opt.stress.margin = 0.05;
  const FormFindingResult f = find_form(m, self_weight(m), opt);
  EXPECT_TRUE(f.converged) << f.message;
  expect_compression(m, f.state, 0.05, "margin");
}

// A spiral dome (no mirror symmetry: a mirror-symmetric plan has c = 0 at the
// optimum) whose oculus ring is anchored: the harmonic part (7.12) carries a
// net torque between the two supports that no single-valued weight can, so
// the best compressive dual has c != 0 and a smaller residual than with c = 0.
TEST(StressOptimization, OculusUsesTheHarmonicPart) {
  Shape shape = dome_with_oculus(6, 0.3, 1, 1.0);
  for (auto& r : shape.roles)
    if (r == Role::free) r = Role::anchored;
  StressModel m = model_of(shape);
  ASSERT_EQ(m.num_holes(), 1);
  const VectorXd loads = self_weight(m).evaluate(m.plan(), m.heights());
  const StressResult without = optimize_stress(m, loads, m.zero_state(), StressUnknowns::weights);
  const StressResult with = optimize_stress(m, loads, m.zero_state(), StressUnknowns::weights_and_holes);
  EXPECT_GT(std::abs(with.state.c[0]), 1e-5);
  EXPECT_EQ(without.state.c[0], 0.0);
  EXPECT_LT(with.residual.norm(), without.residual.norm() * (1 - 1e-6));
  expect_compression(m, with.state, 0, "oculus");
}

TEST(FormFinding, ShapesWithFreeBoundariesAndHoles) {
  for (const Shape& shape : {dome_with_oculus(5), dome_with_doors(6), free_form_with_holes(5)}) {
    StressModel m = model_of(shape);
    const FormFindingResult f = find_form(m, self_weight(m));
    EXPECT_TRUE(f.converged) << shape.name << ": " << f.message << " residual " << f.final_linf;
    expect_compression(m, f.state, 0, shape.name);
  }
}

TEST(FormFinding, ZeroNormalStressIsKept) {
  const Shape shape = free_form_with_holes(4);
  StressModel m = model_of(shape);
  FormFindingOptions opt;
  opt.stress.tau = NormalStress::zero;
  const FormFindingResult f = find_form(m, self_weight(m), opt);
  EXPECT_TRUE(f.converged) << f.message;
  EXPECT_EQ(f.state.tau.cwiseAbs().maxCoeff(), 0.0);
  expect_compression(m, f.state, 0, "tau = 0");
}

TEST(Masonry, BadInputIsRejected) {
  Shape s = paraboloid_dome(3);
  {  // a folded plan
    Shape f = s;
    Index centre = 0;
    for (Index i = 0; i < Index(f.positions.size()); ++i)
      if (f.positions[i].head<2>().norm() < f.positions[centre].head<2>().norm()) centre = i;
    f.positions[centre][0] += 0.6;  // the centre moves past its first ring
    EXPECT_THROW(Plan(f.positions, f.faces), invalid_input);
  }
  {  // NaN height
    Shape f = s;
    f.positions[2][2] = std::nan("");
    EXPECT_THROW(Plan(f.positions, f.faces), invalid_input);
  }
  {  // a face naming a vertex that does not exist
    Shape f = s;
    f.faces[0][1] = 10000;
    EXPECT_THROW(Plan(f.positions, f.faces), invalid_input);
  }
  {  // non-manifold: a face repeated with the opposite orientation
    Shape f = s;
    f.faces.push_back({f.faces[0][0], f.faces[0][2], f.faces[0][1]});
    EXPECT_THROW(Plan(f.positions, f.faces), invalid_input);
  }
  const Plan plan(s.positions, s.faces);
  {  // an interior vertex tagged anchored
    auto roles = s.roles;
    roles[0] = Role::anchored;
    EXPECT_THROW(StressModel(plan, roles), invalid_input);
  }
  {  // a boundary vertex left untagged
    auto roles = s.roles;
    for (auto& r : roles)
      if (r == Role::anchored) {
        r = Role::interior;
        break;
      }
    EXPECT_THROW(StressModel(plan, roles), invalid_input);
  }
  EXPECT_THROW(StressModel(plan, std::vector<Role>(3, Role::interior)), invalid_input);
  EXPECT_THROW(plan_density_loads(plan, std::vector<double>(2, 1.0)), invalid_input);
  EXPECT_THROW(plan_density_loads(plan, std::vector<double>(plan.size(), -1.0)), invalid_input);
}

// The interior point method on the normal equations against IPOPT (the
// thesis's solver) on the same QPs: (7.21) from the circumcentric start and
// (7.22) from its result, with anchored, free and holed boundaries. The
// interior point method must converge by itself (no IPOPT fallback) to a
// residual no larger than IPOPT's, in compression (to 1e-5 relative: on the
// degenerate (7.22), whose feasible set has an empty interior, it stops at an
// acceptable point, as IPOPT does).
TEST(StressOptimization, InteriorPointMatchesIpopt) {
  for (const Shape& shape : {hemisphere(6), dome_with_oculus(5), dome_with_doors(6), free_form_with_holes(5)}) {
    StressModel m = model_of(shape);
    const VectorXd loads = self_weight(m).evaluate(m.plan(), m.heights());
    const double scale = max_load(m, loads);
    StressOptions ipm, ipopt;
    ipopt.qp.solver = QPSolver::ipopt;
    StressState start = m.zero_state();
    for (StressUnknowns which : {StressUnknowns::weights, StressUnknowns::holes}) {
      if (which == StressUnknowns::holes && m.num_holes() == 0) continue;
      const StressResult a = optimize_stress(m, loads, start, which, ipm);
      const StressResult b = optimize_stress(m, loads, start, which, ipopt);
      const std::string what = shape.name + (which == StressUnknowns::holes ? " (7.22)" : " (7.21)");
      // the interior point itself, not IPOPT as its fallback: converged, or at
      // an acceptable point where progress stalled (said so in the status)
      EXPECT_TRUE(a.status == "interior point: converged" ||
                  a.status == "interior point: solved to an acceptable level (progress stalled)")
          << what << ": " << a.status;
      EXPECT_TRUE(b.solved) << what << ": " << b.status;
      EXPECT_LE(a.residual.norm(), b.residual.norm() * (1 + 1e-5) + 1e-9 * scale) << what;
      EXPECT_NEAR(a.residual.norm(), b.residual.norm(), 1e-3 * b.residual.norm() + 1e-7 * scale) << what;
      expect_compression(m, a.state, 0, what);
      start = a.state;
    }
  }
}

// Prescribed normal stress at free boundaries (7.4.4): τ is kept exactly and
// the result is in equilibrium: balance (7.9) at every non-anchored vertex
// and a divergence-free stress (7.16) at the free boundary vertices. The
// prescribed values (one per free boundary edge, all different) are those of
// a form found with τ free, scaled by 1.1: some equilibrium is reachable.
TEST(FormFinding, PrescribedNormalStressIsKept) {
  const Shape shape = dome_with_doors(6);
  StressModel free_tau = model_of(shape);
  const LoadModel loads = self_weight(free_tau);
  const FormFindingResult reference = find_form(free_tau, loads);
  ASSERT_TRUE(reference.converged);
  StressModel m = model_of(shape);
  ASSERT_GT(m.num_tau(), 2);
  FormFindingOptions opt;
  opt.stress.tau = NormalStress::prescribed;
  opt.stress.prescribed_tau = 1.1 * reference.state.tau;
  ASSERT_GT(opt.stress.prescribed_tau.maxCoeff(), opt.stress.prescribed_tau.minCoeff() + 1e-3);
  const FormFindingResult f = find_form(m, loads, opt);
  EXPECT_TRUE(f.converged) << f.message << " residual " << f.final_linf;
  for (Index q = 0; q < m.num_tau(); ++q) EXPECT_EQ(f.state.tau[q], opt.stress.prescribed_tau[q]) << q;
  expect_compression(m, f.state, 0, "prescribed tau");
  const VectorXd final_loads = loads.evaluate(m.plan(), f.heights);
  const VectorXd r = m.balance_residual(f.state, final_loads);
  EXPECT_LE(r.cwiseAbs().maxCoeff(), 1e-6 * max_load(m, final_loads));
  const VectorXd y = m.pack(f.state);
  for (int axis : {0, 1}) {
    const auto& [D, d] = m.divergence_map(axis);
    const VectorXd divergence = D * y + d;
    for (Index i = 0; i < m.num_vertices(); ++i)
      if (m.has_balance(i) && m.plan().is_boundary_vertex(i)) {
        EXPECT_NEAR(divergence[i], 0, 1e-9) << i;
      }
  }
  FormFindingOptions negative = opt;
  negative.stress.prescribed_tau[1] = -0.01;
  StressModel again = model_of(shape);
  EXPECT_THROW(find_form(again, loads, negative), invalid_input);
  negative.stress.prescribed_tau = VectorXd::Constant(m.num_tau() - 1, 0.05);
  EXPECT_THROW(find_form(again, loads, negative), invalid_input);
}

// ODT smoothing of the plan (7.4.3, optional): on a jittered hemisphere plan
// the ODT update improves the triangles (mean and worst quality
// 4√3|t|/Σl²) and keeps the boundary; form finding with it still reaches
// equilibrium in compression.
TEST(FormFinding, OdtSmoothingImprovesThePlan) {
  Shape shape = hemisphere(6);
  const Plan original(shape.positions, shape.faces);
  for (std::size_t i = 0; i < shape.positions.size(); ++i) {
    if (original.is_boundary_vertex(Index(i))) continue;
    const double angle = 2.39996 * double(i), amount = 0.35 / 6;  // golden-angle directions, 0.35 ring spacings
    shape.positions[i][0] += amount * std::cos(angle);
    shape.positions[i][1] += amount * std::sin(angle);
  }
  const Plan jittered(shape.positions, shape.faces);
  const Plan smoothed(odt_smoothed_positions(jittered, 3), shape.faces);
  const TriangleQuality before = triangle_quality(jittered), after = triangle_quality(smoothed);
  EXPECT_GT(after.mean, before.mean + 0.01);
  EXPECT_GT(after.min, before.min);
  for (Index i = 0; i < jittered.size(); ++i) {
    if (!jittered.is_boundary_vertex(i)) continue;
    EXPECT_EQ(smoothed.u(i, 0), jittered.u(i, 0));
    EXPECT_EQ(smoothed.u(i, 1), jittered.u(i, 1));
  }
  StressModel m = model_of(shape);
  FormFindingOptions opt;
  opt.odt_iterations = 2;
  const FormFindingResult f = find_form(m, self_weight(m), opt);
  EXPECT_TRUE(f.converged) << f.message << " residual " << f.final_linf;
  expect_compression(m, f.state, 0, "odt");
  EXPECT_GT(triangle_quality(m.plan()).mean, before.mean);
}
