#ifndef PDM_SAMPLING_PEN_PATH_HPP
#define PDM_SAMPLING_PEN_PATH_HPP
// Pen-travel order for plotting a point set (stipples): a short path through
// every point, as a travelling-salesman heuristic in R^D.
//   1. nearest-neighbour path: from the first point, always on to the nearest
//      point not yet visited (a bucket grid keeps each search local);
//   2. 2-opt with neighbour lists (each point's k nearest) and a queue of
//      points to revisit ("don't-look bits"): replace edges (a,b), (c,d) by
//      (a,c), (b,d) when shorter, reversing the path between them;
//   3. Or-opt: move a run of 1-3 consecutive points between two neighbours
//      of one of its ends, either way round, when shorter.
// An open path is searched as a closed tour through one extra point at
// distance 0 from all others (cutting the tour there gives the path), so the
// same moves also move the path's ends. Every move shortens the tour, so the
// result is never longer than the nearest-neighbour path it starts from.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "pdm/core/errors.hpp"
#include "pdm/core/types.hpp"

namespace pdm {

/// Length of the polyline through `points` in `order` (back to the first
/// point when `closed`).
template <int D>
double path_length(std::span<const Vec<D>> points, std::span<const Index> order, bool closed = false) {
  double total = 0;
  for (std::size_t k = 1; k < order.size(); ++k) total += (points[order[k]] - points[order[k - 1]]).norm();
  if (closed && order.size() > 2) total += (points[order.front()] - points[order.back()]).norm();
  return total;
}

namespace detail {

/// Cubic buckets of side h over the points' bounding box, about two points a
/// bucket, for searches ring by ring (ring r: buckets at Chebyshev distance r
/// from the query's, whose points lie at least (r - 1) h from the query).
template <int D>
class BucketGrid {
 public:
  explicit BucketGrid(std::span<const Vec<D>> points) : points_(points) {
    const std::size_t n = points.size();
    Vec<D> hi = points[0];
    lo_ = points[0];
    for (const auto& x : points) lo_ = lo_.cwiseMin(x), hi = hi.cwiseMax(x);
    const Vec<D> extent = hi - lo_;
    const double largest = extent.maxCoeff();
    double volume = 1;
    for (int k = 0; k < D; ++k) volume *= std::max(extent[k], largest / double(n));
    h_ = largest > 0 ? std::pow(volume / std::max(1.0, double(n) / 2), 1.0 / D) : 1.0;
    std::size_t cells = 1;
    for (int k = 0; k < D; ++k) {
      size_[k] = std::max(1, int(std::ceil(extent[k] / h_)));
      cells *= std::size_t(size_[k]);
    }
    begin_.assign(cells + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) ++begin_[(cell_of_[i] = cell_index(cell(points[i]))) + 1];
    for (std::size_t c = 0; c < cells; ++c) begin_[c + 1] += begin_[c];
    end_.assign(begin_.begin(), begin_.end() - 1);
    items_.resize(n);
    slot_.resize(n);
    for (std::size_t i = 0; i < n; ++i) items_[slot_[i] = end_[cell_of_[i]]++] = Index(i);
  }

  double spacing() const { return h_; }
  int largest_ring() const { return *std::max_element(size_.begin(), size_.end()); }

  std::array<int, D> cell(const Vec<D>& x) const {
    std::array<int, D> c;
    for (int k = 0; k < D; ++k) c[k] = std::clamp(int((x[k] - lo_[k]) / h_), 0, size_[k] - 1);
    return c;
  }

  /// Calls f(i) for every point still in the buckets of ring r around `base`.
  template <class F>
  void for_each_in_ring(const std::array<int, D>& base, int r, F&& f) const {
    if (r == 0) {
      for_each_in_cell(cell_index(base), f);
      return;
    }
    // The ring's buckets once each: axis a is the first at offset ±r.
    for (int a = 0; a < D; ++a)
      for (int side : {-r, r}) {
        std::array<int, D> from, to;
        bool empty = false;
        for (int k = 0; k < D; ++k) {
          const int reach = k < a ? r - 1 : r;
          from[k] = k == a ? base[k] + side : std::max(0, base[k] - reach);
          to[k] = k == a ? base[k] + side : std::min(size_[k] - 1, base[k] + reach);
          empty = empty || from[k] > to[k] || from[k] < 0 || to[k] >= size_[k];
        }
        if (empty) continue;
        std::array<int, D> c = from;
        for (;;) {
          for_each_in_cell(cell_index(c), f);
          int k = 0;
          while (k < D && c[k] == to[k]) c[k] = from[k], ++k;
          if (k == D) break;
          ++c[k];
        }
      }
  }

