#include "fluid_scene.hpp"

#include <muParser.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "pdm/io/text.hpp"

namespace pdm_tool {

// -------------------------------------------------------------- expressions
/// One compiled muparser per thread (a parser evaluates through its variables,
/// so threads cannot share one; densities are integrated in parallel).
struct FieldExpression::Parser {
  struct Local {
    mu::Parser parser;
    double x = 0, y = 0, z = 0;
    explicit Local(const std::string& text) {
      parser.DefineVar("x", &x);
      parser.DefineVar("y", &y);
      parser.DefineVar("z", &z);
      parser.DefineConst("pi", M_PI);
      parser.SetExpr(text);
      parser.Eval();  // muparser compiles on the first evaluation: syntax errors show here
    }
  };
  explicit Parser(const std::string& text)
      : locals([text] { return std::make_unique<Local>(text); }) {
    locals.local();  // compile once now, on this thread, to report errors
  }
  tbb::enumerable_thread_specific<std::unique_ptr<Local>> locals;
};

FieldExpression::FieldExpression(std::string name, std::string text) : name_(std::move(name)), text_(std::move(text)) {
  try {
    parser_ = std::make_shared<Parser>(text_);
  } catch (const mu::Parser::exception_type& e) {
    throw user_error(name_ + ": bad expression '" + text_ + "': " + e.GetMsg());
  }
}

double FieldExpression::operator()(double x, double y, double z) const {
  auto& local = *parser_->locals.local();
  local.x = x;
  local.y = y;
  local.z = z;
  try {
    return local.parser.Eval();
  } catch (const mu::Parser::exception_type& e) {
    throw user_error(name_ + ": cannot evaluate '" + text_ + "': " + e.GetMsg());
  }
}

namespace {

using nlohmann::json;

// ------------------------------------------------------------ field readers
/// "scene.json: field 'dt'".
std::string field_name(const std::string& source, const std::string& key) { return source + ": field '" + key + "'"; }

double read_number(const json& j, const std::string& source, const std::string& key) {
  const json& v = j.at(key);
  if (!v.is_number()) throw user_error(field_name(source, key) + " must be a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw user_error(field_name(source, key) + " is not finite");
  return x;
}

long read_integer(const json& j, const std::string& source, const std::string& key) {
  const double x = read_number(j, source, key);
  if (x != std::floor(x) || std::abs(x) > 1e15)
    throw user_error(field_name(source, key) + " must be a whole number, got " + j.at(key).dump());
  return long(x);
}

std::string read_string(const json& j, const std::string& source, const std::string& key) {
  const json& v = j.at(key);
  if (!v.is_string()) throw user_error(field_name(source, key) + " must be a string, got " + v.dump());
  return v.get<std::string>();
}

/// An expression: a string, a number or (for flags) true/false.
FieldExpression read_expression(const json& v, const std::string& name) {
  if (v.is_string()) return FieldExpression(name, v.get<std::string>());
  if (v.is_boolean()) return FieldExpression(name, v.get<bool>() ? "1" : "0");
  if (v.is_number()) return FieldExpression(name, format_number(v.get<double>()));
  throw user_error(name + " must be an expression of x, y, z (a string) or a number, got " + v.dump());
}

std::vector<double> read_vector(const json& j, const std::string& source, const std::string& key, int dim) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != std::size_t(dim))
    throw user_error(field_name(source, key) + " must be an array of " + std::to_string(dim) + " numbers (dim " +
                     std::to_string(dim) + "), got " + v.dump());
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      throw user_error(field_name(source, key) + " must be an array of finite numbers, got " + v.dump());
    out.push_back(x.get<double>());
  }
  return out;
}

// ---------------------------------------------------------------- checks
/// `what` is "--dt" or "scene.json: field 'dt'", `shown` the value as given.
void require_positive(double x, const std::string& what, const std::string& meaning) {
  if (!(x > 0)) throw user_error(what + " = " + format_number_short(x) + ": " + meaning + " must be positive");
}
void require_non_negative(double x, const std::string& what, const std::string& meaning) {
  if (!(x >= 0)) throw user_error(what + " = " + format_number_short(x) + ": " + meaning + " must not be negative");
}

