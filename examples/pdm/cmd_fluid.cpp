// pdm fluid: power-particle fluids (thesis Ch. 4, Algorithm 2) from a JSON
// scene: energy.csv, final.txt, ParaView frames (.vtp + fluid.pvd) and, in 2D,
// PNG frames.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "fluid_adapter.hpp"
#include "fluid_frames.hpp"
#include "fluid_scene.hpp"

namespace pdm_tool {
namespace {

namespace fs = std::filesystem;

struct FluidArgs {
  std::string scene, out;
  FluidOverrides overrides;
  int threads = 0;
  bool png = false, quiet = false;
};

/// energy.csv, the frames and fluid.pvd, written as the run goes (fluid.pvd
/// is rewritten after every frame, so an interrupted run can be viewed).
template <int D>
class FluidRecorder {
 public:
  FluidRecorder(const FluidArgs& a, const FluidScene& s) : args_(a), scene_(s), dir_(a.out) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec || !fs::is_directory(dir_)) throw user_error("--out " + a.out + ": cannot create the folder: " + ec.message());
    if (a.png && D != 2) throw user_error("--png draws 2D frames only (the scene has dim 3)");
    energy_.open(dir_ / "energy.csv");
    if (!energy_) throw user_error("cannot write " + (dir_ / "energy.csv").string());
    energy_ << "step,time,kinetic_energy,max_volume_error,divergence,momentum_x,momentum_y"
            << (D == 3 ? ",momentum_z" : "") << ",seconds\n";
  }

  /// Row 0 (the initial state; its divergence is nan: no projection yet, its
  /// seconds those of the initialization) and frame 0.
  void record_initial(const pdm::FluidSolver<D>& solver, double seconds) {
    energy_row(0, 0.0, solver.kinetic_energy(), solver.max_volume_error(), NAN, solver.momentum(), seconds);
    write_frame(solver, 0);
  }

  void record_step(const pdm::FluidSolver<D>& solver, const pdm::FluidStepReport<D>& r) {
    energy_row(r.step, r.time, r.kinetic_energy, r.max_volume_error, r.relative_divergence(), r.momentum,
               r.seconds.total);
    if (r.step % scene_.every == 0 || r.step == scene_.steps) write_frame(solver, r.step);
    if (!args_.quiet)
      std::cerr << "pdm fluid: step " << r.step << "/" << scene_.steps << "  t " << format_number_short(r.time) << "  "
                << format_number_short(1e3 * r.seconds.total) << " ms  Newton " << r.capacity_iterations << "  CG "
                << r.pressure_cg_iterations << (r.recentered ? "  recentered" : "") << "\n";
  }

  /// final.txt and the closing checks.
  void finish(const pdm::FluidSolver<D>& solver) {
    energy_.close();
    if (!energy_) throw user_error("error writing " + (dir_ / "energy.csv").string());
    write_final(solver);
    std::cout << "pdm fluid: " << scene_.steps << " steps of " << solver.size() << " particles to t = "
              << format_number_short(solver.time()) << "; " << frames_.size() << " frames in "
              << (dir_ / "fluid.pvd").string() << " (ParaView)" << (args_.png ? " and frame_*.png" : "")
              << ", energy.csv, final.txt\n";
  }

 private:
  void energy_row(long step, double time, double energy, double volume_error, double divergence,
                  const pdm::Vec<D>& momentum, double seconds) {
    energy_ << step << ',' << format_number(time) << ',' << format_number(energy) << ',' << format_number(volume_error)
            << ',' << format_number(divergence);
    for (int k = 0; k < D; ++k) energy_ << ',' << format_number(momentum[k]);
    energy_ << ',' << format_number(seconds) << '\n';
  }

