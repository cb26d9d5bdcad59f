// The archetypes of the concepts (concepts/*.md) run through the generic
// operators and solvers: a power diagram of sites x_0 < ... < x_{n-1} on the
// segment [0, L] (D = 1), written out by hand in this file, in layers that
// model Complex, MutableComplex, EmbeddedComplex + MovableComplex and each
// optional hook (SpatiallyOrderedComplex, TrialUpdatableComplex,
// HidingWitness). Every result is checked against a computation on the chain
// by hand (closed forms) or by finite differences of its own volumes.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "pdm/core/concepts.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/centroidal.hpp"

namespace {

using pdm::Index;
using P1 = pdm::Vec<1>;

/// The power diagram of sorted sites x on [0, L]: cell i = {x : (x - x_i)² -
/// w_i <= (x - x_j)² - w_j for all j} ∩ [0, L], the interval between the
/// bisectors b_ji (j < i) and b_ij (j > i), with
///   b_ij = (x_i + x_j)/2 + (w_i - w_j) / (2 (x_j - x_i)).
/// Facets are the points between consecutive cells: A = 1 (a point's
/// 0-measure), l = x_j - x_i, b_ij. Only the Complex members are public.
class ChainGeometry {
 public:
  static constexpr int dimension = 1;
  using Scalar = double;

  Index size() const { return Index(x_.size()); }
  P1 site(Index i) const { return P1(x_[i]); }
  double weight(Index i) const { return w_[i]; }
  double volume(Index i) const { return hi_[i] - lo_[i]; }
  bool is_hidden(Index i) const { return !(hi_[i] > lo_[i]); }
  std::span<const pdm::Facet<1>> facets() const { return facets_; }

 protected:
  ChainGeometry(std::vector<double> x, double length, std::vector<double> w)
      : x_(std::move(x)), w_(std::move(w)), length_(length) {
    if (w_.empty()) w_.assign(x_.size(), 0.0);
    build();
  }
  double bisector(Index i, Index j) const {
    return (x_[i] + x_[j]) / 2 + (w_[i] - w_[j]) / (2 * (x_[j] - x_[i]));
  }
  void assign_weights(std::span<const double> w) {
    if (w.size() != x_.size()) throw pdm::invalid_input("chain: wrong number of weights");
    w_.assign(w.begin(), w.end());
  }
  void assign_sites(std::span<const P1> q) {
    if (q.size() != x_.size()) throw pdm::invalid_input("chain: wrong number of sites");
    for (std::size_t i = 0; i < q.size(); ++i) x_[i] = q[i][0];
  }
  void build() {
    const Index n = size();
    for (Index i = 1; i < n; ++i)
      if (!(x_[i - 1] < x_[i])) throw pdm::invalid_input("chain: sites must increase");
    lo_.assign(x_.size(), 0.0), hi_.assign(x_.size(), length_);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) {
        if (j < i) lo_[i] = std::max(lo_[i], bisector(j, i));
        if (j > i) hi_[i] = std::min(hi_[i], bisector(i, j));
      }
    for (Index i = 0; i < n; ++i)
      if (is_hidden(i)) lo_[i] = hi_[i] = 0;
    facets_.clear();
    Index last = -1;  // visible cells come in the order of their sites
    for (Index i = 0; i < n; ++i) {
      if (is_hidden(i)) continue;
      if (last >= 0) facets_.push_back({last, i, 1.0, x_[i] - x_[last], P1(bisector(last, i)), P1::Zero()});
      last = i;
    }
  }

  std::vector<double> x_, w_, lo_, hi_;
  double length_;
  std::vector<pdm::Facet<1>> facets_;
};

/// Complex only.
struct Chain : ChainGeometry {
  Chain(std::vector<double> x, double length, std::vector<double> w = {})
      : ChainGeometry(std::move(x), length, std::move(w)) {}
};

/// MutableComplex.
struct MutableChain : ChainGeometry {
  MutableChain(std::vector<double> x, double length, std::vector<double> w = {})
      : ChainGeometry(std::move(x), length, std::move(w)) {}
  void set_weights(std::span<const double> w) { assign_weights(w); }
  void update() { build(); }
};

