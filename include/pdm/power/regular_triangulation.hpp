#ifndef PDM_POWER_REGULAR_TRIANGULATION_HPP
#define PDM_POWER_REGULAR_TRIANGULATION_HPP
// Thin adapters over CGAL's regular triangulations (2D, 3D, dD), exposing the
// one thing pdm needs: the finite full cells as tuples of input indices.
// Everything downstream (dual measures, clipping) is dimension-generic.
#include <CGAL/Epick_d.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Regular_triangulation_3.h>
#include <CGAL/Regular_triangulation_face_base_2.h>
#include <CGAL/Regular_triangulation_vertex_base_2.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure.h>
#include <CGAL/Triangulation_vertex.h>
#include <CGAL/Triangulation_full_cell.h>
#include <CGAL/spatial_sort.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <limits>
#include <memory>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "pdm/core/large_vector.hpp"
#include "pdm/core/types.hpp"
#include "pdm/power/planar_flip.hpp"
#include "pdm/power/power_predicates.hpp"
#include "pdm/power/traits.hpp"

namespace pdm {

template <int D>
using Simplex = std::array<Index, D + 1>;

/// Common output of every adapter.
template <int D>
struct TriangulationCells {
  int dimension = -1;                 ///< affine dimension of the triangulation
  /// Finite full cells with a vertex below keep_below, vertex indices
  /// ascending. The order never depends on the number of threads: 3D and dD
  /// cells come in lexicographic order (CGAL's parallel 3D insertion stores
  /// them in an order that does), 2D cells in the order of CGAL's storage,
  /// which its sequential insertion of the spatially sorted points fixes. In
  /// both, for spatially sorted indices nearby cells are nearby in memory. (An
  /// extraction without adjacency leaves every D in CGAL's order.)
  LargeVector<Simplex<D>> cells;
  std::vector<char> present;          ///< present[k]: point k is a vertex
  std::vector<char> on_hull;          ///< on_hull[k]: vertex k touches an infinite cell
  /// 2D/3D: orientation[c] = ±1, the sign of the orientation of cells[c] in
  /// ascending vertex order (CGAL's finite cells are positively oriented).
  LargeVector<signed char> orientation;
  /// 2D/3D: adjacent[c][k] = the cell across the face of cells[c] opposite its
  /// vertex cells[c][k]; -1 when that cell is infinite or was not extracted.
  LargeVector<Simplex<D>> adjacent;
};

namespace detail {
/// Puts the cells in lexicographic order: a counting sort by the smallest
/// vertex, then a sort of each (small) bucket; orientation and adjacency follow.
template <int D>
void sort_cells(TriangulationCells<D>& out, Index total) {
  const std::size_t m = out.cells.size();
  LargeVector<Index> start(std::size_t(total) + 1, 0);
  for (const auto& c : out.cells) ++start[std::size_t(c[0]) + 1];
  for (std::size_t v = 0; v < std::size_t(total); ++v) start[v + 1] += start[v];
  LargeVector<Index> perm(m);  // new position -> old
  for (std::size_t c = 0; c < m; ++c) perm[std::size_t(start[std::size_t(out.cells[c][0])]++)] = Index(c);
  for (std::size_t v = std::size_t(total); v > 0; --v) start[v] = start[v - 1];  // undo the fill
  start[0] = 0;
  for (std::size_t v = 0; v < std::size_t(total); ++v)
    if (start[v + 1] - start[v] > 1)
      std::sort(perm.begin() + start[v], perm.begin() + start[v + 1],
                [&](Index x, Index y) { return out.cells[std::size_t(x)] < out.cells[std::size_t(y)]; });
  LargeVector<Simplex<D>> sorted(m);
  auto permute = [&](LargeVector<Simplex<D>>& values) {  // through `sorted`, which takes the old values
    for (std::size_t k = 0; k < m; ++k) sorted[k] = values[std::size_t(perm[k])];
    values.swap(sorted);
  };
  permute(out.cells);
  if (!out.orientation.empty()) {
    LargeVector<signed char> o(m);
    for (std::size_t k = 0; k < m; ++k) o[k] = out.orientation[std::size_t(perm[k])];
    out.orientation.swap(o);
  }
  if (!out.adjacent.empty()) {
    permute(out.adjacent);
    LargeVector<Index>& position = start;  // old -> new
    position.resize(m);
    for (std::size_t k = 0; k < m; ++k) position[std::size_t(perm[k])] = Index(k);
    for (auto& adj : out.adjacent)
      for (auto& c : adj)
        if (c >= 0) c = position[std::size_t(c)];
  }
}
template <int D>
void finish_cells(TriangulationCells<D>& out, Index total) {
  for (auto& c : out.cells) std::sort(c.begin(), c.end());
  sort_cells(out, total);
}
/// Sorts the vertices of each positively oriented cell, recording the parity
/// of the sort (the adjacency follows its vertices), then, if `sort`, sorts the cells.
template <int D>
void finish_oriented_cells(TriangulationCells<D>& out, Index total, bool sort) {
  out.orientation.resize(out.cells.size());
  for (std::size_t k = 0; k < out.cells.size(); ++k) {
    auto& c = out.cells[k];
    auto& adj = out.adjacent[k];
    signed char sign = 1;
    for (int x = 1; x <= D; ++x)  // insertion sort, one sign flip per swap
      for (int y = x; y > 0 && c[y] < c[y - 1]; --y) {
        std::swap(c[y], c[y - 1]);
        std::swap(adj[y], adj[y - 1]);
        sign = static_cast<signed char>(-sign);
      }
    out.orientation[k] = sign;
  }
  if (sort) sort_cells(out, total);
}
constexpr Index keep_all = std::numeric_limits<Index>::max();
template <std::size_t N>
bool has_vertex_below(const std::array<Index, N>& c, Index keep_below) {
  for (Index v : c)
    if (v < keep_below) return true;
  return false;
}

/// 2D: whether `tc` (every finite cell, with adjacency), its vertices moved to
/// `points`, is still a triangulation of their convex hull: every cell keeps
/// its orientation (exact test), and the boundary is one convex polygon
/// turning once around. Then every point inside is covered exactly once (a
/// simplicial map of a disk with positively oriented triangles, whose boundary
/// winds once around each inside point, is an embedding), so no two vertices
/// coincide and Lawson's flips apply.
template <class Points>
bool is_embedded(const TriangulationCells<2>& tc, const Points& points) {
  using K = CGAL::Epick;
  const auto orientation = K().orientation_2_object();
  auto point = [&](Index v) { return K::Point_2(points[v][0], points[v][1]); };
  std::atomic<bool> oriented = true;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tc.cells.size(), 4096), [&](const auto& r) {
    for (std::size_t c = r.begin(); c != r.end() && oriented.load(std::memory_order_relaxed); ++c) {
      const auto& s = tc.cells[c];
      const auto expected = tc.orientation[c] > 0 ? CGAL::LEFT_TURN : CGAL::RIGHT_TURN;
      if (orientation(point(s[0]), point(s[1]), point(s[2])) != expected)
        oriented.store(false, std::memory_order_relaxed);
    }
  });
  if (!oriented.load()) return false;
  // Boundary edges a -> b, the cell on their left.
  std::unordered_map<Index, Index> next;
  for (std::size_t c = 0; c < tc.cells.size(); ++c)
    for (int p = 0; p < 3; ++p) {
      if (tc.adjacent[c][p] >= 0) continue;
      const auto r = counter_clockwise_positions(p, tc.orientation[c]);
      if (!next.emplace(tc.cells[c][r[1]], tc.cells[c][r[2]]).second) return false;
    }
  if (next.empty()) return false;
  const Index start = next.begin()->first;
  Index a = start, b = next.begin()->second;
  double turning = 0;
  std::size_t edges = 0;
  do {
    const auto it = next.find(b);
    if (it == next.end()) return false;
    const Index c = it->second;
    const auto o = orientation(point(a), point(b), point(c));
    const double d1x = points[b][0] - points[a][0], d1y = points[b][1] - points[a][1];
    const double d2x = points[c][0] - points[b][0], d2y = points[c][1] - points[b][1];
    const double dot = d1x * d2x + d1y * d2y;
    if (o == CGAL::RIGHT_TURN || (o == CGAL::COLLINEAR && !(dot > 0))) return false;  // reflex, or turning back
    turning += std::atan2(d1x * d2y - d1y * d2x, dot);
    a = b, b = c;
  } while (++edges < next.size() && a != start);
  return a == start && edges == next.size() && std::abs(turning - 2 * std::numbers::pi) < 1;
}

