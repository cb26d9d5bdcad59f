#ifndef PDM_SURFACE_WEIGHTED_TRIANGULATION_HPP
#define PDM_SURFACE_WEIGHTED_TRIANGULATION_HPP
// WeightedTriangulation: a triangle mesh with one weight per vertex and its
// orthogonal dual (thesis Ch. 5). Models Complex and MutableComplex; it does
// not model EmbeddedComplex: on a curved surface a dual cell is a union of
// pieces of different triangle planes, so its centroid and second moment are
// not points / integrals of R^3 in any useful sense.
//
// Everything is computed from edge lengths and weights, triangle by triangle:
// each face is laid out in its own plane and the flag decomposition of
// core/flag_measures.hpp (the same code as for power cells) gives, per face,
// the signed heights h_jki (5.3) and the signed areas ½ d_ij h_jki of the
// orthoschemes, whose sums are A_ij = h_jki + h_imj (5.4) and
// V_i = ½ Σ_j d_ij A_ij (5.5). Closed forms for single elements (5.1)-(5.6),
// (6.2) are accessors below.
//
// Facet::centroid is the midpoint of the dual edge *ij (c_ijk to c_imj),
// developed into the plane of the triangle that contains it and mapped to R^3
// through that triangle's vertices: on planar meshes it is the centroid b_ij
// of the power-diagram facet; on curved surfaces it is a point of the mesh.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/core/flag_measures.hpp"
#include "pdm/surface/surface_mesh.hpp"

namespace pdm {

template <class Scalar_ = double>
struct SurfaceTraits {
  using Scalar = Scalar_;
};

namespace surface_detail {

/// A face laid out in its plane from its lengths: corner 0 at the origin,
/// corner 1 on the positive x axis, corner 2 above it.
template <class Scalar>
struct FaceLayout {
  std::array<Vec<2, Scalar>, 3> p;
  Scalar area;
};
template <class Scalar>
FaceLayout<Scalar> layout_face(Scalar l01, Scalar l12, Scalar l20) {
  FaceLayout<Scalar> L;
  L.area = SurfaceMesh<Scalar>::triangle_area(l01, l12, l20);
  L.p[0] = Vec<2, Scalar>::Zero();
  L.p[1] = Vec<2, Scalar>(l01, 0);
  L.p[2] = Vec<2, Scalar>((l01 * l01 + l20 * l20 - l12 * l12) / (2 * l01), 2 * L.area / l01);
  return L;
}

/// Per-face output: height[k] = signed distance from c_ij to c_ijk for the
/// edge of halfedge k (5.3), corner_area[k] = the part of V_{corner k} in the
/// face (Σ of its two orthoschemes ½ d h).
template <class Scalar>
struct FaceMeasures {
  std::array<Scalar, 3> height{};
  std::array<Scalar, 3> corner_area{};
};

template <class Scalar>
FaceMeasures<Scalar> face_measures(const FaceLayout<Scalar>& L, const std::array<Scalar, 3>& w) {
  FaceMeasures<Scalar> m;
  constexpr std::array<Index, 3> simplex{0, 1, 2};
  for (Index i = 0; i < 3; ++i)
    visit_flags<2, 2, Scalar>(i, simplex, L.p, w, [&](const Flag<2, 2, Scalar>& fl) {
      // flag i -> j -> face: h[1] = d_ij (5.2), h[2] = h for edge ij (5.3)
      m.corner_area[i] += fl.volume();
      const Index j = fl.neighbour;
      const int k = j == (i + 1) % 3 ? int(i) : int(j);  // halfedge k joins corners k, k+1
      m.height[k] += Scalar(0.5) * fl.facet_measure();   // both endpoints measure it: average
    });
  return m;
}

}  // namespace surface_detail

/// Structure of the weak Laplacian d0^T ⋆1 d0 (column-major, sorted rows),
/// built once per connectivity: filling it is then O(|V| + |E|).
struct LaplacianPattern {
  std::vector<int> outer, inner;
  std::vector<std::array<int, 2>> edge_pos;  ///< positions of (high, low) and (low, high)
  std::vector<int> diag_pos;
};

template <class Traits = SurfaceTraits<>>
class WeightedTriangulation {
 public:
  static constexpr int dimension = 3;
  using Scalar = typename Traits::Scalar;
  using Point = Vec<3, Scalar>;
  using FacetType = Facet<3, Scalar>;
  using Mesh = SurfaceMesh<Scalar>;

