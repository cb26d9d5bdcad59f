#ifndef PDM_SURFACE_SURFACE_MESH_HPP
#define PDM_SURFACE_SURFACE_MESH_HPP
// SurfaceMesh: a validated, manifold, oriented triangle mesh in R^3 (planar
// meshes have z = 0) stored as compact index arrays, with one length per edge
// as its metric (Def. 6.3.1: lengths are what every measure is computed from,
// so intrinsic edge flips keep working once the connectivity is no longer
// that of an embedded mesh).
//
// Why not CGAL::Surface_mesh: the DEC matrices (surface/dec.hpp) are indexed by the
// order of the input (vertices and faces as listed, edges by first appearance
// in the face list, oriented low -> high), which plain arrays give by
// construction; the per-face / per-edge loops of the Hodge stars run over
// contiguous arrays (TBB, cache friendly, no handle indirection); intrinsic
// flips may create parallel edges (a Δ-complex), which a halfedge mesh with
// unique vertex pairs cannot hold; and validation must name the offending
// element, which CGAL's readers report as a failed stream. CGAL is still used
// for what it is best at: file formats (io/mesh_io.hpp) and exact predicates
// (surface/delaunay.hpp).
//
// Conventions (halfedge h = 3 f + k):
//   face f = (v0, v1, v2), counter-clockwise seen from its normal side;
//   halfedge 3f+k runs from corner k to corner (k+1) % 3 of face f, so the
//   corner opposite to it is (k+2) % 3;
//   edge e = (low, high) vertex indices, low < high; edges are numbered by
//   first appearance while reading faces in order, halfedges 0, 1, 2 of each;
//   halfedge_sign(h) = +1 if h runs low -> high, -1 otherwise (the entry of
//   d1 at (f, e), see surface/dec.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/types.hpp"

namespace pdm {

struct SurfaceMeshOptions {
  /// Make face orientations consistent (flipping faces to agree with the
  /// lowest-numbered face of their connected component) instead of rejecting
  /// an orientable but inconsistently oriented mesh.
  bool reorient = false;
  /// A face whose area is at most this times its longest squared edge length
  /// is degenerate (zero area, or needle/cap so flat that its cotangents
  /// overflow any meaningful precision).
  double degenerate_area_ratio = 1e-12;
};

template <class Scalar = double>
class SurfaceMesh {
 public:
  using Point = Vec<3, Scalar>;
  using Face = std::array<Index, 3>;
  using Edge = std::array<Index, 2>;

  SurfaceMesh() = default;
  /// Validates and builds the connectivity; throws pdm::invalid_input naming
  /// the offending vertex, face or edge for: non-finite coordinates, face
  /// indices out of range, repeated vertices in a face, isolated vertices,
  /// edges shared by more than two faces, duplicate faces, inconsistent
  /// orientation, non-orientable meshes, non-manifold vertices, degenerate
  /// (zero-area) faces.
  SurfaceMesh(PointList<3, Scalar> positions, std::vector<Face> faces, const SurfaceMeshOptions& opt = {})
      : positions_(std::move(positions)), faces_(std::move(faces)) {
    validate_elements();
    build_edges();
    orient(opt.reorient);
    check_vertex_manifold();
    compute_lengths();
    check_degenerate(opt.degenerate_area_ratio);
    planar_ = std::all_of(positions_.begin(), positions_.end(),
                          [&](const Point& p) { return p[2] == positions_[0][2]; });
    removed_.assign(positions_.size(), 0);
  }

  // ---- sizes and elements ----------------------------------------------------
  Index num_vertices() const { return Index(positions_.size()); }
  Index num_faces() const { return Index(faces_.size()); }
  Index num_edges() const { return Index(edges_.size()); }
  Index num_halfedges() const { return 3 * num_faces(); }
  const Point& position(Index v) const { return positions_[v]; }
  std::span<const Point> positions() const { return positions_; }
  const Face& face(Index f) const { return faces_[f]; }
  std::span<const Face> faces() const { return faces_; }
  const Edge& edge(Index e) const { return edges_[e]; }
  std::span<const Edge> edges() const { return edges_; }