/// The cell of a 2D triangulation that contains p, by a visibility walk from
/// cell `start`: it crosses an edge that has p strictly on its other side.
/// -1 when the walk leaves the hull (or does not end). `on_edge`: p lies on an
/// edge of the cell found.
template <class Points>
Index locate(const TriangulationCells<2>& tc, const Points& points, const Vec<2>& p, Index start, bool& on_edge) {
  const auto orientation = CGAL::Epick().orientation_2_object();
  auto bare = [&](Index v) { return CGAL::Epick::Point_2(points[v][0], points[v][1]); };
  const CGAL::Epick::Point_2 x(p[0], p[1]);
  Index t = start;
  for (std::size_t steps = 0; t >= 0 && steps <= tc.cells.size(); ++steps) {
    const auto& s = tc.cells[std::size_t(t)];
    const auto r = counter_clockwise_positions(0, tc.orientation[std::size_t(t)]);
    Index next = t;
    on_edge = false;
    for (int k = 0; k < 3 && next == t; ++k) {
      const auto o = orientation(bare(s[r[k]]), bare(s[r[(k + 1) % 3]]), x);
      if (o == CGAL::RIGHT_TURN) next = tc.adjacent[std::size_t(t)][r[(k + 2) % 3]];
      on_edge = on_edge || o == CGAL::COLLINEAR;
    }
    if (next == t) return t;
    t = next;
  }
  return -1;
}

