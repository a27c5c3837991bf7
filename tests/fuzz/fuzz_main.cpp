// One libFuzzer executable per target (PHONGSPLAT_FUZZ_TARGET names it; tests/fuzz/harness.h).
#include "harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ps::fuzz::run(PHONGSPLAT_FUZZ_TARGET, data, size);
  return 0;
}