  // ---- halfedges -------------------------------------------------------------
  static Index face_of(Index h) { return h / 3; }
  static int corner_of(Index h) { return int(h % 3); }
  static Index next(Index h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
  static Index prev(Index h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }
  Index tail(Index h) const { return faces_[h / 3][h % 3]; }
  Index head(Index h) const { return faces_[h / 3][(h % 3 + 1) % 3]; }
  /// The vertex opposite to halfedge h in its face.
  Index opposite_vertex(Index h) const { return faces_[h / 3][(h % 3 + 2) % 3]; }
  Index halfedge_edge(Index h) const { return he_edge_[h]; }
  int halfedge_sign(Index h) const { return tail(h) < head(h) ? 1 : -1; }
  /// The (one or two) halfedges of edge e; [1] = -1 on the boundary.
  const std::array<Index, 2>& edge_halfedges(Index e) const { return edge_he_[e]; }
  /// The other halfedge of h's edge, or -1 on the boundary.
  Index twin(Index h) const {
    const auto& p = edge_he_[he_edge_[h]];
    return p[0] == h ? p[1] : p[0];
  }
  bool is_boundary_edge(Index e) const { return edge_he_[e][1] < 0; }

  // ---- metric ------------------------------------------------------------------
  /// l_e: the length of edge e (Euclidean for embedded meshes, intrinsic after flips).
  Scalar length(Index e) const { return lengths_[e]; }
  std::span<const Scalar> lengths() const { return lengths_; }
  /// Area of face f from its edge lengths (Kahan's stable Heron formula).
  Scalar face_area(Index f) const {
    return triangle_area(lengths_[he_edge_[3 * f]], lengths_[he_edge_[3 * f + 1]], lengths_[he_edge_[3 * f + 2]]);
  }

  /// Replaces the metric by one length per edge (Def. 6.3.1; the discrete
  /// metrics of Ch. 6.4 are found as lengths): each must be finite and
  /// positive and every face must satisfy the triangle inequalities (6.1)
  /// strictly. The positions no longer determine the lengths afterwards.
  void set_lengths(std::span<const Scalar> l) {
    if (Index(l.size()) != num_edges())
      throw invalid_input("SurfaceMesh::set_lengths: " + std::to_string(l.size()) + " lengths for " +
                          std::to_string(num_edges()) + " edges");
    for (Index e = 0; e < num_edges(); ++e)
      if (!std::isfinite(l[e]) || !(l[e] > 0))
        throw invalid_input("SurfaceMesh::set_lengths: length of " + edge_name(edges_[e][0], edges_[e][1]) +
                            " is not finite and positive");
    for (Index f = 0; f < num_faces(); ++f)
      if (!(triangle_area(l[he_edge_[3 * f]], l[he_edge_[3 * f + 1]], l[he_edge_[3 * f + 2]]) > 0))
        throw invalid_input("SurfaceMesh::set_lengths: " + face_name(f, faces_[f]) +
                            " violates the triangle inequality (6.1)");
    lengths_.assign(l.begin(), l.end());
    embedded_ = false;
  }

  /// All z coordinates equal (a planar mesh given in 2D).
  bool is_planar() const { return planar_; }
  /// Lengths are the Euclidean distances of the positions (false after an
  /// intrinsic flip on a non-planar mesh: the connectivity is intrinsic).
  bool is_embedded() const { return embedded_; }
  /// Vertex removed by a planar weighted Delaunay flip (hidden).
  bool is_removed(Index v) const { return removed_[v] != 0; }
  /// Incremented whenever the connectivity changes (flips, removals).
  std::uint64_t version() const { return version_; }

  // ---- editing (used by surface/delaunay.hpp) ------------------------------------
  /// Unfolds the two faces of interior edge e into the plane: the edge runs
  /// from (0,0) (tail of edge_halfedges(e)[0]) to (l,0), the opposite vertex
  /// of halfedge [0] is `c` (y > 0), that of halfedge [1] is `d` (y < 0).
  struct Unfolding {
    Vec<2, Scalar> c, d;
    Scalar l;
  };
  Unfolding unfold(Index e) const {
    const Index h0 = edge_he_[e][0], h1 = edge_he_[e][1];
    const Scalar l = lengths_[e];
    auto apex = [&](Scalar l_tail, Scalar l_head) {  // lengths from tail / head of h0
      const Scalar x = (l * l + l_tail * l_tail - l_head * l_head) / (2 * l);
      const Scalar y = 2 * triangle_area(l, l_head, l_tail) / l;
      return Vec<2, Scalar>(x, y);
    };
    // face of h0: tail a -> head b -> c; |ac| = length of prev(h0), |bc| = length of next(h0)
    Vec<2, Scalar> c = apex(lengths_[he_edge_[prev(h0)]], lengths_[he_edge_[next(h0)]]);
    // face of h1: b -> a -> d; |ad| = length of next(h1), |bd| = length of prev(h1)
    Vec<2, Scalar> d = apex(lengths_[he_edge_[next(h1)]], lengths_[he_edge_[prev(h1)]]);
    d[1] = -d[1];
    return {c, d, l};
  }

  /// Flips interior edge e = ab with faces (a, b, c) and (b, a, d) into edge cd
  /// with faces (c, a, d) and (d, b, c), keeping both face and edge indices.
  /// `new_length` is the length of cd (by unfolding, or Euclidean when planar).
  void flip(Index e, Scalar new_length) {
    const Index h0 = edge_he_[e][0], h1 = edge_he_[e][1];
    const Index f0 = face_of(h0), f1 = face_of(h1);
    const Index a = tail(h0), b = head(h0), c = opposite_vertex(h0), d = opposite_vertex(h1);
    const Index e_bc = he_edge_[next(h0)], e_ca = he_edge_[prev(h0)];
    const Index e_ad = he_edge_[next(h1)], e_db = he_edge_[prev(h1)];
    const Index o_bc = next(h0), o_ca = prev(h0), o_ad = next(h1), o_db = prev(h1);
    faces_[f0] = {c, a, d};
    faces_[f1] = {d, b, c};
    he_edge_[3 * f0 + 0] = e_ca;
    he_edge_[3 * f0 + 1] = e_ad;
    he_edge_[3 * f0 + 2] = e;
    he_edge_[3 * f1 + 0] = e_db;
    he_edge_[3 * f1 + 1] = e_bc;
    he_edge_[3 * f1 + 2] = e;
    replace_halfedge(e_ca, o_ca, 3 * f0 + 0);
    replace_halfedge(e_ad, o_ad, 3 * f0 + 1);
    replace_halfedge(e_db, o_db, 3 * f1 + 0);
    replace_halfedge(e_bc, o_bc, 3 * f1 + 1);
    edge_he_[e] = {3 * f0 + 2, 3 * f1 + 2};
    edges_[e] = {std::min(c, d), std::max(c, d)};
    lengths_[e] = new_length;
    if (!planar_) embedded_ = false;
    ++version_;
  }

  /// Halfedges leaving tail(h), one per incident face, in counter-clockwise
  /// order: out[k+1] = twin(prev(out[k])), so face of out[k] is
  /// (v, head(out[k]), head(out[k+1])). Starts from h for an interior vertex,
  /// from the halfedge along the boundary for a boundary vertex.
  std::vector<Index> halfedges_around(Index h) const {
    Index start = h;
    for (Index g = h;;) {  // rotate clockwise until g lies on the boundary
      const Index t = twin(g);
      if (t < 0) {
        start = g;
        break;
      }
      g = next(t);
      if (g == h) break;
    }
    std::vector<Index> out;
    for (Index g = start;;) {
      out.push_back(g);
      const Index t = twin(prev(g));
      if (t < 0) break;
      g = t;
      if (g == start) break;
    }
    return out;
  }
  bool is_boundary_vertex_of(Index h) const {
    for (Index g : halfedges_around(h))
      if (twin(g) < 0 || twin(prev(g)) < 0) return true;
    return false;
  }

  /// Removes the interior vertex v = tail(h) (planar meshes: a hidden
  /// vertex) and fills its star with `fill`, a counter-clockwise triangulation
  /// of its link polygon; the freed face and edge slots are dropped by
  /// compact(), which must be called before the mesh is used again.
  void remove_vertex(Index h, const std::vector<Face>& fill) {
    const Index v = tail(h);
    const std::vector<Index> star = halfedges_around(h);
    const std::size_t d = star.size();
    std::vector<Index> link(d), link_edge(d), link_he(d), star_face(d), spoke(d);
    for (std::size_t i = 0; i < d; ++i) {
      link[i] = head(star[i]);
      link_he[i] = next(star[i]);
      link_edge[i] = he_edge_[link_he[i]];
      star_face[i] = face_of(star[i]);
      spoke[i] = he_edge_[star[i]];
    }
    std::vector<std::pair<Edge, Index>> diagonals;
    std::size_t next_spoke = 0;
    for (std::size_t t = 0; t < fill.size(); ++t) faces_[star_face[t]] = fill[t];
    for (std::size_t t = 0; t < fill.size(); ++t) {
      const Index f = star_face[t];
      for (int k = 0; k < 3; ++k) {
        const Index x = fill[t][k], y = fill[t][(k + 1) % 3], g = 3 * f + k;
        Index e = -1;
        for (std::size_t i = 0; i < d && e < 0; ++i)
          if (link[i] == x && link[(i + 1) % d] == y) {
            e = link_edge[i];
            replace_halfedge(e, link_he[i], g);
          }
        if (e < 0) {
          const Edge key{std::min(x, y), std::max(x, y)};
          for (const auto& [k2, e2] : diagonals)
            if (k2 == key) {
              e = e2;
              edge_he_[e][1] = g;
            }
          if (e < 0) {
            e = spoke[next_spoke++];
            edges_[e] = key;
            lengths_[e] = (positions_[y] - positions_[x]).norm();
            edge_he_[e] = {g, -1};
            diagonals.push_back({key, e});
          }
        }
        he_edge_[g] = e;
      }
    }
    for (std::size_t t = fill.size(); t < d; ++t) {
      const Index f = star_face[t];
      faces_[f] = {-1, -1, -1};
      for (int k = 0; k < 3; ++k) he_edge_[3 * f + k] = -1;
      dead_faces_.push_back(f);
    }
    for (std::size_t i = next_spoke; i < d; ++i) {
      edge_he_[spoke[i]] = {-1, -1};
      dead_edges_.push_back(spoke[i]);
    }
    removed_[v] = 1;
    ++version_;
  }

  /// Drops faces and edges killed by remove_vertex (renumbering the rest in
  /// their order).
  void compact() {
    if (dead_faces_.empty() && dead_edges_.empty()) return;
    std::vector<Index> face_map(faces_.size(), -1), edge_map(edges_.size(), -1);
    std::vector<char> dead_f(faces_.size(), 0), dead_e(edges_.size(), 0);
    for (Index f : dead_faces_) dead_f[f] = 1;
    for (Index e : dead_edges_) dead_e[e] = 1;
    Index nf = 0, ne = 0;
    for (std::size_t f = 0; f < faces_.size(); ++f)
      if (!dead_f[f]) face_map[f] = nf++;
    for (std::size_t e = 0; e < edges_.size(); ++e)
      if (!dead_e[e]) edge_map[e] = ne++;
    std::vector<Face> faces(nf);
    std::vector<Index> he_edge(3 * nf);
    for (std::size_t f = 0; f < faces_.size(); ++f) {
      if (dead_f[f]) continue;
      faces[face_map[f]] = faces_[f];
      for (int k = 0; k < 3; ++k) he_edge[3 * face_map[f] + k] = edge_map[he_edge_[3 * f + k]];
    }
    std::vector<Edge> edges(ne);
    std::vector<std::array<Index, 2>> edge_he(ne);
    std::vector<Scalar> lengths(ne);
    auto map_he = [&](Index h) { return h < 0 ? h : 3 * face_map[h / 3] + h % 3; };
    for (std::size_t e = 0; e < edges_.size(); ++e) {
      if (dead_e[e]) continue;
      edges[edge_map[e]] = edges_[e];
      edge_he[edge_map[e]] = {map_he(edge_he_[e][0]), map_he(edge_he_[e][1])};
      lengths[edge_map[e]] = lengths_[e];
    }
    faces_ = std::move(faces);
    he_edge_ = std::move(he_edge);
    edges_ = std::move(edges);
    edge_he_ = std::move(edge_he);
    lengths_ = std::move(lengths);
    dead_faces_.clear();
    dead_edges_.clear();
    ++version_;
  }

  /// Kahan's numerically stable Heron formula; 0 when the lengths violate
  /// the triangle inequality (6.1).
  static Scalar triangle_area(Scalar a, Scalar b, Scalar c) {
    if (a < b) std::swap(a, b);
    if (b < c) std::swap(b, c);
    if (a < b) std::swap(a, b);
    const Scalar p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
    return p > 0 ? Scalar(0.25) * std::sqrt(p) : Scalar(0);
  }

 private:
  static std::string face_name(Index f, const Face& t) {
    return "face " + std::to_string(f) + " (vertices " + std::to_string(t[0]) + ", " + std::to_string(t[1]) + ", " +
           std::to_string(t[2]) + ")";
  }
  std::string edge_name(Index a, Index b) const {
    return "edge (" + std::to_string(std::min(a, b)) + ", " + std::to_string(std::max(a, b)) + ")";
  }

  void validate_elements() const {
    const Index n = num_vertices();
    if (n == 0) throw invalid_input("SurfaceMesh: no vertices");
    if (faces_.empty()) throw invalid_input("SurfaceMesh: no faces");
    for (Index v = 0; v < n; ++v)
      if (!is_finite(positions_[v]))
        throw invalid_input("SurfaceMesh: vertex " + std::to_string(v) + " has a non-finite coordinate " +
                            to_string(positions_[v]));
    std::vector<char> used(n, 0);
    for (Index f = 0; f < num_faces(); ++f) {
      const Face& t = faces_[f];
      for (Index v : t)
        if (v < 0 || v >= n)
          throw invalid_input("SurfaceMesh: " + face_name(f, t) + " refers to vertex " + std::to_string(v) +
                              " but there are " + std::to_string(n) + " vertices");
      if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
        throw invalid_input("SurfaceMesh: " + face_name(f, t) + " is degenerate: it repeats a vertex");
      for (Index v : t) used[v] = 1;
    }
    for (Index v = 0; v < n; ++v)
      if (!used[v]) throw invalid_input("SurfaceMesh: vertex " + std::to_string(v) + " is isolated (used by no face)");
  }

  /// Edges by first appearance; a per-vertex slot table avoids hashing.
  void build_edges() {
    const Index n = num_vertices(), nh = num_halfedges();
    std::vector<Index> begin(n + 1, 0);
    for (Index h = 0; h < nh; ++h) ++begin[std::min(tail(h), head(h)) + 1];
    for (Index v = 0; v < n; ++v) begin[v + 1] += begin[v];
    std::vector<Index> slot_high(begin[n]), slot_edge(begin[n]);
    std::vector<Index> fill(begin.begin(), begin.end() - 1);
    he_edge_.assign(nh, -1);
    edges_.clear();
    edge_he_.clear();
    edges_.reserve(nh / 2 + 1);
    edge_he_.reserve(nh / 2 + 1);
    for (Index h = 0; h < nh; ++h) {
      const Index a = tail(h), b = head(h), lo = std::min(a, b), hi = std::max(a, b);
      Index e = -1;
      for (Index s = begin[lo]; s < fill[lo]; ++s)
        if (slot_high[s] == hi) {
          e = slot_edge[s];
          break;
        }
      if (e < 0) {
        e = Index(edges_.size());
        edges_.push_back({lo, hi});
        edge_he_.push_back({h, -1});
        slot_high[fill[lo]] = hi;
        slot_edge[fill[lo]++] = e;
      } else if (edge_he_[e][1] < 0) {
        edge_he_[e][1] = h;
        // Two faces on the same three vertices (a "pillow"): not a surface.
        if (opposite_vertex(edge_he_[e][0]) == opposite_vertex(h))
          throw invalid_input("SurfaceMesh: faces " + std::to_string(face_of(edge_he_[e][0])) + " and " +
                              std::to_string(face_of(h)) + " have the same three vertices");
      } else {
        throw invalid_input("SurfaceMesh: non-manifold " + edge_name(a, b) + ": shared by more than two faces (" +
                            std::to_string(face_of(edge_he_[e][0])) + ", " + std::to_string(face_of(edge_he_[e][1])) +
                            ", " + std::to_string(face_of(h)) + ")");
      }
      he_edge_[h] = e;
    }
  }

  /// Consistent orientation: across every interior edge the two faces must
  /// traverse it in opposite directions. Breadth-first propagation tells an
  /// orientable-but-inconsistent mesh from a non-orientable one.
  void orient(bool reorient) {
    const Index nf = num_faces();
    auto consistent = [&](Index e) {
      const auto& p = edge_he_[e];
      return p[1] < 0 || tail(p[0]) != tail(p[1]);
    };
    Index bad = -1;
    for (Index e = 0; e < num_edges(); ++e)
      if (!consistent(e)) {
        bad = e;
        break;
      }
    if (bad < 0) return;
    // flip[f]: face f must be reversed to agree with its component's first face
    std::vector<signed char> flip(nf, -1);
    std::vector<Index> queue;
    for (Index root = 0; root < nf; ++root) {
      if (flip[root] >= 0) continue;
      flip[root] = 0;
      queue.assign(1, root);
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const Index f = queue[q];
        for (int k = 0; k < 3; ++k) {
          const Index h = 3 * f + k, t = twin(h);
          if (t < 0) continue;
          const Index g = face_of(t);
          const auto need = static_cast<signed char>(flip[f] ^ (tail(h) == tail(t) ? 1 : 0));
          if (flip[g] < 0) {
            flip[g] = need;
            queue.push_back(g);
          } else if (flip[g] != need) {
            throw invalid_input("SurfaceMesh: the mesh is not orientable (faces " + std::to_string(f) + " and " +
                                std::to_string(g) + " cannot be oriented consistently across " +
                                edge_name(tail(h), head(h)) + ")");
          }
        }
      }
    }
    if (!reorient) {
      const auto& p = edge_he_[bad];
      throw invalid_input("SurfaceMesh: inconsistent orientation: faces " + std::to_string(face_of(p[0])) + " and " +
                          std::to_string(face_of(p[1])) + " traverse " + edge_name(tail(p[0]), head(p[0])) +
                          " in the same direction (the mesh is orientable: use reorient = true to fix it)");
    }
    for (Index f = 0; f < nf; ++f)
      if (flip[f]) std::swap(faces_[f][1], faces_[f][2]);
    build_edges();
  }

