// pdm analyze: spectral and spatial statistics of a 2D point set in [0,1)^2
// (periodogram, radial power spectrum, Ulichney anisotropy, δ_X), as text
// and PNG plots, for comparison with PSA and UTK.
#include <filesystem>
#include <fstream>

#include "render.hpp"
#include "common.hpp"
#include "pdm/sampling/point_set_analysis.hpp"

namespace pdm_tool {
namespace {

struct Args {
  std::string points, out;
  bool torus = false;
  int max_frequency = 0;
};

void run(const Args& a) {
  const SiteTable table = read_sites(a.points, 2);
  if (table.weighted) throw user_error(a.points + ": expected `x y` per line, found a third column");
  const auto p = table.points<2>();
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((p[i].array() < 0).any() || (p[i].array() >= 1).any())
      throw user_error(table.where(i) + ": point outside the unit square [0,1)^2");
  std::filesystem::create_directories(a.out);
  const auto nn = pdm::nearest_neighbour_stats(p, a.torus);
  {
    std::ofstream s(a.out + "/stats.txt");
    s.precision(17);
    s << "n " << p.size() << "\nperiodic " << (a.torus ? 1 : 0) << "\nd_hex " << nn.d_hex << "\nd_min "
      << nn.min_distance << "\nd_mean " << nn.mean_distance << "\ndelta_min " << nn.delta_min << "\ndelta_mean "
      << nn.delta_mean << "\n";
    if (!s) throw user_error("cannot write " + a.out + "/stats.txt");
  }
  std::cout << "n " << p.size() << "  delta_X " << format_number_short(nn.delta_min) << "  mean NN/d_hex "
            << format_number_short(nn.delta_mean) << "\n";
  if (!a.torus) return;  // spectra are for periodic sets
  const int K = a.max_frequency > 0 ? a.max_frequency
                                    : std::min(256, int(std::ceil(4 * std::sqrt(double(p.size())))));
  const auto P = pdm::periodogram(p, K);
  const auto r = pdm::radial_spectrum(P);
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
  sub->add_option("--out", a->out, "output folder: stats.txt, radial_spectrum.txt, periodogram.txt and PNG plots")
      ->required();
  sub->callback([a] { run(*a); });
}};

}  // namespace
}  // namespace pdm_tool
