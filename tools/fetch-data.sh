#!/bin/bash
# Fetches the real datasets the tests, demo and benchmarks use, from Debian's libcgal-demo package
# (meshes such as fandisk.off, point sets such as building.ply, LAS lidar such as urban.las).
# usage: tools/fetch-data.sh [DATA_DIR]   (default: <repo>/data; writes DATA_DIR/cgal/{data,examples})
# Idempotent: does nothing when the files are already there. Needs apt-get (no root needed for download).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
dest=${1:-$repo/data}
marker=$dest/cgal/.complete
[[ -f $marker ]] && { echo "fetch-data: $dest/cgal already present" >&2; exit 0; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/phongsplat-fetch.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
echo "fetch-data: downloading libcgal-demo from the Debian mirror" >&2
(cd "$tmp" && apt-get download -qq libcgal-demo >/dev/null 2>&1) || {
  # A fresh machine may never have run apt-get update: lists are needed to find the package.
  if [[ $(id -u) -eq 0 ]]; then apt-get update -qq; fi
  (cd "$tmp" && apt-get download -qq libcgal-demo)
}
mkdir -p "$tmp/x"
dpkg --fsys-tarfile "$tmp"/libcgal-demo_*.deb | tar -x -C "$tmp/x" ./usr/share/doc/libcgal-dev/data.tar.gz \
  ./usr/share/doc/libcgal-dev/examples.tar.gz
doc=$tmp/x/usr/share/doc/libcgal-dev
rm -rf "$dest/cgal.partial" && mkdir -p "$dest/cgal.partial"
tar -xzf "$doc/data.tar.gz" -C "$dest/cgal.partial" data/meshes data/points_3
tar -xzf "$doc/examples.tar.gz" -C "$dest/cgal.partial" examples/Point_set_processing_3/data
touch "$dest/cgal.partial/.complete"
rm -rf "$dest/cgal" && mv "$dest/cgal.partial" "$dest/cgal"
echo "fetch-data: wrote $dest/cgal" >&2
