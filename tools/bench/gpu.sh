#!/bin/bash
# The GPU figures in one go, for a machine that has a GPU but not this project's Debian packages.
#
#   tools/bench/gpu.sh pack BUILD_DIR PACK.tar.gz
#       here: the phongsplat binary, bench_render, bench_stream and gen_points, every shared library they
#       load except the C runtime and the GL/EGL vendor libraries (the GPU machine brings its own driver's),
#       and the fandisk mesh, into one archive (OpenVDB alone is 57 MB: compressed, the whole is ~20 MB).
#   tools/bench/gpu.sh run PACK.tar.gz OUT.json [--quick]
#       there (or here, to test it on llvmpipe): unpacks into a temporary folder and writes OUT.json, one
#       JSON object: the GL renderer string, bench_render (100k and 1M splats at 512x512 and 1920x1080, every
#       mode, the *-late modes as the A/B of the early depth test), bench_stream on a store of 20M generated
#       terrain points (1M and 5M splat budgets), and a tradeoff of fandisk (results.csv rows over all views).
#       --quick: 10k splats, a 200k-point store and a 2-epsilon tradeoff (a minute on llvmpipe; for testing).
# Budget: under 5 minutes on a GPU machine with 16 cores (the full run); the store build dominates.
set -euo pipefail
cmd=${1:-}
case $cmd in
pack)
  build=$2 pack=$3
  repo=$(cd "$(dirname "$0")/../.." && pwd)
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/gpu/bin" "$tmp/gpu/lib" "$tmp/gpu/data"
  bins=("$build/phongsplat" "$build/tools/bench/bench_render" "$build/tools/bench/bench_stream" "$build/tools/gen/gen_points")
  cp "${bins[@]}" "$tmp/gpu/bin/"
  # Shared libraries but the C runtime and GL dispatch/vendor libraries (glvnd: the driver provides them).
  ldd "${bins[@]}" | awk '/=> \// {print $3}' | sort -u |
    grep -vE '/(libc|libm|libdl|librt|libpthread|ld-linux[^/]*|libEGL[^/]*|libGL[^/]*|libGLX[^/]*|libGLdispatch|libOpenGL)\.so' |
    xargs -r cp -L -t "$tmp/gpu/lib/"
  cp "$repo/data/cgal/data/meshes/fandisk.off" "$tmp/gpu/data/"
  cp "$0" "$tmp/gpu/gpu.sh"
  tar -czf "$pack" -C "$tmp" gpu
  echo "gpu.sh: wrote $pack ($(du -h "$pack" | cut -f1))" >&2
  ;;
run)
  pack=$2 out=$3 quick=${4:-}
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  tar -xzf "$pack" -C "$tmp"
  g=$tmp/gpu
  export LD_LIBRARY_PATH=$g/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  if [[ $quick == --quick ]]; then
    counts=10000 points=200000 budgets=20k,50k eps=0.004,0.016 samples=30000
  else
    counts=100000,1000000 points=20M budgets=1M,5M eps=0.001,0.002,0.004,0.008,0.016 samples=400000
  fi
  t0=$(date +%s)
  "$g/bin/bench_render" --frames 3 --counts "$counts" >"$tmp/render.jsonl"
  "$g/bin/gen_points" --surface terrain --count "$points" --no-normals --noise 0.02 -o "$tmp/terrain.ply" >/dev/null
  "$g/bin/phongsplat" build "$tmp/terrain.ply" -o "$tmp/terrain.store" --memory 4G --epsilon 0.01 --quiet --force \
    >"$tmp/build.json"
  "$g/bin/bench_stream" "$tmp/terrain.store" --budgets "$budgets" --frames 4 --size 1920x1080 --sse 0.25 \
    --budget-gpu 1G --budget-cache 1G >"$tmp/stream.jsonl"
  "$g/bin/phongsplat" tradeoff "$g/data/fandisk.off" -o "$tmp/tradeoff" --samples "$samples" --size 512x512 \
    --epsilons "$eps" --quiet >"$tmp/ratios.txt"
  t1=$(date +%s)
  # One JSON object: the lines as arrays, the tradeoff's all-view rows as objects.
  {
    echo "{\"host\":\"$(hostname)\",\"seconds\":$((t1 - t0)),"
    echo "\"bench_render\":["; paste -sd, "$tmp/render.jsonl"; echo "],"
    echo "\"build\":"; cat "$tmp/build.json"; echo ","
    echo "\"bench_stream\":["; paste -sd, "$tmp/stream.jsonl"; echo "],"
    echo "\"tradeoff\":["
    awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) h[i] = $i; next} $7 == "all" {
      printf "%s{", (n++ ? "," : ""); for (i = 1; i <= NF; ++i) if ($i != "")
        printf "%s\"%s\":%s", (i > 1 ? "," : ""), h[i], ($i ~ /^[0-9.eE+-]+$/ ? $i : "\"" $i "\""); printf "}\n" }' \
      "$tmp/tradeoff/results.csv"
    echo "],\"tradeoff_ratios\":\"$(tr '\n' ' ' <"$tmp/ratios.txt")\"}"
  } >"$out"
  echo "gpu.sh: wrote $out in $((t1 - t0)) s" >&2
  ;;
*)
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
  [[ $cmd == -h || $cmd == --help ]] && exit 0 || exit 2
  ;;
esac
