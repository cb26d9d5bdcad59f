#ifndef PDM_EXAMPLES_PDM_COMMANDS_HPP
#define PDM_EXAMPLES_PDM_COMMANDS_HPP
// Self-registering subcommands of the `pdm` tool: each examples/pdm/cmd_*.cpp
// defines one with `static pdm_tool::Command reg{"name", setup};`, where setup
// adds the subcommand and its options to the app and sets its callback.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace pdm_tool {

struct Command {
  using Setup = std::function<void(CLI::App&)>;
  Command(std::string name, Setup setup) { registry().push_back({std::move(name), std::move(setup)}); }
  struct Entry {
    std::string name;
    Setup setup;
  };
  static std::vector<Entry>& registry() {
    static std::vector<Entry> r;
    return r;
  }
};

/// Thrown by subcommands for a user error; main prints "pdm: <message>" and exits 1.
struct user_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace pdm_tool

#endif  // PDM_EXAMPLES_PDM_COMMANDS_HPP
