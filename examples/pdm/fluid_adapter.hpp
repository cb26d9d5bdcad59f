#ifndef PDM_EXAMPLES_PDM_FLUID_ADAPTER_HPP
#define PDM_EXAMPLES_PDM_FLUID_ADAPTER_HPP
// From a FluidScene to the library's objects: the domain, the initial
// FluidParticles (muparser expressions wrapped as FluidFields, or a particles
// file) and the FluidOptions (boundary part names to indices).
#include <algorithm>
#include <cmath>
#include <functional>
#include <filesystem>
#include <string>
#include <vector>

#include "common.hpp"
#include "fluid_scene.hpp"
#include "pdm/fluid/fluid.hpp"
#include "pdm/sampling/initial_points.hpp"

namespace pdm_tool {

/// "(0.25, 0.5)".
template <int D>
std::string format_point(const pdm::Vec<D>& x) {
  std::string s = "(";
  for (int k = 0; k < D; ++k) s += (k ? ", " : "") + format_number_short(x[k]);
  return s + ")";
}

/// The scene's domain; a relative polygon:FILE is relative to the scene's folder.
template <int D>
pdm::AnyDomain<D> scene_domain(const FluidScene& s) {
  DomainSpec spec = parse_domain_spec(s.domain);
  if (spec.kind == DomainSpec::Kind::polygon && std::filesystem::path(spec.path).is_relative())
    spec.path = (std::filesystem::path(s.source).parent_path() / spec.path).string();
  try {
    return make_domain<D>(spec);
  } catch (const user_error& e) {
    throw user_error(s.source + ": field 'domain': " + e.what());
  } catch (const std::exception& e) {  // an unreadable or invalid polygon file
    throw user_error(s.source + ": field 'domain' " + s.domain + ": " + e.what());
  }
}

/// The value of `f` at x, which must be finite.
template <int D>
double finite_value(const FieldExpression& f, const pdm::Vec<D>& x) {
  const double v = f(x[0], x[1], D > 2 ? x[D - 1] : 0.0);
  if (!std::isfinite(v))
    throw user_error(f.name() + " = '" + f.text() + "' is " + format_number(v) + " at " + format_point<D>(x));
  return v;
}

/// The scene's expressions as the library's field functions.
template <int D>
pdm::FluidFields<D> scene_fields(const FluidScene& s) {
  pdm::FluidFields<D> f;
  if (!s.velocity.empty())
    f.velocity = [v = s.velocity](const pdm::Vec<D>& x) {
      pdm::Vec<D> u;
      for (int k = 0; k < D; ++k) u[k] = finite_value<D>(v[std::size_t(k)], x);
      return u;
    };
  if (s.density)
    f.density = [e = *s.density](const pdm::Vec<D>& x) {
      const double rho = finite_value<D>(e, x);
      if (!(rho > 0))
        throw user_error(e.name() + " = '" + e.text() + "' is " + format_number(rho) + " at " + format_point<D>(x) +
                         ": a density must be positive");
      return rho;
    };
  if (s.temperature) f.temperature = [e = *s.temperature](const pdm::Vec<D>& x) { return finite_value<D>(e, x); };
  if (s.phase)
    f.phase = [e = *s.phase](const pdm::Vec<D>& x) {
      const double p = finite_value<D>(e, x);
      if (p != std::round(p) || std::abs(p) > 1e6)
        throw user_error(e.name() + " = '" + e.text() + "' is " + format_number(p) + " at " + format_point<D>(x) +
                         ": a phase is a whole number");
      return int(p);
    };
  if (s.compressible)
    f.compressible = [e = *s.compressible](const pdm::Vec<D>& x) { return finite_value<D>(e, x) != 0; };
  return f;
}

/// Particles read from the scene's particles file, each checked to be in Ω.
template <int D>
pdm::FluidParticles<D> table_particles(const FluidScene& s, const pdm::AnyDomain<D>& domain) {
  const ParticleTable& t = *s.particles;
  pdm::PointList<D> q(t.rows.size());
  std::vector<double> volumes;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    for (int k = 0; k < D; ++k) q[i][k] = t.rows[i][std::size_t(k)];
    if (!pdm::detail::strictly_inside<D>(domain, q[i]))
      throw user_error(t.where(i) + ": particle " + format_point<D>(q[i]) + " is outside the domain " + s.domain);
    if (t.has_volume) volumes.push_back(t.rows[i][std::size_t(2 * D + 3)]);
  }
  pdm::FluidFields<D> f;
  if (s.compressible)
    f.compressible = [e = *s.compressible](const pdm::Vec<D>& x) { return finite_value<D>(e, x) != 0; };
  auto p = pdm::particles_at<D>(domain, q, f, volumes);
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    const auto& r = t.rows[i];
    for (int k = 0; k < D; ++k) p.velocity[i][k] = r[std::size_t(D + k)];
    if (t.has_density) {
      if (!(r[2 * D] > 0)) throw user_error(t.where(i) + ": density " + format_number(r[2 * D]) + " is not positive");
      p.density[i] = p.rest_density[i] = r[2 * D];
      p.mass[i] = p.density[i] * p.target_volume[i];  // m_i = ρ_i V̄_i
    }
    if (t.has_temperature) p.temperature[i] = r[2 * D + 1];
    if (t.has_phase) {
      if (r[2 * D + 2] != std::round(r[2 * D + 2]))
        throw user_error(t.where(i) + ": phase " + format_number(r[2 * D + 2]) + " is not a whole number");
      p.phase[i] = int(r[2 * D + 2]);
    }
  }
  return p;
}