/// EmbeddedComplex and MovableComplex: moments of the intervals.
struct MovableChain : MutableChain {
  using MutableChain::MutableChain;
  void set_sites(std::span<const P1> q) { assign_sites(q); }
  P1 centroid(Index i) const { return P1((lo_[i] + hi_[i]) / 2); }
  double second_moment(Index i) const {  // ∫_lo^hi (x - x_i)² dx
    const double a = lo_[i] - x_[i], b = hi_[i] - x_[i];
    return (b * b * b - a * a * a) / 3;
  }
  double boundary_area(Index i) const { return double(at_start(i)) + double(at_end(i)); }
  P1 boundary_centroid(Index i) const {
    return boundary_area(i) > 0 ? P1((at_end(i) ? length_ : 0.0) / boundary_area(i)) : P1::Zero();
  }
  P1 boundary_normal_integral(Index i) const { return P1(double(at_end(i)) - double(at_start(i))); }

 private:
  bool at_start(Index i) const { return !is_hidden(i) && lo_[i] == 0; }
  bool at_end(Index i) const { return !is_hidden(i) && hi_[i] == length_; }
};

/// SpatiallyOrderedComplex: the cells numbered from right to left.
struct OrderedChain : MutableChain {
  OrderedChain(std::vector<double> x, double length) : MutableChain(std::move(x), length) {
    for (Index k = 0; k < size(); ++k) order_.push_back(size() - 1 - k);
    rank_ = order_;  // the reversal is its own inverse
  }
  std::span<const Index> spatial_order() const { return order_; }
  std::span<const Index> spatial_rank() const { return rank_; }

 private:
  std::vector<Index> order_, rank_;
};

/// TrialUpdatableComplex: counts its trial updates and those it reports hidden.
struct TrialChain : MutableChain {
  using MutableChain::MutableChain;
  bool update_unless_hidden() {
    ++trials;
    build();
    for (Index i = 0; i < size(); ++i)
      if (is_hidden(i)) return ++hidden_trials, false;
    return true;
  }
  int trials = 0, hidden_trials = 0;
};

/// HidingWitness: site i (0 < i < n-1) is hidden when its lifted point
/// (x_i, x_i² - w_i) lies strictly above the segment through those of i-1
/// and i+1, i.e. when h_i(w) = λ_-(w_{i-1} - (x_{i-1} - x_i)²) + λ_+(w_{i+1} -
/// (x_{i+1} - x_i)²) - w_i > 0 (λ the barycentric coordinates of x_i),
/// which is affine along w + t dw. Counts the witnesses that held.
struct WitnessChain : MutableChain {
  using MutableChain::MutableChain;
  struct Witness {
    double step = std::numeric_limits<double>::infinity();
    Index site = -1;
  };
  Witness first_hiding(std::span<const double> dw) const {
    ++asked;
    Witness best;
    for (Index i = 1; i + 1 < size(); ++i) {
      const double h = height(i), slope = combination(i, dw);  // h_i(w + t dw) = h + t slope
      if (h <= 0 && slope > 0 && -h / slope < best.step) best = {-h / slope, i};
    }
    return best;
  }
  bool hidden_by(const Witness& h) const {
    const bool hidden = h.site > 0 && height(h.site) > 0;
    held += hidden;
    return hidden;
  }
  mutable int asked = 0, held = 0;

 private:
  /// λ_- a_{i-1} + λ_+ a_{i+1} - a_i.
  template <class Values>
  double combination(Index i, const Values& a) const {
    const double l = x_[i + 1] - x_[i - 1];
    return (x_[i + 1] - x_[i]) / l * a[i - 1] + (x_[i] - x_[i - 1]) / l * a[i + 1] - a[i];
  }
  /// h_i at the current weights: combination(w) minus that of the squared distances to x_i.
  double height(Index i) const {
    std::vector<double> d2(x_.size(), 0.0);
    d2[i - 1] = (x_[i - 1] - x_[i]) * (x_[i - 1] - x_[i]), d2[i + 1] = (x_[i + 1] - x_[i]) * (x_[i + 1] - x_[i]);
    return combination(i, w_) - combination(i, d2);
  }
};

