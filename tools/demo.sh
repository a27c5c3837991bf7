#!/bin/bash
# The main job on the default dataset, from nothing: installs the Debian packages, fetches libcgal-demo's
# data, builds phongsplat, builds an out-of-core LOD store from fandisk sampled densely (1M samples),
# renders it through the streaming runtime (one converged image, and a budgeted camera path with one CSV
# row of stats per frame) and measures it against the mesh (`tradeoff STORE --reference-input`); builds
# building.ply into a store and takes a screenshot of the viewer on it (HUD included, under a virtual
# display); then fits Phong splats to fandisk (mesh, sharp creases), building.ply (point set with
# normals) and urban.las (aerial lidar without normals, normals estimated) and renders them.
# usage: tools/demo.sh [OUT_DIR]   (default out/; as root on a fresh machine)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$repo/out}
build=$repo/build-demo
bash "$repo/tools/setup.sh"
bash "$repo/tools/fetch-data.sh"
cmake -S "$repo" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPHONGSPLAT_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target phongsplat
ps=$build/phongsplat
data=$repo/data/cgal
mkdir -p "$out"

echo "== fandisk, 1M samples -> LOD store -> streaming runtime (deterministic, budgeted)"
"$ps" build "$data/data/meshes/fandisk.off" --samples 1000000 -o "$out/fandisk.store" --memory 256M --force --quiet
"$ps" info "$out/fandisk.store" > "$out/fandisk_store_info.json"
"$ps" render "$out/fandisk.store" --size 640x480 --view 60,30 --sse 1 -o "$out/fandisk_store.png" \
  --stats "$out/fandisk_store_stats.json"
# A path once around it, closing in, under budgets small enough to make it stream (1 MiB of GPU pool,
# 256 KiB of host cache, 64 KiB uploaded per frame): one PNG and one CSV row per frame.
"$ps" render "$out/fandisk.store" --size 640x480 --view 60,30 --orbit-frames 24 --deterministic \
  --budget-splats 150k --budget-gpu 1M --budget-cache 256K --budget-upload 64K --frames "$out/fandisk_path" \
  --stats "$out/fandisk_path_stats.csv" -o "$out/fandisk_path_last.png"
echo "demo: the path's per-frame stats (splats, bytes, nodes, complete):"
cut -d, -f1-6,8-10,14 "$out/fandisk_path_stats.csv" | head -6
# The store against ground truth: the mesh itself drawn by the mesh renderer from four views, each
# --sse's converged frame compared on the pixels both cover and by silhouette.
"$ps" tradeoff "$out/fandisk.store" -o "$out/fandisk_store_quality" --reference-input "$data/data/meshes/fandisk.off" \
  --sse 4,1,0.25 --modes phong --quiet > /dev/null
echo "demo: the store against the mesh (out/fandisk_store_quality/report.md):"
grep '^| ' "$out/fandisk_store_quality/report.md" | head -5

echo "== fandisk: mesh -> splats -> flat, gouraud, phong, and the mesh itself (ground truth)"
"$ps" fit "$data/data/meshes/fandisk.off" -o "$out/fandisk.ply"
for mode in flat gouraud phong; do
  "$ps" render "$out/fandisk.ply" --mode $mode --size 640x480 --view 60,30 -o "$out/fandisk_$mode.png" \
    --stats "$out/fandisk_${mode}_stats.json"
done
"$ps" render "$data/data/meshes/fandisk.off" --mode mesh --size 640x480 --view 60,30 -o "$out/fandisk_mesh.png"

echo "== building.ply -> LOD store -> the viewer (under a virtual display), HUD included"
"$ps" build "$data/data/points_3/building.ply" -o "$out/building.store" --memory 16M --force --quiet
xvfb-run -a -s "-screen 0 1280x800x24" "$ps" view "$out/building.store" --size 960x600 --view 40,25 --up z \
  --frames 60 --screenshot "$out/viewer_building_store.png" --quiet | tail -1

echo "== building.ply: point set with normals"
"$ps" fit "$data/data/points_3/building.ply" -o "$out/building.ply"
"$ps" render "$out/building.ply" --size 640x480 --view 40,25 --up z -o "$out/building_phong.png"

echo "== urban.las: LAS lidar, normals estimated"
"$ps" fit "$data/examples/Point_set_processing_3/data/urban.las" -o "$out/urban.ply"
"$ps" render "$out/urban.ply" --size 640x480 --view 30,50 --up z -o "$out/urban_phong.png"

echo "demo: pictures in $out:"
ls "$out"/*.png
