#ifndef PDM_IO_VTK_HPP
#define PDM_IO_VTK_HPP
// ParaView's VTK XML formats, written without the VTK library:
//   write_vtp  a PolyData file (.vtp): points in R^3, vertex and polygon
//              cells, Float64 arrays on the points and on the cells (ASCII,
//              17 significant digits, so a reader gets the doubles back);
//   write_pvd  a collection file (.pvd) listing such files with their times,
//              which ParaView plays as an animation.
// The layout follows "VTK File Formats" (XML, PolyData and Collection).
// Cells are ordered as VTK orders them: all vertex cells, then all polygons;
// cell_data arrays have one tuple per cell in that order.
#include <charconv>
#include <cstdint>
#include <fstream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "pdm/core/errors.hpp"

namespace pdm::io {

/// A named Float64 data array of `components` values per tuple.
struct VtkArray {
  std::string name;
  int components = 1;
  std::vector<double> values;  ///< tuples one after the other
  std::size_t tuples() const { return components > 0 ? values.size() / std::size_t(components) : 0; }
};

/// A PolyData piece: points, vertex cells, polygon cells and their arrays.
struct VtkPolyData {
  std::vector<double> points;                  ///< x y z per point
  std::vector<std::int64_t> verts;             ///< point indices, one vertex cell each
  std::vector<std::int64_t> poly_connectivity; ///< the polygons' point indices, one after the other
  std::vector<std::int64_t> poly_offsets;      ///< end of each polygon in poly_connectivity
  std::vector<VtkArray> point_data, cell_data;

  std::size_t point_count() const { return points.size() / 3; }
  std::size_t cell_count() const { return verts.size() + poly_offsets.size(); }
  /// Appends a point, returning its index.
  std::int64_t add_point(double x, double y, double z) {
    points.insert(points.end(), {x, y, z});
    return std::int64_t(point_count() - 1);
  }
  /// Appends a polygon through the given point indices.
  void add_polygon(const std::vector<std::int64_t>& ids) {
    poly_connectivity.insert(poly_connectivity.end(), ids.begin(), ids.end());
    poly_offsets.push_back(std::int64_t(poly_connectivity.size()));
  }
};

/// One frame of a .pvd collection.
struct VtkFrame {
  double time = 0;
  std::string file;  ///< path relative to the .pvd file
};

namespace detail {

inline std::string vtk_number(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  return std::string(buf, r.ptr);
}

/// Escapes the XML attribute characters & < > " of a name.
inline std::string xml_attribute(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

template <class T>
void write_values(std::ostream& out, const std::vector<T>& values) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if constexpr (std::is_floating_point_v<T>)
      out << vtk_number(values[k]);
    else
      out << values[k];
    out << ((k + 1) % 9 == 0 || k + 1 == values.size() ? '\n' : ' ');
  }
}

template <class T>
void write_data_array(std::ostream& out, const char* type, const std::string& name, int components,
                      const std::vector<T>& values) {
  out << "        <DataArray type=\"" << type << "\" Name=\"" << xml_attribute(name) << "\"";
  if (components != 1) out << " NumberOfComponents=\"" << components << "\"";
  out << " format=\"ascii\">\n";
  write_values(out, values);
  out << "        </DataArray>\n";
}

inline void check_arrays(const std::vector<VtkArray>& arrays, std::size_t tuples, const char* where,
                         const std::string& path) {
  for (const auto& a : arrays)
    if (a.components < 1 || a.values.size() != tuples * std::size_t(a.components))
      throw invalid_input("write_vtp " + path + ": " + where + " array '" + a.name + "' has " +
                          std::to_string(a.values.size()) + " values, expected " + std::to_string(tuples) + " x " +
                          std::to_string(a.components));
}

/// Sizes and indices consistent, before anything is written.
inline void check_poly_data(const VtkPolyData& d, const std::string& path) {
  if (d.points.size() % 3 != 0)
    throw invalid_input("write_vtp " + path + ": " + std::to_string(d.points.size()) + " point coordinates, not x y z");
  const auto n = std::int64_t(d.point_count());
  auto check_index = [&](std::int64_t i, const char* what) {
    if (i < 0 || i >= n)
      throw invalid_input("write_vtp " + path + ": " + what + " point index " + std::to_string(i) + " not in [0, " +
                          std::to_string(n) + ")");
  };
  for (auto i : d.verts) check_index(i, "vertex");
  for (auto i : d.poly_connectivity) check_index(i, "polygon");
  std::int64_t last = 0;
  for (auto o : d.poly_offsets) {
    if (o < last || o > std::int64_t(d.poly_connectivity.size()))
      throw invalid_input("write_vtp " + path + ": polygon offset " + std::to_string(o) + " out of order");
    last = o;
  }
  if (last != std::int64_t(d.poly_connectivity.size()))
    throw invalid_input("write_vtp " + path + ": the polygon offsets do not end at the connectivity's size");
  check_arrays(d.point_data, d.point_count(), "point", path);
  check_arrays(d.cell_data, d.cell_count(), "cell", path);
}

inline void write_arrays(std::ostream& out, const char* tag, const std::vector<VtkArray>& arrays) {
  out << "      <" << tag << ">\n";
  for (const auto& a : arrays) write_data_array(out, "Float64", a.name, a.components, a.values);
  out << "      </" << tag << ">\n";
}

/// A <Verts> or <Polys> element: connectivity and offsets.
inline void write_cells(std::ostream& out, const char* tag, const std::vector<std::int64_t>& connectivity,
                        const std::vector<std::int64_t>& offsets) {
  out << "      <" << tag << ">\n";
  write_data_array(out, "Int64", "connectivity", 1, connectivity);
  write_data_array(out, "Int64", "offsets", 1, offsets);
  out << "      </" << tag << ">\n";
}

inline void close_checked(std::ofstream& out, const std::string& path) {
  out.close();
  if (!out) throw io_error("cannot write " + path);
}

}  // namespace detail

