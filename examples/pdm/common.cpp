#include "common.hpp"

#include "pdm/io/text.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

namespace pdm_tool {

// ------------------------------------------------------------------ numbers
std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  return std::string(buf, r.ptr);
}

std::string format_number_short(double x) {
  if (std::isnan(x)) return "nan";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}

// ---------------------------------------------------------------- dimension
CLI::Option* add_dim_option(CLI::App& sub, int& dim) {
  return sub.add_option("--dim", dim, "dimension D of the sites (2, 3, 4 or 5)")
      ->required()
      ->check(CLI::Range(min_dimension, max_dimension));
}

// ------------------------------------------------------------------ threads
CLI::Option* add_threads_option(CLI::App& sub, int& threads) {
  return sub.add_option("--threads", threads, "number of threads (default: all cores); results do not depend on it")
      ->check(CLI::NonNegativeNumber);
}

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
}

// ------------------------------------------------------------------- domain
const char* const domain_help =
    "box:x0,x1,y0,y1[,z0,z1,...] (axis-aligned box, 2D numbers) | "
    "torus:L (flat torus [0,L)^D; torus:L1,...,LD for unequal periods) | "
    "polygon:FILE (2D only: rings file, outer ring first then holes, one `x y` per line, "
    "rings separated by blank lines)";

CLI::Option* add_domain_option(CLI::App& sub, std::string& spec, const std::string& default_spec) {
  auto* opt = sub.add_option("--domain", spec, domain_help);
  if (default_spec.empty()) {
    opt->required();
  } else {
    spec = default_spec;
    opt->capture_default_str();
  }
  return opt;
}

namespace {

using pdm::io::parse_double;
using pdm::io::split_whitespace;

std::string column_names(int dim, bool weight) {
  std::string s;
  if (dim <= 3) {
    const char* names[] = {"x", "y", "z"};
    for (int k = 0; k < dim; ++k) s += std::string(k ? " " : "") + names[k];
  } else {
    s = "x1 ... x" + std::to_string(dim);
  }
  return weight ? s + " w" : s;
}

}  // namespace