json parse_json_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw user_error("cannot read scene " + path + ": it is a directory");
  std::ifstream in(path);
  if (!in) throw user_error("cannot read scene " + path + ": " + std::strerror(errno));
  try {
    json j = json::parse(in, nullptr, true, /*ignore_comments=*/true);
    if (!j.is_object()) throw user_error(path + ": a scene is a JSON object {\"dim\": ..., ...}, got " + j.type_name());
    return j;
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    const auto tag = msg.find("] ");
    throw user_error(path + ": not valid JSON: " + (tag == std::string::npos ? msg : msg.substr(tag + 2)));
  }
}

void reject_unknown_fields(const json& j, const std::string& source) {
  const auto& known = scene_field_names();
  for (const auto& [key, value] : j.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw user_error(source + ": unknown field '" + key + "' (known fields: " + [&] {
        std::string s;
        for (const auto& k : known) s += (s.empty() ? "" : ", ") + k;
        return s;
      }() + ")");
}

// ------------------------------------------------------------ scene parts
void read_geometry(FluidScene& s, const json& j) {
  if (!j.contains("dim")) throw user_error(s.source + ": missing field 'dim' (2 or 3)");
  s.dim = int(read_integer(j, s.source, "dim"));
  if (s.dim != 2 && s.dim != 3)
    throw user_error(field_name(s.source, "dim") + " = " + std::to_string(s.dim) + ": fluids run in 2 or 3 dimensions");
  if (!j.contains("domain")) throw user_error(s.source + ": missing field 'domain' (" + domain_help + ")");
  s.domain = read_string(j, s.source, "domain");
  parse_domain_spec(s.domain);  // syntax now; the dimension is applied by make_domain
}

void read_physics(FluidScene& s, const json& j) {
  s.gravity.assign(std::size_t(s.dim), 0.0);
  if (j.contains("gravity")) s.gravity = read_vector(j, s.source, "gravity", s.dim);
  auto coefficient = [&](const char* key, double& out, const char* meaning) {
    if (!j.contains(key)) return;
    out = read_number(j, s.source, key);
    require_non_negative(out, field_name(s.source, key), meaning);
  };
  coefficient("viscosity", s.viscosity, "the viscosity");
  coefficient("diffusivity", s.diffusivity, "the heat diffusivity");
  coefficient("surface_tension", s.surface_tension, "the surface tension");
  coefficient("stiffness", s.stiffness, "the stiffness");
  if (j.contains("buoyancy")) s.buoyancy = read_number(j, s.source, "buoyancy");
  if (j.contains("capacity_tolerance")) {
    s.capacity_tolerance = read_number(j, s.source, "capacity_tolerance");
    require_positive(s.capacity_tolerance, field_name(s.source, "capacity_tolerance"), "the capacity tolerance");
  }
  if (j.contains("no_slip")) {
    json v = j.at("no_slip");
    if (v.is_string()) v = json::array({v});
    if (!v.is_array()) throw user_error(field_name(s.source, "no_slip") + " must be an array of boundary part names");
    for (const auto& part : v) {
      if (!part.is_string())
        throw user_error(field_name(s.source, "no_slip") + " must be an array of boundary part names, got " + v.dump());
      s.no_slip.push_back(part.get<std::string>());
    }
  }
}

void read_particle_fields(FluidScene& s, const json& j, const std::filesystem::path& folder) {
  if (j.contains("init")) {
    s.init = read_string(j, s.source, "init");
    if (s.init != "centroidal" && s.init != "blue_noise")
      throw user_error(field_name(s.source, "init") + " = '" + s.init + "': expected centroidal or blue_noise");
  }
  auto expression = [&](const char* key) -> std::optional<FieldExpression> {
    if (!j.contains(key)) return std::nullopt;
    return read_expression(j.at(key), field_name(s.source, key));
  };
  s.sampling_density = expression("sampling_density");
  s.density = expression("density");
  s.temperature = expression("temperature");
  s.phase = expression("phase");
  s.compressible = expression("compressible");
  s.rest_density = expression("rest_density");
  if (j.contains("velocity")) {
    const json& v = j.at("velocity");
    if (!v.is_array() || v.size() != std::size_t(s.dim))
      throw user_error(field_name(s.source, "velocity") + " must be an array of " + std::to_string(s.dim) +
                       " expressions (one per axis), got " + v.dump());
    for (std::size_t k = 0; k < v.size(); ++k)
      s.velocity.push_back(read_expression(v[k], field_name(s.source, "velocity") + " axis " + std::to_string(k)));
  }
  if (j.contains("particles")) {
    std::filesystem::path p = read_string(j, s.source, "particles");
    if (p.is_relative()) p = folder / p;
    s.particles = read_particle_table(p.string(), s.dim);
    const char* exclusive[] = {"velocity", "density", "temperature", "phase", "init", "sampling_density"};
    for (const char* key : exclusive)
      if (j.contains(key))
        throw user_error(s.source + ": fields 'particles' and '" + key +
                         "' exclude each other (the particles file gives the particles)");
  }
}

void read_run(FluidScene& s, const json& j, std::optional<double>& time) {
  if (j.contains("n")) s.n = read_integer(j, s.source, "n");
  if (j.contains("dt")) s.dt = read_number(j, s.source, "dt");
  if (j.contains("steps") && j.contains("time"))
    throw user_error(s.source + ": fields 'steps' and 'time' exclude each other (give one)");
  if (j.contains("steps")) s.steps = read_integer(j, s.source, "steps");
  if (j.contains("time")) time = read_number(j, s.source, "time");
  if (j.contains("seed")) {
    const long seed = read_integer(j, s.source, "seed");
    require_non_negative(double(seed), field_name(s.source, "seed"), "the seed");
    s.seed = std::uint64_t(seed);
  }
  if (j.contains("every")) s.every = read_integer(j, s.source, "every");
  if (j.contains("color")) s.color = read_string(j, s.source, "color");
  if (j.contains("description")) s.description = read_string(j, s.source, "description");
}

/// The overrides, then the checks of the merged values (naming where each came from).
void merge_and_check_run(FluidScene& s, const json& j, const FluidOverrides& o, std::optional<double> time) {
  const auto origin = [&](bool overridden, const std::string& option, const std::string& key) {
    return overridden ? option : field_name(s.source, key);
  };
  if (o.n) s.n = *o.n;
  if (o.dt) s.dt = *o.dt;
  if (o.steps) s.steps = *o.steps, time.reset();
  if (o.time) time = o.time;
  if (o.seed) s.seed = *o.seed;
  if (o.every) s.every = *o.every;
  if (o.color) s.color = *o.color;

  if (s.particles) {
    const long rows = long(s.particles->rows.size());
    if ((o.n || j.contains("n")) && s.n != rows)
      throw user_error(origin(bool(o.n), "--n " + std::to_string(s.n), "n") + ": the particles file " +
                       s.particles->source + " has " + std::to_string(rows) + " particles");
    s.n = rows;
  } else if (!o.n && !j.contains("n")) {
    throw user_error(s.source + ": missing field 'n' (the number of particles; or give 'particles')");
  }
  if (s.n < 1)
    throw user_error(origin(bool(o.n), "--n", "n") + " = " + std::to_string(s.n) +
                     ": the number of particles must be at least 1");
  if (!o.dt && !j.contains("dt")) throw user_error(s.source + ": missing field 'dt' (the time step)");
  require_positive(s.dt, origin(bool(o.dt), "--dt", "dt"), "the time step");
  if (time) {
    require_non_negative(*time, origin(bool(o.time), "--time", "time"), "the end time");
    s.steps = long(std::ceil(*time / s.dt * (1 - 1e-12)));
  } else if (!o.steps && !j.contains("steps")) {
    throw user_error(s.source + ": missing field 'steps' or 'time' (or give --steps or --time)");
  }
  if (s.steps < 0)
    throw user_error(origin(bool(o.steps), "--steps", "steps") + " = " + std::to_string(s.steps) +
                     ": the number of steps must not be negative");
  if (s.every < 1)
    throw user_error(origin(bool(o.every), "--every", "every") + " = " + std::to_string(s.every) +
                     ": frames need every >= 1 (steps between frames)");
  const auto& colors = frame_colorings();
  if (std::find(colors.begin(), colors.end(), s.color) == colors.end())
    throw user_error(origin(bool(o.color), "--color", "color") + " = '" + s.color +
                     "': expected speed, vorticity, density, pressure, temperature or phase");
}

}  // namespace

