#!/bin/bash
# The whole test suite in a clang build with AddressSanitizer and UndefinedBehaviorSanitizer (build-fuzz/,
# the tree tools/fuzz.sh fuzzes in: its libFuzzer targets come along), then a short run of every fuzz
# target from its seed corpus. Any sanitizer report fails the test that raised it; any fuzz finding fails
# this script. Not yet part of tools/test.sh (CI): see docs/RELIABILITY.md for where it stands.
# usage: tools/test-sanitized.sh [FUZZ_SECONDS per target, default 20]
set -euo pipefail
# -O1 with line tables only: a third less compile and far less link time than -O2 -g, stack traces
# still name files and lines.
repo=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-20}
build=$repo/build-fuzz
CC=clang CXX=clang++ cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DPHONGSPLAT_FUZZ=ON \
  -DPHONGSPLAT_SANITIZE=address,undefined,float-cast-overflow -DPHONGSPLAT_BUILD_BENCH=OFF -DPHONGSPLAT_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
# Leak checking is off for the suite: most tests run Mesa's llvmpipe, whose driver is unloaded at exit and
# leaves allocations LeakSanitizer cannot attribute to any library (so no suppression can name them). The
# fuzz targets (every reader, no GL) run with it on (tools/fuzz.sh).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 1800)
FUZZ_NO_BUILD=1 FUZZ_SEED=1 bash "$repo/tools/fuzz.sh" "$seconds"  # the targets were built above
