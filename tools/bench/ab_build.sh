#!/bin/bash
# A/B of two preprocessor binaries on one input, back to back on the same machine: the same
# `build INPUT --memory M --threads T --epsilon E`, each under /usr/bin/time -v; one JSON line per binary
# (seconds, points/s, peak RSS, splats, phase seconds from meta.json) and one with the ratios. With
# SAMPLES (a point file with normals, e.g. the input's twin generated with normals), `report_levels` runs
# on both stores and their per-level figures are printed side by side (splats, uncovered, RMS angles).
# usage: tools/bench/ab_build.sh OLD_PHONGSPLAT NEW_PHONGSPLAT INPUT EPSILON [MEMORY=1G] [THREADS=2]
#                                [WORKDIR=/tmp] [SAMPLES] [REPORT_LEVELS=build/tools/bench/report_levels]
# The stores stay in WORKDIR/ab_old.store and WORKDIR/ab_new.store.
set -euo pipefail
if [[ $# -lt 4 ]]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
old=$1 new=$2 input=$3 epsilon=$4 memory=${5:-1G} threads=${6:-2} work=${7:-/tmp} samples=${8:-}
report_levels=${9:-$(dirname "$0")/../../build/tools/bench/report_levels}
points=$(head -c 4096 "$input" | sed -n 's/^element vertex \([0-9]*\).*/\1/p' | head -1)

run() {  # run NAME BINARY: prints the row, leaves seconds in $seconds
  local name=$1 bin=$2 store=$work/ab_$1.store
  /usr/bin/time -v "$bin" build "$input" -o "$store" --memory "$memory" --threads "$threads" --epsilon "$epsilon" \
    --force --quiet >"$work/ab_$name.out" 2>"$work/ab_$name.time"
  local rss_kb wall
  rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$work/ab_$name.time")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$work/ab_$name.time")
  seconds=$(echo "$wall" | awk -F: '{ if (NF == 3) print $1 * 3600 + $2 * 60 + $3; else print $1 * 60 + $2 }')
  rss=$((rss_kb / 1024))
  local phases splats
  phases=$(sed -n 's/.*"seconds": {\(.*\)}.*/\1/p' "$store/meta.json" | tr -d '\n')
  splats=$(sed -n 's/.*"splats": *\([0-9]*\)}.*/\1/p' "$store/meta.json" | head -1)
  [[ -z $points ]] && points=$(sed -n 's/.*"points": *\([0-9]*\),.*/\1/p' "$store/meta.json" | head -1)
  echo "{\"ab\":\"$name\",\"binary\":\"$bin\",\"input\":\"$input\",\"points\":$points,\"memory\":\"$memory\"," \
    "\"threads\":$threads,\"epsilon\":$epsilon,\"seconds\":$seconds," \
    "\"points_per_second\":$(awk "BEGIN {print int($points / $seconds)}"),\"peak_rss_mib\":$rss," \
    "\"splats\":${splats:-0},\"phase_seconds\":{$phases}}" | tr -d '\n'
  echo
}

run old "$old"
old_seconds=$seconds old_rss=$rss
run new "$new"
echo "{\"ab\":\"ratio\",\"speedup\":$(awk "BEGIN {printf \"%.2f\", $old_seconds / $seconds}")," \
  "\"peak_rss_new_over_old\":$(awk "BEGIN {printf \"%.3f\", $rss / $old_rss}")}" | tr -d '\n'
echo

if [[ -n $samples ]]; then
  for name in old new; do
    "$report_levels" "$work/ab_$name.store" --samples "$samples" --max-samples 400000 >"$work/ab_$name.levels"
  done
  echo "level | splats old / new | uncovered old / new | RMS linear old / new | RMS constant old / new"
  field() { sed -n "s/.*\"$1\":\([^,}]*\).*/\1/p" "$2"; }
  paste -d' ' <(grep '"report":"levels",' "$work/ab_old.levels" | sed -n 's/.*"level":\([0-9]*\).*/\1/p') \
    <(grep '"report":"levels",' "$work/ab_old.levels" | field splats /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_new.levels" | field splats /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_old.levels" | field uncovered /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_new.levels" | field uncovered /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_old.levels" | field rms_deg_linear /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_new.levels" | field rms_deg_linear /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_old.levels" | field rms_deg_constant /dev/stdin) \
    <(grep '"report":"levels",' "$work/ab_new.levels" | field rms_deg_constant /dev/stdin) |
    awk '{printf "%s | %s / %s | %s / %s | %s / %s | %s / %s\n", $1, $2, $3, $4, $5, $6, $7, $8, $9}'
  for name in old new; do grep levels_summary "$work/ab_$name.levels"; done
fi
