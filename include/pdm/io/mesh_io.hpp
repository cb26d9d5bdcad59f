#ifndef PDM_IO_MESH_IO_HPP
#define PDM_IO_MESH_IO_HPP
// Triangle mesh files (OFF, OBJ, PLY, STL) through CGAL's polygon-soup
// readers and writers, per-vertex weights from a text file or a PLY vertex
// property. Vertex and face order are the file's. Validation (manifold,
// orientable, non-degenerate) is SurfaceMesh's, which names the element.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/PLY/PLY_reader.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Surface_mesh.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/io/text.hpp"
#include "pdm/surface/surface_mesh.hpp"

namespace pdm {

/// Positions and triangles as listed in a file.
struct TriangleSoup {
  PointList<3> positions;
  std::vector<std::array<Index, 3>> faces;
};

namespace io_detail {
inline void require_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw io_error("cannot open '" + path + "': no such file");
}
inline std::string extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}
}  // namespace io_detail

/// Reads a triangle mesh file (.off, .obj, .ply, .stl) with CGAL's readers.
/// Throws io_error if unreadable, invalid_input for a non-triangle face or a
/// vertex index out of range (naming the face).
inline TriangleSoup read_triangle_soup(const std::string& path) {
  io_detail::require_file(path);
  const std::string ext = io_detail::extension(path);
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl")
    throw io_error("cannot read '" + path + "': unsupported mesh format '" + ext + "' (use .off, .obj, .ply or .stl)");
  std::vector<CGAL::Epick::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_polygon_soup(path, points, polygons, CGAL::parameters::verbose(false)))
    throw io_error("cannot read '" + path + "': not a valid " + ext.substr(1) + " mesh file");
  TriangleSoup soup;
  soup.positions.reserve(points.size());
  for (const auto& p : points) soup.positions.emplace_back(p.x(), p.y(), p.z());
  soup.faces.reserve(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& poly = polygons[f];
    if (poly.size() != 3)
      throw invalid_input("'" + path + "': face " + std::to_string(f) + " has " + std::to_string(poly.size()) +
                          " vertices; only triangle meshes are supported");
    std::array<Index, 3> t;
    for (int k = 0; k < 3; ++k) {
      if (poly[k] >= points.size())
        throw invalid_input("'" + path + "': face " + std::to_string(f) + " refers to vertex " + std::to_string(poly[k]) +
                            " but the file has " + std::to_string(points.size()) + " vertices");
      t[k] = Index(poly[k]);
    }
    soup.faces.push_back(t);
  }
  return soup;
}

/// Reads and validates a surface mesh (see SurfaceMesh for the checks).
inline SurfaceMesh<> read_surface_mesh(const std::string& path, const SurfaceMeshOptions& opt = {}) {
  TriangleSoup soup = read_triangle_soup(path);
  try {
    return SurfaceMesh<>(std::move(soup.positions), std::move(soup.faces), opt);
  } catch (const invalid_input& e) {
    throw invalid_input("'" + path + "': " + e.what());
  }
}

/// One weight per vertex, one number per line (blank lines and lines
/// starting with '#' are skipped). Errors name the line.
inline std::vector<double> read_weights(const std::string& path, Index num_vertices) {
  io_detail::require_file(path);
  std::ifstream in(path);
  if (!in) throw io_error("cannot open '" + path + "'");
  std::vector<double> w;
  std::string line;
  for (Index lineno = 1; std::getline(in, line); ++lineno) {
    if (io::is_blank_or_comment(line)) continue;
    const auto fields = io::split_whitespace(line);
    double x;
    if (fields.size() != 1 || !io::parse_double(fields[0], x))
      throw invalid_input("'" + path + "' line " + std::to_string(lineno) + ": expected one number, got '" + line + "'");
    if (!std::isfinite(x))
      throw invalid_input("'" + path + "' line " + std::to_string(lineno) + ": weight '" + std::string(fields[0]) +
                          "' is not finite");
    w.push_back(x);
  }
  if (Index(w.size()) != num_vertices)
    throw invalid_input("'" + path + "' has " + std::to_string(w.size()) + " weights for " +
                        std::to_string(num_vertices) + " vertices");
  return w;
}