  /// Every vertex must have a single fan of faces (union-find over corners
  /// glued across interior edges).
  void check_vertex_manifold() const {
    const Index nh = num_halfedges();
    std::vector<Index> parent(nh);
    std::iota(parent.begin(), parent.end(), Index(0));
    auto find = [&](Index x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    auto unite = [&](Index x, Index y) {
      x = find(x), y = find(y);
      if (x != y) parent[std::max(x, y)] = std::min(x, y);
    };
    // corner id = halfedge leaving that corner (3f + k is corner k of f)
    for (Index e = 0; e < num_edges(); ++e) {
      const auto& p = edge_he_[e];
      if (p[1] < 0) continue;
      // p[0]: a -> b in f0, p[1]: b -> a in f1
      unite(p[0], next(p[1]));  // corner a
      unite(next(p[0]), p[1]);  // corner b
    }
    std::vector<Index> root(num_vertices(), -1), first(num_vertices(), -1);
    for (Index h = 0; h < nh; ++h) {
      const Index v = tail(h), r = find(h);
      if (root[v] < 0) {
        root[v] = r;
        first[v] = h;
      } else if (root[v] != r) {
        throw invalid_input("SurfaceMesh: non-manifold vertex " + std::to_string(v) + ": its faces form more than one fan (faces " +
                            std::to_string(face_of(first[v])) + " and " + std::to_string(face_of(h)) +
                            " are not connected around it)");
      }
    }
  }

  void compute_lengths() {
    lengths_.resize(edges_.size());
    for (Index e = 0; e < num_edges(); ++e) lengths_[e] = (positions_[edges_[e][1]] - positions_[edges_[e][0]]).norm();
  }

  void check_degenerate(double ratio) const {
    for (Index f = 0; f < num_faces(); ++f) {
      const Face& t = faces_[f];
      const Point& p0 = positions_[t[0]];
      const Scalar area = Scalar(0.5) * (positions_[t[1]] - p0).cross(positions_[t[2]] - p0).norm();
      Scalar lmax = 0;
      for (int k = 0; k < 3; ++k) lmax = std::max(lmax, lengths_[he_edge_[3 * f + k]]);
      if (!(area > Scalar(ratio) * lmax * lmax)) {
        std::ostringstream s;
        s.precision(3);
        s << "SurfaceMesh: " << face_name(f, t) << " is degenerate: area " << area << " (longest edge " << lmax << ")";
        throw invalid_input(s.str());
      }
    }
  }

  void replace_halfedge(Index e, Index from, Index to) {
    auto& p = edge_he_[e];
    (p[0] == from ? p[0] : p[1]) = to;
  }

  PointList<3, Scalar> positions_;
  std::vector<Face> faces_;
  std::vector<Index> he_edge_;
  std::vector<Edge> edges_;
  std::vector<std::array<Index, 2>> edge_he_;
  std::vector<Scalar> lengths_;
  std::vector<char> removed_;
  std::vector<Index> dead_faces_, dead_edges_;
  bool planar_ = false, embedded_ = true;
  std::uint64_t version_ = 0;
};

}  // namespace pdm

#endif  // PDM_SURFACE_SURFACE_MESH_HPP
