// pdm analyze: spectral and spatial statistics of a 2D point set in [0,1)^2
// (periodogram, radial power spectrum and its peak, Ulichney anisotropy, δ_X,
// the Delaunay valence histogram; with --density, the same statistics inside
// density bands), as text and PNG plots, for comparison with PSA and UTK.
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>

#include "render.hpp"
#include "common.hpp"
#include "sampling_common.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/sampling/point_set_analysis.hpp"
#include "pdm/sampling/regularity.hpp"

namespace pdm_tool {
namespace {

struct Args {
  std::string points, out;
  bool torus = false;
  int max_frequency = 0;
  std::string density;
  int bands = 4;
};

/// Delaunay valences of the points (periodic on the torus; in the square a
/// boundary cell counts only its neighbours inside, and `boundary` marks it).
std::vector<pdm::Index> point_valences(const pdm::PointList<2>& p, bool torus, std::vector<char>& boundary) {
  if (torus) {
    boundary.assign(p.size(), 0);
    return pdm::valences(pdm::PowerDiagram<2>(pdm::PeriodicBox<2>(), p));
  }
  const pdm::PowerDiagram<2> pd(pdm::Box<2>(), p);
  boundary = pdm::meets_boundary(pd);
  return pdm::valences(pd);
}

/// ∫ρ over the unit square (midpoint rule, 1024² cells).
double unit_square_mass(const std::function<double(const pdm::Vec<2>&)>& rho) {
  const int g = 1024;
  double total = 0;
  for (int y = 0; y < g; ++y)
    for (int x = 0; x < g; ++x) total += rho(pdm::Vec<2>((x + 0.5) / g, (y + 0.5) / g));
  return total / (double(g) * g);
}

/// Statistics inside density bands: nearest distances in units of the local
/// hexagonal spacing d_hex √(M / ρ(q_i)) (M = ∫ρ, |Ω| = 1); valence shares
/// of the cells inside the square (a negative valence leaves a cell out).
void write_bands(const Args& a, const pdm::PointList<2>& p, std::span<const pdm::Index> valence) {
  const auto rho = unit_square_density(a.density);
  const double M = unit_square_mass(rho);
  if (!(M > 0)) throw user_error("--density " + a.density + ": the density has no mass on the unit square");
  const auto nn = pdm::nearest_neighbour_distances(p, a.torus);
  const double d_hex = pdm::hexagonal_spacing(p.size());
  std::vector<double> key, normalized;
  std::vector<pdm::Index> val;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = rho(p[i]);
    if (!(r > 0)) continue;  // no local spacing where the density vanishes
    key.push_back(r);
    normalized.push_back(nn[i] / (d_hex * std::sqrt(M / r)));
    val.push_back(valence[i]);
  }
  if (key.size() < std::size_t(a.bands))
    throw user_error("--bands " + std::to_string(a.bands) + ": only " + std::to_string(key.size()) +
                     " points lie where the density is positive");
  const auto bands = pdm::band_statistics(key, val, normalized, a.bands);
  std::ofstream s(a.out + "/bands.txt");
  s << "# density bands of equal count: rho_min rho_max points valence6_share delta_min delta_mean "
       "(distances / local d_hex; valence6_share of the cells not on the square's boundary)\n";
  std::cout << "density bands (" << a.density << ", " << p.size() - key.size() << " points at zero density left out):\n";
  for (const auto& b : bands) {
    s << b.lower << ' ' << b.upper << ' ' << b.count << ' ' << b.valence6_share << ' ' << b.delta_min << ' '
      << b.delta_mean << '\n';
    std::cout << "  rho " << format_number_short(b.lower) << ".." << format_number_short(b.upper) << ": "
              << b.count << " points, valence-6 share " << format_number_short(b.valence6_share)
              << (a.torus ? "" : " (" + std::to_string(b.valence_count) + " off the boundary)") << ", delta_X "
              << format_number_short(b.delta_min) << ", mean NN " << format_number_short(b.delta_mean) << "\n";
  }
  if (!s) throw user_error("cannot write " + a.out + "/bands.txt");
}

void run(const Args& a) {
  const SiteTable table = read_sites(a.points, 2);
  if (table.weighted) throw user_error(a.points + ": expected `x y` per line, found a third column");
  const auto p = table.points<2>();
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((p[i].array() < 0).any() || (p[i].array() >= 1).any())
      throw user_error(table.where(i) + ": point outside the unit square [0,1)^2");
  std::filesystem::create_directories(a.out);
  const auto nn = pdm::nearest_neighbour_stats(p, a.torus);
  std::vector<char> boundary;
  const auto valence = point_valences(p, a.torus, boundary);
  std::map<pdm::Index, pdm::Index> histogram;
  for (pdm::Index v : valence) ++histogram[v];
  const double six = pdm::share_of(valence, 6);
  // In the square: the share among the cells off its boundary as well.
  std::vector<pdm::Index> inside_valence(valence);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (boundary[i]) inside_valence[i] = -1;
  std::ofstream stats(a.out + "/stats.txt");
  stats.precision(17);
  stats << "n " << p.size() << "\nperiodic " << (a.torus ? 1 : 0) << "\nd_hex " << nn.d_hex << "\nd_min "
        << nn.min_distance << "\nd_mean " << nn.mean_distance << "\ndelta_min " << nn.delta_min << "\ndelta_mean "
        << nn.delta_mean << "\nvalence6_share " << six << "\n";
  std::cout << "n " << p.size() << "  delta_X " << format_number_short(nn.delta_min) << "  mean NN/d_hex "
            << format_number_short(nn.delta_mean) << "  valence-6 share " << format_number_short(six);
  if (!a.torus) {
    const auto inside = pdm::Index(std::count(boundary.begin(), boundary.end(), 0));
    const auto six_inside = std::count(inside_valence.begin(), inside_valence.end(), 6);
    const double share = inside ? double(six_inside) / double(inside) : 0;
    stats << "interior_cells " << inside << "\nvalence6_share_interior " << share << "\n";
    std::cout << " (" << format_number_short(share) << " of the " << inside << " cells off the boundary)";
  }
  std::cout << "\nvalences";
  for (const auto& [v, count] : histogram) {
    stats << "valence_" << v << ' ' << count << '\n';
    std::cout << "  " << v << ": " << count;
  }
  std::cout << "\n";
  if (!a.density.empty()) write_bands(a, p, inside_valence);
  if (!stats) throw user_error("cannot write " + a.out + "/stats.txt");
  if (!a.torus) return;  // spectra are for periodic sets
  const int K = a.max_frequency > 0 ? a.max_frequency
                                    : std::min(256, int(std::ceil(4 * std::sqrt(double(p.size())))));
  const auto P = pdm::periodogram(p, K);
  const auto r = pdm::radial_spectrum(P);
  const auto peak = pdm::spectrum_peak(P, r);
  stats << "peak_frequency " << peak.frequency << "\npeak_power " << peak.power << "\nlow_frequency_power "
        << peak.low_frequency_power << '\n';
  if (!stats) throw user_error("cannot write " + a.out + "/stats.txt");
  std::cout << "radial peak " << format_number_short(peak.power) << " at |k| " << peak.frequency
            << "  low-frequency power (|k| < " << format_number_short(peak.frequency / 2) << ") "
            << format_number_short(peak.low_frequency_power) << "\n";
  {
    std::ofstream s(a.out + "/radial_spectrum.txt");
    s.precision(10);
    s << "# frequency |k|, frequency / sqrt(N), mean power, anisotropy (dB), frequencies in annulus\n";
    for (std::size_t k = 0; k < r.frequency.size(); ++k)
      s << r.frequency[k] << ' ' << r.frequency[k] / std::sqrt(double(p.size())) << ' ' << r.power[k] << ' '
        << r.anisotropy_db[k] << ' ' << r.count[k] << '\n';
    std::ofstream g(a.out + "/periodogram.txt");
    g.precision(10);
    g << "# kx ky P(k), k in [-" << K << ", " << K << "]^2\n";
    for (int ky = -K; ky <= K; ++ky)
      for (int kx = -K; kx <= K; ++kx) g << kx << ' ' << ky << ' ' << P.at(kx, ky) << '\n';
    if (!s || !g) throw user_error("cannot write the spectra into " + a.out);
  }
  // Pictures: the periodogram as an image (P clamped to [0, 4]), the radial
  // spectrum and the anisotropy.
  const int side = 2 * K + 1;
  render_to_file(a.out + "/periodogram.png", false, side, side, std::max(1.0, 512.0 / side), [&](cairo_t* cr) {
    for (int ky = -K; ky <= K; ++ky)
      for (int kx = -K; kx <= K; ++kx) {
        const double v = (kx == 0 && ky == 0) ? 1 : std::min(1.0, P.at(kx, ky) / 4);
        cairo_set_source_rgb(cr, v, v, v);
        cairo_rectangle(cr, kx + K, K - ky, 1, 1);
        cairo_fill(cr);
      }
  });
  double pmax = 2;
  for (double v : r.power) pmax = std::max(pmax, std::min(v, 10.0));
  render_to_file(a.out + "/radial_spectrum.png", false, 640, 400, 1, [&](cairo_t* cr) {
    paint_plot(cr, r.frequency, r.power, "radial power spectrum", "frequency |k|", 0, pmax);
  });
  render_to_file(a.out + "/anisotropy.png", false, 640, 400, 1, [&](cairo_t* cr) {
    paint_plot(cr, r.frequency, r.anisotropy_db, "anisotropy (dB)", "frequency |k|", -10, 10);
  });
}

const Command reg{"analyze", [](CLI::App& app) {
  auto* sub = app.add_subcommand("analyze", "spectral and spatial statistics of a 2D point set in [0,1)^2");
  auto a = std::make_shared<Args>();
  sub->add_option("POINTS", a->points, "points, one `x y` per line (or - for stdin)")->required();
  sub->add_flag("--torus", a->torus, "periodic set on the unit torus: periodic distances and spectra");
  sub->add_option("--max-frequency", a->max_frequency, "periodogram over k in [-K, K]^2 (default 4 sqrt(N), at most 256)");
  sub->add_option("--density", a->density,
                  "statistics inside density bands for a set sampled from this density (as in `pdm bluenoise "
                  "--density`: ramp[:P], gaussian[:S] or an image, dark is dense, on the unit square)");
  sub->add_option("--bands", a->bands, "number of density bands of equal point count")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--out", a->out, "output folder: stats.txt, radial_spectrum.txt, periodogram.txt, bands.txt (with --density) and PNG plots")
      ->required();
  sub->callback([a] { run(*a); });
}};

}  // namespace
}  // namespace pdm_tool
