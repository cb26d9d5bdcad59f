// pdm cpd: centroidal power diagrams (2.23-2.25), optionally capacity-constrained
// (Algorithm 1, lines 3-18).
#include <iostream>
#include <memory>

#include "common.hpp"
#include "density_option.hpp"
#include "pdm/density/image.hpp"
#include "pdm/power/power_diagram.hpp"
#include "pdm/solvers/centroidal.hpp"

namespace pdm_tool {
namespace {

struct CpdArgs {
  int dim = 0;
  int threads = 0;
  std::string domain, input, output, method = "lloyd", capacity = "none";
  DensityArgs density;
  double tol = 0.1, capacity_tol = 1e-10;
  int max_iter = 200;
};

template <int D, class Rho>
void optimise_and_write(const CpdArgs& a, const SiteTable& table, const pdm::AnyDomain<D>& domain, const Rho& rho) {
  const auto sites = table.points<D>();
  auto pd = with_site_lines(table, [&] { return pdm::PowerDiagram<D>(domain, sites, table.weights); });
  pdm::CentroidalOptions opt;
  if (a.method == "lloyd")
    opt.method = pdm::CentroidalMethod::lloyd;
  else if (a.method == "gd")
    opt.method = pdm::CentroidalMethod::gradient_descent;
  else if (a.method == "newton")
    opt.method = pdm::CentroidalMethod::newton;
  else
    opt.method = pdm::CentroidalMethod::schedule;
  opt.enforce_capacities = a.capacity == "equal";
  opt.gradient_tolerance = a.tol;
  opt.max_iterations = a.max_iter;
  opt.capacity.tolerance = a.capacity_tol;
  const auto r = with_site_lines(table, [&] { return pdm::centroidal(pd, rho, opt); });
  std::cerr << "cpd (" << a.method << (opt.enforce_capacities ? ", equal capacities" : "") << "): " << r.iterations
            << " steps, normalised gradient " << format_number_short(r.gradient_history.back()) << ", F "
            << format_number(r.energy_history.back());
  if (opt.enforce_capacities) std::cerr << ", " << r.capacity.iterations << " capacity Newton iterations";
  std::cerr << " (" << r.message << "), " << format_number_short(r.seconds_total) << " s\n";
  if (!r.converged) throw user_error("cpd did not converge: " + r.message);
  write_sites_weights_volumes(a.output, pd, pdm::measure(pd, rho, pdm::MeasureParts::mass));
}

template <int D>
void run(const CpdArgs& a, const SiteTable& table) {
  with_domain_and_density<D>(a.density, a.domain,
                             [&](const auto& domain, const auto& rho) { optimise_and_write<D>(a, table, domain, rho); });
}

void setup(CLI::App& app) {
  auto a = std::make_shared<CpdArgs>();
  auto* sub = app.add_subcommand("cpd", "centroidal power diagram: sites at their cell centroids (2.23-2.25)");
  sub->footer(
      "Methods: lloyd (q_i <- b_i), gd (gradient descent with Armijo line search), newton (closed-form\n"
      "Hessian 2.25 with Armijo damping), schedule (Algorithm 1: Lloyd until the normalised gradient is 0.2,\n"
      "then gd). --capacity equal alternates every step with a capacity solve (equal capacities).\n"
      "Stops when |grad_q F| <= TOL * sqrt(n) * m * h (m = mean capacity, h = (|Omega|/n)^(1/D); 2D, uniform:\n"
      "Algorithm 1's 0.1 sqrt(n m^3) for TOL = 0.1).\n"
      "INPUT: `x_1 ... x_D [w]` per line (weights are kept fixed unless --capacity equal).\n"
      "OUTPUT: one line per site, in input order: `x_1 ... x_D w volume` (volume = capacity V_i^rho).\n"
      "stderr: steps and final normalised gradient.");
  add_dim_option(*sub, a->dim);
  sub->add_option("--domain", a->domain, std::string(domain_help) + " (default: the image rectangle)");
  add_threads_option(*sub, a->threads);
  add_density_options(*sub, a->density);
  sub->add_option("--method", a->method, "lloyd | gd | newton | schedule")
      ->capture_default_str()
      ->check(CLI::IsMember({"lloyd", "gd", "newton", "schedule"}));
  sub->add_option("--capacity", a->capacity, "equal | none")->capture_default_str()->check(CLI::IsMember({"equal", "none"}));
  sub->add_option("--tol", a->tol, "normalised gradient tolerance")->capture_default_str()->check(CLI::PositiveNumber);
  sub->add_option("--capacity-tol", a->capacity_tol, "max relative capacity error of each capacity solve")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-iter", a->max_iter, "maximum position steps")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("INPUT", a->input, "sites file, or - for stdin")->required();
  sub->add_option("-o,--output", a->output, "output file (default: stdout)");
  sub->callback([a] {
    const auto limit = limit_threads(a->threads);
    if (!a->domain.empty()) parse_domain_spec(a->domain);
    const auto table = read_sites(a->input, a->dim);
    dispatch_dimension(a->dim, [&]<int D>() { run<D>(*a, table); });
  });
}

const Command reg{"cpd", setup};

}  // namespace
}  // namespace pdm_tool
