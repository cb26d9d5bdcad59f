#ifndef PDM_FLUID_DETAIL_FLUID_SOLVER_IMPL_HPP
#define PDM_FLUID_DETAIL_FLUID_SOLVER_IMPL_HPP
// FluidSolver<D>: the lines of Algorithm 2 (see fluid_solver.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <variant>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "pdm/density/uniform.hpp"

namespace pdm {

namespace detail {

using FluidVector = Eigen::VectorXd;

struct FluidClock {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double lap() {
    const auto t = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(t - t0).count();
    t0 = t;
    return s;
  }
};

/// Stacks per-particle vectors into one column (entry i*D + k).
template <int D>
FluidVector stacked(const PointList<D>& v) {
  FluidVector x(Index(v.size()) * D);
  for (std::size_t i = 0; i < v.size(); ++i) x.segment<D>(Index(i) * D) = v[i];
  return x;
}

/// The hyperplanes whose mirrors clip the cells (none for a periodic box).
template <int D>
std::vector<HalfSpace<D>> clipping_planes(const AnyDomain<D>& domain) {
  return std::visit(
      [](const auto& d) {
        if constexpr (std::decay_t<decltype(d)>::is_periodic)
          return std::vector<HalfSpace<D>>{};
        else {
          const auto planes = d.halfspaces();  // by value for a Box
          return std::vector<HalfSpace<D>>(planes.begin(), planes.end());
        }
      },
      domain);
}

/// A site moved from `from` to `to`, kept strictly inside Ω: wrapped on a
/// periodic box; pushed back inside every violated bounding hyperplane (by a
/// millionth of the bounding-box diagonal); left at `from` if it still is
/// outside (a hole of a Polygon2).
template <int D>
Vec<D> keep_inside(const AnyDomain<D>& domain, const std::vector<HalfSpace<D>>& planes, const Vec<D>& from,
                   Vec<D> to) {
  return std::visit(
      [&](const auto& d) -> Vec<D> {
        if constexpr (std::decay_t<decltype(d)>::is_periodic) {
          return d.wrap(to);
        } else {
          const double margin = 1e-6 * (Vec<D>(d.upper()) - Vec<D>(d.lower())).norm();
          for (const auto& h : planes)
            if (const double s = h.signed_distance(to); s > -margin) to -= (s + margin) * h.normal;
          bool inside = d.contains(to);
          for (const auto& h : planes) inside = inside && h.signed_distance(to) < 0;
          return inside ? to : from;
        }
      },
      domain);
}

/// The matrix of (4.1) negated, assembled in place (storage kept):
/// A_lj = Σ_c s_c Σ_k D_{l,ck} D_{j,ck} with s_c = dt/(ρ_c V̄_c), i.e.
/// dt D diag(1/(ρV̄)) D^T. Column j gathers, for every ck that D couples to j
/// (the pattern of column j of `gradient`, i.e. row j of D), column ck of D
/// times D_{j,ck} s_c, in a thread-private dense accumulator. Each term is
/// (D_lck D_jck) s_c, summed in increasing ck in both A_lj and A_jl: A is
/// symmetric bit for bit, and the columns are independent of each other, so
/// the result does not depend on the thread count. Equal to pressure_matrix
/// (which forms the sparse products) up to rounding.
template <int D>
void assemble_pressure_system(const SparseMatrix<double>& divergence, const SparseMatrix<double>& gradient,
                              std::span<const double> scale, SparseMatrix<double>& out) {
  const Index n = divergence.rows();
  constexpr Index block = 512;
  const Index blocks = (n + block - 1) / block;
  struct Scratch {
    std::vector<double> sum;
    std::vector<Index> stamp, rows;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  std::vector<std::vector<std::pair<int, double>>> entries(static_cast<std::size_t>(blocks));
  std::vector<Index> count(std::size_t(n) + 1, 0);
  tbb::parallel_for(Index(0), blocks, [&](Index b) {
    Scratch& s = scratch.local();
    if (Index(s.sum.size()) != n) s.sum.assign(std::size_t(n), 0.0), s.stamp.assign(std::size_t(n), -1);
    auto& out_block = entries[std::size_t(b)];
    for (Index j = b * block; j < std::min(n, (b + 1) * block); ++j) {
      s.rows.clear();
      for (SparseMatrix<double>::InnerIterator g(gradient, j); g; ++g) {  // ck with D_{j,ck} ≠ 0, increasing
        const Index ck = g.row(), c = ck / D;
        double djc = 0;
        for (SparseMatrix<double>::InnerIterator d(divergence, ck); d; ++d)
          if (d.row() == j) djc = d.value();
        for (SparseMatrix<double>::InnerIterator d(divergence, ck); d; ++d) {
          const Index l = d.row();
          if (s.stamp[std::size_t(l)] != j) s.stamp[std::size_t(l)] = j, s.sum[std::size_t(l)] = 0, s.rows.push_back(l);
          s.sum[std::size_t(l)] += (d.value() * djc) * scale[std::size_t(c)];
        }
      }
      std::sort(s.rows.begin(), s.rows.end());
      for (Index l : s.rows) out_block.emplace_back(int(l), s.sum[std::size_t(l)]);
      count[std::size_t(j) + 1] = Index(s.rows.size());
    }
  });
  for (Index j = 0; j < n; ++j) count[std::size_t(j) + 1] += count[std::size_t(j)];
  out.resize(n, n);
  out.resizeNonZeros(count[std::size_t(n)]);
  for (Index j = 0; j <= n; ++j) out.outerIndexPtr()[j] = int(count[std::size_t(j)]);
  tbb::parallel_for(Index(0), blocks, [&](Index b) {
    std::size_t k = std::size_t(count[std::size_t(b * block)]);
    for (const auto& [row, value] : entries[std::size_t(b)]) out.innerIndexPtr()[k] = row, out.valuePtr()[k++] = value;
  });
}

}  // namespace detail

template <int D>
SparseMatrix<double> pressure_matrix(const SparseMatrix<double>& divergence, const SparseMatrix<double>& gradient,
                                     std::span<const double> rho, double dt) {
  const Index n = divergence.rows();
  if (Index(rho.size()) != n || gradient.rows() != n * D || divergence.cols() != n * D)
    throw invalid_input("pressure_matrix: sizes do not match (" + std::to_string(rho.size()) + " densities, D " +
                        std::to_string(divergence.rows()) + "x" + std::to_string(divergence.cols()) + ", G " +
                        std::to_string(gradient.rows()) + "x" + std::to_string(gradient.cols()) + ")");
  detail::FluidVector inverse(n * D);
  for (Index i = 0; i < n; ++i) inverse.segment<D>(i * D).setConstant(1 / rho[i]);
  SparseMatrix<double> a = -dt * (divergence * (inverse.asDiagonal() * gradient));  // -(4.1)
  SparseMatrix<double> at = a.transpose();
  return SparseMatrix<double>(0.5 * (a + at));  // symmetric up to rounding: made exactly so
}

// ------------------------------------------------------------- construction
template <int D>
FluidSolver<D>::FluidSolver(const AnyDomain<D>& domain, FluidParticles<D> particles, FluidOptions<D> options)
    : p_(std::move(particles)),
      options_(std::move(options)),
      diagram_(domain, std::span<const Vec<D>>(p_.position), std::span<const double>(p_.weight)) {
  const Index n = p_.size();
  auto check = [&](std::size_t size, const char* name) {
    if (Index(size) != n)
      throw invalid_input("FluidSolver: " + std::to_string(size) + " " + name + " for " + std::to_string(n) +
                          " particles");
  };
  check(p_.weight.size(), "weights"), check(p_.velocity.size(), "velocities");
  check(p_.target_volume.size(), "target volumes"), check(p_.mass.size(), "masses");
  check(p_.density.size(), "densities"), check(p_.rest_density.size(), "rest densities");
  check(p_.pressure.size(), "pressures"), check(p_.temperature.size(), "temperatures");
  check(p_.phase.size(), "phases"), check(p_.compressible.size(), "compressibility flags");
  if (!p_.dirichlet.empty()) check(p_.dirichlet.size(), "Dirichlet flags");
  double total = 0;
  for (Index i = 0; i < n; ++i) {
    if (!(p_.target_volume[i] > 0) || !std::isfinite(p_.target_volume[i]))
      throw invalid_input("FluidSolver: particle " + std::to_string(i) + " has target volume " +
                          std::to_string(p_.target_volume[i]));
    if (!(p_.density[i] > 0) || !std::isfinite(p_.density[i]) || !(p_.mass[i] > 0))
      throw invalid_input("FluidSolver: particle " + std::to_string(i) + " has density " +
                          std::to_string(p_.density[i]) + " and mass " + std::to_string(p_.mass[i]));
    if (!is_finite(p_.velocity[i]) || !std::isfinite(p_.temperature[i]))
      throw invalid_input("FluidSolver: particle " + std::to_string(i) + " has a non-finite velocity or temperature");
    total += p_.target_volume[i];
  }
  const double volume = diagram_.domain_volume();
  if (std::abs(total - volume) > 1e-8 * volume)
    throw invalid_input("FluidSolver: the target volumes sum to " + std::to_string(total) + ", |Ω| = " +
                        std::to_string(volume));
  for (double& v : p_.target_volume) v *= volume / total;  // Σ V̄ = |Ω| (2.12)
  if (!(options_.capacity_tolerance > 0)) throw invalid_input("FluidSolver: capacity_tolerance must be positive");
  FluidStepReport<D> ignored;
  enforce_volumes(ignored);
}

/// G = -diag(V̄)^-1 D^T (2.15) with the volumes the particles carry (V_i = V̄_i
/// up to the capacity tolerance): m_i (dt/ρ_i) [G p]_i = -dt [D^T p]_i then sums
/// to zero on a periodic box (D annihilates translations), so the pressure
/// conserves momentum to rounding whatever the tolerance.
template <int D>
SparseMatrix<double> FluidSolver<D>::particle_gradient(const SparseMatrix<double>& div) const {
  return detail::gradient_from_divergence<D, double>(div, size(), [&](Index i) { return p_.target_volume[i]; }, {});
}

// ------------------------------------------------------------------- step
template <int D>
FluidStepReport<D> FluidSolver<D>::step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw invalid_input("FluidSolver::step: dt must be positive, got " + std::to_string(dt));
  FluidStepReport<D> r;
  detail::FluidClock clock, total;
  divergence_ = divergence(diagram_);             // D (2.8) and G (2.15) of this diagram
  gradient_ = particle_gradient(divergence_);
  if (options_.viscosity != 0 || options_.surface_tension != 0)  // Δ (2.17), storage kept
    detail::assemble_laplacian<D, double>(laplacian_, size(), detail::facet_view(diagram_), {});
  apply_external_forces(dt);                      // line 1
  r.seconds.forces = clock.lap();
  compute_pressure(dt, r);                        // line 2
  r.seconds.pressure = clock.lap();
  project_velocities(dt, r);                      // lines 3-4
  apply_no_slip();                                // (4.3.6)
  advect_sites(dt);                               // lines 5-6
  r.seconds.advection = clock.lap();
  update_target_volumes(dt);                      // line 7 (D of the diagram before advection)
  r.seconds.volumes = clock.lap();
  enforce_volumes(r);                             // line 8
  r.seconds.capacity = clock.lap();
  recenter_sites(r);                              // lines 9-12
  r.seconds.recentering = clock.lap();
  diffuse_heat(dt);                               // (4.4.6)
  r.seconds.heat = clock.lap();
  time_ += dt;
  r.step = ++steps_;
  r.time = time_;
  r.kinetic_energy = kinetic_energy();
  r.momentum = momentum();
  r.max_volume_error = max_volume_error();
  r.seconds.total = total.lap();
  return r;
}

// ------------------------------------------------------- line 1: forces
/// a_i = g + β T_i up + ν [L v]_i + user (4.4.5, 4.4.6); v ← v + dt a.
/// Within walls, gravity is the discrete gradient -G Φ of its potential
/// Φ_i = -g·q_i (well balanced: a fluid of uniform density at rest is then
/// exactly in equilibrium with p = ρΦ, G being exact on linear functions
/// away from ∂Ω, 2.16a, and the same G acting on both). On a torus Φ is not
/// periodic: g itself.
template <int D>
void FluidSolver<D>::apply_external_forces(double dt) {
  const Index n = size();
  PointList<D> accel(n, Vec<D>::Zero());
  const bool periodic = std::visit([](const auto& d) { return std::decay_t<decltype(d)>::is_periodic; }, diagram_.domain());
  if (periodic || options_.gravity.norm() == 0) {
    for (auto& a : accel) a = options_.gravity;
  } else {
    detail::FluidVector potential(n);
    for (Index i = 0; i < n; ++i) potential[i] = -options_.gravity.dot(p_.position[i]);
    const detail::FluidVector g = gradient_ * potential;
    for (Index i = 0; i < n; ++i) accel[i] = -g.segment<D>(i * D);
  }
  if (options_.buoyancy != 0) {
    Vec<D> up = Vec<D>::Unit(D - 1);
    if (options_.gravity.norm() > 0) up = -options_.gravity.normalized();
    for (Index i = 0; i < n; ++i) accel[i] += options_.buoyancy * p_.temperature[i] * up;
  }
  if (options_.viscosity != 0) {
    for (int k = 0; k < D; ++k) {
      detail::FluidVector vk(n);
      for (Index i = 0; i < n; ++i) vk[i] = p_.velocity[i][k];
      const detail::FluidVector lv = laplacian_ * vk;
      for (Index i = 0; i < n; ++i) accel[i][k] -= options_.viscosity * lv[i] / p_.target_volume[i];  // ν L v
    }
  }
  if (options_.force) options_.force(*this, accel);
  for (Index i = 0; i < n; ++i) p_.velocity[i] += dt * accel[i];
}

// ------------------------------------------------------ line 2: pressure
/// Solves -dt D diag(ρ)^-1 G p = -D v (4.1) on the incompressible particles,
/// with p prescribed at compressible ones (p = κ(ρ - ρ̄), 4.2) and at the
/// Dirichlet ones (0); warm-started from the last pressure.
template <int D>
void FluidSolver<D>::compute_pressure(double dt, FluidStepReport<D>& report) {
  const Index n = size();
  std::vector<char> fixed(n, 0);
  for (Index i = 0; i < n; ++i) {
    fixed[i] = p_.compressible[i] || (!p_.dirichlet.empty() && p_.dirichlet[i]);
    if (p_.compressible[i]) p_.pressure[i] = options_.stiffness * (p_.density[i] - p_.rest_density[i]);  // (4.2)
    else if (fixed[i]) p_.pressure[i] = 0;
  }
  const detail::FluidVector dv = divergence_ * detail::stacked<D>(p_.velocity);
  double before = 0;
  for (Index i = 0; i < n; ++i) before += fixed[i] ? 0 : dv[i] * dv[i];
  report.divergence_before = std::sqrt(before);
  const Index free = n - Index(std::count(fixed.begin(), fixed.end(), char(1)));
  if (free == 0) return;
  std::vector<double> scale(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) scale[std::size_t(i)] = dt / (p_.density[i] * p_.target_volume[i]);
  detail::assemble_pressure_system<D>(divergence_, gradient_, scale, pressure_system_);
  const SparseMatrix<double>& a = pressure_system_;
  Eigen::Map<detail::FluidVector> p(p_.pressure.data(), n);
  // Residual of the last pressure: the correction δ solves A δ = -D v - A p,
  // with surface tension -D v - dt D diag(ρ)^-1 G_τ (4.4.4).
  detail::FluidVector rhs = -dv - a * p;
  tension_gradient_.resize(0);
  if (options_.surface_tension != 0) {
    tension_gradient_ = surface_tension_gradient();
    detail::FluidVector scaled = tension_gradient_;
    for (Index i = 0; i < n; ++i) scaled.segment<D>(i * D) /= p_.density[i];
    rhs -= dt * (divergence_ * scaled);
  }
  for (Index i = 0; i < n; ++i)
    if (fixed[i]) rhs[i] = 0;
  // The square system on the free particles: A itself (modified in place)
  // when every particle is free, else a copy with identity rows (Dirichlet).
  SparseMatrix<double> dirichlet_system;
  if (free < n) {
    dirichlet_system = a;
    detail::apply_dirichlet_square(dirichlet_system, std::span<const char>(fixed));
  }
  SparseMatrix<double>& system = free < n ? dirichlet_system : pressure_system_;
  if (free == n) {  // Neumann everywhere: the constants are the kernel (gauge)
    rhs.array() -= rhs.mean();
    Index pin = 0;
    for (Index i = 1; i < n; ++i)
      if (system.coeff(i, i) > system.coeff(pin, pin)) pin = i;
    system.coeffRef(pin, pin) *= 2;  // δ_pin = 0 solves the projected system
  }
  system.makeCompressed();
  detail::FluidVector delta;
  const int cg = pressure_solver_.cg_iterations();
  pressure_solver_.set_preconditioner(options_.pressure_preconditioner);
  if (rhs.norm() > 0 && !pressure_solver_.solve_near(system, rhs, delta, options_.pressure_tolerance, 10))
    throw numerical_error("FluidSolver: the pressure system (4.1) is not positive definite");
  report.pressure_cg_iterations = pressure_solver_.cg_iterations() - cg;
  if (rhs.norm() > 0) p += delta;
  if (free == n) p.array() -= p.mean();
}

// -------------------------------------------------- lines 3-4: projection
/// v ← v - (dt/ρ) G p (with surface tension: G p - G_τ, 4.4.4).
template <int D>
void FluidSolver<D>::project_velocities(double dt, FluidStepReport<D>& report) {
  const Index n = size();
  detail::FluidVector gp = gradient_ * Eigen::Map<const detail::FluidVector>(p_.pressure.data(), n);
  if (tension_gradient_.size() == gp.size()) gp -= tension_gradient_;
  report.kinetic_energy_before_projection = kinetic_energy();
  for (Index i = 0; i < n; ++i) p_.velocity[i] -= dt / p_.density[i] * gp.segment<D>(i * D);
  const detail::FluidVector dv = divergence_ * detail::stacked<D>(p_.velocity);
  double after = 0;
  for (Index i = 0; i < n; ++i)
    if (!p_.compressible[i] && (p_.dirichlet.empty() || !p_.dirichlet[i])) after += dv[i] * dv[i];
  report.divergence_after = std::sqrt(after);
}

// ------------------------------------------------------ lines 5-6: advection
/// q ← q + dt v, kept inside Ω.
template <int D>
void FluidSolver<D>::advect_sites(double dt) {
  const auto planes = detail::clipping_planes<D>(diagram_.domain());
  for (Index i = 0; i < size(); ++i)
    p_.position[i] = detail::keep_inside<D>(diagram_.domain(), planes, p_.position[i],
                                            Vec<D>(p_.position[i] + dt * p_.velocity[i]));
}

// --------------------------------------------------- line 7: target volumes
/// V̄_i ← V̄_i + dt [D v]_i for compressible particles (4.3), ρ_i = m_i / V̄_i.
template <int D>
void FluidSolver<D>::update_target_volumes(double dt) {
  if (std::find(p_.compressible.begin(), p_.compressible.end(), char(1)) == p_.compressible.end()) return;
  const detail::FluidVector dv = divergence_ * detail::stacked<D>(p_.velocity);
  for (Index i = 0; i < size(); ++i) {
    if (!p_.compressible[i]) continue;
    const double v = p_.target_volume[i] + dt * dv[i];
    if (!(v > 0))
      throw numerical_error("FluidSolver: the target volume of particle " + std::to_string(i) +
                            " fell to " + std::to_string(v) + " (dt too large for the compression)");
    p_.target_volume[i] = v;
    p_.density[i] = p_.mass[i] / v;
  }
}

// ------------------------------------------------ lines 8, 12: capacities
/// The weights that give every cell its V̄_i (2.22), from the last weights.
template <int D>
void FluidSolver<D>::enforce_volumes(FluidStepReport<D>& report) {
  diagram_.set_sites(std::span<const Vec<D>>(p_.position));
  diagram_.set_weights(std::span<const double>(p_.weight));
  detail::FluidClock clock;
  diagram_.update();
  report.seconds.diagram_updates += clock.lap();
  capacity_.measures = {};  // the sites moved: measured again by the solve
  CapacityOptions co;
  co.tolerance = options_.capacity_tolerance;
  const CapacityResult cr =
      solve_capacities(diagram_, std::span<const double>(p_.target_volume), Uniform{}, co, capacity_);
  report.capacity_iterations += cr.iterations;
  report.seconds.diagram_updates += cr.timings.update;
  report.seconds.measures += cr.timings.measure;
  for (Index i = 0; i < size(); ++i) p_.weight[i] = diagram_.weight(i);
}

// --------------------------------------------------- lines 9-12: recentering
/// q ← b and the capacities again, unless every |q_i - b_i| is within
/// recenter_threshold of the bounding-box diagonal (thesis 4.5).
template <int D>
void FluidSolver<D>::recenter_sites(FluidStepReport<D>& report) {
  const auto& domain = diagram_.domain();
  const auto [lo, hi] = std::visit([](const auto& d) { return std::pair<Vec<D>, Vec<D>>(d.lower(), d.upper()); }, domain);
  const double bound = options_.recenter_threshold * (hi - lo).norm();
  double farthest = 0;
  for (Index i = 0; i < size(); ++i) farthest = std::max(farthest, (diagram_.centroid(i) - p_.position[i]).norm());
  if (farthest <= bound) return;
  const auto planes = detail::clipping_planes<D>(domain);
  for (Index i = 0; i < size(); ++i)
    p_.position[i] = detail::keep_inside<D>(domain, planes, p_.position[i], diagram_.centroid(i));
  enforce_volumes(report);
  report.recentered = true;
}

// ------------------------------------------------------------ heat (4.4.6)
/// T ← T + dt α L T, L = -diag(V̄)^-1 Δ (2.17): Σ V̄ T is conserved.
template <int D>
void FluidSolver<D>::diffuse_heat(double dt) {
  if (options_.diffusivity == 0) return;
  const Index n = size();
  detail::assemble_laplacian<D, double>(laplacian_, n, detail::facet_view(diagram_), {});  // of the new diagram
  const detail::FluidVector lt = laplacian_ * Eigen::Map<const detail::FluidVector>(p_.temperature.data(), n);
  for (Index i = 0; i < n; ++i) p_.temperature[i] -= dt * options_.diffusivity * lt[i] / p_.target_volume[i];
}

// ------------------------------------------------------- surface tension
/// Mean curvature at the particles, κ = -[D n]_i / V̄_i with n = Gc/‖Gc‖ (4.4.4),
/// c the density scaled to [0, 1] and smoothed by two Jacobi sweeps of Δ
/// (so that n is defined over a band of a few cells around the interface).
/// Zero where n is not defined.
template <int D>
Eigen::VectorXd FluidSolver<D>::interface_curvature() const {
  const Index n = size();
  const auto [lo, hi] = std::minmax_element(p_.density.begin(), p_.density.end());
  Eigen::VectorXd c(n), k = Eigen::VectorXd::Zero(n);
  if (!(*hi > *lo)) return k;
  for (Index i = 0; i < n; ++i) c[i] = (p_.density[i] - *lo) / (*hi - *lo);
  for (int sweep = 0; sweep < 2; ++sweep) c -= 0.5 * (laplacian_ * c).cwiseQuotient(laplacian_.diagonal());
  const Eigen::VectorXd gc = gradient_ * c;
  const double h = std::pow(diagram_.domain_volume() / double(n), 1.0 / D);
  Eigen::VectorXd normal = Eigen::VectorXd::Zero(n * D);
  for (Index i = 0; i < n; ++i)
    if (const double g = gc.segment<D>(i * D).norm(); g > 1e-3 / h) normal.segment<D>(i * D) = gc.segment<D>(i * D) / g;
  const Eigen::VectorXd dn = divergence_ * normal;
  for (Index i = 0; i < n; ++i)
    if (normal.segment<D>(i * D).squaredNorm() > 0) k[i] = -dn[i] / p_.target_volume[i];
  return k;
}

/// G_τ: the gradient (2.15) of the pressure jumps τκ_ij across the facets
/// between particles of different densities, κ_ij = (d_ji κ_i + d_ij κ_j)/l_ij
/// (4.4.4), the denser side higher: G_τ = -diag(V̄)^-1 E with, per facet,
/// E_i += (A/l) s τκ_ij (q_i - b_ij) and E_j -= (A/l) s τκ_ij (q_j - b_ij),
/// s = χ_j - χ_i = ±1 (χ = 1 on the denser side): D^T of the jump field.
/// A pressure p = τκ on the denser side then has G p = G_τ: a drop of uniform
/// curvature stays at rest.
template <int D>
Eigen::VectorXd FluidSolver<D>::surface_tension_gradient() const {
  const Eigen::VectorXd kappa = interface_curvature();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(size() * D);
  for (const auto& f : diagram_.facets()) {
    const double ri = p_.density[f.i], rj = p_.density[f.j];
    if (ri == rj || f.area == 0) continue;
    const Vec<D> qi = diagram_.site(f.i), qj = Vec<D>(diagram_.site(f.j)) + f.shift;
    const Vec<D> normal = (qj - qi) / f.length;
    const double dij = (f.centroid - qi).dot(normal), dji = f.length - dij;  // (5.2)
    const double jump = options_.surface_tension * (dji * kappa[f.i] + dij * kappa[f.j]) / f.length;
    const double s = rj > ri ? 1 : -1, c = f.area / f.length;
    e.segment<D>(f.i * D) += c * s * jump * (qi - f.centroid);
    e.segment<D>(f.j * D) -= c * s * jump * (qj - f.centroid);
  }
  for (Index i = 0; i < size(); ++i) e.segment<D>(i * D) /= -p_.target_volume[i];
  return e;
}

// ------------------------------------------------------------- no slip
/// The tangential velocity removed at the cells touching a no-slip part: for
/// each such part with normal n_k, v ← (v·n_k) n_k (4.3.6).
template <int D>
void FluidSolver<D>::apply_no_slip() {
  if (options_.no_slip.empty()) return;
  const auto planes = detail::clipping_planes<D>(diagram_.domain());
  const Index n = size();
  for (int part : options_.no_slip)
    if (part < 0 || part >= int(planes.size()))
      throw invalid_input("FluidSolver: no-slip boundary part " + std::to_string(part) + " does not exist (the domain has " +
                          std::to_string(planes.size()) + ")");
  for (Index i = 0; i < n; ++i) {
    if (!(diagram_.boundary_area(i) > 0)) continue;
    std::vector<double> area(planes.size(), 0.0);
    const Vec<D> qi = diagram_.site(i);
    diagram_.for_each_cell_simplex(i, [&](const Flag<D, D, double>& flag) {
      if (flag.neighbour < n || diagram_.ghost_origin(flag.neighbour) != -1) return;  // not a mirror
      const Vec<D> g = diagram_.extended_point(flag.neighbour);
      for (std::size_t k = 0; k < planes.size(); ++k)
        if ((planes[k].reflect(qi) - g).norm() <= 1e-9 * (g - qi).norm()) area[k] += flag.facet_measure();
    });
    for (int part : options_.no_slip)
      if (area[std::size_t(part)] > 1e-12 * diagram_.boundary_area(i))
        p_.velocity[i] = p_.velocity[i].dot(planes[part].normal) * planes[part].normal;
  }
}

// --------------------------------------------------------------- reports
template <int D>
double FluidSolver<D>::kinetic_energy() const {
  double e = 0;
  for (Index i = 0; i < size(); ++i) e += 0.5 * p_.mass[i] * p_.velocity[i].squaredNorm();
  return e;
}
template <int D>
Vec<D> FluidSolver<D>::momentum() const {
  Vec<D> m = Vec<D>::Zero();
  for (Index i = 0; i < size(); ++i) m += p_.mass[i] * p_.velocity[i];
  return m;
}
template <int D>
double FluidSolver<D>::max_volume_error() const {
  double e = 0;
  for (Index i = 0; i < size(); ++i)
    e = std::max(e, std::abs(diagram_.volume(i) - p_.target_volume[i]) / p_.target_volume[i]);
  return e;
}

}  // namespace pdm

#endif  // PDM_FLUID_DETAIL_FLUID_SOLVER_IMPL_HPP