  /// Zero weights (the circumcentric dual) unless weights are given.
  explicit WeightedTriangulation(Mesh mesh, std::span<const Scalar> weights = {}) : mesh_(std::move(mesh)) {
    if (weights.empty())
      weights_.assign(mesh_.num_vertices(), Scalar(0));
    else
      set_weights(weights);
    update();
  }
  WeightedTriangulation(Mesh mesh, const std::vector<Scalar>& weights)
      : WeightedTriangulation(std::move(mesh), std::span<const Scalar>(weights)) {}

  // ---- Complex ------------------------------------------------------------
  Index size() const { return mesh_.num_vertices(); }
  const Point& site(Index i) const { return mesh_.position(i); }
  Scalar weight(Index i) const { return weights_[i]; }
  /// V_i (5.5), signed; 0 for a hidden vertex.
  Scalar volume(Index i) const { return volume_[i]; }
  /// Removed by a planar weighted Delaunay flip (surface/delaunay.hpp).
  bool is_hidden(Index i) const { return mesh_.is_removed(i); }
  /// One facet per edge, facet k = edge k: i < j, area = A_ij, length = l_ij.
  std::span<const FacetType> facets() const { return facets_; }

  // ---- MutableComplex -------------------------------------------------------
  void set_weights(std::span<const Scalar> w) {
    if (Index(w.size()) != size())
      throw invalid_input("WeightedTriangulation: " + std::to_string(w.size()) + " weights for " +
                          std::to_string(size()) + " vertices");
    for (std::size_t i = 0; i < w.size(); ++i)
      if (!std::isfinite(w[i]))
        throw invalid_input("WeightedTriangulation: weight of vertex " + std::to_string(i) + " is not finite");
    weights_.assign(w.begin(), w.end());
  }
  /// Recomputes every measure for the current weights (and connectivity).
  void update() {
    if (!caches_valid_ || cache_version_ != mesh_.version()) build_caches();
    compute_measures();
  }

  // ---- the mesh and its measures ---------------------------------------------
  const Mesh& mesh() const { return mesh_; }
  /// For surface/delaunay.hpp: edit the connectivity, then call update().
  Mesh& mutable_mesh() { return mesh_; }
  std::span<const Scalar> weights() const { return weights_; }
  std::span<const Scalar> volumes() const { return volume_; }
  /// Σ a_ijk; equals Σ V_i (closed meshes and meshes with boundary).
  Scalar total_area() const { return total_area_; }
  /// Alias of total_area() for generic code written for PowerDiagram.
  Scalar domain_volume() const { return total_area_; }

  /// a_ijk.
  Scalar face_area(Index f) const { return face_area_[f]; }
  /// l_ij of edge e.
  Scalar edge_length(Index e) const { return mesh_.length(e); }
  /// A_ij = h_jki + h_imj (5.4): signed length of the dual edge of e.
  Scalar dual_length(Index e) const { return dual_length_[e]; }
  std::span<const Scalar> dual_lengths() const { return dual_length_; }
  /// h for halfedge h = 3f + k (5.3): signed distance from c_ij to c_ijk,
  /// positive when c_ijk lies on the side of the face.
  Scalar height(Index h) const { return height_[h]; }
  /// The part of V_i inside face f for corner k (½ Σ d h over its two flags).
  Scalar corner_area(Index h) const { return corner_area_[h]; }

  /// d_ij (5.2) for edge e measured from its endpoint `from` (low or high).
  Scalar signed_distance(Index e, Index from) const {
    const auto& ed = mesh_.edge(e);
    const Index to = ed[0] == from ? ed[1] : ed[0];
    const Scalar l = mesh_.length(e);
    return (l * l + weights_[from] - weights_[to]) / (2 * l);
  }
  /// c_ij (Prop. 5.2.3): the foot of the dual edge on edge e (on the chord
  /// between the endpoints' positions).
  Point edge_foot(Index e) const {
    const auto& ed = mesh_.edge(e);
    const Scalar t = signed_distance(e, ed[0]) / mesh_.length(e);
    return mesh_.position(ed[0]) + t * (mesh_.position(ed[1]) - mesh_.position(ed[0]));
  }
  /// Barycentric coordinates of c_ijk (5.1/5.6) w.r.t. the corners of face f.
  Vec<3, Scalar> dual_vertex_barycentric(Index f) const {
    const auto L = layout(f);
    const auto& t = mesh_.face(f);
    const std::array<Scalar, 3> w{weights_[t[0]], weights_[t[1]], weights_[t[2]]};
    const Vec<2, Scalar> c = weighted_circumcenter<2, 2, Scalar>(std::array<Index, 3>{0, 1, 2}, L.p, w);
    return barycentric(L, c);
  }
  /// c_ijk (5.1/5.6) in R^3, in the plane of face f (for intrinsic
  /// connectivity: through the positions of the face's corners).
  Point dual_vertex(Index f) const {
    const Vec<3, Scalar> b = dual_vertex_barycentric(f);
    const auto& t = mesh_.face(f);
    return b[0] * mesh_.position(t[0]) + b[1] * mesh_.position(t[1]) + b[2] * mesh_.position(t[2]);
  }

