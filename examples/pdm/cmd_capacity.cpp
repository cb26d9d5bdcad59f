// pdm capacity: the weights that give every cell its target capacity (2.22).
#include <iostream>
#include <memory>

#include "common.hpp"
#include "density_option.hpp"
#include "pdm/density/image.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/capacity.hpp"

namespace pdm_tool {
namespace {

struct CapacityArgs {
  int dim = 0;
  int threads = 0;
  std::string domain, input, output, targets = "equal";
  DensityArgs density;
  double tol = 1e-10;
  int max_iter = 60;
  bool zero = false;
};

template <int D, class Rho>
void solve_and_write(const CapacityArgs& a, const SiteTable& table, const pdm::AnyDomain<D>& domain,
                     const Rho& rho) {
  const auto sites = table.points<D>();
  auto pd = with_site_lines(table, [&] { return pdm::PowerDiagram<D>(domain, sites, table.weights); });
  std::vector<double> targets;
  if (a.targets == "equal") {
    const double total = pdm::measure(pd, rho, pdm::MeasureParts::mass).total_mass();
    targets.assign(pd.size(), total / double(pd.size()));
  } else {
    targets = read_targets(a.targets, pd.size());
  }
  pdm::CapacityOptions opt;
  opt.tolerance = a.tol;
  opt.max_iterations = a.max_iter;
  opt.start_from_zero = a.zero;
  opt.throw_on_failure = false;
  const auto r = with_site_lines(table, [&] { return pdm::solve_capacities(pd, std::span<const double>(targets), rho, opt); });
  std::cerr << "capacity: " << r.iterations << " Newton iterations, max relative error "
            << format_number_short(r.max_relative_error) << " (" << r.message << "), "
            << format_number_short(r.seconds_total) << " s\n";
  if (!r.converged) throw user_error("capacity solve failed: " + r.message);
  write_sites_weights_volumes(a.output, pd, pdm::measure(pd, rho, pdm::MeasureParts::mass));
}

template <int D>
void run(const CapacityArgs& a, const SiteTable& table) {
  with_domain_and_density<D>(a.density, a.domain,
                             [&](const auto& domain, const auto& rho) { solve_and_write<D>(a, table, domain, rho); });
}

void setup(CLI::App& app) {
  auto a = std::make_shared<CapacityArgs>();
  auto* sub = app.add_subcommand("capacity", "weights giving every power cell its target capacity (Newton, 2.22)");
  sub->footer(
      "INPUT: one site per line, `x_1 ... x_D [w]` (w = starting weight, default 0); `-` reads stdin.\n"
      "TARGETS: `equal` (|Omega|^rho / n each) or a file with one positive capacity per line, in input\n"
      "order, summing to |Omega|^rho (the measure of the domain under the density; relative tolerance 1e-8).\n"
      "OUTPUT (default stdout): one line per site, in input order: `x_1 ... x_D w volume`, volume = the\n"
      "cell's capacity V_i^rho. stderr: Newton iterations and the final max relative capacity error.\n"
      "An image density lives on [0,width]x[0,height] (pixel (0,0) top-left, y up), which is also the\n"
      "default domain; --fit-image stretches it onto --domain instead.");
  add_dim_option(*sub, a->dim);
  sub->add_option("--domain", a->domain, std::string(domain_help) + " (default: the image rectangle)");
  add_threads_option(*sub, a->threads);
  add_density_options(*sub, a->density);
  sub->add_option("--targets", a->targets, "equal, or a file of capacities")->capture_default_str();
  sub->add_option("--tol", a->tol, "stop at this max relative capacity error")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--max-iter", a->max_iter, "maximum Newton iterations")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_flag("--from-zero", a->zero, "start from zero weights (default: the input weights)");
  sub->add_option("INPUT", a->input, "sites file, or - for stdin")->required();
  sub->add_option("-o,--output", a->output, "output file (default: stdout)");
  sub->callback([a] {
    const auto limit = limit_threads(a->threads);
    if (!a->domain.empty()) parse_domain_spec(a->domain);
    const auto table = read_sites(a->input, a->dim);
    dispatch_dimension(a->dim, [&]<int D>() { run<D>(*a, table); });
  });
}

const Command reg{"capacity", setup};

}  // namespace
}  // namespace pdm_tool
