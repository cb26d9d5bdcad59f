// pdm metric measure KIND MESH [--weights W] -o TARGETS
// pdm metric solve   KIND MESH --targets TARGETS -o OUT
//
// The metric characterizations of thesis 6.4, KIND one of
//   angles-areas   edges: angle sums φ_ij,   vertices: dual areas V_i   (6.4.1)
//   stars-angles   edges: stars A_ij/l_ij,   vertices: angle sums θ_i   (6.4.2)
//   inversive      edges: inversive distances η_ij, vertices: θ_i       (6.4.3)
// `measure` writes the targets of MESH's edge lengths and the weights W;
// `solve` recovers an augmented metric (l, w) from targets, starting from
// MESH's lengths (inversive: radii of half the shortest edge at each vertex).
// TARGETS: "# edges", then `i j value` per edge (pdm dec's order and
// orientation: edges by first appearance in the face list, i < j), then
// "# vertices" and `i value` per vertex. OUT: the same with l_ij and w_i.
// The solve's report (iterations, gradient norm, seconds) goes to stderr; a
// solve that does not converge writes nothing and exits 1.
#include <fstream>
#include <iostream>
#include <map>

#include "common.hpp"
#include "pdm/io/mesh_io.hpp"
#include "pdm/io/text.hpp"
#include "pdm/metric/angles_areas.hpp"
#include "pdm/metric/inversive.hpp"
#include "pdm/metric/stars_angles.hpp"
#include "vertex_weights.hpp"

namespace {

namespace pm = pdm::metric;

/// One value per edge and one per vertex, in the mesh's order.
struct EdgeVertexValues {
  std::vector<double> edge, vertex;
};

const std::vector<std::string> kinds = {"angles-areas", "stars-angles", "inversive"};

void write_values(const std::string& path, const pdm::SurfaceMesh<>& mesh, const EdgeVertexValues& v,
                  const std::string& what) {
  std::ofstream out(path);
  if (!out) throw pdm::io_error("cannot write '" + path + "'");
  out << "# " << what << "\n# edges\n";
  for (pdm::Index e = 0; e < mesh.num_edges(); ++e)
    out << mesh.edge(e)[0] << ' ' << mesh.edge(e)[1] << ' ' << pdm_tool::format_number(v.edge[e]) << '\n';
  out << "# vertices\n";
  for (pdm::Index i = 0; i < mesh.num_vertices(); ++i) out << i << ' ' << pdm_tool::format_number(v.vertex[i]) << '\n';
  if (!out) throw pdm::io_error("cannot write '" + path + "'");
}

// ---- reading TARGETS ------------------------------------------------------------

struct TargetReader {
  const std::string& path;
  const pdm::SurfaceMesh<>& mesh;
  std::map<std::pair<pdm::Index, pdm::Index>, pdm::Index> edge_of;
  EdgeVertexValues values;
  std::vector<char> seen_edge, seen_vertex;

