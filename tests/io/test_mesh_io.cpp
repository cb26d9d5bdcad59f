// Mesh files through CGAL's readers/writers (OFF, OBJ, PLY), weights from a
// text file or a PLY vertex property, and the validation errors that name the
// offending element (non-manifold, non-orientable, degenerate input).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "pdm/io/mesh_io.hpp"

namespace {

namespace fs = std::filesystem;
using pdm::Index;
using V3 = pdm::Vec<3>;

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() / ("pdm-mesh-io-" + std::to_string(::getpid()) + "-" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

/// An octahedron with perturbed vertices (non-representable decimals).
pdm::SurfaceMesh<> octahedron() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  pdm::PointList<3> p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (auto& x : p) x += V3(u(rng), u(rng), u(rng)) / 3;
  std::vector<std::array<Index, 3>> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                         {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return pdm::SurfaceMesh<>(std::move(p), std::move(f));
}

/// Runs f, expects pdm::invalid_input whose message contains every needle.
template <class F>
void expect_invalid(F&& f, std::initializer_list<const char*> needles) {
  try {
    f();
    ADD_FAILURE() << "no pdm::invalid_input thrown";
  } catch (const pdm::invalid_input& e) {
    for (const char* n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
  }
}

std::string off(const std::vector<V3>& p, const std::vector<std::vector<int>>& f) {
  std::ostringstream s;
  s.precision(17);
  s << "OFF\n" << p.size() << ' ' << f.size() << " 0\n";
  for (const auto& x : p) s << x[0] << ' ' << x[1] << ' ' << x[2] << '\n';
  for (const auto& t : f) {
    s << t.size();
    for (int v : t) s << ' ' << v;
    s << '\n';
  }
  return s.str();
}

}  // namespace

TEST(MeshIO, RoundTripThroughCgalWriters) {
  TempDir tmp;
  const auto m = octahedron();
  for (const char* ext : {".off", ".obj", ".ply"}) {
    const std::string path = tmp.path(std::string("oct") + ext);
    pdm::write_surface_mesh(path, m);
    const auto r = pdm::read_surface_mesh(path);
    ASSERT_EQ(r.num_vertices(), m.num_vertices()) << ext;
    ASSERT_EQ(r.num_faces(), m.num_faces()) << ext;
    for (Index v = 0; v < m.num_vertices(); ++v) EXPECT_EQ(r.position(v), m.position(v)) << ext << " vertex " << v;
    for (Index f = 0; f < m.num_faces(); ++f) EXPECT_EQ(r.face(f), m.face(f)) << ext << " face " << f;
    for (Index e = 0; e < m.num_edges(); ++e) EXPECT_EQ(r.edge(e), m.edge(e)) << ext;
  }
}

TEST(MeshIO, ReadsCgalDataMeshesInFileOrder) {
  // the OFF header and the first vertex / face of CGAL's sphere.off, read by hand
  const std::string path = "/usr/share/doc/libcgal-dev/data.tar.gz";
  ASSERT_TRUE(fs::exists(path) || fs::exists("/usr/share/doc/libcgal-demo/data.tar.gz")) << "install libcgal-demo";
  TempDir tmp;
  const std::string tarball = fs::exists(path) ? path : "/usr/share/doc/libcgal-demo/data.tar.gz";
  ASSERT_EQ(std::system(("tar xzf '" + tarball + "' -C '" + tmp.dir.string() + "' data/meshes/sphere.off").c_str()), 0);
  const std::string file = tmp.path("data/meshes/sphere.off");
  std::ifstream in(file);
  std::string magic;
  Index nv, nf, ne;
  in >> magic >> nv >> nf >> ne;
  V3 p0;
  in >> p0[0] >> p0[1] >> p0[2];
  const auto m = pdm::read_surface_mesh(file);
  EXPECT_EQ(m.num_vertices(), nv);
  EXPECT_EQ(m.num_faces(), nf);
  EXPECT_EQ(m.position(0), p0);
  EXPECT_EQ(m.num_vertices() - m.num_edges() + m.num_faces(), 2);  // a sphere
}

TEST(MeshIO, WeightsFromPlyVertexProperty) {
  TempDir tmp;
  const auto m = octahedron();
  const std::vector<double> w = {0.1, -0.25, 1.0 / 3, 2e-3, -7.5, 0.0};
  for (bool binary : {false, true}) {
    const std::string path = tmp.path(binary ? "w_bin.ply" : "w_ascii.ply");
    pdm::write_ply_with_weights(path, m, w, binary);
    const auto r = pdm::read_ply_vertex_property(path, "weight");
    ASSERT_TRUE(r.has_value());
    ASSERT_EQ(r->size(), w.size());
    for (std::size_t i = 0; i < w.size(); ++i) EXPECT_EQ((*r)[i], w[i]) << i;
    EXPECT_FALSE(pdm::read_ply_vertex_property(path, "temperature").has_value());
    const auto mesh = pdm::read_surface_mesh(path);  // the mesh part reads too
    EXPECT_EQ(mesh.num_faces(), m.num_faces());
  }
}

TEST(MeshIO, WeightsFromTextFile) {
  TempDir tmp;
  const auto w = pdm::read_weights(tmp.write("w.txt", "# weights\n0.5\n\n-1e-3\n  2\n"), 3);
  EXPECT_EQ(w, (std::vector<double>{0.5, -1e-3, 2}));
  expect_invalid([&] { pdm::read_weights(tmp.write("a.txt", "1\n2\nabc\n"), 3); }, {"line 3", "abc"});
  expect_invalid([&] { pdm::read_weights(tmp.write("b.txt", "1\n2 3\n"), 2); }, {"line 2"});
  expect_invalid([&] { pdm::read_weights(tmp.write("c.txt", "1\nnan\n"), 2); }, {"line 2", "not finite"});
  expect_invalid([&] { pdm::read_weights(tmp.write("d.txt", "1\n2\n"), 3); }, {"2 weights for 3 vertices"});
  EXPECT_THROW(pdm::read_weights(tmp.path("missing.txt"), 3), pdm::io_error);
}

TEST(MeshIO, UnreadableFiles) {
  TempDir tmp;
  EXPECT_THROW(pdm::read_surface_mesh(tmp.path("missing.off")), pdm::io_error);
  EXPECT_THROW(pdm::read_surface_mesh(tmp.write("garbage.off", "this is not a mesh\n")), pdm::io_error);
  EXPECT_THROW(pdm::read_surface_mesh(tmp.write("mesh.xyz", "OFF\n")), pdm::io_error);
  expect_invalid([&] { pdm::read_surface_mesh(tmp.write("quad.off", off({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2, 3}}))); },
                 {"face 0 has 4 vertices"});
}

TEST(MeshIO, InvalidMeshesNameTheElement) {
  TempDir tmp;
  const std::vector<V3> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  // three faces on edge (0, 1)
  expect_invalid([&] {
    pdm::read_surface_mesh(tmp.write("fin.off", off({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                                                    {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}})));
  }, {"non-manifold edge (0, 1)", "faces"});
  // two triangles touching at vertex 2 only (a bowtie)
  expect_invalid([&] {
    pdm::read_surface_mesh(tmp.write("bowtie.off", off({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0, 2, 0}, {1, 2, 0}},
                                                       {{0, 1, 2}, {2, 4, 3}})));
  }, {"non-manifold vertex 2"});
  // the two faces disagree on the direction of edge (0, 2)
  // ((0,1,2) runs 2->0, and so does (2,0,3))
  expect_invalid([&] { pdm::read_surface_mesh(tmp.write("flip.off", off(square, {{0, 1, 2}, {2, 0, 3}}))); },
                 {"inconsistent orientation", "edge (0, 2)"});
  // zero-area triangle (collinear vertices)
  expect_invalid([&] {
    pdm::read_surface_mesh(tmp.write("flat.off", off({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}}, {{0, 3, 1}, {0, 1, 2}})));
  }, {"face 1", "degenerate"});
  // repeated vertex, out-of-range index, isolated vertex
  expect_invalid([&] { pdm::read_surface_mesh(tmp.write("rep.off", off(square, {{0, 1, 1}}))); }, {"face 0", "repeats"});
  // (CGAL's OFF reader may itself refuse an index out of range: test the mesh directly)
  expect_invalid([&] { pdm::SurfaceMesh<> m(pdm::PointList<3>(square.begin(), square.end()), {{0, 1, 7}}); },
                 {"face 0", "vertex 7"});
  expect_invalid([&] { pdm::read_surface_mesh(tmp.write("iso.off", off(square, {{0, 1, 2}}))); }, {"vertex 3", "isolated"});
  // the error carries the file name
  expect_invalid([&] { pdm::read_surface_mesh(tmp.write("named.off", off(square, {{0, 1, 1}}))); }, {"named.off"});
}

