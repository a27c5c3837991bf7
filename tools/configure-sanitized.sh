#!/bin/bash
# Configures build-fuzz/, the one clang tree with AddressSanitizer + UndefinedBehaviorSanitizer (and
# float-to-int overflow checks) that both tools/test-sanitized.sh (the whole suite) and tools/fuzz.sh (the
# libFuzzer targets, PHONGSPLAT_FUZZ=ON) build in, so that neither reconfigures what the other built.
# -O2 with line tables only: the whole tree builds in about 7 minutes here and the suite runs in about 8
# (at -O1 the suite took 25; full -g mostly costs link time). Stack traces still name files and lines.
# usage: tools/configure-sanitized.sh   (prints the tree's path)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=$repo/build-fuzz
CC=clang CXX=clang++ cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only -DNDEBUG" -DPHONGSPLAT_FUZZ=ON \
  -DPHONGSPLAT_SANITIZE=address,undefined,float-cast-overflow -DPHONGSPLAT_BUILD_BENCH=OFF -DPHONGSPLAT_BUILD_TESTS=ON >/dev/null
echo "$build"
