#!/bin/bash
# Every mesh of the fetched data (tools/fetch-data.sh: libcgal-demo's .off and .obj files with faces) built
# into a store and measured against the mesh itself through the streaming runtime: `phongsplat tradeoff
# STORE --reference-input MESH` at each --sse, Phong splats, VIEWS views around it. The worst meshes by
# silhouette and by shading show where the levels fall short of the surface.
# usage: tools/sweep-quality.sh [OUTDIR [DATADIR [SSE_LIST [VIEWS]]]]
#        (defaults: build/sweep-quality, data/cgal, 1, 4)
# Writes OUTDIR/quality.tsv (one row per mesh and --sse: splats drawn, PSNR dB on the pixels both cover,
# median and RMS normal angle in degrees, silhouette fraction) and OUTDIR/<name>/ (the tradeoff report,
# contact and error sheets); prints the rows, then the five worst by silhouette and by PSNR. Exits 1 when
# a build or a measurement failed.
set -u
cd "$(dirname "$0")/.."
out=${1:-build/sweep-quality}
data=${2:-data/cgal}
sse=${3:-1}
views=${4:-4}
ps=${PHONGSPLAT:-build/phongsplat}
[[ -x $ps ]] || { echo "sweep-quality: $ps not built (cmake --build build)" >&2; exit 2; }
[[ -d $data ]] || { echo "sweep-quality: no $data (run tools/fetch-data.sh)" >&2; exit 2; }
mkdir -p "$out"
tsv=$out/quality.tsv
printf "file\tsse\tsplats\tpsnr_db\tmedian_deg\trms_deg\tsilhouette\n" > "$tsv"
failed=0 total=0
while IFS= read -r -d '' f; do
  # Meshes only: an OFF or OBJ without faces is a point set (CGAL writes point sets as OFF).
  case ${f,,} in
    *.off) # the header's face count: "OFF V F E" on one line, or "OFF" then "V F E" (comments skipped)
      faces=$(grep -v '^\s*#' "$f" | grep -v '^\s*$' | head -n 2 | tr '\n' ' ' |
              awk '{ i = ($1 ~ /OFF$/) ? 2 : 1; print $(i + 1) }') ;;
    *.obj) faces=$(grep -c '^f ' "$f") ;;
  esac
  [[ ${faces:-0} =~ ^[0-9]+$ && ${faces:-0} -gt 0 ]] || continue
  name=$(echo "${f#"$data"/}" | tr '/' '_')
  store=$out/$name.store
  rm -rf "$store" "$store.building"
  total=$((total + 1))
  if ! timeout 600 "$ps" build "$f" -o "$store" --quiet > /dev/null 2> "$out/$name.err"; then
    failed=$((failed + 1))
    echo "$f: build failed: $(head -n1 "$out/$name.err")"
    continue
  fi
  if ! timeout 600 "$ps" tradeoff "$store" -o "$out/$name" --reference-input "$f" --sse "$sse" --modes phong \
      --views "$views" --repeat 1 --quiet > /dev/null 2> "$out/$name.err"; then
    failed=$((failed + 1))
    echo "$f: tradeoff failed: $(head -n1 "$out/$name.err")"
    rm -rf "$store"
    continue
  fi
  rm -rf "$store"
  # results.csv's rows over all views: mode, ..., splats (4th), view "all" (7th), psnr (9th), median (11th),
  # rms (12th), silhouette fraction (14th), sse (16th).
  awk -F, -v f="$f" '$7 == "all" { printf "%s\t%s\t%s\t%s\t%s\t%s\t%s\n", f, $16, $4, $9, $11, $12, $14 }' \
    "$out/$name/results.csv" | tee -a "$tsv"
done < <(find "$data" -type f \( -iname '*.off' -o -iname '*.obj' \) -print0 | sort -z)
echo "sweep-quality: $((total - failed)) of $total meshes built and measured; table in $tsv"
echo "worst silhouettes (fraction of the mesh's pixels covered by one picture only):"
tail -n +2 "$tsv" | sort -t$'\t' -k7,7gr | head -5 | cut -f1,2,3,7
echo "worst shading (PSNR dB on the pixels both cover):"
tail -n +2 "$tsv" | sort -t$'\t' -k4,4g | head -5 | cut -f1,2,3,4
[[ $failed == 0 ]]
