#ifndef PDM_CORE_ERRORS_HPP
#define PDM_CORE_ERRORS_HPP
// Exceptions thrown by pdm. Every message names the offending item.
#include <stdexcept>
#include <string>

namespace pdm {

/// Input that violates a documented precondition (NaN coordinates, a site
/// outside the domain, duplicate sites, inconsistent targets, a bad mesh...).
struct invalid_input : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// A numerical procedure could not reach its goal (a solver that stalls,
/// a periodic image set that cannot cover huge weights...).
struct numerical_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Files that cannot be read or parsed.
struct io_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace pdm

#endif  // PDM_CORE_ERRORS_HPP
