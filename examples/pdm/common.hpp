#ifndef PDM_EXAMPLES_PDM_COMMON_HPP
#define PDM_EXAMPLES_PDM_COMMON_HPP
// Helpers shared by the subcommands of the `pdm` tool:
//   --dim D          dispatch_dimension(D, []<int D>() { ... }) for D in 2..5
//   --domain SPEC    parse_domain_spec + make_domain<D>: box:..., torus:L, polygon:FILE
//   --threads N      add_threads_option + limit_threads (also a global option)
//   INPUT            read_sites: `x_1 .. x_D [w]` per line, errors name the line
//   library errors   with_site_lines: "site 7" in a pdm::invalid_input becomes
//                    "FILE line 9: ..." (the input line of site 7)
//   numbers          format_number: 17 significant digits, `nan` for NaN
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <ostream>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "commands.hpp"
#include "pdm/core/errors.hpp"
#include "pdm/core/types.hpp"
#include "pdm/domain/any_domain.hpp"
#include "pdm/instances.hpp"  // PowerDiagram<2..5> and the solvers are compiled once

#if __has_include("pdm/domain/polygon2.hpp")
#include "pdm/domain/polygon2.hpp"
#define PDM_TOOL_HAS_POLYGON2 1
#else
#define PDM_TOOL_HAS_POLYGON2 0
#endif

namespace pdm_tool {

// ------------------------------------------------------------------ numbers
/// 17 significant digits (round-trips a double), `nan`, `inf`, `-inf`.
std::string format_number(double x);
/// 6 significant digits, for messages and summaries.
std::string format_number_short(double x);

// ---------------------------------------------------------------- dimension
inline constexpr int min_dimension = 2, max_dimension = 5;

/// Adds `--dim D` (required) accepting 2..5.
CLI::Option* add_dim_option(CLI::App& sub, int& dim);

/// Calls f.template operator()<D>() for the run-time dimension `dim`, e.g.
/// `dispatch_dimension(dim, [&]<int D>() { pdm::PowerDiagram<D> pd(...); });`
template <class F>
decltype(auto) dispatch_dimension(int dim, F&& f) {
  switch (dim) {
    case 2: return std::forward<F>(f).template operator()<2>();
    case 3: return std::forward<F>(f).template operator()<3>();
    case 4: return std::forward<F>(f).template operator()<4>();
    case 5: return std::forward<F>(f).template operator()<5>();
    default:
      throw user_error("--dim " + std::to_string(dim) + ": supported dimensions are 2, 3, 4 and 5");
  }
}

// ------------------------------------------------------------------ threads
/// Adds `--threads N` to a subcommand, so that `pdm SUB --threads N ...` works
/// as well as the global `pdm --threads N SUB ...`.
CLI::Option* add_threads_option(CLI::App& sub, int& threads);
/// Caps TBB's parallelism at `threads` while the result lives (0: no cap).
std::unique_ptr<tbb::global_control> limit_threads(int threads);

// ------------------------------------------------------------------- domain
/// A parsed `--domain` argument, before the dimension is applied.
struct DomainSpec {
  enum class Kind { box, torus, polygon } kind = Kind::box;
  std::string text;            ///< the argument as given, for messages
  std::vector<double> numbers;  ///< box: x0,x1,y0,y1,...; torus: L (or L_1..L_D)
  std::string path;            ///< polygon: the rings file
};

/// Help text for `--domain`, shared by the subcommands.
extern const char* const domain_help;

/// Adds `--domain SPEC` (required unless `default_spec` is given).
CLI::Option* add_domain_option(CLI::App& sub, std::string& spec, const std::string& default_spec = "");

/// Syntax only: `box:x0,x1,y0,y1[,...]`, `torus:L[,L2,...]` or `polygon:FILE`.
DomainSpec parse_domain_spec(const std::string& text);

/// polygon:FILE (2D): rings file, outer ring first, then holes, one `x y` per
/// line, rings separated by blank lines (pdm::Polygon2::read).
pdm::AnyDomain<2> make_polygon_domain(const DomainSpec& spec);

/// The domain of dimension D described by `spec`: box needs 2D numbers
/// (lower < upper per axis), torus one period L (or D), polygon only D = 2.
template <int D>
pdm::AnyDomain<D> make_domain(const DomainSpec& spec) {
  const auto& v = spec.numbers;
  switch (spec.kind) {
    case DomainSpec::Kind::box: {
      if (v.size() != 2 * std::size_t(D))
        throw user_error("--domain " + spec.text + ": a box in dimension " + std::to_string(D) + " needs " +
                         std::to_string(2 * D) + " numbers x0,x1,y0,y1,..., got " + std::to_string(v.size()));
      pdm::Vec<D> lo, hi;
      for (int k = 0; k < D; ++k) {
        lo[k] = v[2 * k];
        hi[k] = v[2 * k + 1];
        if (!(lo[k] < hi[k]))
          throw user_error("--domain " + spec.text + ": axis " + std::to_string(k) + " has lower bound " +
                           format_number_short(lo[k]) + " not below upper bound " + format_number_short(hi[k]));
      }
      return pdm::Box<D>(lo, hi);
    }
    case DomainSpec::Kind::torus: {
      if (v.size() != 1 && v.size() != std::size_t(D))
        throw user_error("--domain " + spec.text + ": a torus needs one period L (or " + std::to_string(D) +
                         " periods), got " + std::to_string(v.size()) + " numbers");
      pdm::Vec<D> period;
      for (int k = 0; k < D; ++k) {
        period[k] = v.size() == 1 ? v[0] : v[k];
        if (!(period[k] > 0))
          throw user_error("--domain " + spec.text + ": periods must be positive, got " + format_number_short(period[k]));
      }
      return pdm::PeriodicBox<D>(pdm::Vec<D>::Zero(), period);
    }
    case DomainSpec::Kind::polygon:
      if constexpr (D == 2) {
        return make_polygon_domain(spec);
      } else {
        throw user_error("--domain " + spec.text + ": polygon domains exist only in dimension 2 (got --dim " +
                         std::to_string(D) + ")");
      }
  }
  throw user_error("--domain " + spec.text + ": unknown kind");
}

template <int D>
double domain_volume(const pdm::AnyDomain<D>& d) {
  return std::visit([](const auto& x) { return double(x.volume()); }, d);
}

// -------------------------------------------------------------------- sites
/// Sites read from a text file: one site per line, `x_1 .. x_D [w]`; blank
/// lines and lines starting with `#` are skipped; every site line has the
/// same number of columns (D, or D + 1 with weights).
struct SiteTable {
  std::string source;            ///< file name, or "<stdin>" for `-`
  int dim = 0;
  bool weighted = false;
  std::vector<double> coords;    ///< size() * dim values
  std::vector<double> weights;   ///< size() values (0 when not weighted)
  std::vector<long> lines;       ///< 1-based input line of each site
  std::size_t size() const { return lines.size(); }

