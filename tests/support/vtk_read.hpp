#ifndef PDM_TESTS_SUPPORT_VTK_READ_HPP
#define PDM_TESTS_SUPPORT_VTK_READ_HPP
// Reading back the VTK XML files pdm writes (PolyData .vtp, Collection .pvd)
// as ParaView would: the XML must be well-formed (expat, xml_tree.hpp), the
// element structure that of "VTK File Formats", and every DataArray must hold
// exactly NumberOf... tuples of NumberOfComponents values. A violation throws
// std::runtime_error saying which.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/tool_run.hpp"
#include "support/xml_tree.hpp"

namespace pdm_test {

struct VtpArray {
  int components = 1;
  std::vector<double> values;
};

struct VtpContent {
  std::size_t points = 0, verts = 0, polys = 0;
  std::vector<double> coordinates;  ///< 3 per point
  std::map<std::string, VtpArray> point_data, cell_data;
  std::vector<double> vert_connectivity, vert_offsets, poly_connectivity, poly_offsets;
};

namespace detail {

inline std::size_t count_attribute(const XmlElement& e, const std::string& key) {
  const std::string& s = e.attribute(key);
  std::size_t used = 0;
  const long long v = std::stoll(s, &used);
  if (used != s.size() || v < 0) throw std::runtime_error(key + "=\"" + s + "\" is not a count");
  return std::size_t(v);
}

/// A DataArray with `tuples` tuples; returns its values.
inline VtpArray read_data_array(const XmlElement& a, std::size_t tuples, const std::string& where) {
  if (a.name != "DataArray") throw std::runtime_error(where + ": <" + a.name + "> where a DataArray belongs");
  VtpArray out;
  if (a.attributes.count("NumberOfComponents")) out.components = int(count_attribute(a, "NumberOfComponents"));
  if (a.attribute("format") != "ascii") throw std::runtime_error(where + ": not ascii");
  out.values = xml_numbers(a);
  if (out.values.size() != tuples * std::size_t(out.components))
    throw std::runtime_error(where + " array " + a.attribute("Name") + ": " + std::to_string(out.values.size()) +
                             " values for " + std::to_string(tuples) + " tuples of " + std::to_string(out.components));
  return out;
}

inline std::map<std::string, VtpArray> read_arrays(const XmlElement& parent, std::size_t tuples) {
  std::map<std::string, VtpArray> m;
  for (const auto& a : parent.children) m[a.attribute("Name")] = read_data_array(a, tuples, parent.name);
  return m;
}

/// connectivity and offsets of <Verts> or <Polys> with `cells` cells; the
/// offsets must rise to the connectivity's size and every index name a point.
inline void read_cells(const XmlElement& e, std::size_t cells, std::size_t points, std::vector<double>& connectivity,
                       std::vector<double>& offsets) {
  std::map<std::string, const XmlElement*> byname;
  for (const auto& a : e.children) byname[a.attribute("Name")] = &a;
  if (!byname.count("connectivity") || !byname.count("offsets"))
    throw std::runtime_error("<" + e.name + "> lacks connectivity or offsets");
  offsets = read_data_array(*byname["offsets"], cells, e.name).values;
  connectivity = xml_numbers(*byname["connectivity"]);
  double last = 0;
  for (double o : offsets) {
    if (o < last) throw std::runtime_error("<" + e.name + "> offsets decrease");
    last = o;
  }
  if (last != double(connectivity.size()))
    throw std::runtime_error("<" + e.name + "> offsets end at " + std::to_string(last) + ", connectivity has " +
                             std::to_string(connectivity.size()));
  for (double i : connectivity)
    if (i < 0 || i >= double(points)) throw std::runtime_error("<" + e.name + "> point index out of range");
}

}  // namespace detail

inline VtpContent read_vtp(const std::string& path) {
  const XmlElement root = parse_xml(slurp(path));
  if (root.name != "VTKFile" || root.attribute("type") != "PolyData")
    throw std::runtime_error(path + ": not a VTKFile of type PolyData");
  const XmlElement& piece = root.child("PolyData").child("Piece");
  VtpContent c;
  c.points = detail::count_attribute(piece, "NumberOfPoints");
  c.verts = detail::count_attribute(piece, "NumberOfVerts");
  c.polys = detail::count_attribute(piece, "NumberOfPolys");
  c.point_data = detail::read_arrays(piece.child("PointData"), c.points);
  c.cell_data = detail::read_arrays(piece.child("CellData"), c.verts + c.polys);
  const auto& pts = piece.child("Points").child("DataArray");
  const auto coords = detail::read_data_array(pts, c.points, "Points");
  if (coords.components != 3) throw std::runtime_error(path + ": points need 3 components");
  c.coordinates = coords.values;
  detail::read_cells(piece.child("Verts"), c.verts, c.points, c.vert_connectivity, c.vert_offsets);
  detail::read_cells(piece.child("Polys"), c.polys, c.points, c.poly_connectivity, c.poly_offsets);
  return c;
}

struct PvdEntry {
  double time = 0;
  std::string file;
};

inline std::vector<PvdEntry> read_pvd(const std::string& path) {
  const XmlElement root = parse_xml(slurp(path));
  if (root.name != "VTKFile" || root.attribute("type") != "Collection")
    throw std::runtime_error(path + ": not a VTKFile of type Collection");
  std::vector<PvdEntry> out;
  for (const auto& d : root.child("Collection").children) {
    if (d.name != "DataSet") throw std::runtime_error(path + ": <" + d.name + "> in the collection");
    out.push_back({std::stod(d.attribute("timestep")), d.attribute("file")});
  }
  return out;
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_VTK_READ_HPP
