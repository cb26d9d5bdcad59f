// Self-supporting masonry by form finding (thesis Ch. 7, Algorithm 3).
// A hemisphere over a Delaunay disk (masonry/shapes.hpp; any Plan of a
// height field with boundary roles will do) is not self-supporting in pure
// compression under its own weight: it needs hoop tension near its base.
// find_form alternates the stress optimization (7.21: the weights of the
// force diagram, a convex QP with ⋆^σ >= 0) and the shape optimization
// (7.4.3: the heights) until the balance residual d1ᵀ⋆^σ d0 z − m (7.9)
// at the non-anchored vertices is at most 1e-6 of the largest load (7.4.5).
// The program recomputes that residual and the compression (⋆^σ >= 0,
// τ >= 0) itself, writes the surface as OFF, and exits non-zero if a check
// fails.
// Usage: masonry_form_finding [OUT.off]
#include <pdm/io/mesh_io.hpp>
#include <pdm/masonry/form_finding.hpp>
#include <pdm/masonry/shapes.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

namespace pm = pdm::masonry;

int main(int argc, char** argv) try {
  const std::string out = argc > 1 ? argv[1] : "masonry_form_finding.off";
  const pm::Shape shape = pm::hemisphere(6);  // 6 rings, anchored boundary
  pm::StressModel model(pm::Plan(shape.positions, shape.faces), shape.roles);
  pm::LoadModel loads;  // self weight: density x surface area, lumped to the vertices (7.2)
  loads.corner_areas = pm::circumcentric_corner_areas(model.plan());

  const pm::FormFindingResult r = pm::find_form(model, loads);

  // The criterion of 7.4.5, recomputed from the returned force diagram and heights.
  const pm::VectorXd residual = model.balance_residual(r.state, r.loads);
  double worst = 0, largest_load = 0, moved = 0;
  for (pdm::Index i = 0; i < model.num_vertices(); ++i) {
    if (!model.has_balance(i)) continue;  // anchored: the supports take any reaction
    worst = std::max(worst, std::abs(residual[i]));
    largest_load = std::max(largest_load, std::abs(r.loads[i]));
    moved = std::max(moved, std::abs(r.heights[i] - shape.positions[i][2]));
  }
  const double min_star = model.star(r.state).minCoeff();
  const double min_tau = r.state.tau.size() ? r.state.tau.minCoeff() : 0.0;
  std::printf("hemisphere: %lld vertices, %lld faces, %lld holes\n", (long long)model.num_vertices(),
              (long long)model.plan().mesh().num_faces(), (long long)model.num_holes());
  std::printf("Algorithm 3: %s after %d iterations (%.2f s stress, %.2f s shape)\n", r.message.c_str(), r.iterations,
              r.seconds_stress, r.seconds_shape);
  std::printf("max |residual| / max load: input's best force diagram %.2e -> result %.2e (recomputed %.2e)\n",
              r.initial_linf, r.final_linf, worst / largest_load);
  std::printf("compression: min ⋆^σ = %.3e, min τ = %.3e; heights moved by up to %.3f\n", min_star, min_tau, moved);

  pdm::PointList<3> surface = shape.positions;
  for (pdm::Index i = 0; i < model.num_vertices(); ++i) surface[i][2] = r.heights[i];
  pdm::write_surface_mesh(out, surface, model.plan().mesh().faces());
  std::printf("wrote %s\n", out.c_str());

  const bool ok = r.converged && worst <= 1e-6 * largest_load && min_star >= -1e-9 && min_tau >= -1e-12;
  std::printf(ok ? "checks hold\n" : "a check FAILED\n");
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "masonry_form_finding: %s\n", e.what());
  return 1;
}
