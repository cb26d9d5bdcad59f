// pdm masonry MESH [--anchored boundary|FILE] [--free FILE] [--load FILE]
//         [--tau zero|free|VALUE|FILE] [--margin M] [--max-iterations K]
//         -o OUT.off|.obj|.ply [--dual OUT.svg] [--stress OUT.txt] [--report OUT.json]
//
// Form finding of a self-supporting simplicial masonry structure (thesis
// Algorithm 3): MESH is a 3D triangle mesh whose xy projection is the plan.
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>

#include "commands.hpp"
#include "masonry_common.hpp"
#include "pdm/masonry/distances.hpp"
#include "pdm/masonry/form_finding.hpp"
#include "render.hpp"

namespace pdm_tool {
namespace {

struct MasonryArgs {
  std::string mesh, anchored = "boundary", free, load, tau = "free", output, dual, stress, report;
  double margin = 0;
  int max_iterations = 30;
};

/// Roles from the tags: boundary vertices anchored unless listed in --free
/// (or, with --anchored FILE, unless not listed there).
std::vector<pdm::masonry::Role> vertex_roles(const MasonryArgs& a, const pdm::masonry::Plan& plan) {
  using pdm::masonry::Role;
  const pdm::Index n = plan.size();
  std::vector<Role> roles(n, Role::interior);
  const bool anchored_list = a.anchored != "boundary";
  for (pdm::Index i = 0; i < n; ++i)
    if (plan.is_boundary_vertex(i)) roles[i] = anchored_list ? Role::free : Role::anchored;
  auto tag = [&](const std::string& path, const char* option, Role role) {
    for (const auto& [i, line] : read_vertex_list(path, option, n)) {
      if (!plan.is_boundary_vertex(i))
        throw user_error(std::string(option) + " " + path + " line " + std::to_string(line) + ": vertex " +
                         std::to_string(i) + " is not on the boundary");
      roles[i] = role;
    }
  };
  if (anchored_list) tag(a.anchored, "--anchored", Role::anchored);
  if (!a.free.empty()) tag(a.free, "--free", Role::free);
  return roles;
}

/// --tau VALUE|FILE (7.4.4, prescribed normal stress at free boundaries): one
/// value for every free boundary edge, or `i j value` lines naming each
/// boundary edge with a free endpoint once.
pdm::masonry::VectorXd prescribed_tau(const std::string& arg, const pdm::masonry::StressModel& m) {
  const auto& mesh = m.plan().mesh();
  const pdm::Index nt = m.num_tau();
  auto check = [&](double t, const std::string& where) {
    if (!(t >= 0) || !std::isfinite(t))
      throw user_error("--tau " + where + ": a normal stress must be finite and >= 0, got " + format_number(t));
  };
  double value = 0;
  if (pdm::io::parse_double(arg, value)) {
    check(value, arg);
    return pdm::masonry::VectorXd::Constant(nt, value);
  }
  std::ifstream in(arg);
  if (!in) throw user_error("--tau " + arg + ": not zero, free, a number or a readable file");
  std::map<std::pair<pdm::Index, pdm::Index>, pdm::Index> slot;
  for (pdm::Index q = 0; q < nt; ++q) {
    const auto& ed = mesh.edge(m.tau_edges()[q]);
    slot[std::minmax(ed[0], ed[1])] = q;
  }
  pdm::masonry::VectorXd tau = pdm::masonry::VectorXd::Constant(nt, -1);
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (pdm::io::is_blank_or_comment(line)) continue;
    const std::string where = arg + " line " + std::to_string(lineno);
    const auto f = pdm::io::split_whitespace(line);
    double i = 0, j = 0, t = 0;
    if (f.size() != 3 || !pdm::io::parse_double(f[0], i) || !pdm::io::parse_double(f[1], j) ||
        !pdm::io::parse_double(f[2], t) || i != std::floor(i) || j != std::floor(j))
      throw user_error("--tau " + where + ": expected 'i j value', got '" + line + "'");
    const auto it = slot.find(std::minmax(pdm::Index(i), pdm::Index(j)));
    if (it == slot.end())
      throw user_error("--tau " + where + ": " + std::string(f[0]) + " " + std::string(f[1]) +
                       " is not a boundary edge with a free endpoint");
    check(t, where);
    if (tau[it->second] >= 0) throw user_error("--tau " + where + ": edge listed twice");
    tau[it->second] = t;
  }
  for (pdm::Index q = 0; q < nt; ++q)
    if (tau[q] < 0) {
      const auto& ed = mesh.edge(m.tau_edges()[q]);
      throw user_error("--tau " + arg + ": no value for the free boundary edge " + std::to_string(ed[0]) + " " +
                       std::to_string(ed[1]));
    }
  return tau;
}

void write_stress(const std::string& path, const pdm::masonry::StressModel& m, const pdm::masonry::StressState& s) {
  std::ofstream out(path);
  if (!out) throw pdm::io_error("cannot write '" + path + "'");
  const auto star = m.star(s);
  for (pdm::Index e = 0; e < m.num_edges(); ++e)
    out << m.plan().mesh().edge(e)[0] << ' ' << m.plan().mesh().edge(e)[1] << ' ' << format_number(star[e]) << '\n';
}

nlohmann::json report_of(const pdm::masonry::FormFindingResult& f, const pdm::masonry::StressModel& m,
                         const pdm::masonry::ShapeDistances& d, double seconds_total) {
  const auto star = m.star(f.state);
  nlohmann::json j;
  j["converged"] = f.converged;
  j["message"] = f.message;
  j["iterations"] = f.iterations;
  j["vertices"] = m.num_vertices();
  j["holes"] = m.num_holes();
  j["residual_before"] = {{"linf", f.initial_linf}, {"l2", f.initial_l2}};
  j["residual_after"] = {{"linf", f.final_linf}, {"l2", f.final_l2}};
  j["residual_note"] = "balance residual of non-anchored vertices relative to the largest vertex load; before = the "
                       "input's best compressive force diagram";
  j["residual_history"] = f.history;
  j["distance"] = {{"hausdorff", d.hausdorff}, {"l2", d.l2}, {"relative_to", "bounding-box diagonal"}};
  j["min_star"] = star.minCoeff();
  j["min_tau"] = f.state.tau.size() ? f.state.tau.minCoeff() : 0.0;
  j["max_tau"] = f.state.tau.size() ? f.state.tau.maxCoeff() : 0.0;
  j["harmonic_coefficients"] = std::vector<double>(f.state.c.data(), f.state.c.data() + f.state.c.size());
  j["seconds"] = {{"stress", f.seconds_stress}, {"holes", f.seconds_holes}, {"shape", f.seconds_shape},
                  {"total", seconds_total}};
  return j;
}

void run(const MasonryArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  require_mesh_extension(a.output, "-o");
  if (!a.dual.empty() && pdm::io_detail::extension(a.dual) != ".svg") throw user_error("--dual " + a.dual + ": use .svg");
  const pdm::TriangleSoup soup = read_mesh_for_masonry(a.mesh);
  const pdm::masonry::Plan plan = make_plan(a.mesh, soup);
  pdm::masonry::StressModel model(plan, vertex_roles(a, plan));
  pdm::masonry::LoadModel loads;
  if (!a.load.empty()) {
    loads.self_weight = false;
    loads.fixed = pdm::masonry::plan_density_loads(plan, pdm::read_weights(a.load, plan.size()));
  } else {
    loads.corner_areas = pdm::masonry::circumcentric_corner_areas(plan);
  }
  pdm::masonry::FormFindingOptions opt;
  opt.stress.margin = a.margin;
  if (a.tau == "zero") {
    opt.stress.tau = pdm::masonry::NormalStress::zero;
  } else if (a.tau == "free") {
    opt.stress.tau = pdm::masonry::NormalStress::free;
  } else {
    opt.stress.tau = pdm::masonry::NormalStress::prescribed;
    opt.stress.prescribed_tau = prescribed_tau(a.tau, model);
  }
  opt.max_iterations = a.max_iterations;
  const auto result = pdm::masonry::find_form(model, loads, opt);
  pdm::PointList<3> out = soup.positions;
  for (pdm::Index i = 0; i < plan.size(); ++i) out[i][2] = result.heights[i];
  pdm::write_surface_mesh(a.output, out, plan.mesh().faces());
  if (!a.stress.empty()) write_stress(a.stress, model, result.state);
  if (!a.dual.empty()) draw_force_diagram(a.dual, model, result.state);
  const std::vector<std::array<pdm::Index, 3>> faces(plan.mesh().faces().begin(), plan.mesh().faces().end());
  const auto distances = pdm::masonry::shape_distances(soup.positions, out, faces);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.report.empty()) {
    std::ofstream r(a.report);
    if (!r) throw pdm::io_error("cannot write '" + a.report + "'");
    r << report_of(result, model, distances, total).dump(2) << '\n';
  }
  std::cerr << "masonry: " << result.message << " after " << result.iterations << " iterations, residual "
            << format_number_short(result.initial_linf) << " -> " << format_number_short(result.final_linf)
            << ", Hausdorff distance " << format_number_short(distances.hausdorff) << "\n";
  if (!result.converged) throw user_error("masonry: " + result.message);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<MasonryArgs>();
  auto* sub = app.add_subcommand("masonry", "self-supporting masonry by form finding (thesis Algorithm 3)");
  sub->footer(
      "MESH: a 3D triangle mesh (.off, .obj, .ply) whose xy projection (the plan) does not fold.\n"
      "Tag files: one vertex index per line (0-based). By default every boundary vertex is anchored;\n"
      "--anchored FILE anchors the listed ones and frees the other boundary vertices; --free FILE frees\n"
      "the listed ones. --load FILE: one plan load density per vertex (default: self weight).\n"
      "--tau: the normal stress on boundary edges with a free endpoint: free (optimized, default), zero,\n"
      "a value >= 0 for all of them, or a file of `i j value` lines naming each such edge once.\n"
      "Outputs: the optimized mesh (-o), the force diagram as SVG (--dual), the stress per edge as\n"
      "`i j star` lines (--stress), a JSON report (--report). Exit 1 if equilibrium is not reached.");
  sub->add_option("MESH", a->mesh, "input mesh")->required();
  sub->add_option("--anchored", a->anchored, "boundary, or a file of anchored vertices")->capture_default_str();
  sub->add_option("--free", a->free, "file of free boundary vertices");
  sub->add_option("--load", a->load, "file of vertex load densities");
  sub->add_option("--tau", a->tau,
                  "normal stress at free boundaries: free (optimized), zero, a value >= 0 for every free boundary "
                  "edge, or a file of 'i j value' lines, one per boundary edge with a free endpoint")
      ->capture_default_str();
  sub->add_option("--margin", a->margin, "lower bound of the stress star")->check(CLI::NonNegativeNumber);
  sub->add_option("--max-iterations", a->max_iterations, "form-finding iterations")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("-o,--output", a->output, "optimized mesh (.off, .obj, .ply)")->required();
  sub->add_option("--dual", a->dual, "force diagram (.svg)");
  sub->add_option("--stress", a->stress, "stress per edge (text)");
  sub->add_option("--report", a->report, "report (.json)");
  sub->callback([a] { run(*a); });
}

const Command reg{"masonry", setup};

}  // namespace
}  // namespace pdm_tool