/// The state of flip_to_regular: the triangulation being flipped, the stack
/// of edges to test, and the slots that 3-1 flips emptied. Every step is one
/// member; the edge test is the planar kernel's (planar_flip.hpp).
template <class Points, class Weights>
class RegularFlips {
 public:
  RegularFlips(TriangulationCells<2>& tc, const Points& points, const Weights& weights)
      : tc_(tc), points_(points), weights_(weights), cells_(tc.cells.size()) {
    stack_.reserve(cells_ * 3 / 2 + 16);
  }

  /// The edges that are not locally regular, found in parallel (read-only;
  /// fixed chunks concatenated in order). The flips are those of a stack of
  /// every edge in the same order: the regular ones would be popped as no-ops,
  /// since a flip pushes every edge it changes and those are popped first.
  void push_irregular_edges() {
    constexpr std::size_t chunk = 4096;
    std::vector<std::vector<std::pair<Index, int>>> found((cells_ + chunk - 1) / chunk);
    tbb::parallel_for(std::size_t(0), found.size(), [&](std::size_t b) {
      for (std::size_t c = b * chunk; c < std::min(cells_, (b + 1) * chunk); ++c)
        for (int p = 0; p < 3; ++p)
          if (tc_.adjacent[c][p] > Index(c) && !regular(quad(Index(c), p))) found[b].push_back({Index(c), p});
    });
    for (const auto& f : found) stack_.insert(stack_.end(), f.begin(), f.end());
  }

  /// Flips until the stack is empty. Invariant: every edge neither on the
  /// stack nor waiting is locally regular (a flip pushes the edges whose
  /// triangles it changes). False when a waiting edge stays non-regular or
  /// after more than 64 flips per cell.
  bool flip_all() {
    while (!stack_.empty()) {
      const auto [c, p] = stack_.back();
      stack_.pop_back();
      if (tc_.adjacent[std::size_t(c)][p] < 0) continue;  // a hull edge, or a merged cell
      const Quad q = quad(c, p);
      const PlanarEdgeTest test = test_planar_edge(weighted(q.x), weighted(q.a), weighted(q.b), weighted(q.y));
      if (test.regular) continue;
      if (++flips_ > 64 * cells_) return false;
      if (test.convex())
        flip(c, q);
      else if (!hide_reflex_vertex(c, q, test))
        waiting_.push_back({c, p});  // a flip next to it may make it convex
    }
    // A waiting entry names the edge of cell c opposite position p at the time;
    // if the cell changed since, a flip pushed (and checked) its edges again.
    for (const auto& [c, p] : waiting_)
      if (tc_.adjacent[std::size_t(c)][p] >= 0 && !regular(quad(c, p))) return false;
    waiting_.clear();
    return true;
  }

  /// Every point that is not a vertex, located from a cell of the vertex
  /// before it (nearby: points come in spatial order), is inserted if it lies
  /// below the lifted surface. False as flip_to_regular says.
  bool insert_missing_points() {
    const Index total = Index(tc_.present.size());
    for (Index p = 0; p < total; ++p)
      if (!tc_.present[std::size_t(p)] && !insert_if_below(p)) return false;
    return true;
  }

  /// Drops the cells that 3-1 flips merged, keeping the order of the others.
  void drop_merged_cells() {
    if (merged_.empty()) return;
    std::vector<Index> renumber(tc_.cells.size(), -1);
    std::size_t live = 0;
    for (std::size_t c = 0; c < tc_.cells.size(); ++c) {
      if (tc_.cells[c][0] < 0) continue;
      renumber[c] = Index(live);
      tc_.cells[live] = tc_.cells[c];
      tc_.adjacent[live] = tc_.adjacent[c];
      tc_.orientation[live] = tc_.orientation[c];
      ++live;
    }
    tc_.cells.resize(live);
    tc_.adjacent.resize(live);
    tc_.orientation.resize(live);
    for (auto& adj : tc_.adjacent)
      for (auto& a : adj)
        if (a >= 0) a = renumber[std::size_t(a)];
  }