  [[noreturn]] void fail(pdm::Index line, const std::string& why) const {
    throw pdm::invalid_input("'" + path + "' line " + std::to_string(line) + ": " + why);
  }
  pdm::Index parse_index(std::string_view token, pdm::Index line) const {
    double x;
    if (!pdm::io::parse_double(token, x) || x != std::floor(x) || x < 0 || x > 1e15)
      fail(line, "'" + std::string(token) + "' is not a vertex index");
    return pdm::Index(x);
  }
  double parse_value(std::string_view token, pdm::Index line) const {
    double x;
    if (!pdm::io::parse_double(token, x)) fail(line, "'" + std::string(token) + "' is not a number");
    if (!std::isfinite(x)) fail(line, "value '" + std::string(token) + "' is not finite");
    return x;
  }
  void edge_line(const std::vector<std::string_view>& f, pdm::Index line) {
    if (f.size() != 3) fail(line, "expected `i j value` for an edge, got " + std::to_string(f.size()) + " fields");
    const pdm::Index i = parse_index(f[0], line), j = parse_index(f[1], line);
    const auto it = edge_of.find({std::min(i, j), std::max(i, j)});
    if (it == edge_of.end()) fail(line, "(" + std::to_string(i) + ", " + std::to_string(j) + ") is not an edge of the mesh");
    if (seen_edge[it->second]++) fail(line, "edge (" + std::to_string(i) + ", " + std::to_string(j) + ") is repeated");
    values.edge[it->second] = parse_value(f[2], line);
  }
  void vertex_line(const std::vector<std::string_view>& f, pdm::Index line) {
    if (f.size() != 2) fail(line, "expected `i value` for a vertex, got " + std::to_string(f.size()) + " fields");
    const pdm::Index i = parse_index(f[0], line);
    if (i >= mesh.num_vertices())
      fail(line, "vertex " + std::to_string(i) + " does not exist (the mesh has " + std::to_string(mesh.num_vertices()) +
                     " vertices)");
    if (seen_vertex[i]++) fail(line, "vertex " + std::to_string(i) + " is repeated");
    values.vertex[i] = parse_value(f[1], line);
  }
  EdgeVertexValues read() {
    for (pdm::Index e = 0; e < mesh.num_edges(); ++e) edge_of[{mesh.edge(e)[0], mesh.edge(e)[1]}] = e;
    values.edge.assign(mesh.num_edges(), 0.0);
    values.vertex.assign(mesh.num_vertices(), 0.0);
    seen_edge.assign(mesh.num_edges(), 0);
    seen_vertex.assign(mesh.num_vertices(), 0);
    pdm::io_detail::require_file(path);
    std::ifstream in(path);
    enum class Section { none, edges, vertices } section = Section::none;
    std::string text;
    for (pdm::Index line = 1; std::getline(in, text); ++line) {
      const auto fields = pdm::io::split_whitespace(text);
      if (fields.size() == 2 && fields[0] == "#" && (fields[1] == "edges" || fields[1] == "vertices")) {
        section = fields[1] == "edges" ? Section::edges : Section::vertices;
        continue;
      }
      if (pdm::io::is_blank_or_comment(text)) continue;
      if (section == Section::none) fail(line, "a value before the '# edges' or '# vertices' header");
      section == Section::edges ? edge_line(fields, line) : vertex_line(fields, line);
    }
    for (pdm::Index e = 0; e < mesh.num_edges(); ++e)
      if (!seen_edge[e])
        throw pdm::invalid_input("'" + path + "': no value for edge (" + std::to_string(mesh.edge(e)[0]) + ", " +
                                 std::to_string(mesh.edge(e)[1]) + ")");
    for (pdm::Index i = 0; i < mesh.num_vertices(); ++i)
      if (!seen_vertex[i]) throw pdm::invalid_input("'" + path + "': no value for vertex " + std::to_string(i));
    return values;
  }
};

// ---- measure -------------------------------------------------------------------------

EdgeVertexValues measure(const std::string& kind, const pdm::SurfaceMesh<>& mesh, const std::vector<double>& w) {
  const pdm::WeightedTriangulation<> wt(mesh, w);
  if (kind == "angles-areas") return {pm::edge_angle_sums(mesh), {wt.volumes().begin(), wt.volumes().end()}};
  if (kind == "stars-angles") return {pm::edge_stars(wt), pm::vertex_angle_sums(mesh)};
  for (std::size_t i = 0; i < w.size(); ++i)
    if (!(w[i] > 0))
      throw pdm_tool::user_error("inversive: the weights are squared circle radii and must be positive (vertex " +
                                 std::to_string(i) + " has " + pdm_tool::format_number_short(w[i]) +
                                 "; give --weights)");
  return {pm::inversive_distances(mesh, mesh.lengths(), w), pm::vertex_angle_sums(mesh)};
}

void run_measure(const std::string& kind, const std::string& mesh_path, const std::string& weights_path,
                 const std::string& out) {
  const pdm::SurfaceMesh<> mesh = pdm::read_surface_mesh(mesh_path);
  const auto w = pdm_tool::load_vertex_weights(mesh_path, weights_path, mesh.num_vertices());
  write_values(out, mesh, measure(kind, mesh, w), "pdm metric measure " + kind + " " + mesh_path);
}

// ---- solve ---------------------------------------------------------------------------

std::string report(const char* stage, const pm::MetricResult& r) {
  return std::string(stage) + ": " + std::to_string(r.iterations) + " iterations, gradient " +
         pdm_tool::format_number_short(r.gradient_norm) + " (relative " +
         pdm_tool::format_number_short(r.relative_gradient) + "), " + pdm_tool::format_number_short(r.seconds) + " s";
}

void run_solve(const std::string& kind, const std::string& mesh_path, const std::string& targets_path,
               const std::string& out, double tolerance) {
  const pdm::SurfaceMesh<> mesh = pdm::read_surface_mesh(mesh_path);
  const EdgeVertexValues t = TargetReader{targets_path, mesh, {}, {}, {}, {}}.read();
  pm::AugmentedMetric metric;
  std::string line;
  bool converged = false;
  if (kind == "angles-areas") {
    pm::AnglesAreasOptions opt;
    opt.newton.tolerance = opt.capacity_tolerance = tolerance;
    const auto r = pm::solve_angles_areas(mesh, t.edge, t.vertex, {}, opt);
    line = report("lengths (circle pattern, Newton)", r.lengths) + "; " + report("weights (capacities)", r.weights);
    converged = r.converged();
    if (!converged) line += "; " + (r.lengths.converged ? r.weights.message : r.lengths.message);
    metric = r.metric;
  } else if (kind == "stars-angles") {
    pm::StarsAnglesOptions opt;
    opt.tolerance = tolerance;
    const auto r = pm::solve_stars_angles(mesh, t.edge, t.vertex, {}, opt);
    line = report("lengths and weights (Ceres Levenberg-Marquardt)", r.solve);
    converged = r.converged();
    if (!converged) line += "; " + r.solve.message;
    metric = r.metric;
  } else {
    pm::InversiveOptions opt;
    opt.newton.tolerance = tolerance;
    const auto r = pm::solve_inversive(mesh, t.vertex, t.edge, {}, opt);
    line = report("scalings (circle packing, Newton)", r.solve);
    converged = r.converged();
    if (!converged) line += "; " + r.solve.message;
    metric = r.metric;
  }
  std::cerr << "pdm metric solve " << kind << ": " << (converged ? "converged" : "NOT converged") << "; " << line << "\n";
  if (!converged) throw pdm_tool::user_error("metric solve " + kind + " did not converge; nothing written");
  write_values(out, mesh, {metric.lengths, metric.weights}, "pdm metric solve " + kind + ": l_ij per edge, w_i per vertex");
}

const pdm_tool::Command reg{"metric", [](CLI::App& app) {
  auto* sub = app.add_subcommand("metric", "discrete metrics (l, w) of weighted triangulations from measures (thesis 6.4)");
  sub->require_subcommand(1);
  struct Args {
    std::string kind, mesh, weights, targets, out;
    double tolerance = 1e-12;
  };
  auto a = std::make_shared<Args>();
  auto* m = sub->add_subcommand("measure", "write the targets of MESH's lengths and weights");
  m->add_option("KIND", a->kind, "angles-areas, stars-angles or inversive")->required()->check(CLI::IsMember(kinds));
  m->add_option("MESH", a->mesh, "triangle mesh (.off, .obj, .ply, .stl)")->required();
  m->add_option("--weights", a->weights, "weights: text file (one per vertex) or PLY with a vertex property 'weight'");
  m->add_option("-o,--out", a->out, "targets file")->required();
  m->callback([a] { run_measure(a->kind, a->mesh, a->weights, a->out); });
  auto* s = sub->add_subcommand("solve", "recover lengths and weights from targets");
  s->add_option("KIND", a->kind, "angles-areas, stars-angles or inversive")->required()->check(CLI::IsMember(kinds));
  s->add_option("MESH", a->mesh, "triangle mesh: connectivity and start lengths")->required();
  s->add_option("--targets", a->targets, "targets file (as written by `pdm metric measure`)")->required();
  s->add_option("-o,--out", a->out, "output: l_ij per edge, w_i per vertex")->required();
  s->add_option("--tolerance", a->tolerance, "relative gradient norm to stop at (default 1e-12)")
      ->check(CLI::PositiveNumber);
  s->callback([a] { run_solve(a->kind, a->mesh, a->targets, a->out, a->tolerance); });
}};

}  // namespace
