#!/bin/bash
# The whole test suite from nothing: installs the Debian packages, fetches the real datasets, builds,
# runs every test; then every test again in a clang ASan + UBSan build, and each fuzz target for 10 seconds
# (tools/test-sanitized.sh).
# usage: tools/test.sh [BUILD_DIR]   (default build-test; as root on a fresh machine)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$repo/build-test}
bash "$repo/tools/setup.sh"
bash "$repo/tools/fetch-data.sh"
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "$(nproc)"
(cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 900)
bash "$repo/tools/test-sanitized.sh" 10