 private:
  /// The quadrilateral of the edge of cell c opposite its vertex at position
  /// p: c = (x, a, b) counter-clockwise, its neighbour d = (y, b, a) across (a, b).
  struct Quad {
    Index d, x, a, b, y;
  };

  PlanarWeightedPoint weighted(Index v) const {
    return PlanarWeightedPoint(CGAL::Epick::Point_2(points_[v][0], points_[v][1]), weights_[v]);
  }
  int position(Index c, Index v) const {
    const auto& s = tc_.cells[std::size_t(c)];
    return s[0] == v ? 0 : s[1] == v ? 1 : 2;
  }
  Index across(Index c, Index v) const { return tc_.adjacent[std::size_t(c)][position(c, v)]; }
  bool live(Index c) const { return c >= 0 && tc_.cells[std::size_t(c)][0] >= 0; }  // not merged away

  Quad quad(Index c, int p) const {
    const Index d = tc_.adjacent[std::size_t(c)][p];
    const auto rc = counter_clockwise_positions(p, tc_.orientation[std::size_t(c)]);
    const auto& sc = tc_.cells[std::size_t(c)];
    int pd = 0;
    while (tc_.adjacent[std::size_t(d)][pd] != c) ++pd;
    return Quad{d, sc[rc[0]], sc[rc[1]], sc[rc[2]], tc_.cells[std::size_t(d)][pd]};
  }
  bool regular(const Quad& q) const {
    return outside_power_circle(weighted(q.x), weighted(q.a), weighted(q.b), weighted(q.y));
  }

  /// Stores counter-clockwise vertices v, with adj[k] across the edge
  /// opposite v[k], as ascending vertices and their orientation sign.
  void store(Index c, std::array<Index, 3> v, std::array<Index, 3> adj) {
    signed char sign = 1;
    for (int x = 1; x < 3; ++x)
      for (int y = x; y > 0 && v[y] < v[y - 1]; --y) {
        std::swap(v[y], v[y - 1]);
        std::swap(adj[y], adj[y - 1]);
        sign = static_cast<signed char>(-sign);
      }
    tc_.cells[std::size_t(c)] = v;
    tc_.adjacent[std::size_t(c)] = adj;
    tc_.orientation[std::size_t(c)] = sign;
  }
  /// Cell n (if any) now has `to` where it had `from` as a neighbour.
  void repoint(Index n, Index from, Index to) {
    if (n < 0) return;
    for (auto& a : tc_.adjacent[std::size_t(n)])
      if (a == from) a = to;
  }
  void push_edges(Index c) {
    for (int p = 0; p < 3; ++p) stack_.push_back({c, p});
  }

  /// 2-2: c = (x, a, b), d = (y, b, a) become c' = (x, a, y), d' = (x, y, b).
  void flip(Index c, const Quad& q) {
    const auto [d, x, a, b, y] = q;
    const Index n_bx = across(c, a), n_xa = across(c, b), n_ay = across(d, b), n_yb = across(d, a);
    store(c, {x, a, y}, {n_ay, d, n_xa});
    store(d, {x, y, b}, {n_yb, n_bx, c});
    repoint(n_ay, d, c);
    repoint(n_bx, c, d);
    stack_.push_back({c, position(c, x)});  // edge (a, y)
    stack_.push_back({c, position(c, y)});  // edge (x, a)
    stack_.push_back({d, position(d, x)});  // edge (y, b)
    stack_.push_back({d, position(d, y)});  // edge (b, x)
  }

  /// A non-convex quadrilateral whose reflex vertex has exactly three cells,
  /// c, d and a third e: that vertex lies above the lifted triangle of its
  /// three neighbours and is hidden (3-1). False if neither a nor b qualifies.
  bool hide_reflex_vertex(Index c, const Quad& q, const PlanarEdgeTest& test) {
    const auto [d, x, a, b, y] = q;
    const Index e_a = across(c, b), e_b = across(c, a);
    if (test.turn_a == CGAL::RIGHT_TURN && e_a >= 0 && e_a == across(d, b)) {
      hide(a, c, d, e_a, {y, b, x});
    } else if (test.turn_b == CGAL::RIGHT_TURN && e_b >= 0 && e_b == across(d, a)) {
      hide(b, c, d, e_b, {x, a, y});
    } else {
      return false;
    }
    return true;
  }
  /// 3-1: vertex v with exactly the cells c, d, e leaves; c becomes the
  /// triangle `outer` (counter-clockwise) of its three neighbours.
  void hide(Index v, Index c, Index d, Index e, const std::array<Index, 3>& outer) {
    std::array<Index, 3> adj{};
    for (int k = 0; k < 3; ++k)
      for (Index old : {c, d, e}) {  // the old cell without outer[k] has the edge opposite it
        const auto& s = tc_.cells[std::size_t(old)];
        if (s[0] != outer[k] && s[1] != outer[k] && s[2] != outer[k]) {
          adj[k] = across(old, v);
          break;
        }
      }
    for (Index a : adj) repoint(a, d, c), repoint(a, e, c);
    store(c, outer, adj);
    for (Index k : {d, e}) {
      tc_.cells[std::size_t(k)] = {-1, -1, -1};
      tc_.adjacent[std::size_t(k)] = {-1, -1, -1};
      merged_.push_back(k);
    }
    tc_.present[std::size_t(v)] = 0;
    push_edges(c);
  }

