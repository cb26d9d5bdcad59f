// ClippedPowerDiagram<3> (the per-cell clipping construction) cell by cell
// against PowerDiagram<3> (CGAL's regular triangulation): volumes, centroids,
// second moments, boundary parts, facet areas and centroids, the hidden sites
// and the set of facets of positive area; on random, weighted (many hidden
// sites), clustered and lattice (cospherical, exact ties) sites, in a box, a
// convex polytope and a torus. Then the identities of the construction alone:
// Σ V = |Ω|, A_ij seen from i equals A_ji seen from j, one thread against two
// bit for bit, and solve_capacities on either construction.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstring>
#include <map>
#include <random>
#include <tuple>

#include "pdm/power/clipped_power_diagram.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/centroidal.hpp"
#include "support/power_checks.hpp"

using namespace pdm_test;

namespace {

using V3 = pdm::Vec<3>;
using Clipped = pdm::ClippedPowerDiagram<3>;

static_assert(pdm::MovableComplex<Clipped>);
static_assert(pdm::EmbeddedComplex<Clipped>);
static_assert(pdm::SpatiallyOrderedComplex<Clipped>);

// Every comparison is relative, at the scale where both constructions round:
// ℓ_i = max(V_i^(1/3), the distance from q_i to its nearest neighbour), since
// corners are computed relative to the sites, so ℓ_i³ for volumes, ℓ_i for
// positions, ℓ_i² for areas, ℓ_i^5 for second moments. A centroid of a facet
// (or boundary part) of area A is a moment divided by A, and CGAL's moments
// are sums of signed orthoschemes of size ~ℓ_i² that cancel down to A: its
// positions are compared at ℓ_i max(1, ℓ_i²/A), cell centroids at
// ℓ_i max(1, ℓ_i³/V_i).
constexpr double rel = 1e-12;

using FacetKey = std::tuple<pdm::Index, pdm::Index, long, long, long>;
template <class C>
std::map<FacetKey, pdm::Facet<3>> facet_map(const C& c) {
  std::map<FacetKey, pdm::Facet<3>> m;
  for (const auto& f : c.facets()) {
    const FacetKey key{f.i, f.j, std::lround(f.shift[0] * 1e6), std::lround(f.shift[1] * 1e6), std::lround(f.shift[2] * 1e6)};
    EXPECT_TRUE(m.emplace(key, f).second) << "facet " << f.i << "-" << f.j << " twice";
  }
  return m;
}

/// Returns the number of hidden sites.
template <class Dom>
int expect_same_as_cgal(const Dom& domain, const pdm::PointList<3>& q, const std::vector<double>& w) {
  const pdm::PowerDiagram<3> ref(domain, q, w);
  const Clipped c(domain, q, w);
  const pdm::Index n = ref.size();
  int hidden = 0, mismatches = 0;
  std::map<std::string, double> worst;
  auto near = [&](double a, double b, double scale, const char* what, pdm::Index i) {
    worst[what] = std::max(worst[what], std::abs(a - b) / scale);
    if (std::abs(a - b) <= rel * scale) return;
    if (++mismatches <= 10) ADD_FAILURE() << what << " of cell " << i << ": clipped " << a << " CGAL " << b;
  };
  std::vector<double> scale(std::size_t(n), 0);
  for (pdm::Index i = 0; i < n; ++i)
    if (!ref.is_hidden(i)) scale[std::size_t(i)] = std::cbrt(ref.volume(i));
  {
    std::vector<double> nearest(std::size_t(n), std::numeric_limits<double>::infinity());
    for (const auto& f : ref.facets())
      for (pdm::Index s : {f.i, f.j}) nearest[std::size_t(s)] = std::min(nearest[std::size_t(s)], f.length);
    for (pdm::Index i = 0; i < n; ++i)
      if (std::isfinite(nearest[std::size_t(i)])) scale[std::size_t(i)] = std::max(scale[std::size_t(i)], nearest[std::size_t(i)]);
  }
  auto cancelling = [](double l, double area) { return l * std::max(1.0, l * l / std::max(std::abs(area), 1e-300)); };
  for (pdm::Index i = 0; i < n; ++i) {
    EXPECT_EQ(c.is_hidden(i), ref.is_hidden(i)) << "site " << i;
    if (ref.is_hidden(i) || c.is_hidden(i)) {
      hidden += ref.is_hidden(i);
      continue;
    }
    const double v = ref.volume(i), h = scale[std::size_t(i)];
    near(c.volume(i), v, h * h * h, "volume", i);
    near(c.second_moment(i), ref.second_moment(i), h * h * h * h * h, "second moment", i);
    for (int k = 0; k < 3; ++k) near(c.centroid(i)[k], ref.centroid(i)[k], h * std::max(1.0, h * h * h / v), "centroid", i);
    near(c.boundary_area(i), ref.boundary_area(i), h * h, "boundary area", i);
    for (int k = 0; k < 3; ++k) near(c.boundary_normal_integral(i)[k], ref.boundary_normal_integral(i)[k], h * h, "boundary normal", i);
    if (ref.boundary_area(i) > 1e-9 * h * h)
      for (int k = 0; k < 3; ++k)
        near(c.boundary_centroid(i)[k], ref.boundary_centroid(i)[k], cancelling(h, ref.boundary_area(i)), "boundary centroid", i);
    EXPECT_EQ(c.neighbour_count(i), ref.neighbour_count(i)) << "site " << i;
  }
  // The facets of positive area: the same set, the same measures.
  const auto mine = facet_map(c), theirs = facet_map(ref);
  auto positive = [&](const pdm::Facet<3>& f) {
    const double h = std::max(scale[std::size_t(f.i)], scale[std::size_t(f.j)]);
    return std::abs(f.area) > 1e-9 * h * h;
  };
  for (const auto& [key, f] : theirs) {
    if (!positive(f)) continue;
    const auto it = mine.find(key);
    if (it == mine.end()) {
      if (++mismatches <= 10) ADD_FAILURE() << "facet " << f.i << "-" << f.j << " (area " << f.area << ") missing";
      continue;
    }
    const double h = scale[std::size_t(f.i)];
    near(it->second.area, f.area, h * h, "facet area", f.i);
    near(it->second.length, f.length, h, "facet length", f.i);
    for (int k = 0; k < 3; ++k) near(it->second.centroid[k], f.centroid[k], cancelling(h, f.area), "facet centroid", f.i);
  }
  for (const auto& [key, f] : mine)
    if (positive(f) && !theirs.count(key) && ++mismatches <= 10)
      ADD_FAILURE() << "extra facet " << f.i << "-" << f.j << " (area " << f.area << ")";
  for (const auto& [what, r] : worst) std::printf("  worst %s: %.3g\n", what.c_str(), r);
  EXPECT_EQ(mismatches, 0);
  double total = 0;
  for (pdm::Index i = 0; i < n; ++i) total += c.volume(i);
  EXPECT_NEAR(total, domain.volume(), 1e-12 * domain.volume()) << "Σ V_i = |Ω|";
  return hidden;
}


pdm::ConvexPolytope<3> slanted_polytope() {
  // a cube with two corners cut off by slanted planes
  std::vector<pdm::HalfSpace<3>> h;
  for (int k = 0; k < 3; ++k) {
    V3 n = V3::Zero();
    n[k] = -1;
    h.push_back({n, 0});
    n[k] = 1;
    h.push_back({n, 1});
  }
  h.push_back({V3(1, 1, 1), 2.4});
  h.push_back({V3(-1, 0.5, -0.3), 0.2});
  return pdm::ConvexPolytope<3>(h);
}

template <class Dom>
pdm::PointList<3> points_in(const Dom& d, int n, std::mt19937_64& rng) {
  pdm::PointList<3> q;
  const auto lo = d.lower(), hi = d.upper();
  std::uniform_real_distribution<double> u(0, 1);
  while (int(q.size()) < n) {
    V3 x;
    for (int k = 0; k < 3; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * (0.01 + 0.98 * u(rng));
    bool inside = d.contains(x);
    if constexpr (!Dom::is_periodic)
      for (const auto& h : d.halfspaces()) inside = inside && h.signed_distance(x) < -1e-6;
    if (inside) q.push_back(x);
  }
  return q;
}

TEST(Clipped3D, RandomInBoxMatchesCgal) {
  std::mt19937_64 rng(1);
  const pdm::Box<3> box(V3(-1, 0, 2), V3(1, 0.5, 3));
  const auto q = points_in(box, 2000, rng);
  expect_same_as_cgal(box, q, std::vector<double>(q.size(), 0.0));
  const auto w = random_weights(int(q.size()), 1e-3, rng);
  expect_same_as_cgal(box, q, w);
}

TEST(Clipped3D, WeightedWithManyHiddenSites) {
  std::mt19937_64 rng(2);
  const pdm::Box<3> box;
  const auto q = points_in(box, 1500, rng);
  std::uniform_real_distribution<double> u(0, 0.02);  // power radii up to 0.14, spacing 0.09
  std::vector<double> w(q.size());
  for (auto& x : w) x = u(rng);
  const int hidden = expect_same_as_cgal(box, q, w);
  EXPECT_GT(hidden, 100) << "the test means many hidden sites";
}

TEST(Clipped3D, ClusteredSites) {
  std::mt19937_64 rng(3);
  const pdm::Box<3> box;
  std::normal_distribution<double> g(0, 0.03);
  pdm::PointList<3> q;
  const std::array<V3, 3> centres{V3(0.3, 0.3, 0.3), V3(0.7, 0.5, 0.4), V3(0.5, 0.8, 0.7)};
  while (q.size() < 1500) {
    const V3 x = centres[q.size() % 3] + V3(g(rng), g(rng), g(rng));
    if (box.contains_strictly(x)) q.push_back(x);
  }
  for (int k = 0; k < 50; ++k) q.push_back(points_in(box, 1, rng)[0]);  // a sparse background
  const auto w = random_weights(int(q.size()), 1e-4, rng);
  expect_same_as_cgal(box, q, w);
}

pdm::PointList<3> lattice(int m, const V3& lo, double spacing) {
  pdm::PointList<3> q;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      for (int c = 0; c < m; ++c) q.push_back(lo + spacing * V3(a + 0.5, b + 0.5, c + 0.5));
  return q;
}

TEST(Clipped3D, CubicLatticeExactTies) {
  const int m = 8;
  const pdm::Box<3> box;
  const auto q = lattice(m, V3::Zero(), 1.0 / m);
  expect_same_as_cgal(box, q, std::vector<double>(q.size(), 0.0));
  const Clipped c(box, q);
  for (pdm::Index i = 0; i < c.size(); ++i) {
    const auto cell = c.cell(i);
    ASSERT_FALSE(cell.hidden);
    EXPECT_NEAR(cell.volume, 1.0 / (m * m * m), 1e-15);
    EXPECT_EQ(cell.faces.size(), 6u) << "a lattice cell is a cube: the diagonal bisectors only touch it";
  }
  // a torus: every cell has its six face neighbours and nothing else
  const pdm::PeriodicBox<3> torus;
  const Clipped t(torus, q);
  std::size_t facets = 0;
  for (const auto& f : t.facets()) facets += std::abs(f.area - 1.0 / (m * m)) < 1e-15;
  EXPECT_EQ(facets, t.facets().size());
  EXPECT_EQ(facets, std::size_t(3 * m * m * m));
  expect_same_as_cgal(torus, q, std::vector<double>(q.size(), 0.0));
}

TEST(Clipped3D, ConvexPolytopeMatchesCgal) {
  std::mt19937_64 rng(4);
  const auto poly = slanted_polytope();
  const auto q = points_in(poly, 1500, rng);
  const auto w = random_weights(int(q.size()), 2e-4, rng);
  expect_same_as_cgal(poly, q, w);
}

TEST(Clipped3D, TorusMatchesCgal) {
  std::mt19937_64 rng(5);
  const pdm::PeriodicBox<3> torus(V3(0.5, -1, 0), V3(1, 0.7, 1.3));
  const auto q = points_in(torus, 1500, rng);
  const auto w = random_weights(int(q.size()), 1e-3, rng);
  expect_same_as_cgal(torus, q, w);
  // a handful of sites: cells meet their own periodic images
  const auto few = points_in(torus, 5, rng);
  expect_same_as_cgal(torus, few, std::vector<double>(few.size(), 0.0));
}

/// Huge weights on a torus (the big sites' cells are most of it, nearly every
/// small site is hidden), with either neighbour search.
TEST(Clipped3D, TorusWithHugeWeights) {
  std::mt19937_64 rng(9);
  const pdm::PeriodicBox<3> torus;
  auto q = points_in(torus, 600, rng);
  auto w = random_weights(int(q.size()), 1e-4, rng);
  for (double big : {1.5, 1.4, 1.3}) {
    q.push_back(points_in(torus, 1, rng)[0]);
    w.push_back(big);
  }
  const int hidden = expect_same_as_cgal(torus, q, w);
  EXPECT_GT(hidden, 500);
}

/// The rings of grid cells in exact distance order (the fallback of the offset
/// table) give the same cells (faces, hidden sites, volumes to rounding) on
/// weighted sites in each domain.
TEST(Clipped3D, RingSearchGivesTheSameCells) {
  std::mt19937_64 rng(10);
  auto check = [&](const auto& domain) {
    const auto q = points_in(domain, 800, rng);
    const auto w = random_weights(int(q.size()), 3e-3, rng);
    const Clipped a(domain, q, w);
    Clipped b(domain, q, w);
    b.set_neighbour_search(Clipped::NeighbourSearch::rings);
    b.update();
    int mismatches = 0;
    for (pdm::Index i = 0; i < a.size(); ++i) {
      mismatches += a.is_hidden(i) != b.is_hidden(i);
      const auto ca = a.cell(i), cb = b.cell(i);
      mismatches += ca.faces.size() != cb.faces.size();
      // the same faces; the planes are met in another order, so corners where
      // more than three planes meet may be rounded otherwise: compare measures
      mismatches += std::abs(a.volume(i) - b.volume(i)) > 1e-13 * std::max(a.volume(i), 1e-9);
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(a.facets().size(), b.facets().size());
  };
  check(pdm::Box<3>());
  check(slanted_polytope());
  check(pdm::PeriodicBox<3>(V3(0, 0, 0), V3(1, 0.8, 1.2)));
}

/// A_ij seen from i equals A_ji seen from j (each cell built on its own).
TEST(Clipped3D, FacetSeenFromBothSides) {
  std::mt19937_64 rng(6);
  const pdm::PeriodicBox<3> torus;
  const auto q = points_in(torus, 400, rng);
  const auto w = random_weights(int(q.size()), 3e-3, rng);
  const Clipped c(torus, q, w);
  std::map<FacetKey, double> area;
  for (pdm::Index i = 0; i < c.size(); ++i)
    for (const auto& f : c.cell(i).faces) area[{i, f.neighbour, f.image[0], f.image[1], f.image[2]}] = f.area;
  int checked = 0;
  for (const auto& [key, a] : area) {
    const auto [i, j, x, y, z] = key;
    const auto other = area.find({j, i, -x, -y, -z});
    ASSERT_NE(other, area.end()) << "facet " << i << "-" << j << " seen from " << i << " only";
    // at the scale of the sites' distance l_ij (the corners are rounded relative to each site)
    const V3 d = q[std::size_t(j)] + V3(double(x), double(y), double(z)) - q[std::size_t(i)];
    EXPECT_NEAR(a, other->second, rel * d.squaredNorm()) << "facet " << i << "-" << j;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

/// The side tests at an exact tie and one ulp off it: a plane through a corner
/// of the cube [-1, 1]^3 does not enter the cell (the tie rule), one an ulp
/// closer cuts the corner off, one an ulp farther does not; the values are far
/// below the filter's bound, so only the exact evaluation decides them.
TEST(Clipped3D, ConvexCellExactTies) {
  using pdm::clipping::CellPlane;
  std::array<CellPlane, 6> box;
  for (int k = 0; k < 6; ++k) {
    box[std::size_t(k)].normal = V3::Zero();
    box[std::size_t(k)].normal[k / 2] = k % 2 ? 1 : -1;
    box[std::size_t(k)].offset = 1;
    box[std::size_t(k)].normal_magnitude = box[std::size_t(k)].offset_magnitude = 1;
    box[std::size_t(k)].source.neighbour = -1 - k;
  }
  std::vector<CellPlane> planes(box.begin(), box.end());
  auto exact = [&](const pdm::clipping::PlaneSource& src) {
    const CellPlane& p = planes[std::size_t(src.neighbour < 0 ? -1 - src.neighbour : 6 + src.neighbour)];
    return pdm::clipping::ExactPlane<CGAL::Mpzf>{{CGAL::Mpzf(p.normal[0]), CGAL::Mpzf(p.normal[1]), CGAL::Mpzf(p.normal[2])},
                                                 CGAL::Mpzf(p.offset)};
  };
  auto diagonal = [&](double offset) {
    CellPlane p;
    p.normal = V3(1, 1, 1);
    p.offset = offset;
    p.normal_magnitude = 1;
    p.offset_magnitude = 3;
    p.source.neighbour = pdm::Index(planes.size()) - 6;
    planes.push_back(p);
    return p;
  };
  pdm::clipping::ConvexCell cell;
  cell.reset_to_box(box);
  ASSERT_EQ(cell.corners().size(), 8u);
  EXPECT_FALSE(cell.clip(diagonal(3.0), exact)) << "a plane through a corner only touches the cell";
  EXPECT_FALSE(cell.clip(diagonal(std::nextafter(3.0, 4.0)), exact));
  EXPECT_EQ(cell.corners().size(), 8u);
  EXPECT_TRUE(cell.clip(diagonal(std::nextafter(3.0, 0.0)), exact)) << "an ulp closer, it cuts the corner off";
  EXPECT_EQ(cell.corners().size(), 10u);
  // and a plane through the three new corners' common point region: through
  // the far corner (-1, -1, -1) exactly, from the other side
  CellPlane far;
  far.normal = V3(-1, -1, -1);
  far.offset = 3;
  far.normal_magnitude = 1;
  far.offset_magnitude = 3;
  far.source.neighbour = pdm::Index(planes.size()) - 6;
  planes.push_back(far);
  EXPECT_FALSE(cell.clip(far, exact));
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

TEST(Clipped3D, BitwiseIndependentOfThreads) {
  std::mt19937_64 rng(7);
  const pdm::Box<3> box;
  const auto q = points_in(box, 20000, rng);
  const auto w = random_weights(int(q.size()), 1e-4, rng);
  auto build = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    return Clipped(box, q, w);
  };
  const Clipped one = build(1), two = build(2);
  int mismatches = 0;
  for (pdm::Index i = 0; i < one.size(); ++i) {
    mismatches += !same_bits(one.volume(i), two.volume(i)) || !same_bits(one.second_moment(i), two.second_moment(i));
    for (int k = 0; k < 3; ++k) mismatches += !same_bits(one.centroid(i)[k], two.centroid(i)[k]);
  }
  ASSERT_EQ(one.facets().size(), two.facets().size());
  for (std::size_t k = 0; k < one.facets().size(); ++k) {
    const auto &f = one.facets()[k], &g = two.facets()[k];
    mismatches += f.i != g.i || f.j != g.j || !same_bits(f.area, g.area);
    for (int d = 0; d < 3; ++d) mismatches += !same_bits(f.centroid[d], g.centroid[d]);
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(Clipped3D, BadInput) {
  const pdm::Box<3> box;
  pdm::PointList<3> q{V3(0.5, 0.5, 0.5), V3(0.2, 0.2, 0.2), V3(0.5, 0.5, 0.5)};
  EXPECT_THROW(Clipped(box, q), pdm::invalid_input);
  q[2] = V3(1.5, 0.5, 0.5);
  EXPECT_THROW(Clipped(box, q), pdm::invalid_input);
  q[2] = V3(1.0, 0.5, 0.5);
  EXPECT_THROW(Clipped(box, q), pdm::invalid_input);
  q[2] = V3(0.3, 0.4, 0.5);
  EXPECT_THROW(Clipped(box, q, std::vector<double>{0, 0}), pdm::invalid_input);
  EXPECT_THROW(Clipped(box, q, std::vector<double>{0, 0, std::nan("")}), pdm::invalid_input);
}

/// The capacity solver on either construction: the same weights to its tolerance.
TEST(Clipped3D, CapacitySolveAgreesWithCgal) {
  std::mt19937_64 rng(8);
  const pdm::Box<3> box;
  const auto q = points_in(box, 3000, rng);
  const std::size_t n = q.size();
  std::vector<double> target(n);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  double sum = 0;
  for (auto& t : target) sum += (t = u(rng));
  for (auto& t : target) t /= sum;
  pdm::PowerDiagram<3> ref(box, q);
  Clipped c(box, q);
  const auto a = pdm::solve_capacities(ref, std::span<const double>(target));
  const auto b = pdm::solve_capacities(c, std::span<const double>(target));
  EXPECT_TRUE(a.converged);
  EXPECT_TRUE(b.converged);
  // the weights are defined up to a constant: compare them about their means
  double mean_a = 0, mean_b = 0;
  for (pdm::Index i = 0; i < c.size(); ++i) mean_a += ref.weight(i) / double(n), mean_b += c.weight(i) / double(n);
  double worst = 0;
  for (pdm::Index i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c.volume(i), target[std::size_t(i)], 1e-9 * target[std::size_t(i)]);
    worst = std::max(worst, std::abs((c.weight(i) - mean_b) - (ref.weight(i) - mean_a)));
  }
  const double h2 = std::pow(1.0 / double(n), 2.0 / 3);
  EXPECT_LT(worst, 1e-5 * h2) << "the weights agree to the solver's tolerance";
}

}  // namespace

namespace {
/// update_streaming_facets hands over exactly the facets update() keeps, in
/// the same order, and leaves the per-site measures the same.
TEST(Clipped3D, StreamedFacetsAreTheKeptOnes) {
  std::mt19937_64 rng(12);
  const pdm::Box<3> box;
  const auto q = points_in(box, 5000, rng);
  const auto w = random_weights(int(q.size()), 1e-4, rng);
  const Clipped kept(box, q, w);
  Clipped streamed(box, std::span<const V3>(q), std::span<const double>(w), Clipped::Deferred{});
  std::vector<pdm::Facet<3>> got;
  std::size_t batches = 0;
  streamed.update_streaming_facets([&](std::span<const pdm::Facet<3>> f) {
    got.insert(got.end(), f.begin(), f.end());
    ++batches;
  });
  EXPECT_TRUE(streamed.facets().empty());
  EXPECT_GT(batches, 10u);
  ASSERT_EQ(got.size(), kept.facets().size());
  int mismatches = 0;
  for (std::size_t k = 0; k < got.size(); ++k)
    mismatches += got[k].i != kept.facets()[k].i || got[k].j != kept.facets()[k].j ||
                  std::memcmp(&got[k].area, &kept.facets()[k].area, sizeof(double)) != 0;
  for (pdm::Index i = 0; i < kept.size(); ++i) mismatches += !same_bits(kept.volume(i), streamed.volume(i));
  EXPECT_EQ(mismatches, 0);
}

/// Lloyd steps on either construction move the sites alike (in a torus, so
/// that wrapping is exercised too).
TEST(Clipped3D, LloydStepsAgreeWithCgal) {
  std::mt19937_64 rng(11);
  const pdm::PeriodicBox<3> torus;
  const auto q = points_in(torus, 1000, rng);
  pdm::PowerDiagram<3> ref(torus, q);
  Clipped c(torus, q);
  for (int step = 0; step < 3; ++step) {
    pdm::lloyd_step(ref);
    pdm::lloyd_step(c);
  }
  double worst = 0;
  for (pdm::Index i = 0; i < c.size(); ++i)
    worst = std::max(worst, torus.displacement(c.site(i), ref.site(i)).norm());
  EXPECT_LT(worst, 1e-12) << "three Lloyd steps, sites spaced 0.1 apart";
}
}  // namespace