const std::vector<std::string>& scene_field_names() {
  static const std::vector<std::string> names{
      "description", "dim",      "domain",          "n",                  "dt",       "steps",     "time",
      "gravity",     "viscosity", "diffusivity",    "buoyancy",           "surface_tension", "stiffness",
      "capacity_tolerance",       "no_slip",        "init",               "sampling_density", "velocity",
      "density",     "temperature", "phase",        "compressible", "rest_density",       "particles", "seed",     "every",
      "color"};
  return names;
}

const std::vector<std::string>& frame_colorings() {
  static const std::vector<std::string> names{"speed", "vorticity", "density", "pressure", "temperature", "phase"};
  return names;
}

FluidScene read_fluid_scene(const std::string& path, const FluidOverrides& overrides) {
  const json j = parse_json_file(path);
  FluidScene s;
  s.source = path;
  reject_unknown_fields(j, s.source);
  read_geometry(s, j);
  read_physics(s, j);
  read_particle_fields(s, j, std::filesystem::path(path).parent_path());
  std::optional<double> time;
  read_run(s, j, time);
  merge_and_check_run(s, j, overrides, time);
  return s;
}

ParticleTable read_particle_table(const std::string& path, int dim) {
  ParticleTable t;
  t.source = path;
  t.dim = dim;
  std::ifstream in(path);
  if (!in) throw user_error("cannot read particles " + path + ": " + std::strerror(errno));
  const std::size_t base = 2 * std::size_t(dim);  // position and velocity
  std::string line;
  long number = 0;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    ++number;
    if (pdm::io::is_blank_or_comment(line)) continue;
    const auto tokens = pdm::io::split_whitespace(line);
    const std::string here = path + " line " + std::to_string(number) + ": ";
    if (tokens.size() < base || tokens.size() > base + 4)
      throw user_error(here + std::to_string(tokens.size()) + " columns, expected " + std::to_string(base) + " to " +
                       std::to_string(base + 4) + " (" + (dim == 2 ? "x y vx vy" : "x y z vx vy vz") +
                       " [rho] [T] [phase] [volume])");
    if (columns == 0) columns = tokens.size();
    if (tokens.size() != columns)
      throw user_error(here + std::to_string(tokens.size()) + " columns, but the first particle line has " +
                       std::to_string(columns) + "; every line needs the same columns");
    std::vector<double> row(tokens.size());
    for (std::size_t k = 0; k < tokens.size(); ++k) {
      if (!pdm::io::parse_double(tokens[k], row[k]))
        throw user_error(here + "column " + std::to_string(k + 1) + " '" + std::string(tokens[k]) + "' is not a number");
      if (!std::isfinite(row[k]))
        throw user_error(here + "column " + std::to_string(k + 1) + " '" + std::string(tokens[k]) + "' is not finite");
    }
    t.rows.push_back(std::move(row));
    t.lines.push_back(number);
  }
  if (in.bad()) throw user_error("cannot read particles " + path + " after line " + std::to_string(number));
  if (t.rows.empty()) throw user_error(path + ": no particles (only blank or # comment lines)");
  t.has_density = columns > base;
  t.has_temperature = columns > base + 1;
  t.has_phase = columns > base + 2;
  t.has_volume = columns > base + 3;
  return t;
}

}  // namespace pdm_tool