  /// Takes point i out of its bucket (searches no longer see it).
  void remove(Index i) {
    const std::size_t c = cell_of_[std::size_t(i)], last = --end_[c];
    const Index moved = items_[last];
    items_[slot_[std::size_t(i)]] = moved;
    slot_[std::size_t(moved)] = slot_[std::size_t(i)];
    items_[last] = i;
    slot_[std::size_t(i)] = last;
  }

 private:
  std::size_t cell_index(const std::array<int, D>& c) const {
    std::size_t index = 0;
    for (int k = D - 1; k >= 0; --k) index = index * std::size_t(size_[k]) + std::size_t(c[k]);
    return index;
  }
  template <class F>
  void for_each_in_cell(std::size_t c, F& f) const {
    for (std::size_t s = begin_[c]; s < end_[c]; ++s) f(items_[s]);
  }

  std::span<const Vec<D>> points_;
  Vec<D> lo_;
  double h_ = 1;
  std::array<int, D> size_{};
  std::vector<std::size_t> begin_, end_, cell_of_, slot_;
  std::vector<Index> items_;
};

inline void check_path_points(std::size_t n, bool finite) {
  if (n == 0) throw invalid_input("pen path: no points");
  if (!finite) throw invalid_input("pen path: a point has a coordinate that is not finite");
}

template <int D>
bool all_finite(std::span<const Vec<D>> points) {
  return std::all_of(points.begin(), points.end(), [](const Vec<D>& x) { return x.allFinite(); });
}

}  // namespace detail

/// The k nearest other points of every point, nearest first (ties by index).
template <int D>
std::vector<std::vector<Index>> nearest_neighbour_lists(std::span<const Vec<D>> points, int k) {
  detail::check_path_points(points.size(), detail::all_finite<D>(points));
  if (k < 1) throw invalid_input("nearest_neighbour_lists: k must be at least 1, got " + std::to_string(k));
  const std::size_t n = points.size(), want = std::min(std::size_t(k), n - 1);
  const detail::BucketGrid<D> grid(points);
  std::vector<std::vector<Index>> lists(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    std::vector<std::pair<double, Index>> best;  // max-heap of the `want` nearest so far
    const auto base = grid.cell(points[i]);
    for (int r = 0; r <= grid.largest_ring(); ++r) {
      grid.for_each_in_ring(base, r, [&](Index j) {
        if (std::size_t(j) == i) return;
        const std::pair<double, Index> candidate((points[j] - points[i]).squaredNorm(), j);
        if (best.size() < want) {
          best.push_back(candidate);
          std::push_heap(best.begin(), best.end());
        } else if (candidate < best.front()) {
          std::pop_heap(best.begin(), best.end());
          best.back() = candidate;
          std::push_heap(best.begin(), best.end());
        }
      });
      const double reach = r * grid.spacing();
      if (best.size() == want && best.front().first <= reach * reach) break;
    }
    std::sort_heap(best.begin(), best.end());
    for (const auto& [d2, j] : best) lists[i].push_back(j);
  });
  return lists;
}

/// Greedy path from points[start]: always on to the nearest unvisited point
/// (ties by index).
template <int D>
std::vector<Index> nearest_neighbour_path(std::span<const Vec<D>> points, Index start = 0) {
  detail::check_path_points(points.size(), detail::all_finite<D>(points));
  const Index n = Index(points.size());
  if (start < 0 || start >= n)
    throw invalid_input("nearest_neighbour_path: start " + std::to_string(start) + " is not a point index");
  detail::BucketGrid<D> grid(points);
  std::vector<Index> order{start};
  order.reserve(std::size_t(n));
  grid.remove(start);
  for (Index step = 1; step < n; ++step) {
    const Vec<D>& x = points[order.back()];
    const auto base = grid.cell(x);
    std::pair<double, Index> best(std::numeric_limits<double>::infinity(), -1);
    for (int r = 0; r <= grid.largest_ring(); ++r) {
      grid.for_each_in_ring(base, r, [&](Index j) { best = std::min(best, {(points[j] - x).squaredNorm(), j}); });
      const double reach = r * grid.spacing();
      if (best.second >= 0 && best.first <= reach * reach) break;
    }
    order.push_back(best.second);
    grid.remove(best.second);
  }
  return order;
}

