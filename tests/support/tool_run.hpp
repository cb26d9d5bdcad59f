#ifndef PDM_TESTS_SUPPORT_TOOL_RUN_HPP
#define PDM_TESTS_SUPPORT_TOOL_RUN_HPP
// Running the `pdm` tool (PDM_TOOL) from a test as a user would, in a fresh
// per-test directory.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace pdm_test {

struct ToolRun {
  int status = -1;  ///< exit status; -1 when the tool did not exit normally
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `pdm ARGS` in `dir`, stdin from `stdin_path` (default /dev/null).
inline ToolRun run_tool(const std::string& args, const std::filesystem::path& dir, const std::string& stdin_path = "") {
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "cd '" + dir.string() + "' && '" PDM_TOOL "' " + args + " > '" + out.string() + "' 2> '" +
                          err.string() + "' < '" + (stdin_path.empty() ? std::string("/dev/null") : stdin_path) + "'";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
}

/// A fixture with a fresh directory per test, removed afterwards.
class ToolTest : public ::testing::Test {
 protected:
  std::filesystem::path dir;
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = std::filesystem::temp_directory_path() /
          ("pdm_tool_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  /// Writes `text` to dir/name and returns the path.
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = dir / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  ToolRun run(const std::string& args, const std::string& stdin_path = "") const {
    return run_tool(args, dir, stdin_path);
  }
};

}  // namespace pdm_test

#endif  // PDM_TESTS_SUPPORT_TOOL_RUN_HPP
