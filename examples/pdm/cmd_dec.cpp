// pdm dec MESH [--weights FILE] [--delaunay] --out DIR
//
// The DEC operators of a weighted triangulation (thesis 5.4) as MatrixMarket
// files: d0.mtx (|E| x |V|), d1.mtx (|F| x |E|), star0.mtx, star1.mtx,
// star2.mtx (diagonal), laplacian.mtx (Δ = d0^T ⋆1 d0, positive
// semi-definite convention), and duals.txt (one line per face: c_ijk).
// Vertices and faces are in MESH's order, edges by first appearance in the
// face list, oriented from the lower to the higher vertex index. With
// --delaunay the connectivity is flipped first (planar: exact weighted
// Delaunay with hidden vertices removed; surface: intrinsic flips), so faces
// and edges no longer follow MESH: faces.txt and edges.txt then give them.
#include <unsupported/Eigen/SparseExtra>

#include <filesystem>
#include <fstream>
#include <iostream>

#include "common.hpp"
#include "vertex_weights.hpp"
#include "pdm/io/mesh_io.hpp"
#include "pdm/surface/dec.hpp"
#include "pdm/surface/delaunay.hpp"

namespace {

void save(const Eigen::SparseMatrix<double>& m, const std::filesystem::path& path) {
  if (!Eigen::saveMarket(m, path.string())) throw pdm::io_error("cannot write '" + path.string() + "'");
}

std::ofstream open_out(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw pdm::io_error("cannot write '" + path.string() + "'");
  return out;
}

void run(const std::string& mesh_path, const std::string& weights_path, bool delaunay, const std::string& out_dir) {
  namespace fs = std::filesystem;
  pdm::WeightedTriangulation<> wt(pdm::read_surface_mesh(mesh_path));
  wt.set_weights(pdm_tool::load_vertex_weights(mesh_path, weights_path, wt.size()));
  wt.update();
  pdm::DelaunayReport report;
  if (delaunay) report = pdm::make_weighted_delaunay(wt);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) throw pdm::io_error("cannot create directory '" + out_dir + "'");
  const fs::path dir(out_dir);
  save(pdm::dec::d0(wt), dir / "d0.mtx");
  save(pdm::dec::d1(wt), dir / "d1.mtx");
  save(pdm::dec::star0(wt), dir / "star0.mtx");
  save(pdm::dec::star1(wt), dir / "star1.mtx");
  save(pdm::dec::star2(wt), dir / "star2.mtx");
  save(pdm::dec::laplacian(wt), dir / "laplacian.mtx");
  const auto& mesh = wt.mesh();
  {
    auto out = open_out(dir / "duals.txt");
    for (pdm::Index f = 0; f < mesh.num_faces(); ++f) {
      const auto c = wt.dual_vertex(f);
      out << pdm_tool::format_number(c[0]) << ' ' << pdm_tool::format_number(c[1]) << ' '
          << pdm_tool::format_number(c[2]) << '\n';
    }
  }
  if (delaunay) {
    auto faces = open_out(dir / "faces.txt");
    for (const auto& t : mesh.faces()) faces << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    auto edges = open_out(dir / "edges.txt");
    for (pdm::Index e = 0; e < mesh.num_edges(); ++e)
      edges << mesh.edge(e)[0] << ' ' << mesh.edge(e)[1] << ' ' << pdm_tool::format_number(mesh.length(e)) << '\n';
  }
  // summary
  double sum_v = 0, min_a = 0;
  pdm::Index negative = 0;
  for (pdm::Index i = 0; i < wt.size(); ++i) sum_v += wt.volume(i);
  for (pdm::Index e = 0; e < mesh.num_edges(); ++e) {
    min_a = e == 0 ? wt.dual_length(e) : std::min(min_a, wt.dual_length(e));
    negative += wt.dual_length(e) < 0;
  }
  std::cout << "vertices " << mesh.num_vertices() << "  edges " << mesh.num_edges() << "  faces " << mesh.num_faces()
            << "\n";
  std::cout << "total area " << pdm_tool::format_number_short(wt.total_area()) << "  sum of dual areas "
            << pdm_tool::format_number_short(sum_v) << "\n";
  std::cout << "dual lengths < 0: " << negative << " (min " << pdm_tool::format_number_short(min_a) << ")\n";
  const auto invalid = wt.invalid_dual_metric_edges();
  std::cout << "dual metric (6.2) " << (invalid.empty() ? "valid" : "violated on " + std::to_string(invalid.size()) + " edges")
            << "\n";
  if (delaunay) {
    std::cout << "delaunay: " << report.flips << " flips, " << report.hidden_vertices.size() << " hidden vertices, "
              << report.unflippable_edges.size() << " unflippable edges"
              << (mesh.is_embedded() ? "" : " (intrinsic connectivity)") << "\n";
    if (!report.hidden_vertices.empty()) {
      std::cout << "hidden:";
      for (pdm::Index v : report.hidden_vertices) std::cout << ' ' << v;
      std::cout << "\n";
    }
  }
  std::cout << "wrote " << out_dir << "/{d0,d1,star0,star1,star2,laplacian}.mtx, duals.txt"
            << (delaunay ? ", faces.txt, edges.txt" : "") << "\n";
}

const pdm_tool::Command reg{"dec", [](CLI::App& app) {
  auto* sub = app.add_subcommand("dec", "DEC operators (d0, d1, Hodge stars, Laplacian) of a weighted triangulation");
  auto mesh = std::make_shared<std::string>();
  auto weights = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto delaunay = std::make_shared<bool>(false);
  sub->add_option("MESH", *mesh, "triangle mesh (.off, .obj, .ply, .stl); a PLY vertex property 'weight' is used")
      ->required();
  sub->add_option("--weights", *weights, "weights: text file (one per vertex) or PLY with a vertex property 'weight'");
  sub->add_flag("--delaunay", *delaunay, "flip to weighted Delaunay first (planar: exact; surface: intrinsic)");
  sub->add_option("--out", *out, "output directory")->required();
  sub->callback([=] { run(*mesh, *weights, *delaunay, *out); });
}};

}  // namespace
