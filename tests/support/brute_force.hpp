#ifndef PDM_TESTS_SUPPORT_BRUTE_FORCE_HPP
#define PDM_TESTS_SUPPORT_BRUTE_FORCE_HPP
// Independent reference for clipped power cells (2D and 3D), used only by the
// tests. It shares no code with pdm's power diagram: a cell is the polytope
//   V_i = {x : n_k·x <= c_k (domain)} ∩ {x : 2x·(p_m - q_i) <= |p_m|^2 - |q_i|^2 - w_m + w_i}   (2.2)
// found by vertex enumeration (every D-subset of planes, keep the feasible
// intersection points). To keep that cheap, the enumeration starts from the
// domain planes only and adds, round by round, the most violated bisector at
// each vertex; it stops when every vertex satisfies every constraint, at which
// point the polytope is exactly V_i (a superset whose vertices satisfy all
// constraints is contained in all of them). Measures come from a fan
// decomposition around the vertex mean, with quadrature rules exact for
// quadratics (so ∫|x - q_i|^2 is exact). Only Eigen is used.
#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pdm_test {

template <int D>
using V = Eigen::Matrix<double, D, 1>;
template <int D>
using Points = std::vector<V<D>, Eigen::aligned_allocator<V<D>>>;

/// Half-space n·x <= c in world coordinates (n need not be unit).
template <int D>
struct Plane {
  V<D> n;
  double c = 0;
};

/// The 2D planes of the box [lo, hi].
template <int D>
std::vector<Plane<D>> box_planes(const V<D>& lo, const V<D>& hi) {
  std::vector<Plane<D>> p;
  for (int k = 0; k < D; ++k) {
    V<D> e = V<D>::Zero();
    e[k] = 1;
    p.push_back({-e, -lo[k]});
    p.push_back({e, hi[k]});
  }
  return p;
}

template <int D>
struct BruteFacet {
  long j = -1;                                   ///< index of the other site
  Eigen::Matrix<int, D, 1> z = Eigen::Matrix<int, D, 1>::Zero();  ///< periodic image offset (in periods)
  double area = 0;
  V<D> centroid = V<D>::Zero();                  ///< world coordinates, frame of site i
};

template <int D>
struct BruteCell {
  bool empty = true;
  double volume = 0;
  V<D> centroid = V<D>::Zero();
  double second_moment = 0;                      ///< ∫ |x - q_i|^2
  std::vector<BruteFacet<D>> facets;             ///< facets with other sites (area may be 0)
  double boundary_area = 0;                      ///< measure of V_i ∩ ∂Ω
  V<D> boundary_centroid = V<D>::Zero();
  V<D> boundary_normal = V<D>::Zero();           ///< ∫_{V_i ∩ ∂Ω} n
  int vertex_count = 0;

  /// Total area of the facets shared with site j through image z (0 if none).
  double facet_area(long j, const Eigen::Matrix<int, D, 1>& z = Eigen::Matrix<int, D, 1>::Zero()) const {
    double a = 0;
    for (const auto& f : facets)
      if (f.j == j && f.z == z) a += f.area;
    return a;
  }
  const BruteFacet<D>* facet(long j, const Eigen::Matrix<int, D, 1>& z = Eigen::Matrix<int, D, 1>::Zero()) const {
    for (const auto& f : facets)
      if (f.j == j && f.z == z) return &f;
    return nullptr;
  }
};

