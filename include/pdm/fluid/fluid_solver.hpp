#ifndef PDM_FLUID_FLUID_SOLVER_HPP
#define PDM_FLUID_FLUID_SOLVER_HPP
// Power-particle fluids (Chapter 4): FluidSolver<D>::step(dt) is Algorithm 2,
// one function per line, over a PowerDiagram<D> (D = 2, 3):
//
//   1     apply_external_forces    gravity, buoyancy β T (4.4.6), viscosity
//                                  ν L v per coordinate (4.4.5), user forces
//   2     compute_pressure         dt D diag(ρ)^-1 G p = D v (4.1), negated to
//                                  SPD; Neumann on walls (constant gauge),
//                                  Dirichlet at compressible particles, whose
//                                  p = κ(ρ - ρ̄) (4.2), and where asked;
//                                  surface tension (4.4.4) in its right side
//   3-4   project_velocities       v ← v - (dt/ρ) G p
//   5-6   advect_sites             q ← q + dt v (wrapped on periodic axes)
//   7     update_target_volumes    V̄ ← V̄ + dt D v for compressible ones (4.3)
//   8     enforce_volumes          solve_capacities, CapacityState kept
//   9-12  recenter_sites           q ← b, enforce_volumes again; skipped when
//                                  every |q_i - b_i| <= 1e-3 bbox diagonal (4.5)
//   (4.4.6) diffuse_heat           T ← T + dt α L T
//   no slip                        tangential velocity removed at the cells
//                                  touching the boundary parts listed
//
// G is -diag(V̄)^-1 D^T (2.15 with the particles' volumes V̄ = V up to the
// capacity tolerance: momentum is then conserved to rounding).
// L is the Laplacian -diag(V̄)^-1 Δ (the staggered Laplacian 2.17 divided by
// the volumes, so that L f ≈ ∇²f pointwise; Σ V̄ L f = 0); D, G, Δ are the generic operators
// of operators/operators.hpp on the diagram.
#include <array>
#include <functional>
#include <vector>

#include "pdm/fluid/particles.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/capacity.hpp"
#include "pdm/solvers/spd_solver.hpp"

namespace pdm {

template <int D>
class FluidSolver;

template <int D>
struct FluidOptions {
  Vec<D> gravity = Vec<D>::Zero();   ///< acceleration g (within walls applied as -G Φ, Φ = -g·q: well balanced)
  double viscosity = 0;              ///< ν (4.4.5)
  double diffusivity = 0;            ///< α of the heat equation (4.4.6)
  double buoyancy = 0;               ///< β: acceleration β T_i along -g/|g| (along +x_{D-1} if g = 0)
  double surface_tension = 0;        ///< τ (4.4.4), at facets between phases
  double stiffness = 0;              ///< κ of the state equation p = κ(ρ - ρ̄) (4.2)
  double capacity_tolerance = 1e-3;  ///< max relative volume error of each capacity solve (thesis 4.5: 0.1%)
  double pressure_tolerance = 1e-11; ///< relative residual of the pressure solve (4.1)
  /// How the pressure CG is preconditioned: the smoothed-aggregation V-cycle
  /// (kept and refreshed across steps) or the Cholesky factor of an earlier
  /// step's matrix (refactorized when CG stalls).
  Preconditioner pressure_preconditioner = Preconditioner::multigrid;
  double recenter_threshold = 1e-3;  ///< skip lines 9-12 when every |q_i - b_i| <= this · bbox diagonal
  /// Boundary parts with no slip. Part k < H is the k-th hyperplane of the
  /// domain's halfspaces() (Box: -x0, +x0, -x1, +x1, ...; ConvexPolytope: its
  /// planes); for a Polygon2, part H + r is its ring r (0 the outer ring, then
  /// the holes). A particle whose cell touches a listed part loses the
  /// tangential part of its velocity there (4.3.6).
  std::vector<int> no_slip;
  /// Extra accelerations, called in line 1: add a_i to accel[i].
  std::function<void(const FluidSolver<D>&, PointList<D>& accel)> force;
};

/// Seconds of one step, by phase.
struct FluidTimings {
  double forces = 0;       ///< line 1
  double pressure = 0;     ///< line 2 (operators, assembly, solve)
  double advection = 0;    ///< lines 3-6
  double volumes = 0;      ///< line 7
  double capacity = 0;     ///< line 8 (of which the diagram updates and measures below)
  double recentering = 0;  ///< lines 9-12
  double heat = 0;         ///< heat diffusion
  double diagram_updates = 0;  ///< inside lines 8 and 12: PowerDiagram::update
  double measures = 0;         ///< inside lines 8 and 12: measures
  double total = 0;
};

template <int D>
struct FluidStepReport {
  int step = 0;                 ///< steps done so far (this one included)
  double time = 0;              ///< simulated time after the step
  double kinetic_energy = 0;    ///< ½ Σ m_i |v_i|² after the step
  Vec<D> momentum = Vec<D>::Zero();  ///< Σ m_i v_i after the step
  double max_volume_error = 0;  ///< max_i |V_i - V̄_i| / V̄_i after the step
  double divergence_before = 0; ///< ‖D v‖₂ over the incompressible particles before the projection
  double divergence_after = 0;  ///< the same after it
  double kinetic_energy_before_projection = 0;  ///< ½ Σ m_i |v_i|² after line 1, before lines 3-4
  double relative_divergence() const { return divergence_before > 0 ? divergence_after / divergence_before : 0; }
  int capacity_iterations = 0;  ///< Newton steps of lines 8 and 12
  int pressure_cg_iterations = 0;  ///< CG iterations of the pressure solve
  bool recentered = false;      ///< lines 9-12 ran
  FluidTimings seconds;
};

/// The matrix of (4.1) negated, A = -dt D diag(ρ)^-1 G = dt D diag(1/(ρV)) D^T
/// (n x n, symmetric positive semi-definite; its kernel on a connected diagram
/// without Dirichlet cells is the constants). rho: one density per particle,
/// repeated over the D coordinates of G's rows.
template <int D>
SparseMatrix<double> pressure_matrix(const SparseMatrix<double>& divergence, const SparseMatrix<double>& gradient,
                                     std::span<const double> rho, double dt);

template <int D>
class FluidSolver {
 public:
  /// Builds the power diagram of the particles on `domain` and solves for the
  /// weights giving every cell its V̄_i (to options.capacity_tolerance, or
  /// tighter). Throws invalid_input naming the item for inconsistent sizes,
  /// particles outside Ω, non-positive densities or volumes, Σ V̄ ≠ |Ω|
  /// (relative 1e-8; then rescaled to |Ω| exactly).
  FluidSolver(const AnyDomain<D>& domain, FluidParticles<D> particles, FluidOptions<D> options = {});