struct PenPathOptions {
  bool closed = false;   ///< a tour back to the first point (else an open path)
  int neighbours = 10;   ///< candidate list length for 2-opt and Or-opt
  bool or_opt = true;    ///< Or-opt moves after 2-opt
};

struct PenPath {
  std::vector<Index> order;             ///< every point once
  double length = 0;                    ///< of `order`
  double nearest_neighbour_length = 0;  ///< of the greedy path it started from
  double input_length = 0;              ///< of the points in input order
  Index two_opt_moves = 0, or_opt_moves = 0;
};

namespace detail {

/// A cyclic tour as an array and its inverse; 2-opt moves reverse the
/// shorter of the two arcs, so the direction of travel may flip.
class Tour {
 public:
  explicit Tour(std::vector<Index> cities) : city_(std::move(cities)), pos_(city_.size()) {
    for (std::size_t k = 0; k < city_.size(); ++k) pos_[std::size_t(city_[k])] = k;
  }
  std::size_t size() const { return city_.size(); }
  Index succ(Index a) const { return city_[(pos_[std::size_t(a)] + 1) % size()]; }
  Index pred(Index a) const { return city_[(pos_[std::size_t(a)] + size() - 1) % size()]; }
  Index at(std::size_t k) const { return city_[k % size()]; }
  std::size_t position(Index a) const { return pos_[std::size_t(a)]; }

  /// Replaces edges (a,b), (c,d) by (a,c), (b,d), where b follows a and d
  /// follows c in the same direction.
  void two_opt_move(Index a, Index b, Index c, Index d) {
    if (succ(a) == b)
      reverse(pos_[std::size_t(b)], pos_[std::size_t(c)]);
    else
      reverse(pos_[std::size_t(a)], pos_[std::size_t(d)]);
  }

 private:
  /// Reverses the arc from position i forward to position j (or, when it is
  /// the longer one, the complementary arc: the same cyclic tour).
  void reverse(std::size_t i, std::size_t j) {
    const std::size_t n = size();
    std::size_t length = (j + n - i) % n + 1;
    if (2 * length > n) {
      const std::size_t i2 = (j + 1) % n, j2 = (i + n - 1) % n;
      i = i2, j = j2, length = n - length;
    }
    for (std::size_t k = 0; k < length / 2; ++k) {
      std::swap(city_[i], city_[j]);
      pos_[std::size_t(city_[i])] = i;
      pos_[std::size_t(city_[j])] = j;
      i = (i + 1) % n;
      j = (j + n - 1) % n;
    }
  }
  std::vector<Index> city_;
  std::vector<std::size_t> pos_;
};

}  // namespace detail

