#ifndef PDM_EXAMPLES_PDM_FLUID_SCENE_HPP
#define PDM_EXAMPLES_PDM_FLUID_SCENE_HPP
// The scene of `pdm fluid`: a JSON file (nlohmann-json) whose fields are
// checked one by one, with per-particle fields given as muparser expressions
// of x, y, z, or a particles file. Command-line options override the scene.
// Every problem is a user_error naming the file and the field (or the option,
// or the particle and its input line).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"

namespace pdm_tool {

/// A muparser expression of x, y, z (and the constant pi), compiled once per
/// thread: it may be evaluated from several threads at once.
class FieldExpression {
 public:
  /// `name` says where it came from in messages ("scene.json: field 'density'").
  FieldExpression(std::string name, std::string text);
  /// The value at (x, y, z); throws user_error if the evaluation fails.
  double operator()(double x, double y, double z) const;
  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }

 private:
  struct Parser;
  std::string name_, text_;
  std::shared_ptr<Parser> parser_;
};

/// Values given on the command line; unset ones keep the scene's.
struct FluidOverrides {
  std::optional<long> n, steps;
  std::optional<double> dt, time;
  std::optional<std::uint64_t> seed;
  std::optional<long> every;
  std::optional<std::string> color;
};

/// A particles file: `x y [z] vx vy [vz] [rho] [T] [phase] [volume]` per line.
struct ParticleTable {
  std::string source;
  int dim = 2;
  std::vector<std::vector<double>> rows;  ///< the numbers of each particle line
  std::vector<long> lines;                ///< its input line
  bool has_density = false, has_temperature = false, has_phase = false, has_volume = false;
  std::string where(std::size_t i) const { return source + " line " + std::to_string(lines.at(i)); }
};

struct FluidScene {
  std::string source;  ///< the scene file, for messages
  std::string description;
  int dim = 2;
  std::string domain;  ///< a --domain SPEC string (common.hpp)
  long n = 0;
  double dt = 0;
  long steps = 0;      ///< from `steps`, or from `time` (rounded up to whole steps)
  double end_time = 0; ///< `time` when given, else steps * dt
  std::vector<double> gravity;  ///< dim entries
  double viscosity = 0, diffusivity = 0, buoyancy = 0, surface_tension = 0;
  double stiffness = 0;            ///< κ of p = κ(ρ - ρ̄) (4.2)
  double capacity_tolerance = 1e-3;
  std::vector<std::string> no_slip;  ///< boundary parts with no-slip walls
  std::string init = "centroidal";   ///< centroidal | blue_noise
  std::optional<FieldExpression> sampling_density;
  std::vector<FieldExpression> velocity;  ///< one per axis
  std::optional<FieldExpression> density, temperature, phase, compressible;
  std::optional<FieldExpression> rest_density;  ///< ρ̄ of compressible particles (4.2); default: the initial density
  std::optional<ParticleTable> particles;
  std::uint64_t seed = 1;
  long every = 10;                  ///< a frame every `every` steps
  std::string color = "speed";      ///< the field colouring the PNG frames
};

/// Names of the fields a scene may have, in the order of the documentation.
const std::vector<std::string>& scene_field_names();
/// The colourings of the PNG frames.
const std::vector<std::string>& frame_colorings();

/// Reads and checks the scene at `path`, then applies the overrides (which are
/// checked too, naming the option). Relative `particles` paths are relative to
/// the scene file's folder.
FluidScene read_fluid_scene(const std::string& path, const FluidOverrides& overrides = {});

/// Reads a particles file of dimension `dim` (columns as in ParticleTable).
ParticleTable read_particle_table(const std::string& path, int dim);

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_FLUID_SCENE_HPP
