#!/bin/bash
# End-to-end preprocessor benchmark: generates N points (tools/gen/gen_points, streaming), builds a store
# with a memory budget, and prints one JSON line with points/s, peak resident memory (/usr/bin/time -v)
# and the share of each phase (from the store's meta.json).
# usage: tools/bench/bench_build.sh BUILD_DIR N [MEMORY=1G] [THREADS=2] [SURFACE=city] [WORKDIR=/tmp] [EPSILON]
# EPSILON: passed as --epsilon (an A/B against an older binary needs the same tolerance: builds before
# 2026-12-16 defaulted to 1e-4 of the diagonal, later ones to the measured auto); empty: the binary's default.
set -euo pipefail
build=$1 n=$2 memory=${3:-1G} threads=${4:-2} surface=${5:-city} work=${6:-/tmp} epsilon=${7:-}
eps_arg=()
[[ -n $epsilon ]] && eps_arg=(--epsilon "$epsilon")
input=$work/bench_build_${surface}_$n.ply
store=$work/bench_build_${surface}_$n.store
[[ -f $input ]] || "$build/tools/gen/gen_points" --surface "$surface" --count "$n" -o "$input" >/dev/null
/usr/bin/time -v "$build/phongsplat" build "$input" -o "$store" --memory "$memory" --threads "$threads" --force \
  "${eps_arg[@]}" --quiet >"$work/bench_build.out" 2>"$work/bench_build.time"
rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/bench_build.time")
wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$work/bench_build.time")
seconds=$(echo "$wall" | awk -F: '{ if (NF == 3) print $1 * 3600 + $2 * 60 + $3; else print $1 * 60 + $2 }')
phases=$(sed -n 's/.*"seconds": {\(.*\)}.*/\1/p' "$store/meta.json" | tr -d '\n')
splats=$(sed -n 's/.*"splats": *\([0-9]*\)}.*/\1/p' "$store/meta.json" | head -1)
echo "{\"bench\":\"build\",\"surface\":\"$surface\",\"points\":$n,\"memory\":\"$memory\",\"threads\":$threads," \
  "\"seconds\":$seconds,\"points_per_second\":$(awk "BEGIN {print int($n / $seconds)}"),\"peak_rss_mib\":$((rss_kb / 1024))," \
  "\"splats\":${splats:-0},\"phase_seconds\":{$phases}}" | tr -d '\n'
echo