  /// Where the walk to point p starts: the cell of a vertex among the 8
  /// points before it, else the cell found last, else any live cell.
  Index walk_start(Index p) {
    if (cell_of_.empty()) {
      cell_of_.assign(tc_.present.size(), -1);
      for (std::size_t c = 0; c < tc_.cells.size(); ++c)
        for (Index v : tc_.cells[c])
          if (v >= 0) cell_of_[std::size_t(v)] = Index(c);
    }
    Index t = live(last_) ? last_ : -1;
    for (Index q = p - 1; q >= 0 && q >= p - 8; --q)
      if (tc_.present[std::size_t(q)] && live(cell_of_[std::size_t(q)])) {
        t = cell_of_[std::size_t(q)];
        break;
      }
    for (std::size_t c = 0; t < 0 && c < tc_.cells.size(); ++c)
      if (live(Index(c))) t = Index(c);
    return t;
  }
  /// Locates point p and, if it lies strictly inside the power circle of its
  /// triangle (below the lifted surface), inserts it (1-3) and flips it in.
  bool insert_if_below(Index p) {
    bool on_edge = false;
    const Index t = locate(tc_, points_, Vec<2>(points_[p][0], points_[p][1]), walk_start(p), on_edge);
    if (t < 0) return false;  // outside the hull
    last_ = t;
    const auto r = counter_clockwise_positions(0, tc_.orientation[std::size_t(t)]);
    const auto& s = tc_.cells[std::size_t(t)];
    const std::array<Index, 3> v{s[r[0]], s[r[1]], s[r[2]]};
    if (outside_power_circle(weighted(v[0]), weighted(v[1]), weighted(v[2]), weighted(p))) return true;
    if (on_edge) return false;  // would need a 2-4 split
    split(t, r, v, p);
    tc_.present[std::size_t(p)] = 1;
    cell_of_[std::size_t(p)] = t;
    return flip_all();
  }
  /// A slot for a new cell: one a 3-1 flip emptied, else a new one.
  Index new_cell() {
    if (!merged_.empty()) {
      const Index c = merged_.back();
      merged_.pop_back();
      return c;
    }
    tc_.cells.push_back({-1, -1, -1});
    tc_.adjacent.push_back({-1, -1, -1});
    tc_.orientation.push_back(1);
    return Index(tc_.cells.size() - 1);
  }
  /// 1-3: t = (a, b, c) counter-clockwise (positions r) becomes (a, b, p),
  /// (b, c, p), (c, a, p).
  void split(Index t, const std::array<int, 3>& r, const std::array<Index, 3>& v, Index p) {
    const auto& adj = tc_.adjacent[std::size_t(t)];
    const std::array<Index, 3> outside{adj[r[2]], adj[r[0]], adj[r[1]]};  // across (a, b), (b, c), (c, a)
    std::array<Index, 3> cell{t, -1, -1};
    for (int k = 1; k < 3; ++k) cell[k] = new_cell();
    for (int k = 0; k < 3; ++k) {
      store(cell[k], {v[k], v[(k + 1) % 3], p}, {cell[(k + 1) % 3], cell[(k + 2) % 3], outside[k]});
      if (k > 0) repoint(outside[k], t, cell[k]);
      stack_.push_back({cell[k], position(cell[k], p)});
    }
  }

  TriangulationCells<2>& tc_;
  const Points& points_;
  const Weights& weights_;
  const std::size_t cells_;                    // cells at the start (the flip budget)
  std::vector<std::pair<Index, int>> stack_;   // (cell, position of the vertex opposite the edge)
  std::vector<std::pair<Index, int>> waiting_;  // non-regular edges with a non-convex quadrilateral
  std::vector<Index> merged_;                  // cells a 3-1 flip emptied (cells[c][0] = -1), reused by 1-3
  std::size_t flips_ = 0;
  std::vector<Index> cell_of_;                 // a cell of each vertex (for the walks of insert_missing_points)
  Index last_ = -1;                            // the cell the last walk found
};