  void write_frame(const pdm::FluidSolver<D>& solver, long step) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06ld", step);
    const std::string vtp = std::string(name) + ".vtp";
    pdm::io::write_vtp((dir_ / vtp).string(), frame_poly_data(solver));
    frames_.push_back({solver.time(), vtp});
    pdm::io::write_pvd((dir_ / "fluid.pvd").string(), frames_);
    if constexpr (D == 2)
      if (args_.png) write_png_frame((dir_ / (std::string(name) + ".png")).string(), solver, scene_.color);
  }

  /// `x y [z] vx vy [vz] p rho volume` per particle, in the initial order.
  void write_final(const pdm::FluidSolver<D>& solver) {
    OutputFile out((dir_ / "final.txt").string());
    RowWriter row(out.stream());
    const auto& p = solver.particles();
    for (pdm::Index i = 0; i < solver.size(); ++i) {
      row << p.position[i] << p.velocity[i] << p.pressure[i] << p.density[i] << solver.diagram().volume(i);
      row.end_row();
    }
    out.close();
  }

  const FluidArgs& args_;
  const FluidScene& scene_;
  fs::path dir_;
  std::ofstream energy_;
  std::vector<pdm::io::VtkFrame> frames_;
};

template <int D>
void run_fluid(const FluidArgs& a, const FluidScene& s) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  FluidRecorder<D> recorder(a, s);
  const auto domain = scene_domain<D>(s);
  auto options = scene_options<D>(s, domain);
  pdm::FluidSolver<D> solver(domain, scene_particles<D>(s, domain), std::move(options));
  recorder.record_initial(solver, std::chrono::duration<double>(clock::now() - t0).count());
  for (long step = 1; step <= s.steps; ++step) recorder.record_step(solver, solver.step(s.dt));
  recorder.finish(solver);
}

void setup(CLI::App& app) {
  auto a = std::make_shared<FluidArgs>();
  auto* sub = app.add_subcommand("fluid", "power-particle fluid simulation of a JSON scene (thesis Ch. 4, Algorithm 2)");
  sub->footer(
      "SCENE (JSON, // comments allowed): dim (2|3), domain (SPEC; polygon:FILE relative to the scene), n, dt,\n"
      "steps or time, gravity [gx, gy(, gz)], viscosity, diffusivity, buoyancy, surface_tension, stiffness,\n"
      "capacity_tolerance (1e-3), no_slip [part names: xmin xmax ymin ymax zmin zmax, outer hole1 ..., walls,\n"
      "holes], init (centroidal|blue_noise), sampling_density, and per-particle expressions of x, y, z (muparser):\n"
      "velocity [one per axis], density, temperature, phase, compressible, rest_density (of compressible\n"
      "particles, default the initial density); or particles: a file of\n"
      "`x y [z] vx vy [vz] [rho] [T] [phase] [volume]` lines. Also seed, every, color, description.\n"
      "Options override the scene. Outputs in DIR: energy.csv (one row per step from the initial state, step 0,\n"
      "whose divergence is nan), final.txt (`x y [z] vx vy [vz] p rho volume` per particle, initial order),\n"
      "frame_NNNNNN.vtp every K steps and at the end, listed in fluid.pvd (open it in ParaView), with --png\n"
      "(2D) frame_NNNNNN.png.\n"
      "Example: pdm fluid examples/scenes/taylor-green.json --png --out out/taylor-green");
  sub->add_option("SCENE", a->scene, "scene file (JSON)")->required();
  sub->add_option("-n,--n", a->overrides.n, "number of particles");
  sub->add_option("--dt", a->overrides.dt, "time step");
  auto* steps = sub->add_option("--steps", a->overrides.steps, "number of steps");
  sub->add_option("--time", a->overrides.time, "end time (steps = ceil(T / dt))")->excludes(steps);
  sub->add_option("--seed", a->overrides.seed, "random seed of the initialization");
  add_threads_option(*sub, a->threads)->type_name("T");
  sub->add_option("--every", a->overrides.every, "a frame every K steps (default 10)")->type_name("K");
  sub->add_flag("--png", a->png, "also draw 2D frames as PNG (Cairo)");
  sub->add_option("--color", a->overrides.color, "PNG colouring: speed|vorticity|density|pressure|temperature|phase");
  sub->add_flag("--quiet", a->quiet, "no progress on stderr");
  sub->add_option("--out", a->out, "output folder")->required()->type_name("DIR");
  sub->callback([a] {
    const auto limit = limit_threads(a->threads);
    const FluidScene scene = read_fluid_scene(a->scene, a->overrides);
    if (scene.dim == 2)
      run_fluid<2>(*a, scene);
    else
      run_fluid<3>(*a, scene);
  });
}

const Command reg{"fluid", setup};

}  // namespace
}  // namespace pdm_tool
