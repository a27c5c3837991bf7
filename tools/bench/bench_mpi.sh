#!/bin/bash
# MPI build benchmark (issue 15): N points of the generated terrain without normals in FILES files (the
# ranks share files), built by one process and by RANKS ranks of mpirun, each with THREADS threads and
# --memory MEMORY; prints one JSON line per build with its phase times (meta.json, rank 0's clock), then
# one with the speed-up and the parallel efficiency (single seconds / (ranks x MPI seconds)) and whether the
# stores are byte-identical (every file but meta.json).
# usage: tools/bench/bench_mpi.sh BUILD_DIR [N=20M] [RANKS=2] [THREADS=1] [FILES=8] [MEMORY=1G] [WORKDIR=/tmp]
set -euo pipefail
build=$1 n=${2:-20M} ranks=${3:-2} threads=${4:-1} files=${5:-8} memory=${6:-1G} work=${7:-/tmp}
input=$work/bench_mpi_terrain_${n}_$files
if [[ ! -f $input/.complete ]]; then
  rm -rf "$input" && mkdir -p "$input"
  count=$(awk -v n="$n" -v f="$files" 'BEGIN { m = n; u = substr(n, length(n)); if (u == "M") m = substr(n, 1, length(n) - 1) * 1e6;
    else if (u == "k") m = substr(n, 1, length(n) - 1) * 1e3; else if (u == "G") m = substr(n, 1, length(n) - 1) * 1e9; printf "%d", m / f }')
  for i in $(seq "$files"); do
    "$build/tools/gen/gen_points" --surface terrain --count "$count" --seed "$i" --no-normals -o "$input/part$i.ply" >/dev/null
  done
  touch "$input/.complete"
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() {  # label, command prefix
  local store=$work/bench_mpi_$1.store s0 s
  s0=$EPOCHREALTIME
  $2 "$build/phongsplat" build "$input" -o "$store" --memory "$memory" --threads "$threads" --force --quiet $3 >/dev/null
  s=$(awk -v a="$EPOCHREALTIME" -v b="$s0" 'BEGIN { printf "%.3f", a - b }')
  local phases
  phases=$(sed -n 's/.*"seconds": {\(.*\)}.*/\1/p' "$store/meta.json" | tr -d '\n')
  echo "{\"bench\":\"mpi_build\",\"run\":\"$1\",\"points\":\"$n\",\"files\":$files,\"threads\":$threads,\"seconds\":$s,\"phase_seconds\":{$phases}}"
  eval "seconds_$1=$s"
}
run single "" ""
run mpi "mpirun -np $ranks --oversubscribe" "--mpi"
same=$(diff -r -x meta.json "$work/bench_mpi_single.store" "$work/bench_mpi_mpi.store" >/dev/null && echo true || echo false)
awk -v a="$seconds_single" -v b="$seconds_mpi" -v r="$ranks" -v s="$same" \
  'BEGIN { printf "{\"bench\":\"mpi_summary\",\"ranks\":%d,\"speedup\":%.3f,\"efficiency\":%.3f,\"stores_identical\":%s}\n", r, a / b, a / (r * b), s }'