/// 2D: turns `tc` (every finite cell extracted, with adjacency) into the
/// regular triangulation of the same points under new weights, by the flip
/// algorithm on the lifted points (x, |x|^2 - w) (Edelsbrunner & Shah,
/// Algorithmica 15, 1996):
/// - an edge whose opposite vertex lies strictly inside the power circle of
///   the cell across it is not locally regular. If its quadrilateral is
///   strictly convex, it is flipped (2-2). If not, and the reflex vertex has
///   three cells, that vertex lies above the lifted triangle of its three
///   neighbours: it is hidden and its cells merge (3-1). Otherwise the edge
///   waits until a flip next to it changes its quadrilateral;
/// - then every point that is not a vertex (hidden before, or by a 3-1 flip)
///   is located by a visibility walk and, if it lies strictly inside the power
///   circle of its triangle, inserted (1-3) and flipped in, as in incremental
///   construction (inserting only lowers the lifted surface, so a point found
///   above it stays above).
/// A locally convex lifted surface over the convex hull is the lower hull of
/// its vertices; with every other point above it, the triangulation is regular.
/// Returns false, leaving `tc` to be rebuilt, when an edge is left non-regular,
/// a point to insert lies on an edge, a walk leaves the hull, or after more
/// than 64 flips per cell. Exact predicates (the planar kernel, planar_flip.hpp);
/// the first test of every edge runs in parallel, the flips in sequence, so the
/// result does not depend on the number of threads. Cells keep their order;
/// merged ones are dropped at the end. `regular_already`: the triangulation is
/// regular for these weights; only the points that are not vertices (e.g. new
/// ones, `present` 0) are checked.
template <class Points, class Weights>
bool flip_to_regular(TriangulationCells<2>& tc, const Points& points, const Weights& weights, bool regular_already = false) {
  RegularFlips<Points, Weights> flips(tc, points, weights);
  if (!regular_already) flips.push_irregular_edges();
  if (!flips.flip_all() || !flips.insert_missing_points()) return false;
  flips.drop_merged_cells();
  return true;
}
}  // namespace detail

/// The regular triangulation of weighted points in R^D, behind a pointer so
/// that CGAL is instantiated only where the members are (pdm/instances.hpp
/// declares the default instances extern; one translation unit per D defines them).
template <int D, class Traits = EpickTraits<D>>
class RegularTriangulation {
 public:
  RegularTriangulation();
  ~RegularTriangulation();
  RegularTriangulation(RegularTriangulation&&) noexcept;
  RegularTriangulation& operator=(RegularTriangulation&&) noexcept;

  void clear();
  /// Inserts points[k] with weight weights[k] and index first + k; `parallel`
  /// lets the 3D triangulation insert with TBB. The points should come in a
  /// spatial order (each point is located from the previous one).
  void insert(std::span<const Vec<D>> points, std::span<const double> weights, Index first, bool parallel);
  /// Finite cells with at least one vertex index below keep_below; with
  /// `adjacency` false, only cells, present and on_hull (cells in CGAL's order).
  void extract(TriangulationCells<D>& out, Index total, Index keep_below = detail::keep_all,
               bool adjacency = true) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

namespace detail {
template <int D, class Traits>
class CgalTriangulation;

// ---------------------------------------------------------------- 2D
template <class Traits>
class CgalTriangulation<2, Traits> {
  // Epick's power test through a semi-static filter (power_predicates.hpp)
  using K = std::conditional_t<std::is_same_v<typename Traits::Kernel, CGAL::Epick>, EpickFilteredPower2,
                               typename Traits::Kernel>;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<Index, K, CGAL::Regular_triangulation_vertex_base_2<K>>;
  // face info: the face's position in the extracted cells (adjacency)
  using Fb = CGAL::Triangulation_face_base_with_info_2<Index, K, CGAL::Regular_triangulation_face_base_2<K>>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using RT = CGAL::Regular_triangulation_2<K, Tds>;
  RT rt_;

