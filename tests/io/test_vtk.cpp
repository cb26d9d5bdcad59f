// pdm/io/vtk.hpp: the PolyData and Collection files parse as XML (expat), have
// the structure ParaView reads, every array the declared size, and give back
// the doubles written bit for bit; inconsistent input is rejected before a
// file is written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "pdm/io/vtk.hpp"
#include "support/vtk_read.hpp"

namespace {

namespace fs = std::filesystem;
using pdm::io::VtkArray;
using pdm::io::VtkPolyData;

struct Vtk : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("pdm_vtk_" + std::to_string(::getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
};

/// Two triangles sharing an edge, their 4 corners as vertex cells too, and
/// random values (with extreme magnitudes) in every array.
VtkPolyData two_triangles(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  VtkPolyData d;
  for (int k = 0; k < 4; ++k) d.verts.push_back(d.add_point(u(rng), u(rng) * 1e-300, u(rng) * 1e300));
  d.add_polygon({0, 1, 2});
  d.add_polygon({2, 1, 3});
  VtkArray velocity{"velocity", 3, {}}, pressure{"pressure", 1, {}}, id{"cell id", 1, {}};
  for (int k = 0; k < 12; ++k) velocity.values.push_back(u(rng) / 3);
  for (int k = 0; k < 4; ++k) pressure.values.push_back(std::exp(40 * u(rng)));
  for (int k = 0; k < 6; ++k) id.values.push_back(k);
  d.point_data = {velocity, pressure};
  d.cell_data = {id};
  return d;
}

TEST_F(Vtk, PolyDataReadsBackWithItsSizesAndExactValues) {
  std::mt19937 rng(3);
  const auto d = two_triangles(rng);
  const auto path = (dir / "t.vtp").string();
  pdm::io::write_vtp(path, d);
  const auto c = pdm_test::read_vtp(path);
  EXPECT_EQ(c.points, 4u);
  EXPECT_EQ(c.verts, 4u);
  EXPECT_EQ(c.polys, 2u);
  EXPECT_EQ(c.coordinates, d.points);
  ASSERT_EQ(c.point_data.count("velocity"), 1u);
  EXPECT_EQ(c.point_data.at("velocity").components, 3);
  EXPECT_EQ(c.point_data.at("velocity").values, d.point_data[0].values);
  EXPECT_EQ(c.point_data.at("pressure").values, d.point_data[1].values);
  EXPECT_EQ(c.cell_data.at("cell id").values, d.cell_data[0].values);
  EXPECT_EQ(c.poly_connectivity, (std::vector<double>{0, 1, 2, 2, 1, 3}));
  EXPECT_EQ(c.poly_offsets, (std::vector<double>{3, 6}));
  EXPECT_EQ(c.vert_connectivity, (std::vector<double>{0, 1, 2, 3}));
  EXPECT_EQ(c.vert_offsets, (std::vector<double>{1, 2, 3, 4}));
}

TEST_F(Vtk, NamesAreEscapedAndAnEmptyPieceIsValid) {
  VtkPolyData d;
  d.point_data = {{"a<b & \"c\"", 1, {}}};
  const auto path = (dir / "empty.vtp").string();
  pdm::io::write_vtp(path, d);
  const auto c = pdm_test::read_vtp(path);
  EXPECT_EQ(c.points, 0u);
  EXPECT_EQ(c.point_data.count("a<b & \"c\""), 1u);
}

TEST_F(Vtk, InconsistentDataIsRejectedNamingIt) {
  std::mt19937 rng(4);
  const auto path = (dir / "bad.vtp").string();
  auto expect_message = [&](const VtkPolyData& d, const std::string& part) {
    try {
      pdm::io::write_vtp(path, d);
      ADD_FAILURE() << "no exception for " << part;
    } catch (const pdm::invalid_input& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(path)) << "a file was written for " << part;
  };
  auto d = two_triangles(rng);
  d.point_data[1].values.pop_back();
  expect_message(d, "point array 'pressure' has 3 values, expected 4 x 1");
  d = two_triangles(rng);
  d.cell_data[0].values.push_back(0);
  expect_message(d, "cell array 'cell id'");
  d = two_triangles(rng);
  d.poly_connectivity[4] = 4;
  expect_message(d, "polygon point index 4 not in [0, 4)");
  d = two_triangles(rng);
  d.verts.push_back(-1);
  expect_message(d, "vertex point index -1");
  d = two_triangles(rng);
  d.poly_offsets = {4, 3};
  expect_message(d, "polygon offset 3 out of order");
  d = two_triangles(rng);
  d.points.pop_back();
  expect_message(d, "point coordinates, not x y z");
}

TEST_F(Vtk, CollectionListsTheFramesWithTheirTimes) {
  const std::vector<pdm::io::VtkFrame> frames{{0.0, "frame_000000.vtp"}, {0.1, "frame_000010.vtp"}, {1.0 / 3, "a&b.vtp"}};
  const auto path = (dir / "f.pvd").string();
  pdm::io::write_pvd(path, frames);
  const auto entries = pdm_test::read_pvd(path);
  ASSERT_EQ(entries.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(entries[k].time, frames[k].time);
    EXPECT_EQ(entries[k].file, frames[k].file);
  }
}

TEST_F(Vtk, UnwritablePathIsAnIoError) {
  EXPECT_THROW(pdm::io::write_vtp((dir / "missing" / "x.vtp").string(), VtkPolyData{}), pdm::io_error);
  EXPECT_THROW(pdm::io::write_pvd((dir / "missing" / "x.pvd").string(), {}), pdm::io_error);
}

TEST(XmlReader, RejectsDocumentsThatAreNotWellFormed) {
  // The checker itself must be able to fail: mismatched tags, an unclosed
  // element, an unescaped '&' in an attribute.
  EXPECT_THROW(pdm_test::parse_xml("<a><b></a></b>"), std::runtime_error);
  EXPECT_THROW(pdm_test::parse_xml("<VTKFile><PolyData>"), std::runtime_error);
  EXPECT_THROW(pdm_test::parse_xml("<a name=\"x & y\"/>"), std::runtime_error);
  EXPECT_NO_THROW(pdm_test::parse_xml("<?xml version=\"1.0\"?>\n<a name=\"x &amp; y\"><b/></a>"));
}

}  // namespace
