#ifndef PDM_EXAMPLES_PDM_MASONRY_COMMON_HPP
#define PDM_EXAMPLES_PDM_MASONRY_COMMON_HPP
// Shared by `pdm masonry` and `pdm cmc`: reading meshes and vertex lists,
// and drawing the force diagram (the stress-induced dual) with Cairo.
#include <algorithm>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "pdm/io/mesh_io.hpp"
#include "pdm/masonry/stress_model.hpp"
#include "render.hpp"

namespace pdm_tool {

/// Output meshes: .off, .obj or .ply.
inline void require_mesh_extension(const std::string& path, const char* option) {
  const std::string ext = pdm::io_detail::extension(path);
  if (ext != ".off" && ext != ".obj" && ext != ".ply")
    throw user_error(std::string(option) + " " + path + ": use .off, .obj or .ply");
}

inline pdm::TriangleSoup read_mesh_for_masonry(const std::string& path) { return pdm::read_triangle_soup(path); }

/// The plan of a mesh; library errors name the file.
inline pdm::masonry::Plan make_plan(const std::string& path, const pdm::TriangleSoup& soup) {
  try {
    return pdm::masonry::Plan(soup.positions, soup.faces);
  } catch (const pdm::invalid_input& e) {
    throw pdm::invalid_input("'" + path + "': " + e.what());
  }
}

/// Vertex indices, one per line ('#' comments and blank lines skipped), with their line numbers.
inline std::vector<std::pair<pdm::Index, int>> read_vertex_list(const std::string& path, const char* option, pdm::Index n) {
  std::ifstream in(path);
  if (!in) throw user_error(std::string(option) + " " + path + ": cannot open the file");
  std::vector<std::pair<pdm::Index, int>> out;
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    if (pdm::io::is_blank_or_comment(line)) continue;
    const auto fields = pdm::io::split_whitespace(line);
    double x = 0;
    if (fields.size() != 1 || !pdm::io::parse_double(fields[0], x) || x != std::floor(x))
      throw user_error(std::string(option) + " " + path + " line " + std::to_string(lineno) +
                       ": expected one vertex index, got '" + line + "'");
    if (x < 0 || x >= double(n))
      throw user_error(std::string(option) + " " + path + " line " + std::to_string(lineno) + ": vertex " +
                       fields[0].data() + " does not exist (the mesh has " + std::to_string(n) + " vertices)");
    out.emplace_back(pdm::Index(x), lineno);
  }
  return out;
}

/// The force diagram (Maxwell-Cremona reciprocal, 7.2.5): dual vertices c^σ_ijk
/// joined across interior edges (black); boundary dual edges of length A^σ
/// outwards from c^σ_ijk, perpendicular to the boundary edge (orange).
inline void draw_force_diagram(const std::string& path, const pdm::masonry::StressModel& m,
                               const pdm::masonry::StressState& s) {
  const auto& mesh = m.plan().mesh();
  const auto omega = m.omega(s);
  const auto a = m.dual_lengths(s);
  std::vector<pdm::Vec<2, double>> c(mesh.num_faces());
  for (pdm::Index f = 0; f < mesh.num_faces(); ++f) c[f] = m.dual_vertex(f, omega);
  struct Segment {
    pdm::Vec<2, double> p, q;
    bool boundary;
  };
  std::vector<Segment> segments;
  for (pdm::Index e = 0; e < mesh.num_edges(); ++e) {
    const auto& he = mesh.edge_halfedges(e);
    if (he[1] >= 0) {
      segments.push_back({c[he[0] / 3], c[he[1] / 3], false});
      continue;
    }
    const pdm::Vec<2, double> d = (mesh.position(mesh.head(he[0])) - mesh.position(mesh.tail(he[0]))).head<2>().normalized();
    const pdm::Vec<2, double> outward(d[1], -d[0]);  // the face is on the left
    segments.push_back({c[he[0] / 3], c[he[0] / 3] + a[e] * outward, true});  // h^σ + A∞ beyond c^σ_ijk
  }
  pdm::Vec<2, double> lo = segments.front().p, hi = lo;
  for (const auto& sg : segments) lo = lo.cwiseMin(sg.p).cwiseMin(sg.q), hi = hi.cwiseMax(sg.p).cwiseMax(sg.q);
  const double size = 800, span = std::max({hi[0] - lo[0], hi[1] - lo[1], 1e-12}), k = (size - 40) / span;
  auto X = [&](const pdm::Vec<2, double>& p) { return 20 + k * (p[0] - lo[0]); };
  auto Y = [&](const pdm::Vec<2, double>& p) { return size - 20 - k * (p[1] - lo[1]); };
  render_to_file(path, true, size, size, 1, [&](cairo_t* cr) {
    cairo_set_line_width(cr, 0.6);
    for (bool boundary : {false, true}) {
      if (boundary) cairo_set_source_rgb(cr, 0.95, 0.5, 0.1);
      else cairo_set_source_rgb(cr, 0, 0, 0);
      for (const auto& sg : segments)
        if (sg.boundary == boundary) cairo_move_to(cr, X(sg.p), Y(sg.p)), cairo_line_to(cr, X(sg.q), Y(sg.q));
      cairo_stroke(cr);
    }
  });
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_MASONRY_COMMON_HPP
