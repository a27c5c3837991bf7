// Every kept fuzz input (tests/fuzz/corpus/<target>/: the seed corpora, and each input that once crashed
// a reader, named crash-*) replayed through its target: a reader either accepts the input or throws an
// InputError; anything else aborts the test process (and fails it, as a crash under a sanitizer does).
#include "harness.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

namespace fs = std::filesystem;

class FuzzCorpus : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzCorpus, EveryKeptInputIsAcceptedOrAnInputError) {
  const fs::path dir = fs::path(PHONGSPLAT_FUZZ_CORPUS) / GetParam();
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::size_t inputs = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    SCOPED_TRACE(e.path().string());
    ps::fuzz::run(GetParam(), bytes.data(), bytes.size());
    ++inputs;
  }
  EXPECT_GT(inputs, 0u) << "no seeds for target " << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzCorpus, ::testing::ValuesIn(ps::fuzz::targets()));

}  // namespace