TEST(MeshIO, InconsistentOrientationCanBeRepaired) {
  // (0,1,2) and (0,3,2) both run 2 -> 0 along edge (0, 2)
  const pdm::PointList<3> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<std::array<Index, 3>> f = {{0, 1, 2}, {0, 3, 2}};
  expect_invalid([&] { pdm::SurfaceMesh<> m(p, f); }, {"inconsistent orientation", "edge (0, 2)", "reorient"});
  pdm::SurfaceMeshOptions opt;
  opt.reorient = true;
  pdm::SurfaceMesh<> m(p, f, opt);
  EXPECT_EQ(m.face(0), (std::array<Index, 3>{0, 1, 2}));
  EXPECT_EQ(m.face(1), (std::array<Index, 3>{0, 2, 3}));  // flipped to agree with face 0
}

TEST(MeshIO, NonOrientableMobiusStrip) {
  const int n = 6;
  pdm::PointList<3> p;
  auto point = [](double t, double s) {
    return V3((2 + s * std::cos(t / 2)) * std::cos(t), (2 + s * std::cos(t / 2)) * std::sin(t), s * std::sin(t / 2));
  };
  for (int i = 0; i < n; ++i) p.push_back(point(2 * M_PI * i / n, 0.5));   // top rail t_i = i
  for (int i = 0; i < n; ++i) p.push_back(point(2 * M_PI * i / n, -0.5));  // bottom rail b_i = n + i
  std::vector<std::array<Index, 3>> f;
  for (int i = 0; i < n; ++i) {
    const Index t = i, b = n + i;
    // after a full turn the rails swap: t_n = b_0, b_n = t_0
    const Index t1 = i + 1 < n ? i + 1 : n, b1 = i + 1 < n ? n + i + 1 : 0;
    f.push_back({t, b, t1});
    f.push_back({b, b1, t1});
  }
  for (bool reorient : {false, true}) {
    pdm::SurfaceMeshOptions opt;
    opt.reorient = reorient;
    expect_invalid([&] { pdm::SurfaceMesh<> m(p, f, opt); }, {"not orientable"});
  }
}

TEST(MeshIO, CgalDegenerateTriangleMesh) {
  // degtri_sliding.off from CGAL's data set has a zero-area face
  const std::string tarball = fs::exists("/usr/share/doc/libcgal-dev/data.tar.gz") ? "/usr/share/doc/libcgal-dev/data.tar.gz"
                                                                                  : "/usr/share/doc/libcgal-demo/data.tar.gz";
  TempDir tmp;
  ASSERT_EQ(std::system(("tar xzf '" + tarball + "' -C '" + tmp.dir.string() + "' data/meshes/degtri_sliding.off").c_str()), 0);
  expect_invalid([&] { pdm::read_surface_mesh(tmp.path("data/meshes/degtri_sliding.off")); }, {"face", "degenerate"});
}