  /// One step of Algorithm 2. Throws invalid_input for dt <= 0 or not finite.
  FluidStepReport<D> step(double dt);

  const FluidParticles<D>& particles() const { return p_; }
  /// Changing velocities, temperatures, options between steps is allowed;
  /// positions, weights and volumes belong to the solver.
  PointList<D>& velocities() { return p_.velocity; }
  std::vector<double>& temperatures() { return p_.temperature; }
  FluidOptions<D>& options() { return options_; }
  const FluidOptions<D>& options() const { return options_; }
  const PowerDiagram<D>& diagram() const { return diagram_; }
  Index size() const { return p_.size(); }
  double time() const { return time_; }
  int steps() const { return steps_; }

  double kinetic_energy() const;
  Vec<D> momentum() const;
  double max_volume_error() const;

 private:
  // One per line of Algorithm 2 (see the header comment).
  void apply_external_forces(double dt);
  void compute_pressure(double dt, FluidStepReport<D>& report);
  void project_velocities(double dt, FluidStepReport<D>& report);
  void advect_sites(double dt);
  void update_target_volumes(double dt);
  void enforce_volumes(FluidStepReport<D>& report);
  void recenter_sites(FluidStepReport<D>& report);
  void diffuse_heat(double dt);
  void apply_no_slip();
  SparseMatrix<double> particle_gradient(const SparseMatrix<double>& div) const;
  Eigen::VectorXd interface_curvature() const;
  Eigen::VectorXd surface_tension_gradient() const;

  FluidParticles<D> p_;
  FluidOptions<D> options_;
  PowerDiagram<D> diagram_;
  CapacityState<D> capacity_;
  SpdSolver<double> pressure_solver_;
  SparseMatrix<double> divergence_, gradient_;  // D and G of the current diagram
  SparseMatrix<double> pressure_system_;       // A = -dt D diag(ρ)^-1 G (4.1), storage kept across steps
  SparseMatrix<double> laplacian_;              // Δ (2.17) of it for viscosity, tension and heat, storage kept
  Eigen::VectorXd tension_gradient_;            // G_τ of the pressure jumps τκ (4.4.4); empty: none
  double time_ = 0;
  int steps_ = 0;
};

}  // namespace pdm

#include "pdm/fluid/detail/fluid_solver_impl.hpp"

#endif  // PDM_FLUID_FLUID_SOLVER_HPP
