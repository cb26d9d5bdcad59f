// The extrinsic Delaunay flips before a well-centered optimization: on a
// planar point set they reach the core's exact weighted Delaunay flips with
// zero weights (the Delaunay triangulation), caps between bent faces stay.
#include <gtest/gtest.h>

#include <set>

#include "meshing/meshing_fixtures.hpp"
#include "pdm/meshing/edge_flips.hpp"
#include "pdm/surface/delaunay.hpp"

using namespace pdm_test;

namespace {
std::set<std::pair<Index, Index>> edge_set(const pdm::SurfaceMesh<>& m) {
  std::set<std::pair<Index, Index>> s;
  for (const auto& e : m.edges()) s.insert({e[0], e[1]});
  return s;
}
}  // namespace

TEST(EdgeFlips, PlanarMeshBecomesTheDelaunayTriangulation) {
  const auto input = grid_mesh(8, 8, 0.35, 4);
  const auto flipped = pdm::meshing::flip_non_delaunay_edges(input);
  pdm::WeightedTriangulation<> wt(input);
  const auto report = pdm::make_weighted_delaunay(wt);  // exact predicates, zero weights
  ASSERT_TRUE(report.hidden_vertices.empty());
  ASSERT_GT(report.flips, 0);
  EXPECT_EQ(edge_set(flipped), edge_set(wt.mesh()));
  EXPECT_EQ(flipped.num_faces(), input.num_faces());
}

TEST(EdgeFlips, CapBetweenBentFacesIsKept) {
  // a cap (angle ~ 170° at vertex 2) across edge (0, 1) from a face bent by 60°
  const pdm::PointList<3> p{{0, 0, 0}, {2, 0, 0}, {1, 0.1, 0}, {1, -0.5, 0.5 * std::sqrt(3.0) * 1}};
  const pdm::SurfaceMesh<> bent(p, Faces{{0, 1, 2}, {1, 0, 3}});
  EXPECT_EQ(edge_set(pdm::meshing::flip_non_delaunay_edges(bent, 20)), edge_set(bent));
  // flat: flipped to (2, 3)
  pdm::PointList<3> q = p;
  q[3] = V3(1, -0.5, 0);
  const pdm::SurfaceMesh<> flat(q, Faces{{0, 1, 2}, {1, 0, 3}});
  const auto f = pdm::meshing::flip_non_delaunay_edges(flat, 20);
  EXPECT_TRUE(edge_set(f).count({2, 3}));
  EXPECT_FALSE(edge_set(f).count({0, 1}));
}

TEST(EdgeFlips, CallersFaceTestCanRefuseAFlip) {
  // the flat cap above: flipped to (2, 3) unless the caller refuses a new face
  const pdm::PointList<3> q{{0, 0, 0}, {2, 0, 0}, {1, 0.1, 0}, {1, -0.5, 0}};
  const pdm::SurfaceMesh<> flat(q, Faces{{0, 1, 2}, {1, 0, 3}});
  std::vector<V3> normals;
  const pdm::meshing::FaceTest record = [&](const V3& a, const V3& b, const V3& c) {
    normals.push_back((b - a).cross(c - a));
    return true;
  };
  EXPECT_TRUE(edge_set(pdm::meshing::flip_non_delaunay_edges(flat, 20, record)).count({2, 3}));
  ASSERT_EQ(normals.size(), 2u);  // the two new faces, oriented like the old ones (+z)
  for (const auto& n : normals) EXPECT_GT(n[2], 0);
  const pdm::meshing::FaceTest refuse = [](const V3&, const V3&, const V3&) { return false; };
  EXPECT_EQ(edge_set(pdm::meshing::flip_non_delaunay_edges(flat, 20, refuse)), edge_set(flat));
}