/// A numeric vertex property of a PLY file (ASCII or binary), e.g. "weight";
/// std::nullopt if the file has no such property.
inline std::optional<std::vector<double>> read_ply_vertex_property(const std::string& path,
                                                                   const std::string& name = "weight") {
  io_detail::require_file(path);
  std::ifstream in(path, std::ios::binary);
  CGAL::IO::internal::PLY_reader reader(false);
  if (!reader.init(in)) throw io_error("cannot read '" + path + "': not a PLY file");
  for (std::size_t i = 0; i < reader.number_of_elements(); ++i) {
    auto& element = reader.element(i);
    const bool is_vertex = element.name() == "vertex" || element.name() == "vertices";
    if (is_vertex && !element.has_property<double>(name.c_str())) {
      // integer-typed properties are not accepted as weights
      return std::nullopt;
    }
    std::vector<double> out;
    if (is_vertex) out.reserve(element.number_of_items());
    for (std::size_t j = 0; j < element.number_of_items(); ++j) {
      for (std::size_t k = 0; k < element.number_of_properties(); ++k) {
        element.property(k)->get(in);
        if (in.fail()) throw io_error("cannot read '" + path + "': truncated " + element.name() + " element " + std::to_string(j));
      }
      if (is_vertex) {
        double x = 0;
        element.assign(x, name.c_str());
        if (!std::isfinite(x))
          throw invalid_input("'" + path + "': vertex " + std::to_string(j) + " has a non-finite " + name);
        out.push_back(x);
      }
    }
    if (is_vertex) return out;
  }
  return std::nullopt;
}

/// Writes positions and faces with CGAL's writers (.off, .obj, .ply, .stl),
/// full double precision.
inline void write_surface_mesh(const std::string& path, std::span<const Vec<3>> positions,
                               std::span<const std::array<Index, 3>> faces) {
  std::vector<CGAL::Epick::Point_3> points;
  points.reserve(positions.size());
  for (const auto& p : positions) points.emplace_back(p[0], p[1], p[2]);
  std::vector<std::vector<std::size_t>> polygons;
  polygons.reserve(faces.size());
  for (const auto& f : faces) polygons.push_back({std::size_t(f[0]), std::size_t(f[1]), std::size_t(f[2])});
  if (!CGAL::IO::write_polygon_soup(path, points, polygons, CGAL::parameters::stream_precision(17)))
    throw io_error("cannot write '" + path + "'");
}
template <class Scalar>
void write_surface_mesh(const std::string& path, const SurfaceMesh<Scalar>& mesh) {
  write_surface_mesh(path, mesh.positions(), mesh.faces());
}

/// Writes a PLY file whose vertices carry a "weight" property (through a
/// CGAL::Surface_mesh and its PLY writer, which writes "v:" property maps).
template <class Scalar>
void write_ply_with_weights(const std::string& path, const SurfaceMesh<Scalar>& mesh, std::span<const double> weights,
                            bool binary = false) {
  using SM = CGAL::Surface_mesh<CGAL::Epick::Point_3>;
  SM sm;
  for (const auto& p : mesh.positions()) sm.add_vertex(CGAL::Epick::Point_3(p[0], p[1], p[2]));
  for (const auto& f : mesh.faces())
    if (sm.add_face(SM::Vertex_index(SM::size_type(f[0])), SM::Vertex_index(SM::size_type(f[1])),
                    SM::Vertex_index(SM::size_type(f[2]))) == SM::null_face())
      throw invalid_input("write_ply_with_weights: CGAL::Surface_mesh rejected a face (non-manifold connectivity)");
  auto w = sm.add_property_map<SM::Vertex_index, double>("v:weight", 0.0).first;
  for (std::size_t i = 0; i < weights.size(); ++i) w[SM::Vertex_index(SM::size_type(i))] = weights[i];
  std::ofstream out(path, binary ? std::ios::binary : std::ios::out);
  if (!out) throw io_error("cannot write '" + path + "'");
  if (binary) CGAL::IO::set_binary_mode(out);
  out.precision(17);
  if (!CGAL::IO::write_PLY(out, sm)) throw io_error("cannot write '" + path + "'");
}

}  // namespace pdm

#endif  // PDM_IO_MESH_IO_HPP