  /// (6.2) |w_i - w_j| <= l_ij^2 for every edge, i.e. d_ij >= 0 both ways.
  bool is_valid_dual_metric() const { return invalid_dual_metric_edges().empty(); }
  /// Edges violating (6.2).
  std::vector<Index> invalid_dual_metric_edges() const {
    std::vector<Index> out;
    for (Index e = 0; e < mesh_.num_edges(); ++e) {
      const auto& ed = mesh_.edge(e);
      const Scalar l = mesh_.length(e);
      if (std::abs(weights_[ed[0]] - weights_[ed[1]]) > l * l) out.push_back(e);
    }
    return out;
  }

  /// Shared by the DEC assembly (surface/dec.hpp).
  const LaplacianPattern& laplacian_pattern() const { return pattern_; }

 private:
  surface_detail::FaceLayout<Scalar> layout(Index f) const {
    const Index h = 3 * f;
    return surface_detail::layout_face(mesh_.length(mesh_.halfedge_edge(h)), mesh_.length(mesh_.halfedge_edge(h + 1)),
                                       mesh_.length(mesh_.halfedge_edge(h + 2)));
  }
  static Vec<3, Scalar> barycentric(const surface_detail::FaceLayout<Scalar>& L, const Vec<2, Scalar>& x) {
    const Scalar b2 = x[1] / L.p[2][1];
    const Scalar b1 = (x[0] - b2 * L.p[2][0]) / L.p[1][0];
    return Vec<3, Scalar>(1 - b1 - b2, b1, b2);
  }
  /// Point at (x along halfedge h from its tail, y towards its opposite corner).
  Point point_on_halfedge(Index h, Scalar x, Scalar y) const {
    const Scalar l = mesh_.length(mesh_.halfedge_edge(h));
    const Scalar l_tail = mesh_.length(mesh_.halfedge_edge(Mesh::prev(h)));  // tail - opposite
    const Scalar l_head = mesh_.length(mesh_.halfedge_edge(Mesh::next(h)));  // head - opposite
    const Scalar xc = (l * l + l_tail * l_tail - l_head * l_head) / (2 * l);
    const Scalar yc = 2 * face_area_[Mesh::face_of(h)] / l;
    const Scalar bo = y / yc, bh = (x - bo * xc) / l, bt = 1 - bh - bo;
    return bt * mesh_.position(mesh_.tail(h)) + bh * mesh_.position(mesh_.head(h)) +
           bo * mesh_.position(mesh_.opposite_vertex(h));
  }

  void build_caches() {
    const Index n = mesh_.num_vertices(), nh = mesh_.num_halfedges(), ne = mesh_.num_edges();
    // vertex -> corners (halfedges leaving it), ascending: fixed summation order
    corner_begin_.assign(n + 1, 0);
    for (Index h = 0; h < nh; ++h) ++corner_begin_[mesh_.tail(h) + 1];
    for (Index v = 0; v < n; ++v) corner_begin_[v + 1] += corner_begin_[v];
    corners_.resize(nh);
    {
      std::vector<Index> fill(corner_begin_.begin(), corner_begin_.end() - 1);
      for (Index h = 0; h < nh; ++h) corners_[fill[mesh_.tail(h)]++] = h;
    }
    // Laplacian pattern: column v holds v and its neighbours, sorted, merged
    // (parallel edges of an intrinsic Δ-complex share an entry).
    std::vector<Index> adj_begin(n + 1, 0);
    for (Index e = 0; e < ne; ++e) ++adj_begin[mesh_.edge(e)[0] + 1], ++adj_begin[mesh_.edge(e)[1] + 1];
    for (Index v = 0; v < n; ++v) adj_begin[v + 1] += adj_begin[v];
    std::vector<std::pair<Index, Index>> adj(adj_begin[n]);  // (neighbour, edge)
    {
      std::vector<Index> fill(adj_begin.begin(), adj_begin.end() - 1);
      for (Index e = 0; e < ne; ++e) {
        const auto& ed = mesh_.edge(e);
        adj[fill[ed[0]]++] = {ed[1], e};
        adj[fill[ed[1]]++] = {ed[0], e};
      }
    }
    pattern_.outer.assign(n + 1, 0);
    pattern_.inner.clear();
    pattern_.inner.reserve(n + adj.size());
    pattern_.diag_pos.assign(n, 0);
    pattern_.edge_pos.assign(ne, {0, 0});
    for (Index v = 0; v < n; ++v) {
      auto first = adj.begin() + adj_begin[v], last = adj.begin() + adj_begin[v + 1];
      std::sort(first, last);
      bool diag_done = false;
      Index prev = -1;
      for (auto it = first;; ++it) {
        if (!diag_done && (it == last || it->first > v)) {
          pattern_.diag_pos[v] = int(pattern_.inner.size());
          pattern_.inner.push_back(int(v));
          diag_done = true;
        }
        if (it == last) break;
        if (it->first != prev) pattern_.inner.push_back(int(it->first));
        prev = it->first;
        const int pos = int(pattern_.inner.size()) - 1;
        const auto& ed = mesh_.edge(it->second);
        // column v = low: entry (high, low); column v = high: entry (low, high)
        pattern_.edge_pos[it->second][ed[0] == v ? 0 : 1] = pos;
      }
      pattern_.outer[v + 1] = int(pattern_.inner.size());
    }
    caches_valid_ = true;
    cache_version_ = mesh_.version();
  }

