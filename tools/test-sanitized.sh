#!/bin/bash
# The test suite in a clang build with AddressSanitizer and UndefinedBehaviorSanitizer (build-fuzz/, the
# tree tools/fuzz.sh fuzzes in: its libFuzzer targets come along), then a short run of every fuzz target
# from its seed corpus. Any sanitizer report fails the test that raised it; any fuzz finding fails this
# script.
# usage: tools/test-sanitized.sh [--ci] [FUZZ_SECONDS per target, default 20]
#   default: the whole suite (here, 2 cores: about 30 minutes to build and 30 to run; docs/RELIABILITY.md)
#   --ci:    what tools/test.sh (CI) runs after the regular suite: only the tests labelled hostile_input
#            (readers, store checks, options, input extremes, the kept fuzz inputs) and the fuzz targets,
#            and only the targets they need built
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
ci=0
if [[ ${1:-} == --ci ]]; then ci=1; shift; fi
seconds=${1:-20}
build=$repo/build-fuzz
# -O1 with line tables only: a third less compile and far less link time than -O2 -g, stack traces
# still name files and lines.
CC=clang CXX=clang++ cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DPHONGSPLAT_FUZZ=ON \
  -DPHONGSPLAT_SANITIZE=address,undefined,float-cast-overflow -DPHONGSPLAT_BUILD_BENCH=OFF -DPHONGSPLAT_BUILD_TESTS=ON >/dev/null
fuzz_targets=(fuzz_ply fuzz_xyz fuzz_las fuzz_mesh fuzz_splat_ply fuzz_camera fuzz_store)
if ((ci)); then
  # The executables behind the hostile_input label, as tests/CMakeLists.txt lists them.
  mapfile -t tests < <(sed -n 's/^set(hostile_input_tests \(.*\))$/\1/p' "$repo/tests/CMakeLists.txt" | tr ' ' '\n')
  ((${#tests[@]})) || { echo "test-sanitized.sh: no hostile_input_tests list in tests/CMakeLists.txt" >&2; exit 1; }
  cmake --build "$build" -j "$(nproc)" --target phongsplat "${fuzz_targets[@]}" "${tests[@]}"
else
  cmake --build "$build" -j "$(nproc)"
fi
# Leak checking is off for the suite: most tests run Mesa's llvmpipe, whose driver is unloaded at exit and
# leaves allocations LeakSanitizer cannot attribute to any library (so no suppression can name them). The
# fuzz targets (every reader, no GL) run with it on (tools/fuzz.sh).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
label=()
((ci)) && label=(-L hostile_input)
(cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 1800 "${label[@]}")
FUZZ_NO_BUILD=1 FUZZ_SEED=1 bash "$repo/tools/fuzz.sh" "$seconds"  # the targets were built above