namespace detail {

/// A constraint a·y <= b in coordinates y = x - q_i, |a| = 1.
template <int D>
struct Constraint {
  V<D> a;
  double b;
  int label;  ///< >= 0: index into the list of other points; < 0: -1 - (domain plane index)
};

template <int D>
Constraint<D> normalised(const V<D>& a, double b, int label) {
  const double len = a.norm();
  return {a / len, b / len, label};
}

/// All feasible intersection points of D-subsets of `active`, deduplicated.
template <int D>
Points<D> enumerate_vertices(const std::vector<Constraint<D>>& cons, const std::vector<int>& active, double tol) {
  Points<D> verts;
  const int m = int(active.size());
  if (m < D) return verts;
  std::array<int, D> idx;
  for (int k = 0; k < D; ++k) idx[k] = k;
  for (;;) {
    Eigen::Matrix<double, D, D> A;
    V<D> b;
    for (int r = 0; r < D; ++r) {
      A.row(r) = cons[active[idx[r]]].a.transpose();
      b[r] = cons[active[idx[r]]].b;
    }
    Eigen::FullPivLU<Eigen::Matrix<double, D, D>> lu(A);
    if (std::abs(A.determinant()) > 1e-13) {
      const V<D> y = lu.solve(b);
      bool feasible = y.allFinite();
      for (int k : active)
        if (feasible && cons[k].a.dot(y) - cons[k].b > tol) feasible = false;
      if (feasible) {
        bool dup = false;
        for (const auto& v : verts)
          if ((v - y).template lpNorm<Eigen::Infinity>() <= 10 * tol) dup = true;
        if (!dup) verts.push_back(y);
      }
    }
    // next combination
    int k = D - 1;
    while (k >= 0 && idx[k] == m - D + k) --k;
    if (k < 0) break;
    ++idx[k];
    for (int r = k + 1; r < D; ++r) idx[r] = idx[r - 1] + 1;
  }
  return verts;
}

/// A face: measure, centroid, and the ordered polygon (3D) / end points (2D).
template <int D>
struct Face {
  double area = 0;
  V<D> centroid = V<D>::Zero();
  Points<D> loop;  ///< 3D: polygon ordered counter-clockwise around the outward normal; 2D: 2 end points
};

template <int D>
Face<D> make_face(const Points<D>& verts, const std::vector<int>& on, const V<D>& normal) {
  Face<D> f;
  if constexpr (D == 2) {
    if (on.size() < 2) return f;
    int a = on[0], b = on[0];
    double best = -1;
    for (int s : on)
      for (int t : on)
        if ((verts[s] - verts[t]).norm() > best) best = (verts[s] - verts[t]).norm(), a = s, b = t;
    f.area = best;
    f.centroid = (verts[a] + verts[b]) / 2;
    f.loop = {verts[a], verts[b]};
  } else {
    if (on.size() < 3) return f;
    V<3> m = V<3>::Zero();
    for (int s : on) m += verts[s];
    m /= double(on.size());
    // In-plane frame (u, w) with u x w = normal.
    V<3> u = (std::abs(normal[0]) < 0.9 ? V<3>::UnitX() : V<3>::UnitY()).cross(normal).normalized();
    V<3> w = normal.cross(u);
    std::vector<int> order(on.begin(), on.end());
    std::sort(order.begin(), order.end(), [&](int s, int t) {
      return std::atan2((verts[s] - m).dot(w), (verts[s] - m).dot(u)) <
             std::atan2((verts[t] - m).dot(w), (verts[t] - m).dot(u));
    });
    for (int s : order) f.loop.push_back(verts[s]);
    V<3> moment = V<3>::Zero();
    for (std::size_t k = 0; k < f.loop.size(); ++k) {
      const V<3>& p = f.loop[k];
      const V<3>& q = f.loop[(k + 1) % f.loop.size()];
      const double t = (p - m).cross(q - m).dot(normal) / 2;
      f.area += t;
      moment += t * (m + p + q) / 3;
    }
    f.centroid = f.area > 0 ? V<3>(moment / f.area) : m;
  }
  return f;
}

/// ∫ over the simplex (y_0..y_D) of |y|^2, by rules exact for quadratics:
/// triangle: |T|/3 Σ f(edge midpoints); tetrahedron: |T| (-Σ f(v)/20 + Σ f(edge midpoints)/5).
template <int D>
double simplex_second_moment(const std::array<V<D>, D + 1>& y, double vol) {
  double vertex_sum = 0, mid_sum = 0;
  for (int s = 0; s <= D; ++s) {
    vertex_sum += y[s].squaredNorm();
    for (int t = s + 1; t <= D; ++t) mid_sum += ((y[s] + y[t]) / 2).squaredNorm();
  }
  if constexpr (D == 2)
    return vol * mid_sum / 3;
  else
    return vol * (-vertex_sum / 20 + mid_sum / 5);
}

}  // namespace detail