 public:
  /// The points come spatially sorted (PowerDiagram's Morton order), so they
  /// go in one by one, each located from the last one's face: CGAL's range
  /// insertion without its copies and its Hilbert sort (13% faster at 2·10^4).
  void insert(std::span<const Vec<2>> points, std::span<const double> weights, Index first, bool /*parallel*/) {
    typename RT::Face_handle hint;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto v =
          rt_.insert(typename RT::Weighted_point(typename K::Point_2(points[k][0], points[k][1]), weights[k]), hint);
      if (v == typename RT::Vertex_handle()) continue;
      v->info() = first + Index(k);
      hint = v->face();
    }
  }
  void extract(TriangulationCells<2>& out, Index total, Index keep_below, bool adjacency) const {
    out.dimension = rt_.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    out.adjacent.clear();
    for (auto v : rt_.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt_.dimension() < 2) {
      for (auto v : rt_.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt_.number_of_faces());
    Index next = 0;
    for (auto f : rt_.all_face_handles()) {
      f->info() = -1;
      if (rt_.is_infinite(f)) continue;
      const Simplex<2> s{f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()};
      if (!detail::has_vertex_below(s, keep_below)) continue;
      f->info() = next++;
      out.cells.push_back(s);
    }
    auto c = rt_.incident_vertices(rt_.infinite_vertex()), done = c;
    do {
      if (!rt_.is_infinite(c)) out.on_hull[c->info()] = 1;
    } while (++c != done);
    if (!adjacency) return;
    out.adjacent.resize(out.cells.size());
    for (auto f : rt_.finite_face_handles())
      if (f->info() >= 0)
        for (int k = 0; k < 3; ++k) out.adjacent[std::size_t(f->info())][k] = f->neighbor(k)->info();
    detail::finish_oriented_cells(out, total, /*sort=*/false);  // see TriangulationCells
  }
};

// ---------------------------------------------------------------- 3D
template <class Traits>
class CgalTriangulation<3, Traits> {
  using K = typename Traits::Kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<Index, K, CGAL::Regular_triangulation_vertex_base_3<K>>;
  // cell info: the cell's position in the extracted cells (adjacency)
  using Cb = CGAL::Triangulation_cell_base_with_info_3<Index, K, CGAL::Regular_triangulation_cell_base_3<K>>;
  template <class Tag>
  using RTof = CGAL::Regular_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb, Cb, Tag>>;
  // The concurrent containers of the parallel data structure cost ~10-20% when
  // inserting on one thread: a sequential triangulation is used then.
  using RTs = RTof<CGAL::Sequential_tag>;
  using RTp = RTof<CGAL::Parallel_tag>;
  std::unique_ptr<typename RTp::Lock_data_structure> lock_;
  std::unique_ptr<RTs> seq_;
  std::unique_ptr<RTp> par_;

  template <class RT>
  static void insert_into(RT& rt, std::span<const Vec<3>> points, std::span<const double> weights, Index first) {
    std::vector<std::pair<typename RT::Weighted_point, Index>> wp;
    wp.reserve(points.size());
    for (std::size_t k = 0; k < points.size(); ++k)
      wp.emplace_back(typename RT::Weighted_point(typename K::Point_3(points[k][0], points[k][1], points[k][2]), weights[k]),
                      first + Index(k));
    rt.insert(wp.begin(), wp.end());
  }
  template <class RT>
  static void extract_from(const RT& rt, TriangulationCells<3>& out, Index total, Index keep_below, bool adjacency) {
    out.dimension = rt.dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    out.adjacent.clear();
    for (auto v : rt.finite_vertex_handles()) out.present[v->info()] = 1;
    if (rt.dimension() < 3) {
      for (auto v : rt.finite_vertex_handles()) out.on_hull[v->info()] = 1;
      return;
    }
    out.cells.reserve(rt.number_of_cells());
    Index next = 0;
    for (auto c : rt.all_cell_handles()) {
      c->info() = -1;
      if (rt.is_infinite(c)) continue;
      const Simplex<3> s{c->vertex(0)->info(), c->vertex(1)->info(), c->vertex(2)->info(), c->vertex(3)->info()};
      if (!detail::has_vertex_below(s, keep_below)) continue;
      c->info() = next++;
      out.cells.push_back(s);
    }
    std::vector<typename RT::Vertex_handle> hull;
    rt.adjacent_vertices(rt.infinite_vertex(), std::back_inserter(hull));
    for (auto v : hull) out.on_hull[v->info()] = 1;
    if (!adjacency) return;
    out.adjacent.resize(out.cells.size());
    for (auto c : rt.finite_cell_handles())
      if (c->info() >= 0)
        for (int k = 0; k < 4; ++k) out.adjacent[std::size_t(c->info())][k] = c->neighbor(k)->info();
    detail::finish_oriented_cells(out, total, /*sort=*/true);
  }

