// The pdm command-line tool. Subcommands live in cmd_*.cpp and register
// themselves (commands.hpp).
#include <tbb/global_control.h>

#include <algorithm>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "pdm/core/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"pdm: orthogonal primal-dual meshes (power diagrams, weighted triangulations and their applications)"};
  app.require_subcommand(1);
  int threads = 0;
  app.add_option("--threads", threads, "number of threads (default: all cores)")->check(CLI::NonNegativeNumber);
  auto& reg = pdm_tool::Command::registry();
  std::sort(reg.begin(), reg.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (auto& c : reg) c.setup(app);
  std::unique_ptr<tbb::global_control> limit;
  app.parse_complete_callback([&] {
    if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const pdm_tool::user_error& e) {
    std::cerr << "pdm: " << e.what() << "\n";
    return 1;
  } catch (const pdm::invalid_input& e) {
    std::cerr << "pdm: invalid input: " << e.what() << "\n";
    return 1;
  } catch (const pdm::io_error& e) {
    std::cerr << "pdm: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "pdm: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
