#ifndef PDM_IO_TEXT_HPP
#define PDM_IO_TEXT_HPP
// Parsing the whitespace-separated numbers of pdm's text inputs (sites,
// weights, polygon rings): std::from_chars, so "nan" and "inf" parse (and are
// then rejected by the caller with a message naming them), a leading '+' is
// allowed, and a token must be a whole number ("1x" is not).
#include <charconv>
#include <string_view>
#include <system_error>
#include <vector>

namespace pdm::io {

/// The fields of `line` separated by spaces, tabs or a trailing '\r'.
inline std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && space(line[k])) ++k;
    const std::size_t start = k;
    while (k < line.size() && !space(line[k])) ++k;
    if (k > start) tokens.push_back(line.substr(start, k - start));
  }
  return tokens;
}

/// Parses the whole token as a double; false if it is not one.
inline bool parse_double(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

/// True for blank lines and '#' comments.
inline bool is_blank_or_comment(std::string_view line) {
  const auto first = line.find_first_not_of(" \t\r");
  return first == std::string_view::npos || line[first] == '#';
}

}  // namespace pdm::io

#endif  // PDM_IO_TEXT_HPP