 public:
  /// The first insertion picks CGAL's parallel insertion (lock
  /// grid over the points' bounding box) when `parallel` and there are enough points.
  void insert(std::span<const Vec<3>> points, std::span<const double> weights, Index first, bool parallel) {
    if (!seq_ && !par_) {
      if (parallel && points.size() > 1000) {
        CGAL::Bbox_3 box;
        for (const auto& p : points) box += CGAL::Bbox_3(p[0], p[1], p[2], p[0], p[1], p[2]);
        lock_ = std::make_unique<typename RTp::Lock_data_structure>(box, 50);
        par_ = std::make_unique<RTp>(lock_.get());
      } else {
        seq_ = std::make_unique<RTs>();
      }
    }
    if (par_)
      insert_into(*par_, points, weights, first);
    else
      insert_into(*seq_, points, weights, first);
  }
  void extract(TriangulationCells<3>& out, Index total, Index keep_below, bool adjacency) const {
    if (par_)
      extract_from(*par_, out, total, keep_below, adjacency);
    else if (seq_)
      extract_from(*seq_, out, total, keep_below, adjacency);
    else
      extract_from(RTs(), out, total, keep_below, adjacency);
  }
};

// ---------------------------------------------------------------- dD (D >= 4)
template <int D, class Traits>
class CgalTriangulation {
  static_assert(D >= 4, "2D and 3D have their own specialisations");
  using K = typename Traits::Kernel;
  using RTT = CGAL::Regular_triangulation_traits_adapter<K>;
  using Tds = CGAL::Triangulation_data_structure<CGAL::Dimension_tag<D>, CGAL::Triangulation_vertex<RTT, Index>,
                                                 CGAL::Triangulation_full_cell<RTT>>;
  using RT = CGAL::Regular_triangulation<K, Tds>;
  RT rt_{D};

 public:
  void insert(std::span<const Vec<D>> points, std::span<const double> weights, Index first, bool) {
    using WP = typename RT::Weighted_point;
    using P = typename K::Point_d;
    typename RT::Vertex_handle hint;  // the points come spatially sorted
    for (std::size_t k = 0; k < points.size(); ++k) {
      const WP p(P(points[k].data(), points[k].data() + D), weights[k]);
      auto v = hint == typename RT::Vertex_handle() ? rt_.insert(p) : rt_.insert(p, hint);
      if (v != typename RT::Vertex_handle()) {
        v->data() = first + Index(k);
        hint = v;
      }
    }
  }
  void extract(TriangulationCells<D>& out, Index total, Index keep_below, bool adjacency) const {
    out.dimension = rt_.current_dimension();
    out.present.assign(total, 0);
    out.on_hull.assign(total, 0);
    out.cells.clear();
    out.orientation.clear();
    out.adjacent.clear();
    for (auto v = rt_.finite_vertices_begin(); v != rt_.finite_vertices_end(); ++v) out.present[v->data()] = 1;
    if (out.dimension < D) {
      for (auto v = rt_.finite_vertices_begin(); v != rt_.finite_vertices_end(); ++v) out.on_hull[v->data()] = 1;
      return;
    }
    for (auto c = rt_.full_cells_begin(); c != rt_.full_cells_end(); ++c) {
      if (rt_.is_infinite(c)) {
        for (int k = 0; k <= D; ++k)
          if (!rt_.is_infinite(c->vertex(k))) out.on_hull[c->vertex(k)->data()] = 1;
        continue;
      }
      Simplex<D> s;
      for (int k = 0; k <= D; ++k) s[k] = c->vertex(k)->data();
      if (detail::has_vertex_below(s, keep_below)) out.cells.push_back(s);
    }
    if (adjacency) detail::finish_cells(out, total);  // dD: cells sorted, no adjacency
  }
};
}  // namespace detail

template <int D, class Traits>
struct RegularTriangulation<D, Traits>::Impl : detail::CgalTriangulation<D, Traits> {};

template <int D, class Traits>
RegularTriangulation<D, Traits>::RegularTriangulation() : impl_(std::make_unique<Impl>()) {}
template <int D, class Traits>
RegularTriangulation<D, Traits>::~RegularTriangulation() = default;
template <int D, class Traits>
RegularTriangulation<D, Traits>::RegularTriangulation(RegularTriangulation&&) noexcept = default;
template <int D, class Traits>
RegularTriangulation<D, Traits>& RegularTriangulation<D, Traits>::operator=(RegularTriangulation&&) noexcept = default;

template <int D, class Traits>
void RegularTriangulation<D, Traits>::clear() {
  impl_ = std::make_unique<Impl>();
}
template <int D, class Traits>
void RegularTriangulation<D, Traits>::insert(std::span<const Vec<D>> points, std::span<const double> weights,
                                             Index first, bool parallel) {
  impl_->insert(points, weights, first, parallel);
}
template <int D, class Traits>
void RegularTriangulation<D, Traits>::extract(TriangulationCells<D>& out, Index total, Index keep_below,
                                              bool adjacency) const {
  impl_->extract(out, total, keep_below, adjacency);
}

}  // namespace pdm

#endif  // PDM_POWER_REGULAR_TRIANGULATION_HPP