/// The particles file, or `n` particles placed by `init`.
template <int D>
pdm::FluidParticles<D> initial_particles(const FluidScene& s, const pdm::AnyDomain<D>& domain) {
  if (s.particles) return table_particles<D>(s, domain);
  pdm::FluidInitOptions o;
  o.seed = s.seed;
  const auto fields = scene_fields<D>(s);
  if (s.init == "centroidal") {
    if (s.sampling_density)
      throw user_error(s.source + ": field 'sampling_density' needs \"init\": \"blue_noise\" (importance sampling)");
    return pdm::centroidal_particles<D>(domain, pdm::Index(s.n), fields, o);
  }
  std::function<double(const pdm::Vec<D>&)> rho = [](const pdm::Vec<D>&) { return 1.0; };
  if (s.sampling_density)
    rho = [e = *s.sampling_density](const pdm::Vec<D>& x) {
      const double r = finite_value<D>(e, x);
      if (!(r > 0))
        throw user_error(e.name() + " = '" + e.text() + "' is " + format_number(r) + " at " + format_point<D>(x) +
                         ": a sampling density must be positive");
      return r;
    };
  return pdm::sampled_particles<D>(domain, pdm::Index(s.n), rho, fields, o);
}

/// The rest densities ρ̄ of the state equation p = κ(ρ - ρ̄) (4.2), where the
/// scene gives them (a dam break starts compressed: ρ ≠ ρ̄).
template <int D>
void set_rest_densities(const FluidScene& s, pdm::FluidParticles<D>& p) {
  if (!s.rest_density) return;
  for (pdm::Index i = 0; i < p.size(); ++i) {
    p.rest_density[i] = finite_value<D>(*s.rest_density, p.position[i]);
    if (!(p.rest_density[i] > 0))
      throw user_error(s.rest_density->name() + " is " + format_number(p.rest_density[i]) + " at " +
                       format_point<D>(p.position[i]) + ": a density must be positive");
  }
}

/// The initial particles, from the particles file or `n` of them by `init`.
template <int D>
pdm::FluidParticles<D> scene_particles(const FluidScene& s, const pdm::AnyDomain<D>& domain) {
  auto p = initial_particles<D>(s, domain);
  set_rest_densities<D>(s, p);
  return p;
}

/// The names of the boundary parts of `domain`, part k named names[k]
/// (FluidOptions::no_slip numbering): xmin, xmax, ymin, ymax[, zmin, zmax]
/// for a box's faces, then for a polygon domain outer, hole1, hole2, ...
template <int D>
std::vector<std::string> boundary_part_names(const pdm::AnyDomain<D>& domain) {
  std::vector<std::string> names;
  std::visit(
      [&](const auto& d) {
        using Dom = std::decay_t<decltype(d)>;
        if constexpr (!Dom::is_periodic) {
          const std::size_t h = d.halfspaces().size();
          for (std::size_t k = 0; k < h; ++k)
            names.push_back(h == 2 * D ? std::string(1, "xyz"[k / 2]) + (k % 2 ? "max" : "min")
                                       : "face" + std::to_string(k));
          if constexpr (std::is_same_v<Dom, pdm::Polygon2>)
            for (std::size_t r = 0; r < d.rings().size(); ++r)
              names.push_back(r == 0 ? std::string("outer") : "hole" + std::to_string(r));
        }
      },
      domain);
  return names;
}

/// `no_slip` entries to part indices: a part name, a number, "walls" (every
/// part) or "holes" (every hole of a polygon domain).
template <int D>
std::vector<int> no_slip_parts(const FluidScene& s, const pdm::AnyDomain<D>& domain) {
  const auto names = boundary_part_names<D>(domain);
  std::vector<int> parts;
  for (const auto& entry : s.no_slip) {
    const std::size_t before = parts.size();
    for (std::size_t k = 0; k < names.size(); ++k)
      if (entry == names[k] || entry == std::to_string(k) || entry == "walls" ||
          (entry == "holes" && names[k].rfind("hole", 0) == 0))
        parts.push_back(int(k));
    if (parts.size() == before) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw user_error(s.source + ": field 'no_slip': '" + entry + "' is not a boundary part of " + s.domain +
                       (names.empty() ? std::string(" (a torus has no walls)")
                                      : " (parts: " + known + ", or walls, holes, or a part number)"));
    }
  }
  std::sort(parts.begin(), parts.end());
  parts.erase(std::unique(parts.begin(), parts.end()), parts.end());
  return parts;
}

template <int D>
pdm::FluidOptions<D> scene_options(const FluidScene& s, const pdm::AnyDomain<D>& domain) {
  pdm::FluidOptions<D> o;
  for (int k = 0; k < D; ++k) o.gravity[k] = s.gravity[std::size_t(k)];
  o.viscosity = s.viscosity;
  o.diffusivity = s.diffusivity;
  o.buoyancy = s.buoyancy;
  o.surface_tension = s.surface_tension;
  o.stiffness = s.stiffness;
  o.capacity_tolerance = s.capacity_tolerance;
  o.no_slip = no_slip_parts<D>(s, domain);
  return o;
}

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_FLUID_ADAPTER_HPP