/// The cell of (q, w) against the weighted points (others[m], other_w[m]) and
/// the domain half-spaces. Facets are labelled by m (BruteFacet::j = m).
/// `scale` is a length of the problem (e.g. the domain diameter) for tolerances.
template <int D>
BruteCell<D> brute_force_cell(const V<D>& q, double w, const Points<D>& others, const std::vector<double>& other_w,
                              const std::vector<Plane<D>>& domain, double scale = 1) {
  static_assert(D == 2 || D == 3, "brute force cells are 2D or 3D");
  using namespace detail;
  std::vector<Constraint<D>> cons;
  std::vector<int> active;
  for (std::size_t k = 0; k < domain.size(); ++k) {
    cons.push_back(normalised<D>(domain[k].n, domain[k].c - domain[k].n.dot(q), -1 - int(k)));
    active.push_back(int(k));
  }
  const int first_bisector = int(cons.size());
  for (std::size_t m = 0; m < others.size(); ++m) {
    // |y|^2 - w <= |y - p|^2 - w_m  <=>  2 y·p <= |p|^2 - w_m + w, with p = others[m] - q
    const V<D> p = others[m] - q;
    cons.push_back(normalised<D>(2 * p, p.squaredNorm() - other_w[m] + w, int(m)));
  }
  const double tol = 1e-10 * scale;
  Points<D> verts;
  for (;;) {
    verts = enumerate_vertices<D>(cons, active, tol);
    if (int(verts.size()) < D + 1) {
      verts.clear();
      break;
    }
    std::vector<char> is_active(cons.size(), 0);
    for (int k : active) is_active[k] = 1;
    std::vector<int> add;
    for (const auto& v : verts) {
      int worst = -1;
      double worst_val = tol;
      for (int k = first_bisector; k < int(cons.size()); ++k) {
        if (is_active[k]) continue;
        const double val = cons[k].a.dot(v) - cons[k].b;
        if (val > worst_val) worst_val = val, worst = k;
      }
      if (worst >= 0 && std::find(add.begin(), add.end(), worst) == add.end()) add.push_back(worst);
    }
    if (add.empty()) break;
    active.insert(active.end(), add.begin(), add.end());
  }

  BruteCell<D> cell;
  if (verts.empty()) return cell;
  cell.vertex_count = int(verts.size());
  V<D> c = V<D>::Zero();  // interior point (vertex mean), local coordinates
  for (const auto& v : verts) c += v;
  c /= double(verts.size());

  const double on_tol = 1e-8 * scale;
  std::vector<std::vector<int>> seen_faces;
  V<D> moment = V<D>::Zero(), b_moment = V<D>::Zero();
  double volume = 0, second = 0;
  Points<D> all_sorted;  // 2D: polygon around c
  for (int k : active) {
    std::vector<int> on;
    for (int s = 0; s < int(verts.size()); ++s)
      if (std::abs(cons[k].a.dot(verts[s]) - cons[k].b) <= on_tol) on.push_back(s);
    const Face<D> face = make_face<D>(verts, on, cons[k].a);
    const V<D> world_centroid = face.centroid + q;
    if (cons[k].label >= 0) {
      if (face.area > 0) cell.facets.push_back({cons[k].label, Eigen::Matrix<int, D, 1>::Zero(), face.area, world_centroid});
    } else {
      cell.boundary_area += face.area;
      b_moment += face.area * world_centroid;
      cell.boundary_normal += face.area * cons[k].a;
    }
    if constexpr (D == 3) {
      // Volume by cones from c over each face (a face met twice, through
      // coinciding planes, counts once).
      if (face.loop.size() < 3 || std::find(seen_faces.begin(), seen_faces.end(), on) != seen_faces.end()) continue;
      seen_faces.push_back(on);
      const V<3> m = face.centroid;
      for (std::size_t t = 0; t < face.loop.size(); ++t) {
        const std::array<V<3>, 4> y = {c, m, face.loop[t], face.loop[(t + 1) % face.loop.size()]};
        const double vol = (m - c).dot((y[2] - m).cross(y[3] - m)) / 6;
        volume += vol;
        moment += vol * (y[0] + y[1] + y[2] + y[3]) / 4;
        second += simplex_second_moment<3>(y, vol);
      }
    }
  }
  if constexpr (D == 2) {
    std::vector<int> order(verts.size());
    for (std::size_t s = 0; s < verts.size(); ++s) order[s] = int(s);
    std::sort(order.begin(), order.end(), [&](int s, int t) {
      return std::atan2(verts[s][1] - c[1], verts[s][0] - c[0]) < std::atan2(verts[t][1] - c[1], verts[t][0] - c[0]);
    });
    for (std::size_t t = 0; t < order.size(); ++t) {
      const V<2>& p = verts[order[t]];
      const V<2>& r = verts[order[(t + 1) % order.size()]];
      const double vol = ((p - c)[0] * (r - c)[1] - (p - c)[1] * (r - c)[0]) / 2;
      volume += vol;
      moment += vol * (c + p + r) / 3;
      second += simplex_second_moment<2>({c, p, r}, vol);
    }
  }
  cell.empty = !(volume > 0);
  cell.volume = volume;
  cell.centroid = q + moment / volume;
  cell.second_moment = second;
  if (cell.boundary_area > 0) cell.boundary_centroid = b_moment / cell.boundary_area;
  return cell;
}

