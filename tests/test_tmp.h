// Scratch files and command runs for the tests. A scratch folder per test process: ctest runs the tests
// of one file in parallel processes, which must not share file names.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

namespace ps::test {

/// PHONGSPLAT_TEST_TMP/<pid>/<name>; the folder is created on first use.
inline std::string scratch(const std::string& name) {
  const std::string dir = std::string(PHONGSPLAT_TEST_TMP) + "/" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

/// scratch("<suite>.<test>.<name>") for the running test ('/' of parameterized names replaced by '_').
inline std::string scratch_for_test(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string unique = std::string(info->test_suite_name()) + "." + info->name() + "." + name;
  std::replace(unique.begin(), unique.end(), '/', '_');
  return scratch(unique);
}

/// Writes `bytes` to scratch_for_test(name) and returns the path.
inline std::string write_scratch_file(const std::string& name, const std::string& bytes) {
  const std::string path = scratch_for_test(name);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), std::streamsize(bytes.size()));
  return path;
}

/// The whole file as bytes ("" when it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Every regular file under `dir` but meta.json (which records timings), by path relative to `dir`:
/// what two builds of the same input must agree on byte for byte.
inline std::map<std::string, std::string> store_files(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "meta.json")
      out[std::filesystem::relative(e.path(), dir).string()] = slurp(e.path().string());
  return out;
}

/// Files directly in `dir` whose extension is `ext` (".raw"); 0 when `dir` does not exist.
inline std::size_t count_files(const std::string& dir, const std::string& ext) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) n += e.path().extension() == ext;
  return n;
}

struct CommandResult {
  int status = -1;  ///< exit status; -1 when the command did not exit normally
  std::string out, err;
};

/// Runs a shell command line with stdout and stderr captured in scratch files named after `tag`.
inline CommandResult run_command(const std::string& command, const std::string& tag = "command") {
  const std::string o = scratch(tag + "_stdout.txt"), e = scratch(tag + "_stderr.txt");
  const int rc = std::system((command + " >" + o + " 2>" + e).c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(o), slurp(e)};
}

/// `xvfb-run` with the X authority file in this test's scratch folder: without -f, xvfb-run makes its own
/// temporary folder and, when the command exits quickly, sometimes fails removing it ("problem while
/// cleaning up temporary directory", exit 5) although the command itself succeeded.
inline std::string xvfb_run() {
  return "xvfb-run -a -f '" + scratch_for_test("Xauthority") + "' -s \"-screen 0 1024x768x24\" ";
}

}  // namespace ps::test
