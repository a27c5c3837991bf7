#!/bin/bash
# Every input file of the fetched data (tools/fetch-data.sh: libcgal-demo's meshes, point sets and LAS
# files), each built into a store, verified and rendered through the streaming runtime.
# usage: tools/sweep-data.sh [OUTDIR [DATADIR]]   (defaults: build/sweep, data/cgal)
# Prints one line per file (exit status of build, verify and render, seconds, splats, the first line of
# any error) and writes OUTDIR/sweep.tsv and OUTDIR/<name>.png; exits 1 when any step failed.
set -u
cd "$(dirname "$0")/.."
out=${1:-build/sweep}
data=${2:-data/cgal}
ps=${PHONGSPLAT:-build/phongsplat}
[[ -x $ps ]] || { echo "sweep-data: $ps not built (cmake --build build)" >&2; exit 2; }
[[ -d $data ]] || { echo "sweep-data: no $data (run tools/fetch-data.sh)" >&2; exit 2; }
mkdir -p "$out"
tsv=$out/sweep.tsv
printf "file\tbuild\tverify\trender\tseconds\tsplats\terror\n" > "$tsv"
failed=0 total=0
while IFS= read -r -d '' f; do
  name=$(echo "${f#"$data"/}" | tr '/' '_')
  store=$out/$name.store
  rm -rf "$store" "$store.building"
  t0=$(date +%s.%N)
  timeout 600 "$ps" build "$f" -o "$store" --quiet > "$out/$name.build.json" 2> "$out/$name.err"
  rb=$? rv=- rr=-
  t1=$(date +%s.%N)
  err=$(head -n1 "$out/$name.err")
  if [[ $rb == 0 ]]; then
    timeout 300 "$ps" verify "$store" > "$out/$name.verify.txt" 2>&1; rv=$?
    [[ $rv == 0 ]] || err=$(grep -v '^verify: [0-9]* / [0-9]* nodes' "$out/$name.verify.txt" | head -n1)
    timeout 300 "$ps" render "$store" -o "$out/$name.png" --size 320x240 --quiet > /dev/null 2> "$out/$name.err"
    rr=$?
    [[ $rr == 0 ]] || err=$(head -n1 "$out/$name.err")
  fi
  err=${err:0:200}
  splats=$(grep -o '"splats":[0-9]*' "$out/$name.build.json" | head -n1 | cut -d: -f2)
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')  # awk is in every Debian; bc is not
  total=$((total + 1))
  [[ $rb == 0 && $rv == 0 && $rr == 0 ]] || failed=$((failed + 1))
  printf "%s\t%s\t%s\t%s\t%.1f\t%s\t%s\n" "$f" "$rb" "$rv" "$rr" "$secs" "${splats:-}" "$err" >> "$tsv"
  printf "%-70s build %s verify %s render %s %6.1f s %8s splats %s\n" "$f" "$rb" "$rv" "$rr" "$secs" "${splats:-}" "$err"
  rm -rf "$store"
done < <(find "$data" -type f \( -iname '*.ply' -o -iname '*.xyz' -o -iname '*.pwn' -o -iname '*.xyzn' -o \
                                -iname '*.las' -o -iname '*.laz' -o -iname '*.off' -o -iname '*.obj' \) -print0 | sort -z)
echo "sweep-data: $((total - failed)) of $total files built, verified and rendered; table in $tsv"
[[ $failed == 0 ]]