  void compute_measures() {
    const Index n = mesh_.num_vertices(), nf = mesh_.num_faces(), ne = mesh_.num_edges();
    height_.resize(3 * nf);
    corner_area_.resize(3 * nf);
    face_area_.resize(nf);
    tbb::parallel_for(tbb::blocked_range<Index>(0, nf, 1024), [&](const tbb::blocked_range<Index>& r) {
      for (Index f = r.begin(); f < r.end(); ++f) {
        const auto L = layout(f);
        const auto& t = mesh_.face(f);
        const auto m = surface_detail::face_measures(L, {weights_[t[0]], weights_[t[1]], weights_[t[2]]});
        face_area_[f] = L.area;
        for (int k = 0; k < 3; ++k) {
          height_[3 * f + k] = m.height[k];
          corner_area_[3 * f + k] = m.corner_area[k];
        }
      }
    });
    dual_length_.resize(ne);
    facets_.resize(ne);
    tbb::parallel_for(tbb::blocked_range<Index>(0, ne, 2048), [&](const tbb::blocked_range<Index>& r) {
      for (Index e = r.begin(); e < r.end(); ++e) {
        const auto& he = mesh_.edge_halfedges(e);
        const Scalar h0 = height_[he[0]], h1 = he[1] >= 0 ? height_[he[1]] : Scalar(0);
        dual_length_[e] = h0 + h1;  // (5.4)
        const auto& ed = mesh_.edge(e);
        const Scalar l = mesh_.length(e);
        FacetType& fc = facets_[e];
        fc.i = ed[0];
        fc.j = ed[1];
        fc.area = h0 + h1;
        fc.length = l;
        fc.shift.setZero();
        // midpoint of the dual edge: (h0 - h1)/2 from c_ij towards face of he[0]
        const Index tl = mesh_.tail(he[0]);
        const Scalar x = (l * l + weights_[tl] - weights_[mesh_.head(he[0])]) / (2 * l);
        const Scalar s = (h0 - h1) / 2;
        fc.centroid = s >= 0 || he[1] < 0 ? point_on_halfedge(he[0], x, s) : point_on_halfedge(he[1], l - x, -s);
      }
    });
    volume_.assign(n, Scalar(0));
    tbb::parallel_for(tbb::blocked_range<Index>(0, n, 4096), [&](const tbb::blocked_range<Index>& r) {
      for (Index v = r.begin(); v < r.end(); ++v) {
        Scalar s = 0;
        for (Index c = corner_begin_[v]; c < corner_begin_[v + 1]; ++c) s += corner_area_[corners_[c]];
        volume_[v] = s;  // (5.5)
      }
    });
    Scalar total = 0;
    for (Index f = 0; f < nf; ++f) total += face_area_[f];
    total_area_ = total;
  }

  Mesh mesh_;
  std::vector<Scalar> weights_;
  std::vector<Scalar> volume_, face_area_, dual_length_, height_, corner_area_;
  std::vector<FacetType> facets_;
  Scalar total_area_ = 0;
  // connectivity caches
  bool caches_valid_ = false;
  std::uint64_t cache_version_ = 0;
  std::vector<Index> corner_begin_, corners_;
  LaplacianPattern pattern_;
};

static_assert(Complex<WeightedTriangulation<>>);
static_assert(MutableComplex<WeightedTriangulation<>>);
static_assert(!EmbeddedComplex<WeightedTriangulation<>>);

}  // namespace pdm

#endif  // PDM_SURFACE_WEIGHTED_TRIANGULATION_HPP