  template <int D>
  pdm::PointList<D> points() const {
    pdm::PointList<D> p(size());
    for (std::size_t i = 0; i < size(); ++i)
      for (int k = 0; k < D; ++k) p[i][k] = coords[i * D + k];
    return p;
  }
  /// "FILE line L" for site i.
  std::string where(std::size_t i) const;
};

/// Reads `path` (or stdin for "-"). Throws user_error "FILE line L: problem"
/// for an unreadable file, a token that is not a number, NaN/inf, a wrong
/// column count or an input without sites.
SiteTable read_sites(const std::string& path, int dim);

/// Rewrites a pdm::invalid_input that names site indices ("site 7", "sites 3
/// and 8") as a user_error naming the input lines.
[[noreturn]] void rethrow_with_lines(const pdm::invalid_input& e, const SiteTable& table);

/// Runs f(); a pdm::invalid_input it throws is rethrown by rethrow_with_lines.
template <class F>
decltype(auto) with_site_lines(const SiteTable& table, F&& f) {
  try {
    return std::forward<F>(f)();
  } catch (const pdm::invalid_input& e) {
    rethrow_with_lines(e, table);
  }
}

/// Output stream for `-o FILE` (or stdout when the path is empty or "-").
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  std::ostream& stream() { return *out_; }
  /// Flushes and throws user_error if anything failed to write.
  void close();

 private:
  std::string path_;
  std::unique_ptr<std::ostream> file_;
  std::ostream* out_;
};

/// Writes numbers separated by single spaces, 17 significant digits.
class RowWriter {
 public:
  explicit RowWriter(std::ostream& out) : out_(out) {}
  RowWriter& operator<<(double x);
  RowWriter& operator<<(long long x);
  RowWriter& operator<<(long x) { return *this << static_cast<long long>(x); }
  RowWriter& operator<<(int x) { return *this << static_cast<long long>(x); }
  template <int D>
  RowWriter& operator<<(const pdm::Vec<D>& v) {
    for (int k = 0; k < D; ++k) *this << v[k];
    return *this;
  }
  void end_row();

 private:
  std::ostream& out_;
  bool first_ = true;
};

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_COMMON_HPP