/// Writes `d` as a VTK XML PolyData file; throws invalid_input for
/// inconsistent sizes and io_error when the file cannot be written.
inline void write_vtp(const std::string& path, const VtkPolyData& d) {
  detail::check_poly_data(d, path);
  std::ofstream out(path);
  if (!out) throw io_error("cannot write " + path);
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <PolyData>\n"
      << "    <Piece NumberOfPoints=\"" << d.point_count() << "\" NumberOfVerts=\"" << d.verts.size()
      << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << d.poly_offsets.size() << "\">\n";
  detail::write_arrays(out, "PointData", d.point_data);
  detail::write_arrays(out, "CellData", d.cell_data);
  out << "      <Points>\n";
  detail::write_data_array(out, "Float64", "Points", 3, d.points);
  out << "      </Points>\n";
  std::vector<std::int64_t> vert_offsets(d.verts.size());
  for (std::size_t k = 0; k < vert_offsets.size(); ++k) vert_offsets[k] = std::int64_t(k + 1);
  detail::write_cells(out, "Verts", d.verts, vert_offsets);
  detail::write_cells(out, "Polys", d.poly_connectivity, d.poly_offsets);
  out << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  detail::close_checked(out, path);
}

/// Writes a .pvd collection of the frames (one DataSet per frame, part 0).
inline void write_pvd(const std::string& path, const std::vector<VtkFrame>& frames) {
  std::ofstream out(path);
  if (!out) throw io_error("cannot write " + path);
  out << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
  for (const auto& f : frames)
    out << "    <DataSet timestep=\"" << detail::vtk_number(f.time) << "\" group=\"\" part=\"0\" file=\""
        << detail::xml_attribute(f.file) << "\"/>\n";
  out << "  </Collection>\n</VTKFile>\n";
  detail::close_checked(out, path);
}

}  // namespace pdm::io

#endif  // PDM_IO_VTK_HPP
