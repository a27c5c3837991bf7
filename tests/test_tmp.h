// A scratch folder per test process: ctest runs the tests of one file in parallel processes, which must
// not share file names.
#pragma once

#include <filesystem>
#include <string>
#include <unistd.h>

namespace ps::test {

/// PHONGSPLAT_TEST_TMP/<pid>/<name>; the folder is created on first use.
inline std::string scratch(const std::string& name) {
  const std::string dir = std::string(PHONGSPLAT_TEST_TMP) + "/" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

}  // namespace ps::test