static_assert(pdm::Complex<Chain> && !pdm::MutableComplex<Chain> && !pdm::EmbeddedComplex<Chain>);
static_assert(pdm::MutableComplex<MutableChain> && !pdm::EmbeddedComplex<MutableChain>);
static_assert(pdm::MovableComplex<MovableChain> && pdm::EmbeddedComplex<MovableChain>);
static_assert(pdm::SpatiallyOrderedComplex<OrderedChain> && !pdm::SpatiallyOrderedComplex<MutableChain>);
static_assert(pdm::TrialUpdatableComplex<TrialChain> && !pdm::TrialUpdatableComplex<MutableChain>);
static_assert(pdm::HidingWitness<WitnessChain> && !pdm::HidingWitness<MutableChain>);

// Generic code asks for what it uses: the solvers reject a Complex that
// cannot change its weights, centroidal one without moments.
template <class C>
concept CapacitySolvable = requires(C& c, std::span<const double> t) { pdm::solve_capacities(c, t); };
template <class C>
concept Centroidable = requires(C& c) { pdm::centroidal(c); };
static_assert(CapacitySolvable<MutableChain> && !CapacitySolvable<Chain>);
static_assert(Centroidable<MovableChain> && !Centroidable<MutableChain>);

/// ∂V_i/∂(parameter) of the chain by central differences: `set` puts the
/// parameter at a value and rebuilds.
template <class Set>
std::vector<double> volume_derivative(MovableChain c, Set set, double at, double h = 1e-6) {
  set(c, at + h);
  std::vector<double> up;
  for (Index i = 0; i < c.size(); ++i) up.push_back(c.volume(i));
  set(c, at - h);
  for (Index i = 0; i < c.size(); ++i) up[i] = (up[i] - c.volume(i)) / (2 * h);
  return up;
}

// Sites 0.1, 0.3, 0.7 on [0, 1], zero weights: cells [0, 0.2], [0.2, 0.5],
// [0.5, 1]; facets at 0.2 (l = 0.2) and 0.5 (l = 0.4).
TEST(Archetypes, LaplacianOfAThreeCellChainByHand) {
  const Chain c({0.1, 0.3, 0.7}, 1.0);
  const Eigen::MatrixXd l = Eigen::MatrixXd(pdm::laplacian(c));
  Eigen::Matrix3d hand;  // (2.17): -A/l off the diagonal, rows summing to zero
  hand << 5, -5, 0, -5, 7.5, -2.5, 0, -2.5, 2.5;
  EXPECT_LT((l - hand).cwiseAbs().maxCoeff(), 1e-12) << l;
}

TEST(Archetypes, LaplacianIsTwiceTheWeightDerivativeOfTheVolumes) {
  const std::vector<double> x{0.1, 0.3, 0.45, 0.7}, w{0.0, 0.01, -0.005, 0.002};
  const Chain c(x, 1.0, w);
  const Eigen::MatrixXd l = Eigen::MatrixXd(pdm::laplacian(c));
  for (Index j = 0; j < c.size(); ++j) {  // Δ = 2 ∂V/∂w (2.17, 2.21)
    const auto dv = volume_derivative(MovableChain(x, 1.0, w), [&](MovableChain& m, double v) {
      std::vector<double> wj = w;
      wj[j] = v;
      m.set_weights(wj);
      m.update();
    }, w[j]);
    for (Index i = 0; i < c.size(); ++i) EXPECT_NEAR(l(i, j), 2 * dv[i], 1e-8) << i << ", " << j;
  }
}

TEST(Archetypes, DivergenceOfAThreeCellChainByHand) {
  // V_0 = (x_0 + x_1)/2, V_1 = (x_2 - x_0)/2, V_2 = 1 - (x_1 + x_2)/2: D = ∇_q V (2.8)
  const Chain c({0.1, 0.3, 0.7}, 1.0);
  const Eigen::MatrixXd d = Eigen::MatrixXd(pdm::divergence(c));
  Eigen::Matrix3d hand;
  hand << 0.5, 0.5, 0, -0.5, 0, 0.5, 0, -0.5, -0.5;
  EXPECT_LT((d - hand).cwiseAbs().maxCoeff(), 1e-12) << d;
}