DomainSpec parse_domain_spec(const std::string& text) {
  DomainSpec spec;
  spec.text = text;
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw user_error("--domain " + text + ": expected box:x0,x1,y0,y1[,...], torus:L or polygon:FILE");
  const std::string kind = text.substr(0, colon), rest = text.substr(colon + 1);
  if (kind == "polygon") {
    if (rest.empty()) throw user_error("--domain " + text + ": polygon: needs a file name");
    spec.kind = DomainSpec::Kind::polygon;
    spec.path = rest;
    return spec;
  }
  if (kind == "box")
    spec.kind = DomainSpec::Kind::box;
  else if (kind == "torus")
    spec.kind = DomainSpec::Kind::torus;
  else
    throw user_error("--domain " + text + ": unknown domain kind '" + kind + "' (expected box, torus or polygon)");
  std::size_t start = 0;
  for (int item = 1;; ++item) {
    const auto comma = rest.find(',', start);
    const std::string tok = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double x = 0;
    if (!parse_double(tok, x))
      throw user_error("--domain " + text + ": number " + std::to_string(item) + " ('" + tok + "') is not a number");
    if (!std::isfinite(x))
      throw user_error("--domain " + text + ": number " + std::to_string(item) + " ('" + tok + "') is not finite");
    spec.numbers.push_back(x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return spec;
}

pdm::AnyDomain<2> make_polygon_domain(const DomainSpec& spec) {
#if PDM_TOOL_HAS_POLYGON2
  return pdm::AnyDomain<2>(pdm::Polygon2::read(spec.path));
#else
  throw user_error("--domain " + spec.text +
                   ": polygon domains are not available in this build yet (pdm/domain/polygon2.hpp is missing)");
#endif
}

// -------------------------------------------------------------------- sites
std::string SiteTable::where(std::size_t i) const { return source + " line " + std::to_string(lines.at(i)); }

SiteTable read_sites(const std::string& path, int dim) {
  SiteTable t;
  t.dim = dim;
  t.source = path == "-" ? "<stdin>" : path;
  std::ifstream file;
  std::istream* in = &std::cin;
  if (path != "-") {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw user_error("cannot read " + path + ": it is a directory");
    file.open(path);
    if (!file) throw user_error("cannot read " + path + ": " + std::strerror(errno));
    in = &file;
  }
  std::string line;
  long number = 0, first_line = 0;
  std::size_t columns = 0;
  while (std::getline(*in, line)) {
    ++number;
    const auto tokens = split_whitespace(line);
    if (tokens.empty() || tokens.front().front() == '#') continue;
    const std::string here = t.source + " line " + std::to_string(number) + ": ";
    if (tokens.size() != std::size_t(dim) && tokens.size() != std::size_t(dim) + 1)
      throw user_error(here + std::to_string(tokens.size()) + " columns, expected " + std::to_string(dim) + " (" +
                       column_names(dim, false) + ") or " + std::to_string(dim + 1) + " (" + column_names(dim, true) +
                       ") for --dim " + std::to_string(dim));
    if (columns == 0) {
      columns = tokens.size();
      first_line = number;
      t.weighted = columns == std::size_t(dim) + 1;
    } else if (tokens.size() != columns) {
      throw user_error(here + std::to_string(tokens.size()) + " columns, but line " + std::to_string(first_line) +
                       " has " + std::to_string(columns) + " (" + column_names(dim, t.weighted) +
                       "); every site line needs the same columns");
    }
    for (std::size_t k = 0; k < tokens.size(); ++k) {
      double x = 0;
      const std::string what = k < std::size_t(dim) ? "coordinate " + std::to_string(k + 1) : std::string("weight");
      if (!parse_double(tokens[k], x))
        throw user_error(here + what + " '" + std::string(tokens[k]) + "' is not a number");
      if (!std::isfinite(x)) throw user_error(here + what + " '" + std::string(tokens[k]) + "' is not finite");
      (k < std::size_t(dim) ? t.coords : t.weights).push_back(x);
    }
    if (!t.weighted) t.weights.push_back(0);
    t.lines.push_back(number);
  }
  if (in->bad()) throw user_error("cannot read " + t.source + " after line " + std::to_string(number));
  if (t.size() == 0)
    throw user_error(t.source + (number ? ": no sites in its " + std::to_string(number) +
                                              " lines (only blank or # comment lines)"
                                        : std::string(": no sites (empty input)")));
  return t;
}

void rethrow_with_lines(const pdm::invalid_input& e, const SiteTable& table) {
  std::string msg = e.what();
  for (const char* prefix : {"PowerDiagram: "})
    if (msg.rfind(prefix, 0) == 0) msg.erase(0, std::strlen(prefix));
  // "site 7", "sites 3 and 8", "weight 2": append the input line of each index.
  static const std::regex ref(R"(\b(sites?|weights?) (\d+)(?: and (\d+))?)");
  std::string out;
  long last_line = -1;
  std::size_t count = 0;
  auto pos = msg.cbegin();
  for (std::sregex_iterator it(msg.begin(), msg.end(), ref), end; it != end; ++it) {
    const auto& m = *it;
    out.append(pos, m[0].first);
    std::string piece = m[1].str() + " ";
    for (int g : {2, 3}) {
      if (!m[g].matched) continue;
      const unsigned long long idx = std::stoull(m[g].str());
      if (g == 3) piece += " and ";
      piece += m[g].str();
      if (idx < table.size()) {
        const long line = table.lines[idx];
        last_line = std::max(last_line, line);
        ++count;
        piece += " (line " + std::to_string(line) + ")";
      }
    }
    out += piece;
    pos = m[0].second;
  }
  out.append(pos, msg.cend());
  if (last_line < 0) throw user_error(table.source + ": " + msg);
  if (count == 1) {  // the prefix names the line already
    static const std::regex single(R"( \(line \d+\))");
    out = std::regex_replace(out, single, "", std::regex_constants::format_first_only);
  }
  throw user_error(table.source + " line " + std::to_string(last_line) + ": " + out);
}

// ------------------------------------------------------------------- output
OutputFile::OutputFile(const std::string& path) : path_(path), out_(&std::cout) {
  if (path.empty() || path == "-") return;
  auto f = std::make_unique<std::ofstream>(path);
  if (!*f) throw user_error("cannot write " + path + ": " + std::strerror(errno));
  out_ = f.get();
  file_ = std::move(f);
}

OutputFile::~OutputFile() = default;

void OutputFile::close() {
  out_->flush();
  if (!*out_) throw user_error("error writing " + (file_ ? path_ : std::string("<stdout>")));
  if (file_) static_cast<std::ofstream&>(*file_).close();
}

RowWriter& RowWriter::operator<<(double x) {
  if (!first_) out_ << ' ';
  out_ << format_number(x);
  first_ = false;
  return *this;
}

RowWriter& RowWriter::operator<<(long long x) {
  if (!first_) out_ << ' ';
  out_ << x;
  first_ = false;
  return *this;
}

void RowWriter::end_row() {
  out_ << '\n';
  first_ = true;
}

}  // namespace pdm_tool
