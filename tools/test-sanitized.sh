#!/bin/bash
# The whole test suite again in a clang build with AddressSanitizer and UndefinedBehaviorSanitizer
# (build-fuzz/, the tree tools/fuzz.sh fuzzes in: its libFuzzer targets come along), then a short run of
# every fuzz target from its seed corpus. Any sanitizer report fails the test that raised it; any fuzz
# finding fails this script. tools/test.sh runs it after the regular suite.
# usage: tools/test-sanitized.sh [FUZZ_SECONDS per target, default 20]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-20}
build=$repo/build-fuzz
CC=clang CXX=clang++ cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPHONGSPLAT_FUZZ=ON \
  -DPHONGSPLAT_SANITIZE=address,undefined,float-cast-overflow -DPHONGSPLAT_BUILD_BENCH=OFF -DPHONGSPLAT_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
# Leaks inside the GL driver (Mesa's llvmpipe, loaded by EGL and GLX) are the driver's, not ours: the
# suppressions name only those libraries.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0
export LSAN_OPTIONS=suppressions=$repo/tests/sanitizer/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 1800)
bash "$repo/tools/fuzz.sh" "$seconds"
