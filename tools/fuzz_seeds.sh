#!/bin/bash
# Writes the seed corpora of the fuzz targets into tests/fuzz/corpus/<target>/ (committed; rerun to
# regenerate): small real files from tools/fetch-data.sh's datasets and generated ones in every encoding
# the readers take. usage: tools/fuzz_seeds.sh BUILD_DIR   (a build with phongsplat and gen_points)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:?usage: tools/fuzz_seeds.sh BUILD_DIR}" && pwd)
out=$repo/tests/fuzz/corpus
data=$repo/data/cgal
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for t in ply xyz las mesh splat_ply camera store; do mkdir -p "$out/$t"; rm -f "$out/$t"/seed-*; done
gen=$build/tools/gen/gen_points
ps=$build/phongsplat

# PLY: generated binary (normals, colours, doubles), real ASCII ones, and one big-endian.
"$gen" --surface sphere --count 40 -o "$out/ply/seed-normals.ply" >/dev/null
"$gen" --surface torus --count 40 --colors --no-normals -o "$out/ply/seed-colors.ply" >/dev/null
"$gen" --surface sphere --count 30 --double -o "$out/ply/seed-double.ply" >/dev/null
cp "$data/data/points_3/colors.ply" "$out/ply/seed-cgal-colors.ply"
/usr/bin/python3 - "$out/ply/seed-be.ply" <<'PY'
import struct, sys
pts = [(0.5 * i, -1.0 * i, 2.0 + i, 0.0, 0.0, 1.0, 10 * i, 20, 30) for i in range(8)]
head = ("ply\nformat binary_big_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
        "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
        "property uchar green\nproperty uchar blue\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n" % len(pts)).encode()
body = b"".join(struct.pack(">6f3B", *p) for p in pts) + struct.pack(">B3i", 3, 0, 1, 2)
open(sys.argv[1], "wb").write(head + body)
PY
# XYZ / PWN: real files cut short, and one with normals.
head -c 4000 "$data/data/points_3/oneK.xyz" | head -n -1 > "$out/xyz/seed-oneK.xyz"
head -n 60 "$data/data/points_3/half.xyz" > "$out/xyz/seed-half.xyz"
printf '0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n# comment\n1 1 0.5 0 0.7071 0.7071\n' > "$out/xyz/seed-normals.xyz"
# LAS: a real tile and generated 1.2 / 1.4 headers.
cp "$data/examples/Point_set_processing_3/data/pig_points.las" "$out/las/seed-pig.las"
/usr/bin/python3 - "$out/las" <<'PY'
import struct, sys
def las(minor, fmt, reclen, pts):
    header = {2: 227, 3: 235, 4: 375}[minor]
    h = bytearray(header)
    h[0:4] = b"LASF"; h[24] = 1; h[25] = minor
    struct.pack_into("<HIIBHI", h, 94, header, header, 0, fmt, reclen, len(pts) if fmt < 6 else 0)
    struct.pack_into("<3d3d", h, 131, 0.01, 0.01, 0.01, 100.0, -50.0, 0.0)
    if minor >= 4: struct.pack_into("<Q", h, 247, len(pts))
    rgb = {2: 20, 3: 28, 7: 30, 8: 30}.get(fmt)
    body = b""
    for i, (x, y, z) in enumerate(pts):
        r = bytearray(reclen); struct.pack_into("<3i", r, 0, x, y, z)
        if rgb is not None: struct.pack_into("<3H", r, rgb, 256 * i, 512, 65535)
        body += bytes(r)
    return bytes(h) + body
pts = [(i * 100, -i * 50, i * i) for i in range(12)]
open(sys.argv[1] + "/seed-12-f2.las", "wb").write(las(2, 2, 26, pts))
open(sys.argv[1] + "/seed-14-f7.las", "wb").write(las(4, 7, 36, pts))
open(sys.argv[1] + "/seed-13-f0.las", "wb").write(las(3, 0, 20, pts))
PY
# Meshes (the first byte picks the reader: even = OFF, odd = OBJ).
for m in tetrahedron icosahedron; do { printf '\x00'; cat "$data/data/meshes/$m.off"; } > "$out/mesh/seed-$m.off"; done
{ printf '\x01'; printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1 2 3\nf 1//1 2//1 4//1\nf -1 -2 -3\n'; } > "$out/mesh/seed-quad.obj"
# Splat PLY: a fitted sphere.
"$gen" --surface sphere --count 400 -o "$tmp/sphere.ply" >/dev/null
"$ps" fit "$tmp/sphere.ply" -o "$out/splat_ply/seed-sphere.ply" >/dev/null
# Cameras (the first byte picks: even = camera, odd = camera path).
{ printf '\x00'; printf '{"eye": [2.5, 1.5, 2.0], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y": 35}'; } > "$out/camera/seed-camera.json"
{ printf '\x01'; printf '{"fov_y": 40, "keyframes": [{"eye": [3, 0, 0], "target": [0, 0, 0]}, {"eye": [0, 3, 0], "target": [0, 0, 0], "up": [0, 0, 1]}], "frames_between": 3}'; } > "$out/camera/seed-path.json"
{ printf '\x01'; printf '{"frames": [{"eye": [1, 2, 3], "target": [0, 0, 0], "fov_y": 50}]}'; } > "$out/camera/seed-frames.json"
# A store of two chunks (the container format of tests/fuzz/harness.h).
"$gen" --surface sphere --count 3000 -o "$tmp/s.ply" >/dev/null
"$ps" build "$tmp/s.ply" -o "$tmp/s.store" --memory 16M --quiet --force >/dev/null
/usr/bin/python3 - "$tmp/s.store" "$out/store/seed-sphere.store" <<'PY'
import struct, sys, os
out = b""
for name in ["meta.json", "hierarchy.bin", "chunks/top.bin", "chunks/0.bin", "occupancy.vdb"]:
    p = os.path.join(sys.argv[1], name)
    b = open(p, "rb").read() if os.path.exists(p) else b""
    out += struct.pack("<I", len(b)) + b
open(sys.argv[2], "wb").write(out)
PY
du -sh "$out"/* | sed "s|$repo/||"