TEST(Archetypes, DivergenceIsTheSiteDerivativeOfTheVolumesWithWeights) {
  const std::vector<double> x{0.1, 0.3, 0.45, 0.7}, w{0.0, 0.01, -0.005, 0.002};
  const Eigen::MatrixXd d = Eigen::MatrixXd(pdm::divergence(Chain(x, 1.0, w)));
  for (Index j = 0; j < Index(x.size()); ++j) {
    const auto dv = volume_derivative(MovableChain(x, 1.0, w), [&](MovableChain& m, double v) {
      std::vector<P1> q;
      for (Index k = 0; k < Index(x.size()); ++k) q.push_back(P1(k == j ? v : x[k]));
      m.set_sites(q);
      m.update();
    }, x[j]);
    for (Index i = 0; i < Index(x.size()); ++i) EXPECT_NEAR(d(i, j), dv[i], 1e-8) << i << ", " << j;
  }
}

TEST(Archetypes, GradientOfALinearFunctionIsOneInside) {
  // Equal spacing h: (D^T x)_i = x_{i-1}/2 - x_{i+1}/2 = -h inside, so
  // (G x)_i = -(-h)/V_i = 1 (2.15); the end cells see one neighbour only.
  const Chain c({0.1, 0.3, 0.5, 0.7, 0.9}, 1.0);
  const Eigen::VectorXd x = (Eigen::VectorXd(5) << 0.1, 0.3, 0.5, 0.7, 0.9).finished();
  const Eigen::VectorXd g = pdm::gradient(c) * x;
  for (Index i = 1; i < 4; ++i) EXPECT_NEAR(g[i], 1.0, 1e-12) << i;
  EXPECT_NEAR(g[0], -(0.5 * 0.1 - 0.5 * 0.3) / 0.2, 1e-12);  // D_00 = 1/2, D_10 = -1/2
  EXPECT_NEAR(g[4], -(0.5 * 0.7 - 0.5 * 0.9) / 0.2, 1e-12);
}

// Capacities on [0, 1]: the boundary between cells i and i+1 must sit at
// B_i = V̄_0 + ... + V̄_i, so by the bisector formula
//   w_{i+1} - w_i = 2 (x_{i+1} - x_i) ((x_i + x_{i+1})/2 - B_i).
const std::vector<double> chain_sites{0.05, 0.2, 0.3, 0.6, 0.95};
const std::vector<double> chain_targets{0.3, 0.05, 0.4, 0.05, 0.2};

template <class C>
void expect_hand_capacity_weights(const C& c) {
  double boundary = 0;
  for (Index i = 0; i + 1 < c.size(); ++i) {
    boundary += chain_targets[i];
    const double xi = chain_sites[i], xj = chain_sites[i + 1];
    EXPECT_NEAR(c.weight(i + 1) - c.weight(i), 2 * (xj - xi) * ((xi + xj) / 2 - boundary), 1e-12) << i;
  }
  for (Index i = 0; i < c.size(); ++i) EXPECT_NEAR(c.volume(i), chain_targets[i], 1e-12) << i;
}

/// Solves the chain's capacities to the round-off and checks the weights by hand.
template <class C>
pdm::CapacityResult solve_chain(C& c, pdm::CapacityState<1>& state) {
  pdm::CapacityOptions options;
  options.tolerance = 1e-13;
  const auto r = pdm::solve_capacities(c, std::span<const double>(chain_targets), pdm::Uniform{}, options, state);
  EXPECT_TRUE(r.converged) << r.message;
  expect_hand_capacity_weights(c);
  return r;
}

TEST(Archetypes, MutableComplexReachesTheHandCapacityWeights) {
  MutableChain c(chain_sites, 1.0);
  pdm::CapacityState<1> state;
  solve_chain(c, state);
  EXPECT_TRUE(state.numbering.empty()) << "no spatial order: the cells' own numbering";
}

