#!/bin/bash
# The whole test suite in a clang build with AddressSanitizer and UndefinedBehaviorSanitizer (build-fuzz/,
# the tree tools/fuzz.sh fuzzes in: its libFuzzer targets come along), then a short run of every fuzz
# target from its seed corpus. Any sanitizer report fails the test that raised it; any fuzz finding fails
# this script. tools/test.sh (CI) runs it after the regular suite, with 10 s a target.
# usage: tools/test-sanitized.sh [--hostile-only] [FUZZ_SECONDS per target, default 20]
#   default:        every test (here, 2 cores: about 7 minutes to build, 8 to run; docs/RELIABILITY.md)
#   --hostile-only: only the tests labelled hostile_input (readers, store checks, options, input
#                   extremes, the kept fuzz inputs) and only what they need built: a quick check while
#                   working on a reader
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
hostile=0
if [[ ${1:-} == --hostile-only ]]; then hostile=1; shift; fi
seconds=${1:-20}
build=$(bash "$repo/tools/configure-sanitized.sh")
fuzz_targets=(fuzz_ply fuzz_xyz fuzz_las fuzz_mesh fuzz_splat_ply fuzz_camera fuzz_store)
label=()
if ((hostile)); then
  # The executables behind the hostile_input label, as tests/CMakeLists.txt lists them.
  mapfile -t tests < <(sed -n 's/^set(hostile_input_tests \(.*\))$/\1/p' "$repo/tests/CMakeLists.txt" | tr ' ' '\n')
  ((${#tests[@]})) || { echo "test-sanitized.sh: no hostile_input_tests list in tests/CMakeLists.txt" >&2; exit 1; }
  cmake --build "$build" -j "$(nproc)" --target phongsplat "${fuzz_targets[@]}" "${tests[@]}"
  label=(-L hostile_input)
else
  cmake --build "$build" -j "$(nproc)"
fi
# Leak checking is off for the suite: most tests run Mesa's llvmpipe, whose driver is unloaded at exit and
# leaves allocations LeakSanitizer cannot attribute to any library (so no suppression can name them). The
# fuzz targets (every reader, no GL) run with it on (tools/fuzz.sh).
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 1800 "${label[@]}")
FUZZ_NO_BUILD=1 FUZZ_SEED=1 bash "$repo/tools/fuzz.sh" "$seconds"  # the targets were built above
