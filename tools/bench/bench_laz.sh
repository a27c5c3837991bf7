#!/bin/bash
# LAZ input benchmark (issue 14): the decoder helper's throughput, and a build of a folder of LAZ tiles
# against the same build of their LAS twins, alternated RUNS times so that both see the same machine.
# Data: tools/fetch-data.sh's data/lion, potree-core's lion scan (341,989 points) tiled two ways:
#   TILING=lion: 200 LAZ tiles of 1,710 points on average (one chunk each), with the LAS twins it ships
#   TILING=ept:  its Entwine (EPT) tiles, the same points in 16 LAZ files of up to 50,549 points (chunks of
#                50,000, LASzip's default), whose LAS twins this script writes once into WORKDIR: each tile's
#                bytes before its points (header and VLRs) with the compression bits cleared, then the
#                helper's one-shot records (LAS 1.2-1.3 tiles only: no EVLRs to move)
# usage: tools/bench/bench_laz.sh BUILD_DIR [RUNS=5] [THREADS=2] [WORKDIR=/tmp] [TILING=lion]
# PHONGSPLAT_NODE picks the Node.js binary (the reader's own override; default: node on PATH), e.g. Debian
# 12's Node 18 beside another install; the lines name the version that ran.
# Prints one JSON line per measurement, then a summary line: the medians, their ratio, and the median of
# the ratios of each LAZ build to the LAS build run just before it.
set -euo pipefail
build=$1 runs=${2:-5} threads=${3:-2} work=${4:-/tmp} tiling=${5:-lion}
repo=$(cd "$(dirname "$0")/../.." && pwd)
lion=$repo/data/lion
[[ -d $lion/lion_takanawa_laz/data ]] || { echo "bench_laz: run tools/fetch-data.sh first" >&2; exit 1; }
helper=$repo/tools/laz/laz-decode.js
node=${PHONGSPLAT_NODE:-$(command -v node || command -v nodejs || true)}
[[ -n $node ]] || { echo "bench_laz: no node or nodejs on PATH (or set PHONGSPLAT_NODE)" >&2; exit 1; }
version=$("$node" --version)
# The helper alone: one server decoding the largest LAZ at hand REPEAT times (the first request also pays
# for Node.js's start), output thrown away; the same for one request of one point gives the start cost.
largest=$(ls -S "$lion"/lion_takanawa_ept_laz/ept-data/*.laz "$lion"/lion_takanawa_laz/data/*.laz | sed -n 1p)
points=$("$node" -e "const b=require('fs').readFileSync(process.argv[1]);console.log(b.readUInt32LE(107))" "$largest")
repeat=20
now() { echo "$EPOCHREALTIME"; }
minus() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a - b }'; }
t0=$(now)
printf '{"file":"%s","count":1}\n' "$largest" | env -u NODE_EXTRA_CA_CERTS "$node" "$helper" --serve >/dev/null
t1=$(now)
for _ in $(seq $repeat); do printf '{"file":"%s"}\n' "$largest"; done | env -u NODE_EXTRA_CA_CERTS "$node" "$helper" --serve >/dev/null
t2=$(now)
awk -v f="$(basename "$largest")" -v n="$version" -v p="$points" -v r=$repeat -v s0="$(minus "$t1" "$t0")" -v s="$(minus "$t2" "$t1")" \
  'BEGIN { printf "{\"bench\":\"laz_decode\",\"node\":\"%s\",\"file\":\"%s\",\"points\":%d,\"repeat\":%d,\"start_seconds\":%.3f,\"seconds\":%.3f,\"points_per_second\":%d}\n", n, f, p, r, s0, s, p * r / (s - s0) }'
case $tiling in
  lion) laz_dir=$lion/lion_takanawa_laz/data las_dir=$lion/lion_takanawa_las/data ;;
  ept)
    laz_dir=$lion/lion_takanawa_ept_laz/ept-data las_dir=$work/bench_laz_ept_las
    rm -rf "$las_dir" && mkdir -p "$las_dir"
    for f in "$laz_dir"/*.laz; do
      twin=$las_dir/$(basename "$f" .laz).las
      "$node" -e '
        const fs = require("fs"), [src, dst] = process.argv.slice(1), h = Buffer.alloc(227);
        const fd = fs.openSync(src, "r"); fs.readSync(fd, h, 0, 227, 0);
        if (h.toString("latin1", 0, 4) !== "LASF" || h[24] !== 1 || h[25] > 3) throw new Error(src + ": not LAS 1.0-1.3");
        const start = h.readUInt32LE(96), head = Buffer.alloc(start); fs.readSync(fd, head, 0, start, 0);
        head[104] &= 0x3f;  // the compression bits
        fs.writeFileSync(dst, head);' "$f" "$twin"
      env -u NODE_EXTRA_CA_CERTS "$node" "$helper" "$f" >>"$twin"
    done ;;
  *) echo "bench_laz: TILING is lion or ept, not $tiling" >&2; exit 2 ;;
esac
# The builds, alternated.
las=() laz=()
for i in $(seq "$runs"); do
  for kind in las laz; do
    store=$work/bench_laz_$kind.store
    s0=$(now)
    PHONGSPLAT_NODE=$node "$build/phongsplat" build "$([[ $kind == las ]] && echo "$las_dir" || echo "$laz_dir")" -o "$store" --threads "$threads" --force --quiet >/dev/null
    s=$(minus "$(now)" "$s0")
    decode=$(sed -n 's/.*"decode": *\([0-9.e-]*\).*/\1/p' "$store/meta.json" | head -1)
    echo "{\"bench\":\"laz_build\",\"tiling\":\"$tiling\",\"input\":\"$kind\",\"run\":$i,\"threads\":$threads,\"seconds\":$s,\"decode_seconds\":${decode:-0}}"
    if [[ $kind == las ]]; then las+=("$s"); else laz+=("$s"); fi
  done
done
same=$(diff -r -x meta.json "$work/bench_laz_las.store" "$work/bench_laz_laz.store" >/dev/null && echo true || echo false)
median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ml=$(median "${las[@]}") mz=$(median "${laz[@]}")
ratios=()  # each LAZ build over the LAS build just before it: the machine's drift cancels in each pair
for i in "${!las[@]}"; do ratios+=("$(awk -v z="${laz[$i]}" -v l="${las[$i]}" 'BEGIN { printf "%.4f", z / l }')"); done
mr=$(median "${ratios[@]}")
awk -v l="$ml" -v z="$mz" -v p="$mr" -v s="$same" -v r="$runs" -v n="$version" -v t="$tiling" \
  'BEGIN { printf "{\"bench\":\"laz_build_summary\",\"node\":\"%s\",\"tiling\":\"%s\",\"runs\":%d,\"las_median_seconds\":%.3f,\"laz_median_seconds\":%.3f,\"laz_over_las\":%.3f,\"paired_ratio_median\":%.3f,\"stores_identical\":%s}\n", n, t, r, l, z, z / l, p, s }'