TEST(Archetypes, SpatiallyOrderedComplexNumbersTheUnknownsByItsRank) {
  OrderedChain c(chain_sites, 1.0);
  pdm::CapacityState<1> state;
  solve_chain(c, state);
  const auto rank = c.spatial_rank();
  EXPECT_TRUE(std::equal(rank.begin(), rank.end(), state.numbering.begin(), state.numbering.end()));
}

// The chain's volumes are affine in the weights while no cell vanishes, so
// from zero weights (all cells visible) full Newton steps land on the
// solution up to the linear solve's residual and no trial hides a site: the
// solver must still route every trial through the hooks.
TEST(Archetypes, TrialUpdatableComplexTakesEveryLineSearchTrial) {
  TrialChain c(chain_sites, 1.0);
  pdm::CapacityState<1> state;
  const auto r = solve_chain(c, state);
  EXPECT_EQ(c.trials, r.diagram_updates) << "every update of this solve is a trial";
  EXPECT_EQ(r.trials_with_hidden_sites, c.hidden_trials);
}

TEST(Archetypes, HidingWitnessOfAChainByHand) {
  // x = 0.1, 0.5, 0.9, w = 0, dw = (0, -1, 0): b_01 = 0.3 + t/0.8 meets
  // b_12 = 0.7 - t/0.8 at t = 0.16, where site 1 disappears.
  WitnessChain c({0.1, 0.5, 0.9}, 1.0);
  const std::vector<double> dw{0, -1, 0};
  const auto h = pdm::detail::first_hiding(std::as_const(c), std::span<const double>(dw));
  EXPECT_EQ(h.site, 1);
  EXPECT_NEAR(h.step, 0.16, 1e-15);
  for (const double t : {0.1, 0.2}) {
    const std::vector<double> w{0, -t, 0};
    EXPECT_EQ(pdm::detail::certainly_hidden(c, h, t, w), t > 0.16) << t;
    c.update();
    EXPECT_EQ(c.is_hidden(1), t > 0.16) << t;  // the chain's own cells agree
  }
}

TEST(Archetypes, HidingWitnessIsAskedInTheDampedFirstStep) {
  WitnessChain c(chain_sites, 1.0);
  pdm::CapacityState<1> state;
  const auto r = solve_chain(c, state);
  EXPECT_GT(c.asked, 0) << "the first step of a stage asks for a witness";
  EXPECT_EQ(r.trials_skipped, c.held);
}

// Centroidal (2.23): with ρ = 1 and zero weights the sites go to the midpoints
// of n equal cells; with capacities V̄ enforced the cells are fixed, [B_{i-1},
// B_i], and the sites go to their midpoints.
TEST(Archetypes, CentroidalLloydOnAChainByHand) {
  MovableChain c({0.05, 0.1, 0.6, 0.65}, 1.0);
  pdm::CentroidalOptions options;
  options.gradient_tolerance = 1e-10;
  options.max_iterations = 2000;
  const auto r = pdm::centroidal(c, pdm::Uniform{}, options);
  EXPECT_TRUE(r.converged) << r.message;
  for (Index i = 0; i < 4; ++i) EXPECT_NEAR(c.site(i)[0], (2 * i + 1) / 8.0, 1e-9) << i;
}

TEST(Archetypes, CentroidalWithCapacitiesOnAChainByHand) {
  MovableChain c(chain_sites, 1.0);
  pdm::CentroidalOptions options;
  options.enforce_capacities = true;
  options.targets = chain_targets;
  options.capacity.tolerance = 1e-13;
  options.gradient_tolerance = 1e-10;
  options.max_iterations = 50;
  const auto r = pdm::centroidal(c, pdm::Uniform{}, options);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_GT(r.capacity.iterations, 0);
  double boundary = 0;
  for (Index i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c.site(i)[0], boundary + chain_targets[i] / 2, 1e-9) << i;
    boundary += chain_targets[i];
  }
}

}  // namespace
