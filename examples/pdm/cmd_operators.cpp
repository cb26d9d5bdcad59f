// pdm operators: the discrete operators of a power diagram (2.8-2.17) as
// MatrixMarket files.
#include <unsupported/Eigen/SparseExtra>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "common.hpp"
#include "pdm/operators/operators.hpp"
#include "pdm/power/power_diagram.hpp"

namespace pdm_tool {
namespace {

struct OperatorsArgs {
  int dim = 0;
  int threads = 0;
  std::string domain, input, out;
  bool dirichlet = false;
};

void save(const Eigen::SparseMatrix<double>& m, const std::filesystem::path& path) {
  if (!Eigen::saveMarket(m, path.string())) throw user_error("cannot write " + path.string());
}

template <int D>
void run(const OperatorsArgs& a, const SiteTable& table) {
  const auto domain = make_domain<D>(parse_domain_spec(a.domain));
  const auto sites = table.points<D>();
  const auto pd = with_site_lines(table, [&] { return pdm::PowerDiagram<D>(domain, sites, table.weights); });
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw user_error("cannot create directory " + a.out + ": " + ec.message());
  const std::filesystem::path dir(a.out);
  pdm::OperatorOptions opt;
  std::vector<char> mask;
  if (a.dirichlet) {
    mask = pdm::boundary_mask(pd);
    opt.dirichlet = mask;
  }
  save(pdm::divergence(pd, opt), dir / "D.mtx");
  save(pdm::gradient(pd, opt), dir / "G.mtx");
  save(pdm::laplacian(pd, opt), dir / "L.mtx");
  OutputFile vol((dir / "volumes.txt").string());
  RowWriter row(vol.stream());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    row << pd.volume(i);
    row.end_row();
  }
  vol.close();
  std::cerr << "operators: " << pd.size() << " cells, " << pd.facets().size() << " facets -> " << a.out
            << "/{D,G,L}.mtx, volumes.txt\n";
}

void setup(CLI::App& app) {
  auto a = std::make_shared<OperatorsArgs>();
  auto* sub = app.add_subcommand("operators", "divergence, gradient and Laplacian of a power diagram (MatrixMarket)");
  sub->footer(
      "Writes into DIR:\n"
      "  D.mtx        divergence D = grad_q V (2.8), n x nD; column i*D + k is component k of site i\n"
      "  G.mtx        gradient G = -diag(V)^-1 D^T (2.15), nD x n\n"
      "  L.mtx        staggered Laplacian Delta, Delta_ij = -A_ij / l_ij (2.17), n x n\n"
      "  volumes.txt  V_i, one per line\n"
      "Neumann boundaries; --dirichlet prescribes zero values on the cells touching the boundary\n"
      "(masked columns vanish; the Laplacian gets identity rows there). Rows and columns follow the\n"
      "input order (MatrixMarket indices start at 1).");
  add_dim_option(*sub, a->dim);
  add_domain_option(*sub, a->domain);
  add_threads_option(*sub, a->threads);
  sub->add_flag("--dirichlet", a->dirichlet, "zero Dirichlet conditions on the boundary cells (Prop. 2.4.4)");
  sub->add_option("INPUT", a->input, "sites file, or - for stdin")->required();
  sub->add_option("--out", a->out, "output directory")->required();
  sub->callback([a] {
    const auto limit = limit_threads(a->threads);
    parse_domain_spec(a->domain);
    const auto table = read_sites(a->input, a->dim);
    dispatch_dimension(a->dim, [&]<int D>() { run<D>(*a, table); });
  });
}

const Command reg{"operators", setup};

}  // namespace
}  // namespace pdm_tool