/// A short pen path through `points`: nearest-neighbour path, then 2-opt and
/// Or-opt on neighbour lists (see the top of this header).
template <int D>
PenPath pen_path(std::span<const Vec<D>> points, const PenPathOptions& o = {}) {
  detail::check_path_points(points.size(), detail::all_finite<D>(points));
  const Index n = Index(points.size());
  PenPath result;
  std::vector<Index> input(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) input[std::size_t(i)] = i;
  result.input_length = path_length<D>(points, input, o.closed);
  std::vector<Index> path = nearest_neighbour_path<D>(points, 0);
  result.nearest_neighbour_length = path_length<D>(points, path, o.closed);
  if (n < 4) {
    result.order = std::move(path);
    result.length = result.nearest_neighbour_length;
    return result;
  }
  const auto neighbours = nearest_neighbour_lists<D>(points, o.neighbours);
  // The open path's extra city `n`, at distance 0 from every point.
  const Index free_end = o.closed ? -1 : n;
  if (!o.closed) path.insert(path.begin(), free_end);
  detail::Tour tour(std::move(path));
  auto dist = [&](Index a, Index b) { return a == free_end || b == free_end ? 0.0 : (points[a] - points[b]).norm(); };
  double diameter = 0;
  for (Index i = 1; i < n; ++i) diameter = std::max(diameter, (points[i] - points[0]).norm());
  const double eps = 1e-12 * std::max(diameter, std::numeric_limits<double>::min());

  // Points whose edges changed are revisited (queue without duplicates).
  std::deque<Index> queue;
  std::vector<char> queued(std::size_t(n), 0);
  auto push = [&](Index a) {
    if (a != free_end && !queued[std::size_t(a)]) queued[std::size_t(a)] = 1, queue.push_back(a);
  };
  auto step = [&](Index a, bool forward) { return forward ? tour.succ(a) : tour.pred(a); };

  // 2-opt from a: a new edge (a, c) to a neighbour c closer than a's tour neighbour b.
  auto improve_2opt = [&](Index a) {
    for (bool forward : {true, false}) {
      const Index b = step(a, forward);
      const double ab = dist(a, b);
      for (Index c : neighbours[std::size_t(a)]) {
        const double ac = dist(a, c);
        if (!(ac < ab - eps)) break;
        const Index d = step(c, forward);
        if (c == b || d == a) continue;
        if (ab + dist(c, d) - ac - dist(b, d) > eps) {
          tour.two_opt_move(a, b, c, d);
          for (Index x : {a, b, c, d}) push(x);
          ++result.two_opt_moves;
          return true;
        }
      }
    }
    return false;
  };

  // Or-opt from a: the run s1..s2 (a and the next 0-2 points, either
  // direction) moves between c and its tour neighbour e, c a neighbour of s1 or s2.
  auto improve_or_opt = [&](Index a) {
    for (bool forward : {true, false})
      for (int run = 1; run <= 3; ++run) {
        const Index s1 = a;
        Index s2 = a;
        bool ok = true;
        for (int k = 1; k < run && ok; ++k) ok = (s2 = step(s2, forward)) != free_end;
        if (!ok) break;
        const Index p = step(s1, !forward), q = step(s2, forward);
        if (p == q || p == s2 || q == s1) break;  // the run is (almost) the whole tour
        const double removal = dist(p, s1) + dist(s2, q) - dist(p, q);
        if (!(removal > eps)) continue;
        for (Index end : {s1, s2})
          for (Index c : neighbours[std::size_t(end)]) {
            if (!(dist(end, c) < removal - eps)) break;
            bool inside = false;  // c within the run
            for (Index x = s1;; x = step(x, forward)) {
              inside = inside || x == c;
              if (x == s2) break;
            }
            if (inside) continue;
            for (bool side : {true, false}) {
              const Index e = step(c, side);
              if (e == s1 || e == s2) continue;
              // Insert between c and e: s1 next to c or s2 next to c.
              const double keep = dist(c, e);
              const double straight = dist(c, s1) + dist(s2, e), flipped = dist(c, s2) + dist(s1, e);
              const double added = std::min(straight, flipped) - keep;
              if (!(removal - added > eps)) continue;
              // As 2-opt moves, with the tour read so that s2 follows s1 and
              // y follows x ({x, y} = {c, e}):
              //   p S q .. x y  ->  p x .. q S' y  ->  p q .. x S' y  [-> p q .. x S y]
              auto next = [&](Index v) { return step(v, forward); };
              Index x = c, y = e;
              if (next(c) != e) std::swap(x, y);  // now y follows x
              if (x == q || y == p) continue;       // adjacent: the 2-opt moves degenerate
              const bool s1_next_to_x = (x == c) == (straight <= flipped);
              tour.two_opt_move(p, s1, x, y);       // p x .. q s2 .. s1 y
              tour.two_opt_move(p, x, q, s2);       // p q .. x s2 .. s1 y
              if (run > 1 && s1_next_to_x) tour.two_opt_move(x, s2, s1, y);  // p q .. x s1 .. s2 y
              for (Index v : {p, q, s1, s2, c, e}) push(v);
              ++result.or_opt_moves;
              return true;
            }
          }
      }
    return false;
  };

  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1 && !o.or_opt) break;
    for (std::size_t k = 0; k < tour.size(); ++k) push(tour.at(k));
    while (!queue.empty()) {
      const Index a = queue.front();
      queue.pop_front();
      queued[std::size_t(a)] = 0;
      if (improve_2opt(a) || (pass == 1 && improve_or_opt(a))) push(a);
    }
  }

  // Read the tour: from the free end, or from point 0 for a closed tour.
  const Index first = o.closed ? 0 : free_end;
  const std::size_t at = tour.position(first);
  for (std::size_t k = 0; k < tour.size(); ++k)
    if (tour.at(at + k) != free_end) result.order.push_back(tour.at(at + k));
  result.length = path_length<D>(points, result.order, o.closed);
  return result;
}

}  // namespace pdm

#endif  // PDM_SAMPLING_PEN_PATH_HPP
