// pdm cells: volumes, centroids and neighbour counts of a clipped power diagram.
#include <memory>
#include <optional>
#include <span>

#include "common.hpp"
#include "pdm/power/clipped_power_diagram.hpp"
#include "pdm/power/power_diagram.hpp"

namespace pdm_tool {
namespace {

struct CellsOptions {
  int dim = 0;
  int threads = 0;
  std::string domain, input, output, facets, construction = "cgal";
};

/// One line per site: index, volume, centroid, neighbour count.
template <class Diagram>
void write_cells(const std::string& path, const Diagram& pd) {
  OutputFile out(path);
  RowWriter row(out.stream());
  for (pdm::Index i = 0; i < pd.size(); ++i) {
    row << i << pd.volume(i) << pd.centroid(i) << pd.neighbour_count(i);
    row.end_row();
  }
  out.close();
}

/// The cells (and facets) of the 3D clipping construction: the facets are
/// written batch by batch as the cells are built, never held together.
void run_cells_clipped(const CellsOptions& opt) {
  const auto spec = parse_domain_spec(opt.domain);
  const auto domain = make_domain<3>(spec);
  const auto table = read_sites(opt.input, 3);
  auto pd = with_site_lines(table, [&] {
    const auto sites = table.points<3>();  // copied into the diagram, freed here
    return pdm::ClippedPowerDiagram<3>(domain, std::span<const pdm::Vec<3>>(sites), std::span<const double>(table.weights),
                                       pdm::ClippedPowerDiagram<3>::Deferred{});
  });
  std::optional<OutputFile> fout;
  std::optional<RowWriter> frow;
  if (!opt.facets.empty()) {
    fout.emplace(opt.facets);
    frow.emplace(fout->stream());
  }
  with_site_lines(table, [&] {  // coinciding sites are found here
    pd.update_streaming_facets([&](std::span<const pdm::Facet<3>> facets) {
      if (!frow) return;
      for (const auto& f : facets) {
        *frow << f.i << f.j << f.area << f.centroid;
        frow->end_row();
      }
    });
  });
  if (fout) fout->close();
  write_cells(opt.output, pd);
}

template <int D>
void run_cells(const CellsOptions& opt) {
  const auto domain = make_domain<D>(parse_domain_spec(opt.domain));  // domain errors first
  const auto table = read_sites(opt.input, D);
  const auto sites = table.points<D>();
  const auto pd = with_site_lines(table, [&] { return pdm::PowerDiagram<D>(domain, sites, table.weights); });
  write_cells(opt.output, pd);

  if (!opt.facets.empty()) {
    OutputFile fout(opt.facets);
    RowWriter frow(fout.stream());
    for (const auto& f : pd.facets()) {
      frow << f.i << f.j << f.area << f.centroid;
      frow.end_row();
    }
    fout.close();
  }
}

void setup(CLI::App& app) {
  auto opt = std::make_shared<CellsOptions>();
  auto* sub = app.add_subcommand("cells", "volume, centroid and neighbour count of every cell of a power diagram");
  sub->footer(
      "INPUT: one site per line, `x_1 ... x_D [w]` (w = weight, default 0; every line the same columns);\n"
      "blank lines and lines starting with # are skipped; `-` reads stdin.\n"
      "OUTPUT (default stdout): one line per site, in input order:\n"
      "  index volume c_1 ... c_D neighbours\n"
      "index from 0; c = centroid of the cell clipped to the domain (`nan` for a hidden site, whose cell\n"
      "is empty); neighbours = number of sites sharing a facet of positive measure.\n"
      "FACETS_OUT: one line per dual facet, `i j A_ij b_1 ... b_D` with i < j (A_ij = facet measure,\n"
      "b = facet centroid). On a torus a pair may appear once per periodic image it meets through (and a\n"
      "site may neighbour its own image, i = j); b is then given in the frame of site i.\n"
      "With --construction clipping (3D) the cells are built one by one and the facets written as they\n"
      "come (grouped by the grid order of their owners), which holds about 200 bytes a site.\n"
      "Numbers have 17 significant digits. Errors name the input line and exit non-zero.");
  add_dim_option(*sub, opt->dim)->type_name("D");
  add_domain_option(*sub, opt->domain)->type_name("SPEC");
  add_threads_option(*sub, opt->threads)->type_name("N");
  sub->add_option("--construction", opt->construction,
                  "cgal (regular triangulation, default) or clipping (3D: cell by cell, facets streamed)")
      ->check(CLI::IsMember({"cgal", "clipping"}))
      ->type_name("KIND");
  sub->add_option("--facets", opt->facets, "also write the facets to FACETS_OUT")->type_name("FACETS_OUT");
  sub->add_option("INPUT", opt->input, "sites file, or - for stdin")->required()->type_name("INPUT");
  sub->add_option("-o,--output", opt->output, "output file (default: stdout)")->type_name("OUTPUT");
  sub->callback([opt] {
    const auto limit = limit_threads(opt->threads);
    if (opt->construction == "clipping") {
      if (opt->dim != 3) throw pdm::invalid_input("pdm cells: --construction clipping is for --dim 3");
      run_cells_clipped(*opt);
      return;
    }
    dispatch_dimension(opt->dim, [&]<int D>() { run_cells<D>(*opt); });
  });
}

const Command reg{"cells", setup};

}  // namespace
}  // namespace pdm_tool