/// Cells of every site against all other sites, clipped to the domain planes.
template <int D>
std::vector<BruteCell<D>> brute_force_cells(const Points<D>& sites, const std::vector<double>& w,
                                            const std::vector<Plane<D>>& domain, double scale = 1) {
  std::vector<BruteCell<D>> cells;
  for (std::size_t i = 0; i < sites.size(); ++i) {
    Points<D> others;
    std::vector<double> ow;
    std::vector<long> label;
    for (std::size_t j = 0; j < sites.size(); ++j)
      if (j != i) others.push_back(sites[j]), ow.push_back(w[j]), label.push_back(long(j));
    auto cell = brute_force_cell<D>(sites[i], w[i], others, ow, domain, scale);
    for (auto& f : cell.facets) f.j = label[f.j];
    cells.push_back(cell);
  }
  return cells;
}

/// Cells on the flat torus [lower, lower + period): every site meets the
/// images q_j + z∘period, z ∈ {-1,0,1}^D. That is enough for any weights: the
/// own images q_i ± period_k e_k bound cell i to q_i + [-period/2, period/2],
/// and within it the nearest image of any q_j is one of those. A box of twice
/// that size closes the enumeration and is never touched (boundary_area = 0).
template <int D>
std::vector<BruteCell<D>> brute_force_periodic_cells(const Points<D>& sites, const std::vector<double>& w,
                                                     const V<D>& period) {
  std::vector<BruteCell<D>> cells;
  const int images = int(std::pow(3, D));
  for (std::size_t i = 0; i < sites.size(); ++i) {
    Points<D> others;
    std::vector<double> ow;
    std::vector<std::pair<long, Eigen::Matrix<int, D, 1>>> label;
    for (std::size_t j = 0; j < sites.size(); ++j)
      for (int code = 0; code < images; ++code) {
        Eigen::Matrix<int, D, 1> z;
        for (int k = 0, r = code; k < D; ++k, r /= 3) z[k] = r % 3 - 1;
        if (j == i && z.isZero()) continue;
        others.push_back(sites[j] + (z.template cast<double>().array() * period.array()).matrix());
        ow.push_back(w[j]);
        label.push_back({long(j), z});
      }
    auto cell = brute_force_cell<D>(sites[i], w[i], others, ow,
                                    box_planes<D>(sites[i] - period, sites[i] + period), period.norm());
    for (auto& f : cell.facets) {
      const auto l = label[f.j];
      f.j = l.first;
      f.z = l.second;
    }
    cells.push_back(cell);
  }
  return cells;
}

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_BRUTE_FORCE_HPP
