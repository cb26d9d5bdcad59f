// Your own Complex: pdm's generic code (operators, capacity solver) is written
// once against the concepts of core/concepts.hpp, and any model reuses it.
// This model is written here from scratch: the power diagram of weighted
// points 0 < x_0 < ... < x_{n-1} < 1 on the segment Ω = [0, 1], a chain of
// intervals. Between neighbours i, i+1 (distance l_i) the cells meet at the
// point of equal power distance (2.1),
//     β_i = (x_i + x_{i+1})/2 + (w_i − w_{i+1}) / (2 l_i),
// so V_i = β_i − β_{i−1} (β_{−1} = 0, β_{n−1} = 1), and each dual facet is a
// point (A = 1, a 0-dimensional measure). The program checks the concepts with
// static_assert, then hands the chain to the generic laplacian, divergence and
// solve_capacities and compares each with the hand computation:
//     Δ_ii = Σ_j 1/l_ij,  Δ_ij = −1/l_ij                     (2.17)
//     [D v]_i = Σ_j A_ij (v_i + v_j)/2 · n_ij, n_ij = ±1       (2.11), Σ_i [D v]_i = 0 (2.12)
//     weights with V_i(w) = V̄_i: Newton on ½Δ δw = V̄ − V (2.22)
// Exit status 0 when every check holds. See concepts/Complex.md.
#include <pdm/core/concepts.hpp>
#include <pdm/operators/operators.hpp>
#include <pdm/solvers/capacity.hpp>

#include <cmath>
#include <cstdio>
#include <span>
#include <vector>

class IntervalChain {
 public:
  static constexpr int dimension = 1;
  using Scalar = double;
  using Point = pdm::Vec<1>;

  explicit IntervalChain(std::vector<double> x) : x_(std::move(x)), w_(x_.size(), 0.0) { update(); }

  // Complex
  pdm::Index size() const { return pdm::Index(x_.size()); }
  Point site(pdm::Index i) const { return Point(x_[i]); }
  double weight(pdm::Index i) const { return w_[i]; }
  double volume(pdm::Index i) const { return volume_[i]; }
  bool is_hidden(pdm::Index i) const { return volume_[i] <= 0; }
  std::span<const pdm::Facet<1>> facets() const { return facets_; }

  // MutableComplex
  void set_weights(std::span<const double> w) { w_.assign(w.begin(), w.end()); }
  void update() {
    const std::size_t n = x_.size();
    std::vector<double> beta(n + 1);  // beta[k] = β_{k−1}
    beta[0] = 0, beta[n] = 1;
    facets_.clear();
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double l = x_[i + 1] - x_[i];
      beta[i + 1] = (x_[i] + x_[i + 1]) / 2 + (w_[i] - w_[i + 1]) / (2 * l);
      facets_.push_back({pdm::Index(i), pdm::Index(i + 1), 1.0, l, Point(beta[i + 1]), Point::Zero()});
    }
    volume_.resize(n);  // a simple model: a site whose V_i <= 0 is reported hidden (no cell merging)
    for (std::size_t i = 0; i < n; ++i) volume_[i] = beta[i + 1] - beta[i];
  }

 private:
  std::vector<double> x_, w_, volume_;
  std::vector<pdm::Facet<1>> facets_;
};

static_assert(pdm::Complex<IntervalChain>);
static_assert(pdm::MutableComplex<IntervalChain>);
static_assert(!pdm::MovableComplex<IntervalChain>);  // no set_sites: the sites stay

int main() {
  const int n = 8;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = (i + 0.5 + 0.3 * std::sin(3.0 * i)) / n;  // uneven points
  IntervalChain chain(x);
  bool ok = true;
  auto check = [&](const char* what, double error, double tol) {
    std::printf("  %-52s %.2e%s\n", what, error, error <= tol ? "" : "  FAILED");
    ok = ok && error <= tol;
  };
  std::printf("an interval chain of %d cells on [0, 1], through pdm's generic code:\n", n);

  // Laplacian (2.17) against the hand-built tridiagonal matrix.
  const pdm::SparseMatrix<double> L = pdm::laplacian(chain);
  Eigen::MatrixXd hand = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) {
    const double c = 1 / (x[i + 1] - x[i]);
    hand(i, i) += c, hand(i + 1, i + 1) += c, hand(i, i + 1) -= c, hand(i + 1, i) -= c;
  }
  check("laplacian(chain) - hand tridiagonal matrix", (Eigen::MatrixXd(L) - hand).norm(), 1e-12);

  // Divergence (2.11) of the field v(x) = x(1 − x): each facet term enters its two
  // cells with opposite signs, so the sum over the cells vanishes (2.12).
  const pdm::SparseMatrix<double> Dv = pdm::divergence(chain);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = x[i] * (1 - x[i]);
  const Eigen::VectorXd div = Dv * v;
  check("|Σ_i [D v]_i| (2.12)", std::abs(div.sum()), 1e-12);
  Eigen::VectorXd div_hand = Eigen::VectorXd::Zero(n);  // (2.11) with n_ij = +1 from i to i+1
  for (int i = 0; i + 1 < n; ++i) {
    const double flux = (v[i] + v[i + 1]) / 2;
    div_hand[i] += flux, div_hand[i + 1] -= flux;
  }
  check("divergence(chain) v - hand (2.11)", (div - div_hand).norm(), 1e-12);

  // Capacities: cells of prescribed lengths V̄_i ∝ 1 + i, Σ V̄_i = |Ω| = 1.
  std::vector<double> target(n);
  for (int i = 0; i < n; ++i) target[i] = (1.0 + i) / (n * (n + 1) / 2.0);
  pdm::CapacityOptions options;
  options.tolerance = 1e-12;
  const pdm::CapacityResult result = pdm::solve_capacities(chain, std::span<const double>(target), pdm::Uniform{}, options);
  double worst = 0;
  for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(chain.volume(i) - target[i]) / target[i]);
  std::printf("  solve_capacities: %s in %d Newton steps\n", result.converged ? "converged" : "FAILED",
              result.iterations);
  ok = ok && result.converged;
  check("max_i |V_i - V̄_i| / V̄_i after solve_capacities", worst, 1e-11);
  // Independent check: the cell boundaries are the partial sums of V̄, and the
  // weights follow from β_i by (2.1) up to a constant: w_{i+1} = w_i − 2 l_i (β_i − midpoint).
  double beta = 0, w = chain.weight(0), weight_error = 0;
  for (int i = 0; i + 1 < n; ++i) {
    beta += target[i];
    w -= 2 * (x[i + 1] - x[i]) * (beta - (x[i] + x[i + 1]) / 2);
    weight_error = std::max(weight_error, std::abs(chain.weight(i + 1) - w));
  }
  check("weights - weights from the partial sums of V̄", weight_error, 1e-10);

  std::printf(ok ? "checks hold\n" : "a check FAILED\n");
  return ok ? 0 : 1;
}
